// Position-error statistics (HMD study Table 1): hand-computed split, RMSE, ADE/FDE, IoU.
#include <gtest/gtest.h>

#include <cmath>

#include "moth/core/error.hpp"
#include "moth/eval/position_error.hpp"

namespace {

using V = Eigen::Vector3d;

// Object 1 rests at the origin for t = 0, 1 s, then moves along x at 1 m/s (x = 1, 2 at
// t = 2, 3). Object 2 rests at (5, 5, 0) throughout but is only estimated at t = 3.
std::vector<moth::PositionFrame> two_objects() {
  const V gt1[4] = {V(0, 0, 0), V(0, 0, 0), V(1, 0, 0), V(2, 0, 0)};
  const V est1[4] = {V(0.1, 0, 0), V(0, 0.2, 0), V(1, 0, 0.3), V(2.4, 0, 0)};
  std::vector<moth::PositionFrame> frames(4);
  for (int f = 0; f < 4; ++f) {
    frames[f].time = f;
    frames[f].gt_ids = {1, 2};
    frames[f].gt_positions = {gt1[f], V(5, 5, 0)};
    frames[f].estimate_ids = {1};
    frames[f].estimate_positions = {est1[f]};
  }
  frames[3].estimate_ids.push_back(2);
  frames[3].estimate_positions.push_back(V(6, 5, 0));
  return frames;
}

TEST(PositionError, StationaryMovingSplitById) {
  moth::PositionErrorParams p;
  p.association = moth::PositionAssociation::kById;
  const moth::PositionErrorReport r = moth::evaluate_position_error(two_objects(), p);
  // Speeds of object 1 by central differences: t0 |x1 - x0| / 1 = 0 (one-sided), t1 (1 - 0) / 2
  // = 0.5, t2 (2 - 0) / 2 = 1, t3 (2 - 1) / 1 = 1. Object 2: 0 always.
  // Errors: object 1 -> 0.1 (stationary), 0.2, 0.3, 0.4 (moving); object 2 -> 1.0 at t3
  // (stationary).
  EXPECT_EQ(r.total.count, 5);
  EXPECT_NEAR(r.total.mean, (0.1 + 0.2 + 0.3 + 0.4 + 1.0) / 5, 1e-12);
  EXPECT_NEAR(r.total.max, 1.0, 1e-12);
  // RMSE = sqrt((0.01 + 0.04 + 0.09 + 0.16 + 1) / 5) = sqrt(0.26).
  EXPECT_NEAR(r.total.rmse, std::sqrt(0.26), 1e-12);
  EXPECT_EQ(r.stationary.count, 2);
  EXPECT_NEAR(r.stationary.mean, (0.1 + 1.0) / 2, 1e-12);
  EXPECT_EQ(r.moving.count, 3);
  EXPECT_NEAR(r.moving.mean, 0.3, 1e-12);
  EXPECT_NEAR(r.moving.max, 0.4, 1e-12);
  // ADE: object 1 (0.1 + 0.2 + 0.3 + 0.4) / 4 = 0.25, object 2 1.0 -> (0.25 + 1) / 2 = 0.625.
  // FDE: last errors 0.4 and 1.0 -> 0.7.
  EXPECT_EQ(r.trajectories, 2);
  EXPECT_NEAR(r.ade, 0.625, 1e-12);
  EXPECT_NEAR(r.fde, 0.7, 1e-12);
  EXPECT_EQ(r.unmatched_gt, 3);  // object 2 at t0..t2
  EXPECT_EQ(r.unmatched_estimates, 0);
  EXPECT_EQ(r.iou_count, 0);

  // A higher threshold (0.75 m/s) makes t1 (0.5 m/s) stationary too.
  p.moving_speed_threshold = 0.75;
  const auto r2 = moth::evaluate_position_error(two_objects(), p);
  EXPECT_EQ(r2.stationary.count, 3);
  EXPECT_EQ(r2.moving.count, 2);

  // Planar: the z offset at t2 vanishes: object 1 errors 0.1, 0.2, 0, 0.4.
  p.moving_speed_threshold = 0.1;
  p.planar = true;
  const auto r3 = moth::evaluate_position_error(two_objects(), p);
  EXPECT_NEAR(r3.total.mean, (0.1 + 0.2 + 0.0 + 0.4 + 1.0) / 5, 1e-12);
}

TEST(PositionError, NearestWithinGateIsOptimal) {
  auto frames = two_objects();
  for (auto& f : frames) {
    for (auto& id : f.estimate_ids) id += 100;  // ids no longer meaningful
  }
  moth::PositionErrorParams p;  // kNearest, infinite gate
  const auto all = moth::evaluate_position_error(frames, p);
  EXPECT_EQ(all.total.count, 5);
  EXPECT_NEAR(all.total.mean, (0.1 + 0.2 + 0.3 + 0.4 + 1.0) / 5, 1e-12);
  p.gate = 0.5;  // object 2's estimate is 1 m away: left unpaired
  const auto gated = moth::evaluate_position_error(frames, p);
  EXPECT_EQ(gated.total.count, 4);
  EXPECT_EQ(gated.unmatched_estimates, 1);
  EXPECT_NEAR(gated.total.max, 0.4, 1e-12);

  // Optimal, not greedy: gt at x = 0 and 1, estimates at 0.6 and 1.7. Greedy from gt 1 takes
  // 0.6 (0.4) and leaves 1.7 for gt 0 (1.7): total 2.1. Optimal pairs 0-0.6, 1-1.7: 1.3.
  moth::PositionFrame f;
  f.gt_ids = {0, 1};
  f.gt_positions = {V(0, 0, 0), V(1, 0, 0)};
  f.estimate_ids = {7, 8};
  f.estimate_positions = {V(0.6, 0, 0), V(1.7, 0, 0)};
  const auto o = moth::evaluate_position_error({f}, moth::PositionErrorParams{});
  EXPECT_NEAR(o.total.mean, 1.3 / 2, 1e-12);
}

TEST(PositionError, MeanIouOfMatchedBoxes) {
  moth::PositionFrame f;
  f.gt_ids = {0};
  f.gt_positions = {V(0, 0, 0)};
  f.estimate_ids = {0};
  f.estimate_positions = {V(0.5, 0, 0)};
  f.gt_boxes = {moth::Box3{V(0, 0, 0), V(1, 1, 1), 0.0}};
  f.estimate_boxes = {moth::Box3{V(0.5, 0, 0), V(1, 1, 1), 0.0}};
  const auto r = moth::evaluate_position_error({f}, moth::PositionErrorParams{});
  // Overlap 0.5 x 1 x 1 = 0.5, union 1 + 1 - 0.5 = 1.5: IoU = 1/3.
  EXPECT_EQ(r.iou_count, 1);
  EXPECT_NEAR(r.mean_iou, 1.0 / 3.0, 1e-12);
}

TEST(PositionError, CloudToCloud) {
  const std::vector<V> compared = {V(0, 0, 0), V(1, 0, 0)};
  const std::vector<V> reference = {V(0, 0.1, 0), V(1, 0, 0.3), V(9, 9, 9)};
  // Nearest distances 0.1 and 0.3: mean 0.2, population std 0.1, max 0.3.
  const auto c = moth::cloud_to_cloud_distance(compared, reference);
  EXPECT_EQ(c.count, 2);
  EXPECT_NEAR(c.mean, 0.2, 1e-12);
  EXPECT_NEAR(c.std_dev, 0.1, 1e-12);
  EXPECT_NEAR(c.max, 0.3, 1e-12);
  // Planar: 0.1 and 0.
  EXPECT_NEAR(moth::cloud_to_cloud_distance(compared, reference, true).mean, 0.05, 1e-12);
  EXPECT_THROW((void)moth::cloud_to_cloud_distance(compared, {}), moth::InvalidArgument);
}

TEST(PositionError, RejectsBadInput) {
  auto frames = two_objects();
  frames[2].time = 1.0;  // not increasing
  EXPECT_THROW((void)moth::evaluate_position_error(frames), moth::InvalidArgument);
  frames = two_objects();
  frames[0].gt_positions.pop_back();
  EXPECT_THROW((void)moth::evaluate_position_error(frames), moth::InvalidArgument);
  frames = two_objects();
  frames[1].estimate_ids = {1, 1};
  frames[1].estimate_positions = {V(0, 0, 0), V(0, 0, 0)};
  EXPECT_THROW((void)moth::evaluate_position_error(frames), moth::InvalidArgument);
  moth::PositionErrorParams p;
  p.gate = 0.0;
  EXPECT_THROW((void)moth::evaluate_position_error(two_objects(), p), moth::InvalidArgument);
  p = {};
  p.moving_speed_threshold = -1.0;
  EXPECT_THROW((void)moth::evaluate_position_error(two_objects(), p), moth::InvalidArgument);
}

}  // namespace
