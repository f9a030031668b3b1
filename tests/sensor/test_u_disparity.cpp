// UDisparityLifter: the column histograms against brute force, the V-disparity floor line, the
// obstacle segments and box lifting on a ray-cast scene, depth and disparity inputs, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "moth/sensor/lifter.hpp"
#include "moth/sensor/u_disparity.hpp"
#include "support/lift_scene.hpp"

namespace {

using moth::Box2;
using moth::Image;
using moth::DepthOrDisparity;
using moth::UDisparityLifter;
using moth::UDisparityParams;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

UDisparityParams scene_params() {
  UDisparityParams p;
  p.bin_width = 0.25;
  p.max_disparity = 32.0;
  p.min_pixels = 30;
  return p;
}

moth::test::LiftScene person_scene() {
  moth::test::LiftScene s = moth::test::small_scene();
  s.blobs.push_back({.z = 4.0, .x0 = -0.25, .x1 = 0.25, .y0 = -0.8, .y1 = 1.0});
  return s;
}

TEST(UDisparity, ColumnHistogramsMatchBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  const moth::test::LiftScene s = moth::test::small_scene();
  const moth::PinholeCamera cam = s.camera();
  Image<float> disp(160, 120);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const float x = uni(rng);
      disp(u, v) = x < 0.1f ? 0.0f : x < 0.15f ? kNaN : x < 0.2f ? -3.0f : 40.0f * uni(rng);
    }
  UDisparityParams p = scene_params();
  p.ground.enabled = false;
  UDisparityLifter lifter(p);
  (void)lifter.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), cam);
  const moth::UDisparityMap map = lifter.u_disparity();
  ASSERT_EQ(map.columns, 160);
  ASSERT_EQ(map.bins, 128);
  for (int u = 0; u < 160; ++u) {
    std::vector<int> expect(128, 0);
    for (int v = 0; v < 120; ++v) {
      const float d = disp(u, v);
      if (d > 0.0f && d < 32.0f) ++expect[static_cast<int>(d / 0.25f)];
    }
    for (int b = 0; b < 128; ++b) ASSERT_EQ(map.at(b, u), expect[b]) << "u " << u << " bin " << b;
  }
}

TEST(UDisparity, VDisparityFindsTheFloorLine) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> disp = s.disparity_image();
  UDisparityLifter lifter(scene_params());
  (void)lifter.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_TRUE(lifter.ground_line());
  // Floor y = h: d = f·B / z = B·(v − cy) / h.
  EXPECT_NEAR(lifter.ground_line()->slope, 0.12, 0.01);
  EXPECT_NEAR(lifter.ground_line()->disparity(100.0), 0.12 * (100.0 - 59.5), 0.3);
  EXPECT_GE(lifter.ground_line()->rows, 40);
}

TEST(UDisparity, ObstaclesAreThePersonAndTheWallNotTheFloor) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> disp = s.disparity_image();
  UDisparityLifter lifter(scene_params());
  const auto& obstacles = lifter.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_EQ(obstacles.size(), 2u);
  // Most pixels first: the wall, then the person.
  EXPECT_NEAR(obstacles[0].position.z(), 8.0, 1e-3);
  const moth::LiftResult& person = obstacles[1];
  EXPECT_NEAR(person.position.z(), 4.0, 1e-3);
  EXPECT_NEAR(person.position.x(), 0.0, 0.03);
  EXPECT_NEAR(person.box.size.x(), 0.5, 0.06);
  EXPECT_NEAR(person.box.centre.y() - 0.5 * person.box.size.y(), -0.8, 0.03);  // head
  EXPECT_NEAR(person.box.centre.y() + 0.5 * person.box.size.y(), 1.0, 0.15);   // feet, floor cut
  EXPECT_NEAR(person.box.size.z(), 0.0, 1e-3);
  // Without the floor line the floor at the wall's foot joins the wall's segment.
  UDisparityParams no_floor = scene_params();
  no_floor.ground.enabled = false;
  UDisparityLifter raw(no_floor);
  const auto& merged = raw.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_FALSE(merged.empty());
  EXPECT_GT(merged[0].box.size.z(), 0.3);
  EXPECT_LT(obstacles[0].box.size.z(), 1e-3);
}

TEST(UDisparity, BoxRestrictedLiftIsThePersonFromDepthOrDisparity) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> depth = s.depth_image(), disp = s.disparity_image();
  UDisparityParams p = scene_params();
  p.depth_rig = s.rig;
  UDisparityLifter lifter(p);
  // A detector's box around the person with background on both sides and the floor below.
  const Box2 box = Box2::from_corners(60, 25, 100, 105);
  const auto a = lifter.lift(box, DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->position.z(), 4.0, 1e-3);
  EXPECT_NEAR(a->box.size.x(), 0.5, 0.06);
  EXPECT_NEAR(a->box.size.z(), 0.0, 1e-3);
  const auto b = lifter.lift(box, DepthOrDisparity::depth(depth.view()), s.camera());
  ASSERT_TRUE(b);
  EXPECT_NEAR((a->position - b->position).norm(), 0.0, 1e-4);
  EXPECT_EQ(a->pixels_used, b->pixels_used);
  // The whole-image mode picks the segment with most pixels in the box: the same person.
  UDisparityParams whole = p;
  whole.restrict_to_box = false;
  UDisparityLifter w(whole);
  const Box2 tight = Box2::from_corners(66, 27, 93, 100);
  const auto c = w.lift(tight, DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->position.z(), 4.0, 1e-3);
}

TEST(UDisparity, BadInputGivesTheEmptyResultOrThrows) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> depth = s.depth_image(), disp = s.disparity_image();
  UDisparityLifter lifter(scene_params());
  const DepthOrDisparity range = DepthOrDisparity::disparity(disp.view(), s.rig);
  EXPECT_FALSE(lifter.lift(Box2::from_corners(200, 10, 220, 30), range, s.camera()));  // outside
  EXPECT_FALSE(lifter.lift(Box2::from_corners(5.2, 5.2, 5.8, 9), range, s.camera()));  // no centre
  // No valid disparity: zero, negative and NaN are skipped.
  Image<float> bad(160, 120, 0.0f);
  for (int u = 0; u < 160; ++u) bad(u, 3) = -1.0f, bad(u, 4) = kNaN;
  EXPECT_FALSE(lifter.lift(Box2::from_corners(0, 0, 159, 119),
                           DepthOrDisparity::disparity(bad.view(), s.rig), s.camera()));
  EXPECT_TRUE(lifter.obstacles(DepthOrDisparity::disparity(bad.view(), s.rig), s.camera()).empty());
  // A depth image without depth_rig, and mismatched sizes.
  EXPECT_THROW((void)lifter.lift(Box2::from_corners(60, 25, 100, 105),
                                 DepthOrDisparity::depth(depth.view()), s.camera()),
               moth::InvalidArgument);
  Image<float> small(80, 120, 1.0f);
  EXPECT_THROW((void)lifter.lift(Box2::from_corners(0, 0, 5, 5),
                                 DepthOrDisparity::disparity(small.view(), s.rig), s.camera()),
               moth::InvalidArgument);
  EXPECT_THROW((void)lifter.obstacles(DepthOrDisparity::disparity(small.view(), s.rig), s.camera()),
               moth::InvalidArgument);
}

TEST(UDisparity, InvalidParametersThrow) {
  UDisparityParams p;
  p.bin_width = 0.0;
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
  p = {};
  p.ground.min_camera_height = 1.0, p.ground.max_camera_height = 0.5;
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
  p = {};
  p.depth_rig = moth::StereoRig{-0.1, 500.0};
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
  p = {};
  p.max_disparity = 8192.0, p.bin_width = 0.01;
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
}

static_assert(moth::Lifter<UDisparityLifter, moth::PinholeCamera>);

}  // namespace
