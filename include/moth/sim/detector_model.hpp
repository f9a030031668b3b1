#pragma once
/// \file
/// A simulated object detector: turns a frame's ground truth and each actor's visibility from a
/// sensor into `Detection3`s with realistic faults — position noise growing with range, box-size
/// noise, misses (more likely for partly hidden actors), label confusion, and false positives
/// scattered over a region (clutter) — so that trackers can be exercised and scored against
/// ground truth without a perception front end. Deterministic for a given `Rng` state.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "moth/core/detection.hpp"
#include "moth/core/error.hpp"
#include "moth/geometry/box3.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sim/ground_truth.hpp"
#include "moth/sim/random.hpp"

namespace moth::sim {

/// Fault model of `SimulatedDetector`.
struct DetectorModelParams {
  double sigma_position = 0.04;      ///< Position noise at 0 m, m (per axis), >= 0.
  double sigma_per_metre = 0.01;     ///< Additional noise per metre of range, m/m, >= 0.
  double sigma_size = 0.05;          ///< Box size noise (relative, per axis), >= 0.
  double miss_probability = 0.08;    ///< Miss rate of a fully visible actor, in [0, 1].
  double min_visible_fraction = 0.1; ///< Actors less visible than this are never detected.
  double label_confusion = 0.03;     ///< Probability of a wrong label, in [0, 1].
  double false_positives_per_frame = 0.3;  ///< Poisson rate of clutter detections, >= 0.
  double max_range = 8.0;            ///< Actors farther than this are not detected, m, > 0.
  /// Clutter is drawn uniformly in this box (world frame); its label uniformly among `labels`.
  Box3 clutter_region{Eigen::Vector3d(5, 4, 0.9), Eigen::Vector3d(10, 8, 1.8), 0.0};
  std::vector<ClassId> labels{classes::kPerson, classes::kRobotArm, classes::kSmallObject};

  void validate() const {
    require_in_range("DetectorModelParams.sigma_position", sigma_position, 0.0, 10.0);
    require_in_range("DetectorModelParams.sigma_per_metre", sigma_per_metre, 0.0, 1.0);
    require_in_range("DetectorModelParams.sigma_size", sigma_size, 0.0, 1.0);
    require_in_range("DetectorModelParams.miss_probability", miss_probability, 0.0, 1.0);
    require_in_range("DetectorModelParams.min_visible_fraction", min_visible_fraction, 0.0, 1.0);
    require_in_range("DetectorModelParams.label_confusion", label_confusion, 0.0, 1.0);
    require_in_range("DetectorModelParams.false_positives_per_frame", false_positives_per_frame, 0.0, 100.0);
    require_positive("DetectorModelParams.max_range", max_range);
    if (labels.empty()) raise_invalid("DetectorModelParams.labels must not be empty");
    if (!clutter_region.all_finite()) raise_invalid("DetectorModelParams.clutter_region is not finite");
  }
};

/// One detection with its provenance, for scoring the detector itself.
struct SimulatedDetection {
  Detection3 detection;
  ActorId actor = 0;  ///< The actor it came from, or 0 for clutter.
};

/// The simulated detector (see the file comment).
class SimulatedDetector {
 public:
  SimulatedDetector() : SimulatedDetector(DetectorModelParams{}) {}
  explicit SimulatedDetector(DetectorModelParams params) : p_(std::move(params)) { p_.validate(); }

  [[nodiscard]] const DetectorModelParams& params() const noexcept { return p_; }

  /// Detections of one frame at `t`: `truth[i]` is seen with visible fraction `visible[i]`
  /// from a sensor at `T_world_sensor`. Throws `InvalidArgument` when the sizes differ or the
  /// pose is not rigid.
  [[nodiscard]] std::vector<SimulatedDetection> detect(const std::vector<ActorTruth>& truth,
                                                       const std::vector<double>& visible,
                                                       const Rigid3d& T_world_sensor, Timestamp t,
                                                       Rng& rng) const {
    if (truth.size() != visible.size()) {
      raise_invalid("SimulatedDetector::detect: ", truth.size(), " truths but ", visible.size(),
                    " visibilities");
    }
    require_valid_rigid("SimulatedDetector::detect: T_world_sensor", T_world_sensor);
    std::vector<SimulatedDetection> out;
    const Eigen::Vector3d origin = T_world_sensor.translation();
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const ActorTruth& g = truth[i];
      const double range = (g.centre - origin).norm();
      if (visible[i] < p_.min_visible_fraction || range > p_.max_range) continue;
      // Partly hidden actors are missed more often: the miss rate rises to 1 at the visibility
      // floor.
      const double span = std::max(1e-9, 1.0 - p_.min_visible_fraction);
      const double seen = std::clamp((visible[i] - p_.min_visible_fraction) / span, 0.0, 1.0);
      const double p_miss = 1.0 - (1.0 - p_.miss_probability) * std::sqrt(seen);
      if (rng.bernoulli(p_miss)) continue;
      const double sigma = p_.sigma_position + p_.sigma_per_metre * range;
      Detection3 d;
      d.position = g.centre + Eigen::Vector3d(rng.normal(0.0, sigma), rng.normal(0.0, sigma),
                                              rng.normal(0.0, 0.5 * sigma));
      d.covariance = Eigen::Vector3d(sigma * sigma, sigma * sigma, 0.25 * sigma * sigma).asDiagonal();
      Box3 b = g.box;
      b.centre = d.position;
      for (int k = 0; k < 3; ++k) b.size(k) = std::max(0.05, b.size(k) * (1.0 + rng.normal(0.0, p_.sigma_size)));
      d.box = b;
      d.label = g.class_id;
      if (rng.bernoulli(p_.label_confusion)) d.label = random_label(rng);
      d.score = std::clamp(0.5 + 0.5 * seen + rng.normal(0.0, 0.05), 0.0, 1.0);
      d.stamp = t;
      out.push_back({d, g.id});
    }
    // Clutter: Poisson count by inversion (deterministic given the generator).
    const double limit = std::exp(-p_.false_positives_per_frame);
    double prod = rng.uniform();
    while (prod > limit) {
      Detection3 d;
      const Eigen::Vector3d u(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
      d.position = p_.clutter_region.centre + u.cwiseProduct(p_.clutter_region.size);
      const double range = (d.position - origin).norm();
      const double sigma = p_.sigma_position + p_.sigma_per_metre * range;
      d.covariance = Eigen::Vector3d(sigma * sigma, sigma * sigma, 0.25 * sigma * sigma).asDiagonal();
      d.box = Box3{d.position, Eigen::Vector3d(rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8), rng.uniform(0.3, 1.8)),
                   rng.uniform(-3.14159, 3.14159)};
      d.label = random_label(rng);
      d.score = std::clamp(rng.uniform(0.2, 0.7), 0.0, 1.0);
      d.stamp = t;
      out.push_back({d, 0});
      prod *= rng.uniform();
    }
    return out;
  }

 private:
  ClassId random_label(Rng& rng) const {
    const auto k = static_cast<std::size_t>(rng.uniform(0.0, static_cast<double>(p_.labels.size())));
    return p_.labels[std::min(k, p_.labels.size() - 1)];
  }

  DetectorModelParams p_;
};

}  // namespace moth::sim
