#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "moth/sim.hpp"

namespace {

using namespace moth::sim;
using Eigen::Vector3d;
using moth::Timestamp;

Timestamp at(double s) { return Timestamp::from_seconds(s); }

bool same_truth(const std::vector<ActorTruth>& a, const std::vector<ActorTruth>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].centre != b[i].centre || a[i].box.size != b[i].box.size ||
        a[i].box.yaw != b[i].box.yaw || a[i].velocity != b[i].velocity) {
      return false;
    }
  }
  return true;
}

template <class T>
bool same_image(const moth::Image<T>& a, const moth::Image<T>& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), sizeof(T) * static_cast<std::size_t>(a.width() * a.height())) == 0;
}

TEST(SimScenarios, SameSeedIsBitIdenticalDifferentSeedDiffers) {
  DepthCameraParams small = hololens2_long_throw();
  small.width = 80;
  small.height = 72;
  small.fx = small.fy = 52.0;
  small.cx = 39.5;
  small.cy = 35.5;
  const DepthCamera cam(small);
  const Scenario a = multi_person_room({.seed = 17, .people = 3, .duration = 10});
  const Scenario b = multi_person_room({.seed = 17, .people = 3, .duration = 10});
  const Scenario c = multi_person_room({.seed = 18, .people = 3, .duration = 10});
  Rng ra(5), rb(5), rc(5);
  bool truth_differs = false, image_differs = false;
  for (double t : {0.0, 2.5, 7.0}) {
    const auto ga = ground_truth(a.world, at(t)), gb = ground_truth(b.world, at(t));
    EXPECT_TRUE(same_truth(ga, gb));
    truth_differs |= !same_truth(ga, ground_truth(c.world, at(t)));
    const DepthFrame fa = cam.render(a.world, a.rig("hmd").pose(at(t)), at(t), ra);
    const DepthFrame fb = cam.render(b.world, b.rig("hmd").pose(at(t)), at(t), rb);
    const DepthFrame fc = cam.render(c.world, c.rig("hmd").pose(at(t)), at(t), rc);
    EXPECT_TRUE(same_image(fa.depth, fb.depth));
    EXPECT_TRUE(same_image(fa.labels, fb.labels));
    image_differs |= !same_image(fa.depth, fc.depth);
  }
  EXPECT_TRUE(truth_differs);
  EXPECT_TRUE(image_differs);
  // The same world rendered with a different noise seed differs too.
  Rng r1(1), r2(2);
  EXPECT_FALSE(same_image(cam.render(a.world, a.rig("static").pose(at(1)), at(1), r1).depth,
                          cam.render(a.world, a.rig("static").pose(at(1)), at(1), r2).depth));
}

// Paper 000 section 7: nobody is seen while mapping; then, from the table, the person enters
// the depth camera's view six times.
TEST(SimScenarios, HmdStudyProtocol) {
  const Scenario sc = hmd_study_scene();
  const DepthCamera cam(sc.camera);
  const AnyRig& rig = sc.rig("hmd");
  const auto& hmd = std::get<HeadMountedRig>(rig.get());
  EXPECT_NEAR(hmd.static_from(), 82.0, 1e-12);
  EXPECT_NEAR(sc.end.seconds() - hmd.static_from(), 75.0, 1e-9);
  for (double t = 0.0; t < hmd.static_from(); t += 0.2) {
    EXPECT_TRUE(ground_truth(sc.world, at(t)).empty()) << "t = " << t;
  }
  int entries = 0, visible_frames = 0, frames = 0;
  bool was_visible = false;
  int hidden_run = 100;
  for (double t = hmd.static_from(); t <= sc.end.seconds(); t += 0.2, ++frames) {
    const Scene scene = sc.world.snapshot(at(t));
    const Visibility vis = visibility(scene, 1, cam, rig.pose(at(t)));
    const bool visible = vis.fraction() > 0.15;
    // Debounce: an entry follows at least 1 s out of view.
    if (visible && !was_visible && hidden_run >= 5) ++entries;
    hidden_run = visible ? 0 : hidden_run + 1;
    was_visible = visible;
    visible_frames += visible;
  }
  EXPECT_EQ(entries, 6);
  EXPECT_GT(visible_frames, frames / 4);
  EXPECT_LT(visible_frames, frames * 3 / 4);
}

// Paper 000 section 7.3 (Experiment 3, Table 1): nobody while mapping; then, from the table, one
// person walks inside a tracking area in view for 97 s, standing still about a fifth of the time.
TEST(SimScenarios, HmdTrackingProtocol) {
  const Scenario sc = hmd_tracking_scene();
  const DepthCamera cam(sc.camera);
  const AnyRig& rig = sc.rig("hmd");
  const auto& hmd = std::get<HeadMountedRig>(rig.get());
  EXPECT_NEAR(hmd.static_from(), 32.0, 1e-12);
  EXPECT_NEAR(sc.end.seconds() - hmd.static_from(), 97.0, 1e-9);
  for (int f = 0; f < 160; ++f) {  // 5 Hz frames before 32 s
    EXPECT_TRUE(ground_truth(sc.world, at(0.2 * f)).empty()) << "t = " << 0.2 * f;
  }
  const Vector3d eye = rig.pose(at(hmd.static_from())).translation();
  int frames = 0, visible_frames = 0, stationary_frames = 0;
  double nearest = 1e9;
  for (int f = 0; hmd.static_from() + 0.2 * f < sc.end.seconds(); ++f, ++frames) {
    const Timestamp t = at(hmd.static_from() + 0.2 * f);
    const auto truth = ground_truth(sc.world, t);
    ASSERT_EQ(truth.size(), 1u) << "t = " << t.seconds();
    ASSERT_EQ(truth[0].id, 1);
    const Visibility vis = visibility(sc.world.snapshot(t), 1, cam, rig.pose(t));
    visible_frames += vis.fraction() >= 0.1;
    stationary_frames += truth[0].velocity.norm() < 0.1;
    nearest = std::min(nearest, (truth[0].centre - eye).head<2>().norm());
  }
  EXPECT_EQ(frames, 485);
  EXPECT_GE(visible_frames, 0.9 * frames);
  EXPECT_GE(nearest, 1.0) << "the person keeps 1 m from the camera";
  const double stationary_share = static_cast<double>(stationary_frames) / frames;
  EXPECT_GE(stationary_share, 0.15);
  EXPECT_LE(stationary_share, 0.35);

  // Deterministic from the seed: equal seeds give the same walk, another seed another one.
  const Scenario same = hmd_tracking_scene(), other = hmd_tracking_scene({.seed = kDefaultSeed + 1});
  bool differs = false;
  for (double t = hmd.static_from(); t < sc.end.seconds(); t += 3.7) {
    const auto g = ground_truth(sc.world, at(t));
    EXPECT_TRUE(same_truth(g, ground_truth(same.world, at(t)))) << "t = " << t;
    EXPECT_TRUE(moth::is_valid_rigid(same.rig("hmd").pose(at(t))));
    EXPECT_TRUE(same.rig("hmd").pose(at(t)).isApprox(rig.pose(at(t))));
    differs |= !same_truth(g, ground_truth(other.world, at(t)));
  }
  EXPECT_TRUE(differs);
}

TEST(SimScenarios, AllScenariosBuildAndStayConsistent) {
  const Scenario scenes[] = {hmd_study_scene(), hmd_tracking_scene(), multi_person_room(), robot_arm_cell(),
                             drone_scene()};
  for (const auto& sc : scenes) {
    EXPECT_FALSE(sc.rigs.empty()) << sc.name;
    EXPECT_LT(sc.begin, sc.end) << sc.name;
    EXPECT_FALSE(sc.world.actors().empty()) << sc.name;
    for (const auto& r : sc.rigs) EXPECT_TRUE(moth::is_valid_rigid(r.rig.pose(sc.begin))) << sc.name << "/" << r.name;
  }
  // People stay inside the room.
  const Scenario room = multi_person_room({.seed = 4, .people = 6, .duration = 30});
  for (double t = 0; t <= 30; t += 0.5) {
    for (const auto& g : ground_truth(room.world, at(t))) {
      EXPECT_GT(g.box.centre.x(), 0.3);
      EXPECT_LT(g.box.centre.x(), 9.7);
      EXPECT_GT(g.box.centre.y(), 0.3);
      EXPECT_LT(g.box.centre.y(), 7.7);
    }
  }
  // The drone scene's ball is thrown at 2 s and rests on the ground by the end.
  const Scenario drone = drone_scene();
  const auto* ball = drone.world.find(2);
  ASSERT_NE(ball, nullptr);
  EXPECT_FALSE(std::get<Ball>(*ball).present(at(1.0)));
  EXPECT_LT(std::get<Ball>(*ball).rest_time(), drone.end.seconds());
  // The arm is seen by the static rig of its cell.
  const Scenario arm = robot_arm_cell();
  const Visibility v = visibility(arm.world.snapshot(at(1)), 1, DepthCamera(arm.camera), arm.rig("static").pose(at(1)));
  EXPECT_GT(v.fraction(), 0.3);
}

TEST(SimScenarios, InvalidParametersThrow) {
  EXPECT_THROW((void)multi_person_room({.people = -1}), moth::InvalidArgument);
  EXPECT_THROW((void)multi_person_room({.people = 40}), moth::InvalidArgument);
  EXPECT_THROW((void)hmd_study_scene({.mapping_duration = 5.0}), moth::InvalidArgument);
  EXPECT_THROW((void)hmd_tracking_scene({.tracking_duration = 5.0}), moth::InvalidArgument);
  EXPECT_THROW((void)hmd_tracking_scene({.stop_share = 0.6}), moth::InvalidArgument);
  EXPECT_THROW((void)robot_arm_cell({.duration = 0.0}), moth::InvalidArgument);
  EXPECT_THROW((void)drone_scene({.duration = 5.0, .throw_time = 6.0}), moth::InvalidArgument);
  World w;
  RoomParams r;
  r.door_x = 100.0;
  EXPECT_THROW(add_room(w, r), moth::InvalidArgument);
}

}  // namespace
