// A measurer that turns detections into measurements but cannot give a track's box, given to a
// Tracker: the error names the Measurer concept, for this type, and the member it lacks.
// Compiled with -DMOTH_GOOD_TWIN the type has box() and the same file compiles.
// expect: satisfaction of [^ ]*Measurer<Ms, F, Det>[^ ]* \[with Ms = BadMeasurer.*required expression [^ ]*m\.box\(f, t\)[^ ]* is invalid
#include <moth/associate/distance_cost.hpp>
#include <moth/associate/hungarian.hpp>
#include <moth/filter/constant_velocity.hpp>
#include <moth/filter/kalman_filter.hpp>
#include <moth/track/lifecycle.hpp>
#include <moth/track/measurer.hpp>
#include <moth/track/tracker.hpp>

#include <optional>
#include <utility>
#include <vector>

struct BadMeasurer {
  // The detection's position, as PositionMeasurer measures it.
  template <class F, class Det>
  std::pair<typename F::Measurement, typename F::MeasurementCovariance> measure(const Det& d) const {
    return moth::PositionMeasurer{}.measure<F>(d);
  }
#ifdef MOTH_GOOD_TWIN
  template <class F, int N>
  std::optional<moth::Box3> box(const F&, const moth::Track<N>&) const { return std::nullopt; }
#endif
};

int main() {
  using Filter = moth::KalmanFilter<moth::ConstantVelocity<2>>;
  moth::Tracker<Filter, moth::EuclideanCost, moth::HungarianAssociator, moth::HitWindowLifecycle, BadMeasurer>
      tracker(moth::ConstantVelocity<2>{}, moth::EuclideanCost{});
  const std::vector<moth::Detection2> detections(1);
  (void)tracker.step(detections, moth::Timestamp{});
}
