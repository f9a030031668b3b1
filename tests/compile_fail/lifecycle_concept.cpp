// A lifecycle policy that decides the status but not which tracks are reported, given to a
// Tracker: the error names the Lifecycle concept, for this type, and the member it lacks.
// Compiled with -DMOTH_GOOD_TWIN the type has reports() and the same file compiles.
// expect: satisfaction of [^ ]*Lifecycle<L>[^ ]* \[with L = BadLifecycle\].*required expression [^ ]*l\.reports\(h\.status, h\)[^ ]* is invalid
#include <moth/associate/distance_cost.hpp>
#include <moth/associate/hungarian.hpp>
#include <moth/filter/constant_velocity.hpp>
#include <moth/filter/kalman_filter.hpp>
#include <moth/track/tracker.hpp>

#include <vector>

struct BadLifecycle {
  // Confirmed on the first hit, deleted on the first miss.
  moth::TrackStatus next(const moth::TrackHistory& h) const {
    return h.misses == 0 ? moth::TrackStatus::kConfirmed : moth::TrackStatus::kDeleted;
  }
#ifdef MOTH_GOOD_TWIN
  bool reports(moth::TrackStatus status, const moth::TrackHistory&) const {
    return status == moth::TrackStatus::kConfirmed;
  }
#endif
};

int main() {
  using Filter = moth::KalmanFilter<moth::ConstantVelocity<2>>;
  moth::Tracker<Filter, moth::EuclideanCost, moth::HungarianAssociator, BadLifecycle> tracker(
      moth::ConstantVelocity<2>{}, moth::EuclideanCost{});
  const std::vector<moth::Detection2> detections(1);
  (void)tracker.step(detections, moth::Timestamp{});
}
