#pragma once
/// \file
/// Distance costs: Euclidean distance between the predicted position and the detection, and the
/// squared Mahalanobis distance of the detection under the predicted measurement distribution
/// with a χ² gate.

#include <Eigen/Core>
#include <Eigen/LU>  // determinant() (add_log_det)
#include <algorithm>
#include <array>
#include <type_traits>
#include <cmath>
#include <limits>
#include <optional>

#include "moth/associate/chi_square.hpp"
#include "moth/core/error.hpp"

namespace moth {

/// Euclidean distance (metres) between the track's predicted position and the detection's
/// position, over the first `min(track position dim, detection dim)` axes (so a 2D ground-plane
/// track compares x, y of a 3D detection). Gated out beyond `max_distance`.
class EuclideanCost {
 public:
  struct Params {
    double max_distance = std::numeric_limits<double>::infinity();  ///< metres, > 0
    void validate() const {
      if (!(max_distance > 0.0)) raise_invalid("EuclideanCost: max_distance = ", max_distance, " must be > 0");
    }
  };
  EuclideanCost() = default;
  explicit EuclideanCost(const Params& p) : params_(p) { params_.validate(); }
  explicit EuclideanCost(double max_distance) : EuclideanCost(Params{max_distance}) {}

  /// The largest cost a pair can have, `max_distance` (the tracker's default threshold).
  [[nodiscard]] double max_cost(int /*measurement_dim*/) const noexcept {
    return params_.max_distance;
  }

  template <class View, class Det>
  [[nodiscard]] std::optional<double> operator()(const View& v, const Det& d) const {
    const auto p = v.filter().position();
    constexpr int kDim = std::min<int>(decltype(p)::RowsAtCompileTime, Det::kDim);
    const double dist = (p.template head<kDim>() - d.position.template head<kDim>()).norm();
    if (!(dist <= params_.max_distance)) return std::nullopt;
    return dist;
  }

 private:
  Params params_{};
};

/// Squared Mahalanobis distance `yᵀ S⁻¹ y` of the detection's measurement (innovation `y`,
/// innovation covariance `S = H P Hᵀ + R`), gated by the χ² quantile of probability
/// `gate_probability` with the measurement's degrees of freedom. With `add_log_det`, the cost is
/// `yᵀ S⁻¹ y + ln det S`, the negative log-likelihood up to a constant, which does not favour
/// tracks with inflated covariance.
class MahalanobisCost {
 public:
  struct Params {
    double gate_probability = 0.99;  ///< in (0, 1)
    bool add_log_det = false;
    void validate() const {
      if (!(gate_probability > 0.0 && gate_probability < 1.0)) {
        raise_invalid("MahalanobisCost: gate_probability = ", gate_probability, " must be in (0, 1)");
      }
    }
  };
  /// Measurements of up to this many dimensions are supported.
  static constexpr int kMaxDof = 12;

  MahalanobisCost() : MahalanobisCost(Params{}) {}
  explicit MahalanobisCost(const Params& p) : params_(p) {
    params_.validate();
    for (int k = 1; k <= kMaxDof; ++k) gates_[k - 1] = chi_square_quantile(k, params_.gate_probability);
  }

  /// The gate (χ² quantile) for a measurement of `dof` dimensions.
  [[nodiscard]] double gate(int dof) const { return gates_.at(static_cast<std::size_t>(dof - 1)); }
  /// The largest cost a pair can have: the gate for `measurement_dim` (without `add_log_det`;
  /// with it the cost has no fixed bound, and the gate is still the natural threshold).
  [[nodiscard]] double max_cost(int measurement_dim) const { return gate(measurement_dim); }

  template <class View, class Det>
  [[nodiscard]] std::optional<double> operator()(const View& v, const Det& d) const {
    const auto& filter = v.filter();
    using F = std::remove_cvref_t<decltype(filter)>;
    static_assert(F::kMeasurementDim <= kMaxDof, "MahalanobisCost: measurement dimension above kMaxDof");
    const auto [z, R] = v.measure(d);
    const std::optional<double> m2 = filter.mahalanobis_squared(z, R);
    if (!m2 || !(*m2 <= gates_[F::kMeasurementDim - 1])) return std::nullopt;
    if (!params_.add_log_det) return *m2;
    const auto S = filter.innovation_covariance(R);
    return *m2 + std::log(S.determinant());
  }

 private:
  Params params_;
  std::array<double, kMaxDof> gates_{};
};

}  // namespace moth
