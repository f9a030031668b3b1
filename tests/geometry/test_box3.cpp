// Box3: exact yawed-box IoU and GIoU, checked against closed forms and against Monte Carlo
// integration on random boxes (property test).
#include <gtest/gtest.h>

#include <moth/geometry/box3.hpp>
#include <numbers>
#include <random>

namespace {

using moth::Box3;

Box3 make_box(double x, double y, double z, double l, double w, double h, double yaw = 0.0) {
  return Box3{Eigen::Vector3d(x, y, z), Eigen::Vector3d(l, w, h), yaw};
}

TEST(Box3, VolumeAndIdentity) {
  const Box3 a = make_box(1, 2, 3, 2, 3, 4, 0.3);
  EXPECT_DOUBLE_EQ(a.volume(), 24.0);
  EXPECT_NEAR(moth::iou(a, a), 1.0, 1e-12);
  EXPECT_NEAR(moth::giou(a, a), 1.0, 1e-12);
}

TEST(Box3, AxisAlignedHalfOverlap) {
  const Box3 a = make_box(0, 0, 0, 2, 2, 2);
  const Box3 b = make_box(1, 0, 0, 2, 2, 2);
  EXPECT_NEAR(moth::intersection_volume(a, b), 4.0, 1e-12);
  EXPECT_NEAR(moth::iou(a, b), 4.0 / 12.0, 1e-12);
  // Enclosing hull 3x2x2 = 12 = union, so GIoU equals IoU.
  EXPECT_NEAR(moth::giou(a, b), 4.0 / 12.0, 1e-12);
}

TEST(Box3, DisjointBoxesHaveNegativeGiou) {
  const Box3 a = make_box(0, 0, 0, 1, 1, 1);
  const Box3 b = make_box(3, 0, 0, 1, 1, 1);
  EXPECT_EQ(moth::iou(a, b), 0.0);
  // Hull 4x1x1 = 4, union 2: GIoU = 0 - 2/4.
  EXPECT_NEAR(moth::giou(a, b), -0.5, 1e-12);
}

TEST(Box3, RotatedSquareOctagon) {
  // A unit square and the same square turned 45 degrees overlap in a regular octagon of area
  // 2(sqrt2 - 1) (side 1, inscribed-circle radius 1/2).
  const Box3 a = make_box(0, 0, 0, 1, 1, 1);
  const Box3 b = make_box(0, 0, 0, 1, 1, 1, std::numbers::pi / 4);
  const double octagon = 2.0 * (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(moth::intersection_volume(a, b), octagon, 1e-12);
  EXPECT_NEAR(moth::iou(a, b), octagon / (2.0 - octagon), 1e-12);
}

TEST(Box3, YawByPiIsTheSameBox) {
  const Box3 a = make_box(0.5, -0.2, 1, 4, 1.8, 1.5, 0.2);
  Box3 b = a;
  b.yaw += std::numbers::pi;
  EXPECT_NEAR(moth::iou(a, b), 1.0, 1e-12);
}

TEST(Box3, ZOverlapOnly) {
  const Box3 a = make_box(0, 0, 0, 1, 1, 2);
  const Box3 b = make_box(0, 0, 1.0, 1, 1, 1);  // z in [0.5, 1.5] vs [-1, 1]
  EXPECT_NEAR(moth::intersection_volume(a, b), 0.5, 1e-12);
}

TEST(Box3, DegenerateBoxesGiveZero) {
  const Box3 a = make_box(0, 0, 0, 0, 1, 1);
  EXPECT_EQ(moth::iou(a, a), 0.0);
}

TEST(Box3, PropertyMatchesMonteCarlo) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-1.0, 1.0), ext(0.3, 2.0), ang(-3.2, 3.2);
  for (int trial = 0; trial < 40; ++trial) {
    const Box3 a = make_box(pos(rng), pos(rng), pos(rng), ext(rng), ext(rng), ext(rng), ang(rng));
    const Box3 b = make_box(pos(rng), pos(rng), pos(rng), ext(rng), ext(rng), ext(rng), ang(rng));
    // Sample uniformly in a's bounding cube; the fraction inside b estimates inter / vol(a).
    const double r = 0.5 * a.size.norm();
    std::uniform_real_distribution<double> u(-r, r);
    const int n = 200000;
    int in_both = 0, in_a = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p = a.centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (a.contains(p)) {
        ++in_a;
        if (b.contains(p)) ++in_both;
      }
    }
    ASSERT_GT(in_a, 0);
    const double estimate = a.volume() * static_cast<double>(in_both) / in_a;
    const double sigma = a.volume() / std::sqrt(static_cast<double>(in_a));
    EXPECT_NEAR(moth::intersection_volume(a, b), estimate, 4.0 * sigma + 1e-9) << "trial " << trial;
    EXPECT_NEAR(moth::intersection_volume(a, b), moth::intersection_volume(b, a), 1e-9);
  }
}

}  // namespace
