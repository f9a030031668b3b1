// KITTI camera boxes <-> moth Box3: round trips, corners against the KITTI devkit's
// compute_box_3d (re-derived here), point containment, and IoU against Monte Carlo integration
// done directly in camera coordinates.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <moth/geometry/box3.hpp>
#include <moth/geometry/transform.hpp>
#include <moth/io/kitti_box.hpp>
#include <numbers>
#include <random>

namespace {

using moth::io::KittiBox3;

constexpr double kPi = std::numbers::pi;

KittiBox3 random_box(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return KittiBox3{1.0 + u(rng),        0.5 + 1.5 * u(rng),      0.5 + 4.5 * u(rng),
                   -10.0 + 20.0 * u(rng), -1.0 + 3.0 * u(rng),   5.0 + 35.0 * u(rng),
                   -kPi + 2.0 * kPi * u(rng)};
}

/// R_y(ry) as in the devkit: rotation about camera +y.
Eigen::Matrix3d rot_y(double ry) {
  const double c = std::cos(ry), s = std::sin(ry);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

/// The devkit's compute_box_3d: R_y(ry) * [x_corners; y_corners; z_corners] + (x, y, z).
std::array<Eigen::Vector3d, 8> devkit_corners(const KittiBox3& b) {
  const double l = b.l, w = b.w, h = b.h;
  const std::array<double, 8> xc{l / 2, l / 2, -l / 2, -l / 2, l / 2, l / 2, -l / 2, -l / 2};
  const std::array<double, 8> yc{0, 0, 0, 0, -h, -h, -h, -h};
  const std::array<double, 8> zc{w / 2, -w / 2, -w / 2, w / 2, w / 2, -w / 2, -w / 2, w / 2};
  std::array<Eigen::Vector3d, 8> out;
  for (std::size_t i = 0; i < 8; ++i) {
    out[i] = rot_y(b.ry) * Eigen::Vector3d(xc[i], yc[i], zc[i]) + Eigen::Vector3d(b.x, b.y, b.z);
  }
  return out;
}

/// Point-in-box in camera coordinates, straight from the devkit's parametrisation.
bool inside_camera(const KittiBox3& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local = rot_y(b.ry).transpose() * (p - Eigen::Vector3d(b.x, b.y, b.z));
  return std::abs(local.x()) <= 0.5 * b.l && local.y() <= 0.0 && local.y() >= -b.h &&
         std::abs(local.z()) <= 0.5 * b.w;
}

TEST(KittiBox, FrameRotationIsProperAndMatchesThePointMaps) {
  const Eigen::Matrix3d R = moth::io::kitti_R_zup_camera();
  EXPECT_TRUE((R * R.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  EXPECT_DOUBLE_EQ(R.determinant(), 1.0);
  // Camera forward (+z) is moth forward (+x), camera right (+x) is moth -y, camera down is -z.
  EXPECT_EQ(R * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(R * Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY());
  EXPECT_EQ(R * Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ());
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 10.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p(n(rng), n(rng), n(rng));
    EXPECT_EQ(moth::io::kitti_camera_to_zup(p), R * p);
    EXPECT_EQ(moth::io::zup_to_kitti_camera(moth::io::kitti_camera_to_zup(p)), p);
  }
}

TEST(KittiBox, HeadingAtZeroRyIsCameraPlusX) {
  const KittiBox3 b{1.5, 1.6, 4.0, 2.0, 1.7, 20.0, 0.0};
  const moth::Box3 m = moth::io::to_box3(b);
  EXPECT_NEAR(m.yaw, -kPi / 2, 1e-15);
  const Eigen::Vector3d heading_zup(std::cos(m.yaw), std::sin(m.yaw), 0.0);
  EXPECT_TRUE(heading_zup.isApprox(moth::io::kitti_camera_to_zup(Eigen::Vector3d::UnitX()), 1e-12));
  // Centre: bottom centre (2, 1.7, 20) raised by h/2 (camera -y), then re-axed.
  EXPECT_EQ(m.centre, Eigen::Vector3d(20.0, -2.0, 0.75 - 1.7));
  EXPECT_EQ(m.size, Eigen::Vector3d(4.0, 1.6, 1.5));
}

TEST(KittiBox, KittiToBox3ToKittiRoundTrips) {
  std::mt19937 rng(2);
  for (int i = 0; i < 1000; ++i) {
    const KittiBox3 b = random_box(rng);
    const KittiBox3 back = moth::io::to_kitti_box3(moth::io::to_box3(b));
    EXPECT_EQ(back.h, b.h);
    EXPECT_EQ(back.w, b.w);
    EXPECT_EQ(back.l, b.l);
    EXPECT_EQ(back.x, b.x);
    EXPECT_EQ(back.z, b.z);
    EXPECT_NEAR(back.y, b.y, 1e-14);
    EXPECT_NEAR(moth::wrap_angle(back.ry - b.ry), 0.0, 1e-14);
    EXPECT_GT(back.ry, -kPi);
    EXPECT_LE(back.ry, kPi);
  }
}

TEST(KittiBox, Box3ToKittiToBox3RoundTrips) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int i = 0; i < 1000; ++i) {
    const moth::Box3 m{Eigen::Vector3d(u(rng), u(rng), u(rng)),
                       Eigen::Vector3d(std::abs(u(rng)), std::abs(u(rng)), std::abs(u(rng))),
                       u(rng)};
    const moth::Box3 back = moth::io::to_box3(moth::io::to_kitti_box3(m));
    EXPECT_EQ(back.size, m.size);
    EXPECT_LT((back.centre - m.centre).norm(), 1e-13) << back.centre.transpose();
    EXPECT_NEAR(moth::wrap_angle(back.yaw - m.yaw), 0.0, 1e-13);
  }
}

TEST(KittiBox, DevkitCornersMapOntoBox3CornersFaceByFace) {
  std::mt19937 rng(4);
  for (int i = 0; i < 300; ++i) {
    const KittiBox3 b = random_box(rng);
    const auto dev = devkit_corners(b);
    const auto lib = moth::io::kitti_corners_camera(b);
    for (std::size_t k = 0; k < 8; ++k) EXPECT_TRUE(lib[k].isApprox(dev[k], 1e-12)) << k;

    const auto mc = moth::io::to_box3(b).corners();  // bottom face 0..3, top face 4..7
    // The devkit's first four corners are the bottom face (y offset 0, camera down).
    for (std::size_t face = 0; face < 2; ++face) {
      std::array<bool, 4> used{};
      for (std::size_t k = 4 * face; k < 4 * face + 4; ++k) {
        const Eigen::Vector3d p = moth::io::kitti_camera_to_zup(dev[k]);
        bool found = false;
        for (std::size_t j = 0; j < 4; ++j) {
          if (!used[j] && (mc[4 * face + j] - p).norm() < 1e-9) {
            used[j] = true;
            found = true;
            break;
          }
        }
        EXPECT_TRUE(found) << "box " << i << " corner " << k << " at " << p.transpose();
      }
    }
  }
}

TEST(KittiBox, ContainmentAgreesWithCameraFrameTest) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.5);
  int inside = 0;
  for (int i = 0; i < 200; ++i) {
    const KittiBox3 b = random_box(rng);
    const moth::Box3 m = moth::io::to_box3(b);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p(b.x + n(rng), b.y - 0.5 * b.h + n(rng), b.z + n(rng));
      const bool cam = inside_camera(b, p);
      inside += cam ? 1 : 0;
      EXPECT_EQ(m.contains(moth::io::kitti_camera_to_zup(p), 0.0), cam);
    }
  }
  EXPECT_GT(inside, 2000);  // the property was exercised on both sides of the boundary
}

TEST(KittiBox, IouMatchesMonteCarloInCameraCoordinates) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kSamples = 80000;
  for (int pair = 0; pair < 8; ++pair) {
    const KittiBox3 a = random_box(rng);
    KittiBox3 b = random_box(rng);
    // Overlapping partner: nearby bottom centre, own size and heading.
    b.x = a.x + (u(rng) - 0.5) * a.l * 0.6;
    b.y = a.y + (u(rng) - 0.5) * 0.6;
    b.z = a.z + (u(rng) - 0.5) * a.l * 0.6;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const KittiBox3* box : {&a, static_cast<const KittiBox3*>(&b)}) {
      for (const auto& c : devkit_corners(*box)) {
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
    }
    long both = 0, either = 0;
    for (int s = 0; s < kSamples; ++s) {
      const Eigen::Vector3d p = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      const bool ia = inside_camera(a, p), ib = inside_camera(b, p);
      both += (ia && ib) ? 1 : 0;
      either += (ia || ib) ? 1 : 0;
    }
    ASSERT_GT(either, 1000);
    const double mc = static_cast<double>(both) / static_cast<double>(either);
    const double exact = moth::iou(moth::io::to_box3(a), moth::io::to_box3(b));
    const double sigma = std::sqrt(std::max(mc * (1.0 - mc), 1e-4) / static_cast<double>(either));
    EXPECT_NEAR(exact, mc, 5.0 * sigma + 1e-3) << "pair " << pair;
  }
}

}  // namespace
