#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "moth/pipeline/voxel_motion_pipeline.hpp"
#include "moth/pipeline/voxel_motion_presets.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/ground_truth.hpp"
#include "moth/sim/scenarios.hpp"

namespace moth {
namespace {

// The second simulated scene: a robot arm (id 1) working in a cluttered cell, with no
// empty-room mapping phase (the arm is there from the first frame). The arm's swept volume turns
// free → occupied as it moves, so the voxel differencer must find it; the size/ratio classifier
// must call it a robot arm; the boxes, tables and shelf around it must give no track.
struct ArmRun {
  int frames = 0;
  int frames_with_dynamic_voxels = 0;
  int confirmed_frames = 0;
  double farthest_track_m = 0.0;  // largest distance of a confirmed track from the arm, ground plane
  std::map<TrackId, std::map<ClassId, int>> labels;  // per confirmed track: label → frames
};

ArmRun run_cell(const std::string& rig_name) {
  const sim::Scenario sc = sim::robot_arm_cell();
  const sim::DepthCameraParams& cp = sc.camera;
  const sim::DepthCamera camera(cp);
  // The simulated camera is a HoloLens 2 long-throw one: its preset, with every cluster tracked
  // whatever the classifier calls it (the label is checked).
  auto preset =
      presets::hololens2_long_throw(PinholeCamera(PinholeIntrinsics{cp.width, cp.height, cp.fx, cp.fy, cp.cx, cp.cy}));
  preset.config.pipeline.tracked_labels.clear();
  VoxelMotionPipeline pipeline(preset);
  const sim::AnyRig& rig = sc.rig(rig_name);
  sim::Rng rng(5);
  ArmRun r;
  const double span = (sc.end - sc.begin).seconds();
  for (int f = 0; f * 0.2 < span; ++f) {  // 5 Hz, the long-throw rate
    const Timestamp t = sc.begin + Duration::from_seconds(0.2 * f);
    const Rigid3d pose = rig.pose(t);
    const sim::DepthFrame frame = camera.render(sc.world.snapshot(t), pose, rng);
    const VoxelMotionFrame& out = pipeline.step(frame.depth.view(), pose, t);
    const std::vector<sim::ActorTruth> truth = sim::ground_truth(sc.world, t);
    EXPECT_EQ(truth.size(), 1u);
    ++r.frames;
    r.frames_with_dynamic_voxels += out.dynamic_voxels.empty() ? 0 : 1;
    r.confirmed_frames += out.tracks.empty() ? 0 : 1;
    for (const auto& trk : out.tracks) {
      r.farthest_track_m =
          std::max(r.farthest_track_m, (trk.state.head<2>() - truth.front().centre.head<2>()).norm());
      ++r.labels[trk.id][trk.label];
    }
  }
  // What the comments below quote (run: moth_test_eval --gtest_filter='RobotArmCell.*').
  std::printf("robot arm cell, rig %s: %d frames, %d with dynamic voxels, %d with a confirmed track, %zu tracks,"
              " farthest %.2f m from the arm\n",
              rig_name.c_str(), r.frames, r.frames_with_dynamic_voxels, r.confirmed_frames, r.labels.size(),
              r.farthest_track_m);
  for (const auto& [id, counts] : r.labels) {
    int total = 0, arm = 0;
    for (const auto& [label, frames] : counts) total += frames, arm += label == classes::kRobotArm ? frames : 0;
    std::printf("  track %lld: %d frames, robot arm in %d\n", static_cast<long long>(id), total, arm);
  }
  return r;
}

void expect_arm_tracked(const ArmRun& r, int min_confirmed_frames) {
  EXPECT_GE(r.confirmed_frames, min_confirmed_frames);
  EXPECT_FALSE(r.labels.empty()) << "the arm is never tracked";
  // A track on any part of the arm lies within half its reach (0.55 + 0.45 m links) of the
  // centre of its box, 0.5 m, plus up to 0.3 m for a cluster's extent beyond the links (gripper,
  // voxel quantisation): farther is a track on something else.
  EXPECT_LT(r.farthest_track_m, 0.8) << "a confirmed track away from the arm (clutter)";
  // The size/ratio classifier sees the arm's changing pose: tracks of ten frames or more must be
  // labelled robot arm in most of their frames (a strict majority), and so must all confirmed
  // frames together.
  int arm_frames = 0, all_frames = 0;
  for (const auto& [id, counts] : r.labels) {
    int arm = 0, total = 0;
    for (const auto& [label, frames] : counts) {
      total += frames;
      arm += label == classes::kRobotArm ? frames : 0;
    }
    arm_frames += arm, all_frames += total;
    if (total >= 10) {
      EXPECT_GT(2 * arm, total) << "track " << id << ": robot arm in " << arm << " of " << total;
    }
  }
  EXPECT_GT(2 * arm_frames, all_frames) << "robot arm in " << arm_frames << " of " << all_frames << " frames";
}

// From a tripod. Measured (the test prints it; the HoloLens 2 long-throw preset, after the
// composition change): 151 frames, 121 with dynamic voxels, 57 with a confirmed track, 3 tracks
// (40, 13 and 4 frames, labelled robot arm in 29, 10 and 2 of them; small object otherwise), at
// most 0.45 m from the arm's centre. The bounds are regression bounds below those values: half
// the frames with dynamic voxels, 30 confirmed frames.
TEST(RobotArmCell, TheArmIsFoundAndCalledARobotArmFromATripod) {
  const ArmRun r = run_cell("static");
  EXPECT_GE(r.frames_with_dynamic_voxels, r.frames / 2);
  expect_arm_tracked(r, 30);
}

// Worn, walking around the cell with map updates on: the arm is seen from changing sides and
// partly occluded. Measured (printed by the test): 31 frames with dynamic voxels, one track of 21
// frames (robot arm in all), at most 0.29 m from the arm, nothing on the clutter; the bound of
// 10 confirmed frames is a regression bound below that.
TEST(RobotArmCell, WalkingAroundTheCellGivesNoTrackOnTheClutter) {
  const ArmRun r = run_cell("hmd");
  expect_arm_tracked(r, 10);
}

}  // namespace
}  // namespace moth
