#include <gtest/gtest.h>

#include "moth/pipeline/voxel_study.hpp"

namespace moth {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// The HMD study's protocol on simulated data, both configurations; the goal of the voxel issue:
// with the map frozen after mapping, mean total error below 0.10 m and moving error below 0.12 m
// (the study: 0.112 / 0.140 m), no false tracks, and the person tracked on nearly every frame in
// which they are in view.
TEST(VoxelStudy, BeatsTheStudysTable1WithoutMapUpdates) {
  // 785 rendered frames through two pipelines: minutes under sanitizers, whose target is memory
  // errors — the pipeline tests exercise the same code there on small scenes.
  if (kSanitized) GTEST_SKIP() << "slow under sanitizers; the unsanitized build runs it";
  VoxelStudyOptions o;
  const VoxelStudyReport r = run_voxel_study(o);
  const VoxelStudyRun& frozen = r.without_updates;
  EXPECT_LT(frozen.position.total.mean, 0.10);
  EXPECT_LT(frozen.position.moving.mean, 0.12);
  EXPECT_LT(frozen.position.total.max, kStudyVoxelNoUpdates.total_max);
  EXPECT_EQ(frozen.false_tracks, 0);
  EXPECT_EQ(frozen.mapping_false_tracks, 0);
  EXPECT_LE(frozen.tracks, r.view_entries + 1) << "one track per entry into the view, at most one split";
  // At 5 Hz the person can give at most rate × time-in-view detections; ask for 85 % of them.
  EXPECT_GE(static_cast<double>(frozen.position.total.count), 0.85 * o.rate_hz * r.person_in_view_s);
  // With map updates the map absorbs whoever stands still (the study saw the same: 0.155 m).
  EXPECT_LT(r.with_updates.position.moving.mean, 0.12);
  EXPECT_EQ(r.with_updates.false_tracks, 0);
}

TEST(VoxelStudy, InvalidOptionsThrow) {
  VoxelStudyOptions o;
  o.rate_hz = 0.0;
  EXPECT_THROW((void)run_voxel_study(o), InvalidArgument);
}

}  // namespace
}  // namespace moth
