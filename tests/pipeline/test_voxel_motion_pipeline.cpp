#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "moth/pipeline/voxel_motion_pipeline.hpp"
#include "moth/sensor/pinhole_camera.hpp"

namespace moth {
namespace {

using Pipeline = VoxelMotionPipeline<PinholeCamera>;

Pipeline make_pipeline() {
  return Pipeline(PinholeCamera(PinholeIntrinsics{64, 48, 50.0, 50.0, 31.5, 23.5}), HashedOccupancyMap{});
}

// A wall 3 m ahead, with a 0.5 m-wide, 1 m-tall block at 2 m whose column range moves.
Image<float> scene(int block_u0) {
  Image<float> img(64, 48, 3.0f);
  for (int v = 10; v < 40; ++v) {
    for (int u = block_u0; u < block_u0 + 12 && u < 64; ++u) img(u, v) = 2.0f;
  }
  return img;
}

// Optical frame looking along world +x from 1 m height: x_world = z_opt, y_world = −x_opt, z_world = −y_opt.
Rigid3d pose() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return make_rigid<double>(R, Eigen::Vector3d(0, 0, 1.0));
}

TEST(VoxelMotionPipeline, BadInputThrowsAndChangesNothing) {
  Pipeline p = make_pipeline();
  const Image<float> ok = scene(5);
  (void)p.step(ok.view(), pose(), Timestamp::from_seconds(1.0));
  const std::size_t blocks = p.map().block_count();

  const Image<float> small(32, 24, 2.0f);
  EXPECT_THROW((void)p.step(small.view(), pose(), Timestamp::from_seconds(1.1)), InvalidArgument);
  Rigid3d bad = pose();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)p.step(ok.view(), bad, Timestamp::from_seconds(1.1)), InvalidArgument);
  EXPECT_THROW((void)p.step(ok.view(), pose(), Timestamp::from_seconds(0.5)), InvalidArgument) << "time went back";
  Image<float> millimetres(64, 48, 3000.0f);
  EXPECT_THROW((void)p.step(millimetres.view(), pose(), Timestamp::from_seconds(1.1)), InvalidArgument)
      << "millimetres fed as metres";
  EXPECT_EQ(p.map().block_count(), blocks);
  EXPECT_EQ(p.differencer().frames(), 1);
  // Still usable.
  EXPECT_NO_THROW((void)p.step(ok.view(), pose(), Timestamp::from_seconds(1.2)));
}

TEST(VoxelMotionPipeline, AllInvalidDepthIsAnEmptyFrame) {
  Pipeline p = make_pipeline();
  Image<float> nan_img(64, 48, std::numeric_limits<float>::quiet_NaN());
  const auto& out = p.step(nan_img.view(), pose(), Timestamp::from_seconds(0.0));
  EXPECT_EQ(out.cloud_points, 0u);
  EXPECT_TRUE(out.tracks.empty());
  EXPECT_TRUE(out.dynamic_voxels.empty());
}

TEST(VoxelMotionPipeline, AMovingBlockBecomesDynamicVoxelsAndTheWallDoesNot) {
  VoxelMotionParams params;
  params.tracked_labels.clear();  // track every cluster, whatever its class
  params.differencer.estimate_floor = false;
  Pipeline p(PinholeCamera(PinholeIntrinsics{64, 48, 50.0, 50.0, 31.5, 23.5}), HashedOccupancyMap{}, params);
  // Map the empty scene first.
  Image<float> wall(64, 48, 3.0f);
  for (int f = 0; f < 5; ++f) (void)p.step(wall.view(), pose(), Timestamp::from_seconds(0.2 * f));
  std::size_t dynamic_frames = 0;
  for (int f = 0; f < 20; ++f) {
    const Image<float> img = scene(4 + 2 * f);
    const auto& out = p.step(img.view(), pose(), Timestamp::from_seconds(1.0 + 0.2 * f));
    for (const VoxelKey& k : out.dynamic_voxels) {
      const Eigen::Vector3f c = voxel_centre(k, 0.1f);
      EXPECT_LT(c.x(), 2.6f) << "a wall voxel (x = 3 m) reported as dynamic";
    }
    dynamic_frames += out.dynamic_voxels.empty() ? 0 : 1;
  }
  EXPECT_GE(dynamic_frames, 18u);
  EXPECT_FALSE(p.last_frame().tracks.empty()) << "the block is tracked";
}

TEST(VoxelMotionPipeline, Deterministic) {
  auto run = [] {
    Pipeline p = make_pipeline();
    Image<float> wall(64, 48, 3.0f);
    for (int f = 0; f < 3; ++f) (void)p.step(wall.view(), pose(), Timestamp::from_seconds(0.2 * f));
    std::vector<VoxelKey> voxels;
    std::vector<double> xs;
    for (int f = 0; f < 15; ++f) {
      const Image<float> img = scene(4 + 3 * f);
      const auto& out = p.step(img.view(), pose(), Timestamp::from_seconds(1.0 + 0.2 * f));
      voxels.insert(voxels.end(), out.dynamic_voxels.begin(), out.dynamic_voxels.end());
      for (const auto& d : out.detections) xs.push_back(d.position.x());
    }
    return std::make_pair(voxels, xs);
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
}  // namespace moth
