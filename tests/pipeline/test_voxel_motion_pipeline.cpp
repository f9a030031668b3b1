#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "moth/associate/hungarian.hpp"
#include "moth/filter/unscented_kalman_filter.hpp"
#include "moth/pipeline/voxel_motion_pipeline.hpp"
#include "moth/pipeline/voxel_motion_presets.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/ground_truth.hpp"
#include "moth/sim/scenarios.hpp"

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

// --- The pipeline on the simulator's HMD tracking scene, against ground truth -----------------

struct SceneRun {
  std::vector<double> errors;               // planar distance of each reported track to the person
  std::vector<std::vector<double>> tracks;  // per frame: x, y of every reported track, in id order
  int in_view_frames = 0;
};

// The HMD study's Experiment 3 scene, shortened: 10 s mapping while worn, then 20 s of one person
// walking and stopping in view of the long-throw camera resting on a table; 5 Hz.
template <class P>
SceneRun run_scene(P& pipeline) {
  sim::HmdTrackingParams sp;
  sp.mapping_duration = 10.0;
  sp.tracking_duration = 20.0;
  const sim::Scenario sc = sim::hmd_tracking_scene(sp);
  const sim::DepthCamera camera(sc.camera);
  const sim::AnyRig& rig = sc.rig("hmd");
  sim::Rng rng(11);
  SceneRun r;
  for (int f = 0; f * 0.2 < (sc.end - sc.begin).seconds(); ++f) {
    const Timestamp t = sc.begin + Duration::from_seconds(0.2 * f);
    const Rigid3d T_world_sensor = rig.pose(t);
    const sim::Scene scene = sc.world.snapshot(t);
    const sim::DepthFrame frame = camera.render(scene, T_world_sensor, rng);
    const auto& out = pipeline.step(frame.depth.view(), T_world_sensor, t);
    if (t.seconds() < sp.mapping_duration) {
      EXPECT_TRUE(out.tracks.empty()) << "a track while mapping the empty room, t = " << t.seconds();
      continue;
    }
    const std::vector<sim::ActorTruth> truth = sim::ground_truth(sc.world, t);
    if (truth.empty()) continue;
    r.in_view_frames += sim::visibility(scene, truth.front().id, camera, T_world_sensor).fraction() >= 0.5 ? 1 : 0;
    std::vector<double> xy;
    for (const auto& trk : out.tracks) {
      r.errors.push_back((trk.state.template head<2>() - truth.front().centre.head<2>()).norm());
      xy.push_back(trk.state(0));
      xy.push_back(trk.state(1));
    }
    r.tracks.push_back(std::move(xy));
  }
  return r;
}

VoxelMotionPreset<PinholeCamera> long_throw_preset() {
  const sim::DepthCameraParams cp = sim::hololens2_long_throw();
  return presets::hololens2_long_throw(PinholeCamera(PinholeIntrinsics{cp.width, cp.height, cp.fx, cp.fy, cp.cx, cp.cy}));
}

// Independent bounds: the raw centroid (no centre offset) of a body's visible surface lies about
// half a body depth (0.1–0.15 m) in front of the true centre, plus up to half a 10 cm voxel of
// quantisation; so a correct track is within 0.25 m of the person on average and never farther
// than one body width (0.5 m). A detector that misses half the in-view frames is broken.
void expect_tracks_the_person(const SceneRun& r) {
  ASSERT_GT(r.in_view_frames, 50);
  EXPECT_GE(static_cast<int>(r.errors.size()), r.in_view_frames / 2);
  double sum = 0.0, worst = 0.0;
  for (const double e : r.errors) sum += e, worst = std::max(worst, e);
  const double mean = r.errors.empty() ? 1e9 : sum / static_cast<double>(r.errors.size());
  EXPECT_LT(mean, 0.25) << "mean planar error";
  EXPECT_LT(worst, 0.5) << "a reported track away from the person";
}

TEST(VoxelMotionPipeline, TracksTheSimulatedPersonWhereSheIs) {
  Pipeline p(long_throw_preset());
  expect_tracks_the_person(run_scene(p));
}

// The swap: the UKF (on the same linear constant-velocity model) and the Hungarian
// associator instead of the Kalman filter and GNN, every other stage unchanged. On a linear
// model the UKF's sigma points reproduce the Kalman filter's moments exactly, and with one
// person Hungarian and GNN make the same pairs: the two pipelines must report the same tracks.
TEST(VoxelMotionPipeline, SwappingTheTrackerKeepsEveryOtherStage) {
  using UkfTracker = Tracker<UnscentedKalmanFilter<ConstantVelocity<2>>, SumCost<MahalanobisCost, EuclideanCost>,
                             HungarianAssociator>;
  const GroundPlaneTrackerParams tp = long_throw_preset().config.tracker;
  ConstantVelocity<2>::Params cv;
  cv.acceleration_psd.setConstant(tp.acceleration_psd);
  const SumCost<MahalanobisCost, EuclideanCost> cost(
      {1.0, 0.0}, MahalanobisCost({.gate_probability = tp.gate_probability, .add_log_det = false}),
      EuclideanCost(tp.max_distance));
  UkfTracker ukf(ConstantVelocity<2>(cv), cost, TrackerParams{}, HungarianAssociator{},
                 HitWindowLifecycle(tp.lifecycle));
  EXPECT_DOUBLE_EQ(ukf.max_cost(), chi_square_quantile(2, tp.gate_probability)) << "the pair threshold is the cost's gate";

  auto swapped = Pipeline(long_throw_preset()).with_tracker(std::move(ukf));
  static_assert(std::is_same_v<std::remove_cvref_t<decltype(swapped.tracker())>, UkfTracker>);
  static_assert(std::is_same_v<std::remove_cvref_t<decltype(swapped.detector())>, MotionDifferencer>);
  const SceneRun with_ukf = run_scene(swapped);
  expect_tracks_the_person(with_ukf);

  Pipeline reference(long_throw_preset());
  const SceneRun with_kf = run_scene(reference);
  ASSERT_EQ(with_ukf.tracks.size(), with_kf.tracks.size());
  for (std::size_t f = 0; f < with_kf.tracks.size(); ++f) {
    ASSERT_EQ(with_ukf.tracks[f].size(), with_kf.tracks[f].size()) << "frame " << f;
    for (std::size_t i = 0; i < with_kf.tracks[f].size(); ++i) {
      EXPECT_NEAR(with_ukf.tracks[f][i], with_kf.tracks[f][i], 1e-6) << "frame " << f;
    }
  }
}

}  // namespace
}  // namespace moth
