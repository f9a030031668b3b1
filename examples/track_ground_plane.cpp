// Composing a tracker from policies: ground-plane people tracking as in the HMD study.
//
//   KalmanFilter<ConstantVelocity<2>>   x, y, vx, vy with white-noise acceleration
//   SumCost<Mahalanobis, Euclidean>     chi-square gate on the innovation, plus a 0.8 m gate
//   GnnAssociator                       global nearest neighbour: most pairs, then least cost
//   HitWindowLifecycle                  tentative -> confirmed after 3 hits in 5 frames,
//                                       deleted after 15 missed frames
//
// Two people cross; one detection in ten is missed. The program prints the confirmed tracks.
#include <cmath>
#include <cstdio>
#include <moth/associate.hpp>
#include <moth/filter.hpp>
#include <moth/track.hpp>
#include <vector>

int main() {
  using Filter = moth::KalmanFilter<moth::ConstantVelocity<2>>;
  using Cost = moth::SumCost<moth::MahalanobisCost, moth::EuclideanCost>;
  using Tracker = moth::Tracker<Filter, Cost, moth::GnnAssociator>;

  moth::ConstantVelocity<2>::Params motion;
  motion.acceleration_psd.setConstant(1.0);  // m^2/s^3
  moth::TrackerParams params;
  const Cost cost({1.0, 0.0}, moth::MahalanobisCost({.gate_probability = 0.999, .add_log_det = false}), moth::EuclideanCost(0.8));
  Tracker tracker(moth::ConstantVelocity<2>(motion), cost, params, moth::GnnAssociator{},
                  moth::HitWindowLifecycle({.confirm_hits = 3,
                                            .confirm_window = 5,
                                            .max_misses = 15,
                                            .max_tentative_misses = 1,
                                            .report_coasting = false}));

  for (int frame = 0; frame < 50; ++frame) {
    const double t = frame * 0.2;  // 5 Hz
    std::vector<moth::Detection2> detections;
    for (int person = 0; person < 2; ++person) {
      if ((frame + 3 * person) % 10 == 0) continue;  // a missed detection
      moth::Detection2 d;
      const double y = person == 0 ? 1.0 + 0.1 * t : 3.0 - 0.1 * t;
      d.position = Eigen::Vector2d(0.5 + (person == 0 ? 0.8 : 0.7) * t, y + 0.02 * std::sin(7.0 * t));
      d.covariance = Eigen::Matrix2d::Identity() * 0.05 * 0.05;  // m^2
      d.label = moth::classes::kPerson;
      detections.push_back(d);
    }
    const auto& tracks = tracker.step(detections, moth::Timestamp::from_seconds(t));
    if (frame % 10 != 9) continue;
    std::printf("t = %4.1f s:", t);
    for (const auto& trk : tracks) {
      std::printf("  track %lld at (%.2f, %.2f) m moving (%.2f, %.2f) m/s", static_cast<long long>(trk.id),
                  trk.state(0), trk.state(1), trk.state(2), trk.state(3));
    }
    std::printf("\n");
  }
  return 0;
}
