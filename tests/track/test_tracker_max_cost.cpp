// TrackerParams::max_cost unset: the pair threshold is the cost's own gate, in the cost's units;
// a cost without one is refused at construction instead of being cut at a unit-less 1.0.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "moth/associate/box_cost.hpp"
#include "moth/associate/chi_square.hpp"
#include "moth/associate/cost.hpp"
#include "moth/associate/distance_cost.hpp"
#include "moth/associate/hungarian.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/filter/constant_velocity.hpp"
#include "moth/filter/kalman_filter.hpp"
#include "moth/track/constant_velocity_tracker.hpp"
#include "moth/track/tracker.hpp"

namespace moth {
namespace {

using Cv2 = KalmanFilter<ConstantVelocity<2>>;

Detection2 det(double x, double y) {
  Detection2 d;
  d.position = {x, y};
  d.covariance = Eigen::Matrix2d::Identity() * 0.01;
  return d;
}

TEST(TrackerMaxCost, UnsetTakesTheCostsGate) {
  const Tracker<Cv2, MahalanobisCost> m(ConstantVelocity<2>(), MahalanobisCost({.gate_probability = 0.99, .add_log_det = false}));
  EXPECT_DOUBLE_EQ(m.max_cost(), chi_square_quantile(2, 0.99));
  const Tracker<Cv2, EuclideanCost> e(ConstantVelocity<2>(), EuclideanCost(2.5));
  EXPECT_DOUBLE_EQ(e.max_cost(), 2.5);
  // Weighted sum: 2·χ² + 0·distance (the distance part only gates).
  const SumCost<MahalanobisCost, EuclideanCost> sum({2.0, 0.0}, MahalanobisCost(), EuclideanCost());
  const Tracker<Cv2, SumCost<MahalanobisCost, EuclideanCost>> s(ConstantVelocity<2>(), sum);
  EXPECT_DOUBLE_EQ(s.max_cost(), 2.0 * chi_square_quantile(2, 0.99));
  EXPECT_DOUBLE_EQ(BoxOverlapCost(BoxOverlap::kGiou3d, -0.2).max_cost(7), 1.2);
  EXPECT_DOUBLE_EQ(LabelGate<EuclideanCost>(EuclideanCost(1.5)).max_cost(2), 1.5);
  // An explicit max_cost wins.
  TrackerParams p;
  p.max_cost = 3.0;
  const Tracker<Cv2, MahalanobisCost> explicit_one(ConstantVelocity<2>(), MahalanobisCost(), p);
  EXPECT_DOUBLE_EQ(explicit_one.max_cost(), 3.0);
}

// A user's cost without max_cost().
struct Unbounded {
  template <class View, class Det>
  std::optional<double> operator()(const View& v, const Det& d) const {
    return (v.filter().position() - d.position).norm();
  }
};

TEST(TrackerMaxCost, ACostWithoutAGateIsRefused) {
  // The default EuclideanCost gates nothing (max_distance = +inf): no finite threshold to take.
  EXPECT_THROW((void)(Tracker<Cv2, EuclideanCost>(ConstantVelocity<2>(), EuclideanCost())), InvalidArgument);
  // A user's cost without max_cost(): the tracker cannot know its units.
  EXPECT_THROW((void)(Tracker<Cv2, Unbounded>(ConstantVelocity<2>(), Unbounded{})), InvalidArgument);
  TrackerParams p;
  p.max_cost = 1.0;
  EXPECT_NO_THROW((void)(Tracker<Cv2, Unbounded>(ConstantVelocity<2>(), Unbounded{}, p)));
}

// The defect the change removes: with a Mahalanobis cost, a threshold of 1.0 (the old default)
// rejects correct pairs whose squared Mahalanobis distance lies between 1 and the χ² gate; the
// cost's own gate keeps them.
TEST(TrackerMaxCost, TheCostsGateKeepsPairsAUnitLessDefaultWouldCut) {
  auto run = [](std::optional<double> max_cost) {
    TrackerParams p;
    p.max_cost = max_cost;
    Tracker<Cv2, MahalanobisCost> t(ConstantVelocity<2>(), MahalanobisCost({.gate_probability = 0.999, .add_log_det = false}), p,
                                    HungarianAssociator{}, HitWindowLifecycle({.confirm_hits = 1, .confirm_window = 1}));
    // One target at rest, measured 0.2 m (2 σ) off alternately left and right.
    std::size_t tracks_seen = 0;
    for (int f = 0; f < 20; ++f) {
      const auto& out = t.step(std::vector<Detection2>{det(f % 2 ? 0.2 : -0.2, 0.0)}, Timestamp::from_seconds(0.1 * f));
      for (const auto& trk : out) tracks_seen = std::max<std::size_t>(tracks_seen, static_cast<std::size_t>(trk.id) + 1);
    }
    return tracks_seen;
  };
  EXPECT_EQ(run(std::nullopt), 1u) << "one target, one track";
  EXPECT_GT(run(1.0), 1u) << "a threshold of 1 (in χ² units) breaks the track apart";
}

TEST(TrackerMaxCost, ConstantVelocityTrackerNeedsNoThreshold) {
  auto t = make_constant_velocity_tracker<3>();
  EXPECT_DOUBLE_EQ(t.max_cost(), chi_square_quantile(3, 0.999));
  auto g = make_ground_plane_tracker();
  EXPECT_DOUBLE_EQ(g.max_cost(), chi_square_quantile(2, 0.999));
}

// ConstantVelocityTrackerParams::add_log_det: a track confirmed on a steady walk (tight
// prediction) and a tentative track born one frame ago beside it (velocity unknown: a wide
// prediction). The next detection is 0.14 m off the steady track's prediction and 0.25 m off the
// tentative track. By yᵀS⁻¹y alone the tentative track is the cheaper pair and takes it; priced
// by the negative log-likelihood (+ ln det S) the steady track, which explains it far better,
// keeps it.
TEST(TrackerMaxCost, LogDetCostKeepsDetectionsWithTheWellPredictedTrack) {
  const auto run = [](bool log_det) {
    ConstantVelocityTrackerParams p;
    p.add_log_det = log_det;
    p.max_distance = 2.0;
    ConstantVelocityTracker<2> tracker = make_constant_velocity_tracker<2>(p);
    for (int k = 0; k < 10; ++k) {
      std::vector<Detection2> dets{det(0.1 * k, 0.0)};
      if (k == 9) dets.push_back(det(1.25, 0.3));  // the tentative track's first hit
      (void)tracker.step(dets, Timestamp::from_seconds(0.1 * k));
    }
    EXPECT_EQ(tracker.num_live_tracks(), 2u);
    EXPECT_DOUBLE_EQ(tracker.max_cost(), chi_square_quantile(2, p.gate_probability));  // unchanged
    (void)tracker.step(std::vector<Detection2>{det(1.1, 0.1)}, Timestamp::from_seconds(1.0));
    TrackId taker = kNoTrack;
    for (const auto& t : tracker.tracks()) {
      if (t.detection_index == 0) taker = t.id;
    }
    return taker;
  };
  EXPECT_EQ(run(false), 1);  // the tentative track (ids in birth order)
  EXPECT_EQ(run(true), 0);   // the steady one
}

}  // namespace
}  // namespace moth
