// BoxLiftPipeline through its public API on ray-cast scenes: exact world positions, the MAD band
// rejecting the wall behind a person, per-label tracking, swapped stages and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "moth/geometry/transform.hpp"
#include "moth/pipeline/box_lift_pipeline.hpp"
#include "moth/sensor/recorded_detector.hpp"
#include "moth/sensor/u_disparity.hpp"
#include "support/lift_scene.hpp"

namespace {

using moth::Box2;
using moth::BoxLiftPipeline;
using moth::FrameDetection2D;
using moth::DepthOrDisparity;
using moth::RecordedDetector;
using moth::Rigid3d;
using moth::Timestamp;
namespace classes = moth::classes;

// The camera 1 m above a z-up world's floor, looking along world +x (camera z → world x,
// camera x → world −y, camera y → world −z), at world (1, 2, 1).
Rigid3d camera_pose() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return moth::make_rigid<double>(R, Eigen::Vector3d(1.0, 2.0, 1.0));
}

// The pixel box of a blob (its projection).
Box2 box_of(const moth::test::LiftScene& s, const moth::test::Blob& b, double margin = 3.0) {
  const double u0 = s.k.fx * b.x0 / b.z + s.k.cx, u1 = s.k.fx * b.x1 / b.z + s.k.cx;
  const double v0 = s.k.fy * b.y0 / b.z + s.k.cy, v1 = s.k.fy * b.y1 / b.z + s.k.cy;
  return Box2::from_corners(u0 - margin, v0 - margin, u1 + margin, v1 + margin);
}

TEST(BoxLiftPipeline, BoxOverFlatPatchGivesItsExactWorldPosition) {
  moth::test::LiftScene s = moth::test::small_scene();
  s.camera_height = 0.0;  // no floor: the box sees only the patch
  s.wall = 0.0;
  const moth::test::Blob patch{.z = 2.5, .x0 = -0.3, .x1 = 0.3, .y0 = -0.2, .y1 = 0.2};
  s.blobs.push_back(patch);
  const moth::Image<float> depth = s.depth_image();
  const Box2 box = box_of(s, patch, 0.0);
  BoxLiftPipeline pipeline(s.camera(),
                           RecordedDetector({FrameDetection2D{0, {box, classes::kPerson, 0.9}}}));
  const auto& f = pipeline.step(0, DepthOrDisparity::depth(depth.view()), camera_pose(), Timestamp{});
  ASSERT_EQ(f.detections.size(), 1u);
  ASSERT_EQ(f.box_detection, std::vector<int>{0});
  const moth::Detection3& d = f.detections[0];
  // Per-axis medians of a symmetric patch: its centre (camera (≈0, ≈0, 2.5)).
  const Eigen::Vector3d expect = camera_pose() * f.lifts[0].position;
  EXPECT_NEAR((d.position - expect).norm(), 0.0, 1e-12);
  EXPECT_NEAR(d.position.x(), 1.0 + 2.5, 1e-6);
  EXPECT_NEAR(d.position.y(), 2.0, 2.5 / 150.0);  // within a pixel of the centre
  EXPECT_NEAR(d.position.z(), 1.0, 2.5 / 150.0);
  EXPECT_EQ(d.label, classes::kPerson);
  EXPECT_DOUBLE_EQ(d.score, 0.9);
  ASSERT_TRUE(d.box);
  EXPECT_NEAR(d.box->size.x(), 0.0, 1e-6);  // a flat patch facing the camera
  EXPECT_NEAR(d.box->size.y(), 0.6, 2 * 2.5 / 150.0);
  EXPECT_NEAR(d.box->size.z(), 0.4, 2 * 2.5 / 150.0);
  // Covariance: the spread's weight plus the floor, positive definite.
  EXPECT_GT(d.covariance.llt().matrixL().determinant(), 0.0);
  EXPECT_NEAR(d.covariance(0, 0), 0.05 * 0.05, 1e-9);  // no spread along depth
}

TEST(BoxLiftPipeline, MadBandRejectsTheWallBehindAPerson) {
  moth::test::LiftScene s = moth::test::small_scene();
  s.camera_height = 0.0;
  s.wall = 5.0;
  // A torso and a head, narrower than a detector's box: the wall shows around them.
  const moth::test::Blob torso{.z = 2.0, .x0 = -0.25, .x1 = 0.25, .y0 = -0.3, .y1 = 0.9};
  const moth::test::Blob head{.z = 2.05, .x0 = -0.1, .x1 = 0.1, .y0 = -0.55, .y1 = -0.3};
  s.blobs = {torso, head};
  const moth::Image<float> depth = s.depth_image();
  const Box2 box = Box2::from_corners(box_of(s, torso).min.x(), box_of(s, head).min.y(),
                                      box_of(s, torso).max.x(), box_of(s, torso).max.y());
  BoxLiftPipeline pipeline(s.camera(),
                           RecordedDetector({FrameDetection2D{0, {box, classes::kPerson, 1.0}}}));
  const auto& f = pipeline.step(0, DepthOrDisparity::depth(depth.view()), camera_pose(), Timestamp{});
  ASSERT_EQ(f.detections.size(), 1u);
  const moth::LiftResult& lift = f.lifts[0];
  EXPECT_LT(lift.pixels_used, lift.pixels_valid);  // the wall's pixels were valid but dropped
  for (const Eigen::Vector3f& p : lift.points) EXPECT_LT(p.z(), 2.1f);
  EXPECT_NEAR(f.detections[0].position.x(), 1.0 + 2.0, 1e-6);
  EXPECT_LT(f.detections[0].box->size.x(), 0.06);  // 2.0 to 2.05 m, no wall at 5 m
}

TEST(BoxLiftPipeline, TracksTwoPeopleOfOneLabelAndADroneApart) {
  moth::test::LiftScene s = moth::test::small_scene();
  s.camera_height = 0.0;
  s.wall = 9.0;
  std::vector<FrameDetection2D> boxes;
  std::vector<moth::Image<float>> frames;
  for (int k = 0; k < 8; ++k) {
    const double dx = 0.05 * k;  // both people walk to the camera's right at 0.5 m/s
    const moth::test::Blob a{.z = 3.0, .x0 = -1.2 + dx, .x1 = -0.7 + dx, .y0 = -0.8, .y1 = 0.9};
    const moth::test::Blob b{.z = 4.0, .x0 = 0.5 + dx, .x1 = 1.0 + dx, .y0 = -0.8, .y1 = 0.9};
    const moth::test::Blob drone{.z = 3.5, .x0 = -0.1, .x1 = 0.1, .y0 = -0.9, .y1 = -0.85};
    s.blobs = {a, b, drone};
    frames.push_back(s.depth_image());
    boxes.push_back({k, {box_of(s, a), classes::kPerson, 0.9}});
    boxes.push_back({k, {box_of(s, b), classes::kPerson, 0.8}});
    boxes.push_back({k, {box_of(s, drone, 1.0), classes::kDrone, 0.7}});
  }
  BoxLiftPipeline pipeline(s.camera(), RecordedDetector(boxes));
  for (int k = 0; k < 8; ++k) {
    const auto& f = pipeline.step(0, DepthOrDisparity::depth(frames[k].view()), camera_pose(),
                                  Timestamp::from_seconds(0.1 * k));
    ASSERT_EQ(f.detections.size(), 3u) << "frame " << k;
  }
  const auto& tracks = pipeline.last_frame().tracks;
  ASSERT_EQ(tracks.size(), 3u);
  int people = 0, drones = 0;
  for (const auto& t : tracks) {
    EXPECT_EQ(t.status, moth::TrackStatus::kConfirmed);
    EXPECT_EQ(t.hits, 8);
    if (t.label == classes::kPerson) {
      ++people;
      EXPECT_NEAR(t.state[4], -0.5, 0.15);  // camera x right = world −y
    } else {
      EXPECT_EQ(t.label, classes::kDrone);
      ++drones;
    }
  }
  EXPECT_EQ(people, 2);
  EXPECT_EQ(drones, 1);
}

// min_separation: a second, higher-scoring box on the upper part of one person (a detector's
// head-and-shoulder duplicate) lifts 0.1 m beside the first across the world's up axis but 0.5 m
// above it; the pair is one person, so only the higher-scoring box's detection is kept. A person
// 1 m away and a box of another label on the same person are kept. 0 keeps every box.
TEST(BoxLiftPipeline, MinSeparationKeepsOneDetectionPerObject) {
  moth::test::LiftScene s = moth::test::small_scene();
  s.camera_height = 0.0;
  s.wall = 9.0;
  const moth::test::Blob a{.z = 3.0, .x0 = -0.25, .x1 = 0.25, .y0 = -0.8, .y1 = 0.9};
  const moth::test::Blob a_upper{.z = 3.0, .x0 = -0.05, .x1 = 0.25, .y0 = -0.8, .y1 = -0.2};
  const moth::test::Blob b{.z = 3.0, .x0 = 0.75, .x1 = 1.25, .y0 = -0.8, .y1 = 0.9};
  s.blobs = {a, b};
  const moth::Image<float> depth = s.depth_image();
  const std::vector<FrameDetection2D> boxes{{0, {box_of(s, a, 0.0), classes::kPerson, 0.5}},
                                            {0, {box_of(s, a_upper, 0.0), classes::kPerson, 0.9}},
                                            {0, {box_of(s, b, 0.0), classes::kPerson, 0.8}},
                                            {0, {box_of(s, a_upper, 0.0), classes::kDrone, 0.7}}};
  moth::BoxLiftParams params;
  params.min_separation = 0.4;
  BoxLiftPipeline pipeline(s.camera(), RecordedDetector(boxes), params);
  const auto& f =
      pipeline.step(0, DepthOrDisparity::depth(depth.view()), camera_pose(), Timestamp{});
  ASSERT_EQ(f.detections.size(), 3u);
  ASSERT_EQ(f.lifts.size(), 3u);
  EXPECT_EQ(f.box_detection, (std::vector<int>{-1, 0, 1, 2}));
  EXPECT_DOUBLE_EQ(f.detections[0].score, 0.9);
  EXPECT_DOUBLE_EQ(f.detections[1].score, 0.8);
  EXPECT_EQ(f.detections[2].label, classes::kDrone);
  for (std::size_t i = 0; i < 3; ++i) {  // each lift is its detection's
    EXPECT_NEAR((camera_pose() * f.lifts[i].position - f.detections[i].position).norm(), 0.0,
                1e-12);
  }

  // Without it every box is a detection; the suppressed pair is near across up, far along it.
  BoxLiftPipeline all(s.camera(), RecordedDetector(boxes));
  const auto& g = all.step(0, DepthOrDisparity::depth(depth.view()), camera_pose(), Timestamp{});
  ASSERT_EQ(g.detections.size(), 4u);
  EXPECT_EQ(g.box_detection, (std::vector<int>{0, 1, 2, 3}));
  const Eigen::Vector3d d = g.detections[1].position - g.detections[0].position;
  EXPECT_LT(d.head<2>().norm(), 0.4);
  EXPECT_GT(d.norm(), 0.4);
  // The same scene with up along world x (the optical axis): the pair is 0.5 m apart across it.
  params.up = Eigen::Vector3d(2.0, 0.0, 0.0);
  BoxLiftPipeline sideways(s.camera(), RecordedDetector(boxes), params);
  EXPECT_EQ(sideways.step(0, DepthOrDisparity::depth(depth.view()), camera_pose(), Timestamp{})
                .detections.size(),
            4u);

  moth::BoxLiftParams bad;
  bad.min_separation = -0.1;
  EXPECT_THROW(bad.validate(), moth::InvalidArgument);
  bad.min_separation = 0.4;
  bad.up = Eigen::Vector3d::Zero();
  EXPECT_THROW(bad.validate(), moth::InvalidArgument);
}

TEST(BoxLiftPipeline, LabelsScoresAndEmptyLiftsAreFilteredPerBox) {
  moth::test::LiftScene s = moth::test::small_scene();
  const moth::Image<float> depth = s.depth_image();
  const Box2 inside = Box2::from_corners(10, 10, 30, 30);
  moth::BoxLiftParams params;
  params.tracked_labels = {classes::kPerson};
  params.min_score = 0.5;
  BoxLiftPipeline pipeline(
      s.camera(),
      RecordedDetector({{0, {inside, classes::kPerson, 0.9}},
                        {0, {inside, classes::kCar, 0.9}},     // label
                        {0, {inside, classes::kPerson, 0.1}},  // score
                        {0, {Box2::from_corners(500, 10, 520, 30), classes::kPerson, 0.9}}}),
      params);
  const auto& f = pipeline.step(0, DepthOrDisparity::depth(depth.view()), camera_pose(), Timestamp{});
  EXPECT_EQ(f.boxes.size(), 4u);
  EXPECT_EQ(f.box_detection, (std::vector<int>{0, -1, -1, -1}));
  EXPECT_EQ(f.detections.size(), 1u);
  EXPECT_EQ(f.frame, 0);
}

TEST(BoxLiftPipeline, SwappedLifterAndTrackerKeepTheFrameCount) {
  moth::test::LiftScene s = moth::test::small_scene();
  const moth::test::Blob person{.z = 4.0, .x0 = -0.25, .x1 = 0.25, .y0 = -0.8, .y1 = 1.0};
  s.blobs = {person};
  const moth::Image<float> disp = s.disparity_image();
  std::vector<FrameDetection2D> boxes;
  for (int k = 0; k < 3; ++k) boxes.push_back({k, {box_of(s, person), classes::kPerson, 1.0}});
  moth::UDisparityParams up;
  up.bin_width = 0.25, up.max_disparity = 32.0, up.min_pixels = 30;
  BoxLiftPipeline first(s.camera(), RecordedDetector(boxes));
  const DepthOrDisparity range = DepthOrDisparity::disparity(disp.view(), s.rig);
  (void)first.step(0, range, camera_pose(), Timestamp::from_seconds(0.0));
  auto second = std::move(first).with_lifter(moth::UDisparityLifter(up));
  const auto& f = second.step(0, range, camera_pose(), Timestamp::from_seconds(0.1));
  EXPECT_EQ(f.frame, 1);
  ASSERT_EQ(f.detections.size(), 1u);
  EXPECT_NEAR(f.detections[0].position.x(), 1.0 + 4.0, 1e-3);
  auto third = std::move(second).with_tracker(moth::make_box_lift_tracker({.max_distance = 0.5}));
  const auto& g = third.step(0, range, camera_pose(), Timestamp::from_seconds(0.2));
  EXPECT_EQ(g.frame, 2);
  EXPECT_TRUE(g.tracks.empty());  // a new tracker: one hit, tentative
  EXPECT_THROW((void)third.step(0, range, camera_pose(), Timestamp::from_seconds(0.1)),
               moth::InvalidArgument);
}

TEST(BoxLiftPipeline, BadInputThrows) {
  moth::test::LiftScene s = moth::test::small_scene();
  BoxLiftPipeline pipeline(s.camera(), RecordedDetector{});
  moth::Image<float> small(80, 60, 1.0f);
  EXPECT_THROW((void)pipeline.step(0, DepthOrDisparity::depth(small.view()), camera_pose(), Timestamp{}),
               moth::InvalidArgument);
  const moth::Image<float> depth = s.depth_image();
  Rigid3d bad = camera_pose();
  bad.translation().x() = std::nan("");
  EXPECT_THROW((void)pipeline.step(0, DepthOrDisparity::depth(depth.view()), bad, Timestamp{}),
               moth::InvalidArgument);
  moth::BoxLiftParams p;
  p.min_sigma = 0.0;
  EXPECT_THROW(BoxLiftPipeline(s.camera(), RecordedDetector{}, p), moth::InvalidArgument);
}

}  // namespace
