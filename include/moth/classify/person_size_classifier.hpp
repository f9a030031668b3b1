#pragma once
/// \file
/// `PersonSizeClassifier`: a `PointClusterClassifier` that calls a cluster a person when its
/// shape fits a standing or walking person: the HMD study's person box (Bösing, Puljiz & Hein,
/// "MOTH: Moving Object Tracking via Head-Mounted Displays", VAM-HRI 2023, section 6:
/// 0.2 ≤ w, d ≤ 1 m, 0.2 ≤ h ≤ 2 m, after Yan, Duckett & Bellotto, Autonomous Robots 2020), with
/// three additions:
/// - the horizontal extents are measured along the cluster's own principal axes (2D PCA of the
///   footprint), not along x and y: an axis-aligned box of a person walking diagonally, arms
///   swinging, is up to √2 wider than the person, and a 1 m long bench seen at 45° passes as
///   0.7 × 0.7 m;
/// - the top of the cluster must be at head height above the ground under it
///   (`min_top`..`max_top`, default 0.9–2.3 m): a LiDAR sees the head even when a car hides the
///   legs, and a 0.5 m box lying on the floor (a bin, a chair seat) is no person;
/// - the cluster must be at least as tall as its footprint is long (`min_height_to_length`,
///   1.0): a person's body is 1.5–1.9 m tall and 0.3–0.7 m across (arms swinging); a car bonnet
///   or a bush shaped like a slab is not.
/// The default model until the SVM of Yan et al. (`moth/svm/`) replaces it: it has no learned
/// part, so its `probability` is a fixed, stated confidence, not a calibrated one.
///
/// Frames and units: a z-up frame (the observation's), metres.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "moth/classify/point_cluster_classifier.hpp"
#include "moth/core/error.hpp"
#include "moth/core/types.hpp"

namespace moth {

/// Parameters of `PersonSizeClassifier`, m unless stated; the box is the study's.
struct PersonSizeParams {
  float min_length = 0.2f, max_length = 1.0f;  ///< Larger horizontal extent (study: w, d).
  float min_width = 0.2f, max_width = 1.0f;    ///< Smaller horizontal extent (study: w, d).
  float min_height = 0.2f, max_height = 2.0f;  ///< Vertical extent (study: h).
  /// Height of the cluster's top above `PointClusterObservation::ground_z`. 0.9 m: the head of
  /// a sitting adult or a standing six-year-old (anthropometric tables: ≈ 1.15 m stature);
  /// 2.3 m: a tall adult (2.0 m) with an arm raised is beyond it, its head is not. Set `min_top`
  /// to 0 for a sensor that sees people only from the chest down (a head-mounted one).
  float min_top = 0.9f, max_top = 2.3f;
  /// Smallest height / length ratio, ≥ 0 (see the file comment). 0 disables.
  float min_height_to_length = 1.0f;
  /// The confidence reported with a person, in (0, 1]. 0.6: a shape rule alone is a weak cue
  /// (Yan et al. report many false positives for the size filter before the SVM).
  float person_probability = 0.6f;

  /// Throws `InvalidArgument` unless 0 ≤ min ≤ max (finite) for each pair, the ratio ≥ 0 and
  /// the probability in (0, 1].
  void validate() const {
    constexpr float kBig = 1e6f;
    require_in_range("PersonSizeParams.min_length", min_length, 0.0f, kBig);
    require_in_range("PersonSizeParams.max_length", max_length, min_length, kBig);
    require_in_range("PersonSizeParams.min_width", min_width, 0.0f, kBig);
    require_in_range("PersonSizeParams.max_width", max_width, min_width, kBig);
    require_in_range("PersonSizeParams.min_height", min_height, 0.0f, kBig);
    require_in_range("PersonSizeParams.max_height", max_height, min_height, kBig);
    require_in_range("PersonSizeParams.min_top", min_top, -kBig, kBig);
    require_in_range("PersonSizeParams.max_top", max_top, min_top, kBig);
    require_in_range("PersonSizeParams.min_height_to_length", min_height_to_length, 0.0f, kBig);
    require_in_range("PersonSizeParams.person_probability", person_probability, 1e-6f, 1.0f);
  }
};

/// The shape of one cluster as `PersonSizeClassifier` measures it, m.
struct ClusterShape {
  float length = 0.0f;  ///< Extent along the footprint's major principal axis.
  float width = 0.0f;   ///< Extent along the minor axis.
  float height = 0.0f;  ///< max z − min z.
  float top = 0.0f;     ///< max z − ground z.
};

/// The person-shape rule (a `PointClusterClassifier`; see the file comment). A cluster with no
/// finite point, or one that fails any bound, is `kUnknownClass` with probability
/// 1 − `person_probability`; a person gets `person_probability`.
class PersonSizeClassifier {
 public:
  PersonSizeClassifier() = default;
  /// Validates `params` (throws `InvalidArgument`).
  explicit PersonSizeClassifier(const PersonSizeParams& params) : params_(params) {
    params_.validate();
  }
  [[nodiscard]] const PersonSizeParams& params() const noexcept { return params_; }

  /// Measures `o.points` into `shape` (non-finite points ignored); false, `shape` untouched,
  /// when none is finite.
  [[nodiscard]] static bool measure(const PointClusterObservation& o, ClusterShape& shape) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
    std::size_t n = 0;
    for (const Eigen::Vector3f& p : o.points) {
      if (!p.allFinite()) continue;
      mean += p.head<2>().cast<double>();
      zmin = std::min(zmin, static_cast<double>(p.z()));
      zmax = std::max(zmax, static_cast<double>(p.z()));
      ++n;
    }
    if (n == 0) return false;
    mean /= static_cast<double>(n);
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const Eigen::Vector3f& p : o.points) {
      if (!p.allFinite()) continue;
      const Eigen::Vector2d d = p.head<2>().cast<double>() - mean;
      cov += d * d.transpose();
    }
    // Principal axes of the footprint; for fewer than two distinct points any axes do. The
    // closed-form 2x2 solver: the iterative one costs seconds of compile time per translation
    // unit and nothing in accuracy here.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
    es.computeDirect(cov);
    const Eigen::Vector2d major = es.eigenvectors().col(1), minor = es.eigenvectors().col(0);
    double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = -lo1;
    for (const Eigen::Vector3f& p : o.points) {
      if (!p.allFinite()) continue;
      const Eigen::Vector2d d = p.head<2>().cast<double>() - mean;
      lo1 = std::min(lo1, d.dot(major)), hi1 = std::max(hi1, d.dot(major));
      lo2 = std::min(lo2, d.dot(minor)), hi2 = std::max(hi2, d.dot(minor));
    }
    const auto a = static_cast<float>(hi1 - lo1), b = static_cast<float>(hi2 - lo2);
    shape.length = std::max(a, b);
    shape.width = std::min(a, b);
    shape.height = static_cast<float>(zmax - zmin);
    shape.top = static_cast<float>(zmax) - o.ground_z;
    return true;
  }

  /// True when `s` passes every bound.
  [[nodiscard]] bool fits(const ClusterShape& s) const {
    const PersonSizeParams& p = params_;
    return s.length >= p.min_length && s.length <= p.max_length && s.width >= p.min_width &&
           s.width <= p.max_width && s.height >= p.min_height && s.height <= p.max_height &&
           s.top >= p.min_top && s.top <= p.max_top &&
           s.height >= p.min_height_to_length * s.length;
  }

  [[nodiscard]] ClassScore classify(const PointClusterObservation& o) const {
    ClusterShape s;
    if (measure(o, s) && fits(s)) return {classes::kPerson, params_.person_probability};
    return {kUnknownClass, 1.0f - params_.person_probability};
  }

 private:
  PersonSizeParams params_{};
};

static_assert(PointClusterClassifier<PersonSizeClassifier>);

}  // namespace moth
