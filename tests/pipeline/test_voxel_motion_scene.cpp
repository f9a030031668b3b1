// VoxelMotionPipeline on the simulator's HMD tracking scene, against ground truth, with the
// default stages and with a swapped tracker. Rendering-bound (about 18 s in RelWithDebInfo), so
// CI's sanitizer pass leaves this file out; the small-scene tests in
// test_voxel_motion_pipeline.cpp cover the same code under ASan.
#include <gtest/gtest.h>

#include <algorithm>
#include <type_traits>
#include <vector>

#include "moth/associate/chi_square.hpp"
#include "moth/associate/hungarian.hpp"
#include "moth/filter/unscented_kalman_filter.hpp"
#include "moth/pipeline/voxel_motion_pipeline.hpp"
#include "moth/pipeline/voxel_motion_presets.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/ground_truth.hpp"
#include "moth/sim/scenarios.hpp"
#include "moth/sim/sensor.hpp"

namespace moth {
namespace {

using Pipeline = VoxelMotionPipeline<PinholeCamera>;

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
