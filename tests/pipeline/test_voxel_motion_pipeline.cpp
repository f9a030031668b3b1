#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "moth/pipeline/voxel_motion_pipeline.hpp"
#include "moth/pipeline/voxel_motion_presets.hpp"
#include "moth/sensor/pinhole_camera.hpp"

namespace moth {
namespace {

using Pipeline = VoxelMotionPipeline<PinholeCamera>;

const PinholeIntrinsics kSmall{64, 48, 50.0, 50.0, 31.5, 23.5};

// The RGB-D preset on a 64×48 z-depth camera; `float` images are metres.
VoxelMotionPreset<PinholeCamera> small_preset() { return presets::rgbd_z_depth(kSmall); }

Pipeline make_pipeline() { return Pipeline(small_preset()); }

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
  EXPECT_EQ(p.detector().frames(), 1);
  // Still usable.
  EXPECT_NO_THROW((void)p.step(ok.view(), pose(), Timestamp::from_seconds(1.2)));
}

TEST(VoxelMotionPipeline, BadConfigurationThrows) {
  VoxelMotionPreset<PinholeCamera> preset = small_preset();
  preset.config.pipeline.measurement_sigma = 0.0;
  EXPECT_THROW((void)Pipeline(preset), InvalidArgument);
  preset = small_preset();
  preset.config.tracker.max_distance = -1.0;
  EXPECT_THROW((void)Pipeline(preset), InvalidArgument);
  // A map whose resolution is not the one the configuration was chosen for.
  HashedOccupancyMapParams mp;
  mp.resolution = 0.05f;
  EXPECT_THROW((void)Pipeline(PinholeCamera(kSmall), HashedOccupancyMap(mp), small_preset().config),
               InvalidArgument);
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
  VoxelMotionPreset<PinholeCamera> preset = small_preset();
  preset.config.pipeline.tracked_labels.clear();  // track every cluster, whatever its class
  preset.config.differencer.estimate_floor = false;
  Pipeline p(preset);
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
  // The block is in view in every frame and moves 2 pixels (8 cm at 2 m) a frame into space the
  // mapping frames saw free, and the differencer holds its voxels out of the map: every frame
  // has dynamic voxels.
  EXPECT_EQ(dynamic_frames, 20u);
  // The block's front face is at x = 2 m (z-depth 2 m along world +x), 1 m wide in y around the
  // image column it occupies: the track must sit on it.
  ASSERT_FALSE(p.last_frame().tracks.empty()) << "the block is tracked";
  for (const auto& trk : p.last_frame().tracks) EXPECT_NEAR(trk.state(0), 2.0, 0.15) << "track " << trk.id;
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

// A classifier that records what it is shown and calls everything a person.
struct RecordingClassifier {
  int clusters = 0, with_points = 0, points_outside = 0;
  ClassId classify(const ClusterObservation& o) {
    ++clusters;
    with_points += o.points.empty() ? 0 : 1;
    for (const Eigen::Vector3f& q : o.points) {
      const VoxelKey k = voxel_of(q, o.resolution);
      points_outside += std::binary_search(o.cluster.voxels.begin(), o.cluster.voxels.end(), k) ? 0 : 1;
    }
    return classes::kPerson;
  }
};

TEST(VoxelMotionPipeline, TheClassifierSeesEachClustersPoints) {
  VoxelMotionPreset<PinholeCamera> preset = small_preset();
  preset.config.differencer.estimate_floor = false;
  auto p = Pipeline(preset).with_classifier(RecordingClassifier{});
  Image<float> wall(64, 48, 3.0f);
  for (int f = 0; f < 5; ++f) (void)p.step(wall.view(), pose(), Timestamp::from_seconds(0.2 * f));
  for (int f = 0; f < 10; ++f) {
    const Image<float> img = scene(4 + 2 * f);
    (void)p.step(img.view(), pose(), Timestamp::from_seconds(1.0 + 0.2 * f));
  }
  EXPECT_GT(p.classifier().clusters, 5);
  EXPECT_EQ(p.classifier().with_points, p.classifier().clusters) << "a dynamic cluster without its points";
  EXPECT_EQ(p.classifier().points_outside, 0);
  EXPECT_FALSE(p.last_frame().tracks.empty());
}

}  // namespace
}  // namespace moth
