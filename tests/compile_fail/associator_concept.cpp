// An association policy whose member is not called assign() given to a Tracker: the error names
// the Associator concept, for this type, and the expression it lacks. Compiled with
// -DMOTH_GOOD_TWIN the type has assign() and the same file compiles (the good-twin test), so
// nothing else in the file is wrong.
// expect: satisfaction of [^ ]*Associator<A>[^ ]* \[with A = BadAssociator\].*required expression [^ ]*a\.assign\(cost, threshold\)[^ ]* is invalid
#include <moth/associate/distance_cost.hpp>
#include <moth/associate/hungarian.hpp>
#include <moth/filter/constant_velocity.hpp>
#include <moth/filter/kalman_filter.hpp>
#include <moth/track/tracker.hpp>

#include <vector>

struct BadAssociator {
  // Pairs by the Hungarian method, but under another name than the concept's.
  moth::Association solve(const Eigen::MatrixXd& cost, double threshold) {
    return moth::HungarianAssociator{}.assign(cost, threshold);
  }
#ifdef MOTH_GOOD_TWIN
  moth::Association assign(const Eigen::MatrixXd& cost, double threshold) { return solve(cost, threshold); }
#endif
};

int main() {
  using Filter = moth::KalmanFilter<moth::ConstantVelocity<2>>;
  moth::Tracker<Filter, moth::EuclideanCost, BadAssociator> tracker(moth::ConstantVelocity<2>{},
                                                                    moth::EuclideanCost{});
  const std::vector<moth::Detection2> detections(1);
  (void)tracker.step(detections, moth::Timestamp{});
}
