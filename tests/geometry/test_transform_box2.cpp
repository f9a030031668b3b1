// Rigid transforms and 2D boxes.
#include <gtest/gtest.h>

#include <moth/geometry.hpp>
#include <numbers>
#include <random>

namespace {

TEST(Transform, CompositionFollowsFrameNames) {
  const moth::Rigid3d T_world_body = moth::make_rigid_yaw(std::numbers::pi / 2, Eigen::Vector3d(1, 0, 0));
  const moth::Rigid3d T_body_sensor = moth::make_rigid_yaw(0.0, Eigen::Vector3d(0, 0, 1.5));
  const moth::Rigid3d T_world_sensor = T_world_body * T_body_sensor;
  // The sensor's origin, 1.5 m above the body, in the world.
  EXPECT_TRUE(T_world_sensor.translation().isApprox(Eigen::Vector3d(1, 0, 1.5)));
  // A point 1 m ahead of the body (+x body) lies at +y in the world after a 90° yaw.
  EXPECT_TRUE((T_world_body * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 1, 0)));
  EXPECT_NEAR(moth::yaw_of<double>(T_world_sensor.linear()), std::numbers::pi / 2, 1e-12);
  EXPECT_TRUE(moth::is_valid_rigid(T_world_sensor));
}

TEST(Transform, RejectsNonRigidAndNonFinite) {
  moth::Rigid3d T = moth::Rigid3d::Identity();
  T.linear() *= 1.1;  // a scale is not a rigid motion
  EXPECT_FALSE(moth::is_valid_rigid(T));
  EXPECT_THROW(moth::require_valid_rigid("T_world_sensor", T), moth::InvalidArgument);
  moth::Rigid3d U = moth::Rigid3d::Identity();
  U.translation().x() = std::numeric_limits<double>::quiet_NaN();
  try {
    moth::require_valid_rigid("T_world_sensor", U);
    FAIL();
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("T_world_sensor"), std::string::npos);
  }
  moth::Rigid3d M = moth::Rigid3d::Identity();
  M.linear() = Eigen::Vector3d(1, 1, -1).asDiagonal();  // a mirror: determinant -1
  EXPECT_FALSE(moth::is_valid_rigid(M));
}

TEST(Transform, WrapAngle) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = u(rng);
    const double w = moth::wrap_angle(a);
    EXPECT_GT(w, -std::numbers::pi);
    EXPECT_LE(w, std::numbers::pi);
    EXPECT_NEAR(std::remainder(a - w, 2 * std::numbers::pi), 0.0, 1e-9);
  }
  EXPECT_NEAR(moth::wrap_angle(std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(moth::wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
}

TEST(Box2, IouAndGiou) {
  const auto a = moth::Box2::from_corners(0, 0, 2, 2);
  const auto b = moth::Box2::from_corners(1, 1, 3, 3);
  EXPECT_DOUBLE_EQ(moth::intersection_area(a, b), 1.0);
  EXPECT_DOUBLE_EQ(moth::iou(a, b), 1.0 / 7.0);
  // Hull 3x3 = 9, union 7: GIoU = 1/7 - 2/9.
  EXPECT_DOUBLE_EQ(moth::giou(a, b), 1.0 / 7.0 - 2.0 / 9.0);
  const auto far = moth::Box2::from_corners(10, 10, 11, 11);
  EXPECT_EQ(moth::iou(a, far), 0.0);
  EXPECT_LT(moth::giou(a, far), 0.0);
  EXPECT_EQ(moth::iou(moth::Box2{}, moth::Box2{}), 0.0);
  EXPECT_TRUE(moth::Box2::from_centre_size(Eigen::Vector2d(1, 1), Eigen::Vector2d(2, 2)) == a);
  EXPECT_TRUE(a.contains(Eigen::Vector2d(2, 2)));
  EXPECT_FALSE(a.contains(Eigen::Vector2d(2.1, 1)));
}

TEST(Box2, MatchesBox3FootprintForAxisAlignedBoxes) {
  // Property: for yaw = 0, 3D IoU of unit-height boxes equals 2D IoU of their footprints.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-1, 1), ext(0.2, 2);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d ca(pos(rng), pos(rng)), cb(pos(rng), pos(rng));
    const Eigen::Vector2d sa(ext(rng), ext(rng)), sb(ext(rng), ext(rng));
    const moth::Box3 a{Eigen::Vector3d(ca.x(), ca.y(), 0), Eigen::Vector3d(sa.x(), sa.y(), 1), 0};
    const moth::Box3 b{Eigen::Vector3d(cb.x(), cb.y(), 0), Eigen::Vector3d(sb.x(), sb.y(), 1), 0};
    const double iou2 = moth::iou(moth::Box2::from_centre_size(ca, sa), moth::Box2::from_centre_size(cb, sb));
    EXPECT_NEAR(moth::iou(a, b), iou2, 1e-12);
    EXPECT_NEAR(moth::iou_bev(a, b), iou2, 1e-12);
    const double giou2 = moth::giou(moth::Box2::from_centre_size(ca, sa), moth::Box2::from_centre_size(cb, sb));
    // The 3D enclosing region is the convex hull of the footprints, never larger than the
    // axis-aligned hull Box2's GIoU uses, so the 3D GIoU is at least the 2D one...
    EXPECT_GE(moth::giou(a, b), giou2 - 1e-12);
    // ...and equal when both boxes share a y-extent (then the convex hull is a rectangle).
    moth::Box3 c = b;
    c.centre.y() = a.centre.y();
    c.size.y() = a.size.y();
    const double giou2_aligned = moth::giou(moth::Box2::from_centre_size(ca, sa),
        moth::Box2::from_centre_size(Eigen::Vector2d(cb.x(), ca.y()), Eigen::Vector2d(sb.x(), sa.y())));
    EXPECT_NEAR(moth::giou(a, c), giou2_aligned, 1e-12);
  }
}

}  // namespace
