#include <gtest/gtest.h>

#include <cmath>

#include "moth/sim/ground_truth.hpp"
#include "moth/sim/lidar.hpp"
#include "moth/sim/rig.hpp"
#include "moth/sim/scenarios.hpp"
#include "moth/sim/stereo.hpp"

namespace {

using namespace moth::sim;
using Eigen::Vector3d;
using moth::Rigid3d;
using moth::Timestamp;

Timestamp at(double s) { return Timestamp::from_seconds(s); }

TEST(SimLidar, RingsHitAFlatFloorAtAnalyticRanges) {
  World w;
  w.add_static(Plane{Vector3d::Zero(), Vector3d::UnitZ()});
  LidarParams p = vlp16_like();
  p.range_noise = 0.0;
  p.azimuth_steps = 360;
  const Lidar lidar(p);
  // LiDAR frame x forward, y left, z up, mounted level 1.2 m above the floor.
  const Rigid3d T = moth::make_rigid_yaw(0.4, Vector3d(1.0, 2.0, 1.2));
  Rng rng(1);
  const LidarScan scan = lidar.render(w, T, at(0), rng);
  // 8 downward rings × 360 azimuths hit the floor (within 100 m), upward ones hit nothing.
  int expected = 0;
  for (double e : p.elevations) expected += (e < 0.0 && 1.2 / std::sin(-e) <= p.max_range) ? 360 : 0;
  ASSERT_EQ(static_cast<int>(scan.points.size()), expected);
  for (const auto& pt : scan.points) {
    const double el = p.elevations[static_cast<std::size_t>(pt.ring)];
    ASSERT_LT(el, 0.0);
    EXPECT_NEAR(pt.range, 1.2 / std::sin(-el), 1e-4);
    const Vector3d world = T * pt.point.cast<double>();
    EXPECT_NEAR(world.z(), 0.0, 1e-4);
    EXPECT_EQ(pt.label, kLabelStatic);
  }
}

TEST(SimLidar, PersonPointsLieInTheGroundTruthBoxAndNoiseMatches) {
  const Scenario sc = multi_person_room({.seed = 9, .people = 3, .duration = 10});
  LidarParams p = vlp16_like();
  p.azimuth_steps = 900;
  const Rigid3d T = moth::make_rigid_yaw(0.0, Vector3d(5.0, 4.0, 1.0));
  Rng rng(4);
  const Scene scene = sc.world.snapshot(at(2.0));
  const auto gt = ground_truth(sc.world, at(2.0));
  const LidarScan scan = Lidar(p).render(scene, T, rng);
  int person_points = 0;
  double s1 = 0, s2 = 0;
  for (const auto& pt : scan.points) {
    const Vector3d d = pt.point.cast<double>().normalized();
    const auto hit = scene.cast(T.translation(), T.linear() * d, p.max_range);
    ASSERT_TRUE(hit);
    const double z = (pt.range - hit->distance) / p.range_noise;
    s1 += z, s2 += z * z;
    if (pt.label > 0) {
      ++person_points;
      for (const auto& g : gt) {
        if (g.id != pt.label) continue;
        moth::Box3 grown = g.box;
        grown.size.array() += 2.0 * 5.0 * p.range_noise;
        EXPECT_TRUE(grown.contains(T * pt.point.cast<double>()));
      }
    }
  }
  const double n = static_cast<double>(scan.points.size());
  EXPECT_GT(n, 5000);
  EXPECT_NEAR(s1 / n, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(s2 / n), 1.0, 0.05);
  EXPECT_GT(person_points, 20);
  EXPECT_THROW(Lidar(LidarParams{}), moth::InvalidArgument);  // no rings
}

TEST(SimStereo, DisparityOfAWallAndOcclusionShadow) {
  World w;
  w.add_static(Plane{Vector3d(5.0, 0, 0), -Vector3d::UnitX()});
  StereoParams p;
  p.width = 80;
  p.height = 60;
  p.fx = p.fy = 60.0;
  p.cx = 39.5;
  p.cy = 29.5;
  p.baseline = 0.3;
  p.disparity_noise = 0.0;
  const StereoCamera cam(p);
  const Rigid3d T = look_at(Vector3d::Zero(), Vector3d::UnitX());
  Rng rng(1);
  StereoFrame f = cam.render(w, T, at(0), rng);
  const float expected = static_cast<float>(p.fx * p.baseline / 5.0);
  int right_border_invalid = 0;
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) {
      if (f.disparity(u, v) == 0.0f) {
        // Only where the right camera's image ends (leftmost columns of the left image).
        EXPECT_LT(u, static_cast<int>(expected) + 2);
        ++right_border_invalid;
        continue;
      }
      EXPECT_NEAR(f.disparity(u, v), expected, 1e-4f);
      EXPECT_NEAR(f.depth(u, v), 5.0f, 1e-4f);
    }
  }
  EXPECT_GT(right_border_invalid, 0);

  // A pole in front: a strip of background just left of it is hidden from the right camera.
  w.add_static(moth::Box3{Vector3d(2.0, 0.0, 0.0), Vector3d(0.1, 0.3, 4.0), 0.0});
  f = cam.render(w, T, at(0), rng);
  const int v = 30;
  int pole_left = -1;
  for (int u = 0; u < p.width; ++u) {
    if (std::abs(f.depth(u, v) - 1.95f) < 0.05f) {
      pole_left = u;
      break;
    }
  }
  ASSERT_GT(pole_left, 0);
  const double shadow = p.fx * p.baseline * (1.0 / 1.95 - 1.0 / 5.0);
  int hidden = 0;
  for (int u = pole_left - 1; u >= 0 && f.disparity(u, v) == 0.0f; --u) ++hidden;
  EXPECT_NEAR(hidden, shadow, 1.5);
  EXPECT_GT(f.disparity(pole_left - hidden - 1, v), 0.0f);
}

TEST(SimStereo, DisparityNoiseStatistics) {
  World w;
  w.add_static(Plane{Vector3d(8.0, 0, 0), -Vector3d::UnitX()});
  StereoParams p;
  p.width = 64;
  p.height = 48;
  p.cx = 31.5;
  p.cy = 23.5;
  p.disparity_noise = 0.25;
  const StereoCamera cam(p);
  const Rigid3d T = look_at(Vector3d::Zero(), Vector3d::UnitX());
  Rng rng(2);
  double s1 = 0, s2 = 0;
  int n = 0;
  for (int k = 0; k < 5; ++k) {
    const StereoFrame f = cam.render(w, T, at(0), rng);
    for (int v = 0; v < p.height; ++v) {
      for (int u = 0; u < p.width; ++u) {
        if (f.disparity(u, v) == 0.0f) continue;
        const double z = (f.disparity(u, v) - p.fx * p.baseline / 8.0) / p.disparity_noise;
        s1 += z, s2 += z * z, ++n;
      }
    }
  }
  EXPECT_GT(n, 10000);
  EXPECT_NEAR(s1 / n, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(s2 / n), 1.0, 0.03);
  StereoParams bad = p;
  bad.baseline = 0.0;
  EXPECT_THROW(StereoCamera{bad}, moth::InvalidArgument);
}

}  // namespace
