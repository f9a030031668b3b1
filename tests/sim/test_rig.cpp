#include <gtest/gtest.h>

#include <cmath>

#include "moth/sim/rig.hpp"
#include "moth/sim/scenarios.hpp"

namespace {

using namespace moth::sim;
using Eigen::Vector3d;
using moth::Rigid3d;
using moth::Timestamp;

Timestamp at(double s) { return Timestamp::from_seconds(s); }

static_assert(Rig<StaticRig> && Rig<HeadMountedRig> && Rig<DroneRig> && Rig<AnyRig>);

TEST(SimRig, LookAtPutsTheTargetOnTheOpticalAxisWithImageUpAlongWorldUp) {
  const Vector3d eye(1, 2, 1.5), target(4, -1, 0.5);
  const Rigid3d T = look_at(eye, target);
  EXPECT_TRUE(moth::is_valid_rigid(T));
  const Vector3d p = T.inverse() * target;
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), (target - eye).norm(), 1e-12);
  EXPECT_LT(T.linear().col(1).z(), 0.0) << "optical y must point down";
  EXPECT_NEAR(T.linear().col(0).z(), 0.0, 1e-12) << "no roll";
  EXPECT_THROW((void)look_along(eye, Vector3d::UnitZ()), moth::InvalidArgument);
}

TEST(SimRig, HeadMountedRigWalksLooksAroundThenRestsOnTheTable) {
  const Scenario sc = hmd_study_scene();
  const AnyRig& rig = sc.rig("hmd");
  const auto& hmd = std::get<HeadMountedRig>(rig.get());
  const double put = hmd.params().put_down_time;
  EXPECT_DOUBLE_EQ(put, 80.0);
  // Worn: at eye height, moving, turning.
  double yaw_min = 10, yaw_max = -10, path = 0.0;
  Rigid3d prev = rig.pose(at(0.0));
  for (double t = 0.1; t < put; t += 0.1) {
    const Rigid3d T = rig.pose(at(t));
    ASSERT_TRUE(moth::is_valid_rigid(T));
    EXPECT_NEAR(T.translation().z(), 1.65, 0.021);
    const Vector3d fwd = T.linear().col(2);
    const double yaw = std::atan2(fwd.y(), fwd.x());
    yaw_min = std::min(yaw_min, yaw), yaw_max = std::max(yaw_max, yaw);
    const double step = (T.translation() - prev.translation()).norm();
    EXPECT_LT(step, 0.1) << "t = " << t;
    path += step;
    prev = T;
  }
  EXPECT_GT(path, 25.0);
  EXPECT_GT(yaw_max - yaw_min, 3.0);
  // Continuous through the put-down, then exactly static.
  EXPECT_LT((rig.pose(at(put + 1e-3)).translation() - rig.pose(at(put)).translation()).norm(), 1e-3);
  const Rigid3d table = rig.pose(at(hmd.static_from()));
  EXPECT_TRUE(table.isApprox(hmd.params().T_world_table, 1e-15));
  for (double t = hmd.static_from(); t < sc.end.seconds() + 10; t += 0.7) {
    EXPECT_EQ(rig.pose(at(t)).matrix(), table.matrix()) << "t = " << t;
  }
}

TEST(SimRig, StaticAndDroneRigs) {
  EXPECT_THROW(StaticRig(Rigid3d(Eigen::Matrix4d::Constant(std::nan("")))), moth::InvalidArgument);
  Eigen::Matrix4d sheared = Eigen::Matrix4d::Identity();
  sheared(0, 1) = 0.5;
  EXPECT_THROW(StaticRig(Rigid3d(sheared)), moth::InvalidArgument);
  const StaticRig s(look_at(Vector3d(0, 0, 1), Vector3d(1, 0, 1)));
  EXPECT_EQ(s.pose(at(0)).matrix(), s.pose(at(100)).matrix());

  const Scenario sc = drone_scene();
  const AnyRig& d = sc.rig("drone");
  const Rigid3d a = d.pose(at(1.0)), b = d.pose(at(1.1));
  EXPECT_TRUE(moth::is_valid_rigid(a));
  EXPECT_GT((a.translation() - b.translation()).norm(), 0.01);
  EXPECT_GT(a.translation().z(), 4.0);
  EXPECT_LT(a.linear().col(2).z(), 0.0) << "the drone camera looks down";
  EXPECT_THROW((void)sc.rig("nope"), moth::InvalidArgument);

  HeadMountedRigParams hp;
  hp.walk.waypoints = {{{0, 0}, 0}, {{1, 0}, 0}};
  hp.eye_height = 3.0;
  EXPECT_THROW(HeadMountedRig{hp}, moth::InvalidArgument);
}

}  // namespace
