#pragma once
/// \file
/// `KalmanFilter<Model>`: the linear Kalman filter over any `LinearMotionModel` (constant
/// velocity, constant acceleration, AB3DMOT's box model, or a user's), with variable time steps,
/// the Joseph-form covariance update and χ² gating helpers. Models `moth::Filter`.
///
/// Prediction (UAV study eq. (7)): `x ← F(dt) x`, `P ← F P Fᵀ + Q(dt)`.
/// Update (eq. (8), with the covariance in Joseph form, Bucy & Joseph 1968, which keeps P
/// symmetric positive semi-definite for any gain):
/// `y = z ⊖ H x`, `S = H P Hᵀ + R`, `K = P Hᵀ S⁻¹`, `x ← x + K y`,
/// `P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ`, then symmetrised.

#include <Eigen/Core>
#include <optional>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/filter/impl/filter_checks.hpp"
#include "moth/filter/linear_motion_model.hpp"
#include "moth/filter/model_hooks.hpp"

namespace moth {

/// Linear Kalman filter over the linear motion model `ModelT` (see the file comment).
/// Invariants: the covariance is exactly symmetric; state and covariance are finite; the state
/// is normalised by the model's `normalize_state` hook.
template <LinearMotionModel ModelT>
class KalmanFilter {
 public:
  using Model = ModelT;
  static constexpr int kStateDim = Model::kStateDim;
  static constexpr int kMeasurementDim = Model::kMeasurementDim;
  static constexpr int kPositionDim = Model::kPositionDim;
  using State = StateOf<Model>;
  using Covariance = CovarianceOf<Model>;
  using Measurement = MeasurementOf<Model>;
  using MeasurementCovariance = MeasurementCovarianceOf<Model>;
  using Position = PositionOf<Model>;
  using Observation = ObservationOf<Model>;

  /// Initialises from a first measurement `z0` with covariance `R0` taken at `t0`, through the
  /// model's `initial_state` / `initial_covariance`. Throws `InvalidArgument` when `z0` or `R0`
  /// is non-finite or `R0` asymmetric, or when the initial covariance is not positive definite.
  KalmanFilter(const Model& model, const Measurement& z0, const MeasurementCovariance& R0,
               Timestamp t0)
      : model_(model), stamp_(t0) {
    detail::require_all_finite("KalmanFilter: initial measurement z0", z0);
    detail::require_all_finite("KalmanFilter: initial measurement covariance R0", R0);
    detail::require_symmetric("KalmanFilter: initial measurement covariance R0", R0);
    init(model_.initial_state(z0), model_.initial_covariance(R0));
  }

  /// A filter with an explicit prior `N(x0, P0)` at `t0`. Throws `InvalidArgument` when `x0` or
  /// `P0` is non-finite, `P0` asymmetric or not positive definite.
  [[nodiscard]] static KalmanFilter from_state(const Model& model, const State& x0,
                                               const Covariance& P0, Timestamp t0) {
    return KalmanFilter(FromState{}, model, x0, P0, t0);
  }

  /// Moves the estimate to time `t`. `t == stamp()` changes nothing; `t < stamp()` throws
  /// `InvalidArgument`. Returns `kNotFinite` (filter unchanged) if the result would not be finite.
  Status predict(Timestamp t) {
    detail::require_not_earlier("KalmanFilter::predict", t, stamp_);
    if (t == stamp_) return Status::kOk;
    const double dt = (t - stamp_).seconds();
    const Covariance F = model_.transition(dt);
    State x = detail::mul(F, x_);
    Covariance P = detail::congruence(F, P_) + model_.process_noise(dt);
    detail::symmetrize(P);
    detail::hook_normalize_state(model_, x);
    if (!x.allFinite() || !P.allFinite()) return Status::kNotFinite;
    x_ = x;
    P_ = P;
    stamp_ = t;
    return Status::kOk;
  }

  /// The filter predicted to `t` (this one unchanged), or `std::nullopt` if prediction failed
  /// numerically. Throws like `predict` for `t < stamp()`.
  [[nodiscard]] std::optional<KalmanFilter> predicted(Timestamp t) const {
    KalmanFilter copy(*this);
    if (copy.predict(t) != Status::kOk) return std::nullopt;
    return copy;
  }

  /// Fuses measurement `z` with covariance `R`, taken at `stamp()`. Throws `InvalidArgument`
  /// for non-finite `z`/`R` or asymmetric `R`. Returns `kNotPositiveDefinite` when
  /// `S = H P Hᵀ + R` is not positive definite and `kNotFinite` when the result would not be
  /// finite; in both cases the filter is unchanged.
  Status update(const Measurement& z, const MeasurementCovariance& R) {
    detail::require_all_finite("KalmanFilter::update: measurement z", z);
    detail::require_all_finite("KalmanFilter::update: measurement covariance R", R);
    detail::require_symmetric("KalmanFilter::update: measurement covariance R", R);
    const Observation H = model_.observation();
    const Measurement y = innovation(z);
    const MeasurementCovariance S = innovation_covariance(R);
    const detail::SmallCholesky<kMeasurementDim> chol(S);
    if (!chol.ok()) return Status::kNotPositiveDefinite;
    // K = P Hᵀ S⁻¹, computed as (S⁻¹ H P)ᵀ since S and P are symmetric.
    const Eigen::Matrix<double, kMeasurementDim, kStateDim> HP = detail::mul(H, P_);
    const Eigen::Matrix<double, kStateDim, kMeasurementDim> K = chol.solve(HP).transpose();
    State x = x_ + detail::mul(K, y);
    const Covariance I_KH = Covariance::Identity() - detail::mul(K, H);
    Covariance P = detail::congruence(I_KH, P_) + detail::congruence(K, R);
    detail::symmetrize(P);
    detail::hook_normalize_state(model_, x);
    if (!x.allFinite() || !P.allFinite()) return Status::kNotFinite;
    x_ = x;
    P_ = P;
    last_innovation_ = y;
    return Status::kOk;
  }

  /// The motion model.
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  /// State estimate (layout defined by the model).
  [[nodiscard]] const State& state() const noexcept { return x_; }
  /// State covariance (exactly symmetric, positive definite).
  [[nodiscard]] const Covariance& covariance() const noexcept { return P_; }
  /// Position: the first `kPositionDim` state entries, metres.
  [[nodiscard]] Position position() const { return x_.template head<kPositionDim>(); }
  /// Velocity in the position frame, m/s.
  [[nodiscard]] Position velocity() const { return model_.velocity(x_); }
  /// Time the estimate refers to.
  [[nodiscard]] Timestamp stamp() const noexcept { return stamp_; }
  /// The noise-free measurement of the current estimate, `H x`.
  [[nodiscard]] Measurement predicted_measurement() const { return detail::mul(model_.observation(), x_); }
  /// Innovation `y` of the last successful update (zero before the first one).
  [[nodiscard]] const Measurement& last_innovation() const noexcept { return last_innovation_; }

  /// Innovation `z ⊖ H x` of a candidate measurement (after the model's measurement
  /// correction, e.g. a box's yaw flipped by pi, and with angle residuals wrapped).
  [[nodiscard]] Measurement innovation(const Measurement& z) const {
    const Measurement zc = detail::hook_correct_measurement(model_, z, x_);
    return detail::hook_measurement_residual(model_, zc, predicted_measurement());
  }
  /// Innovation covariance `H P Hᵀ + R` (symmetrised).
  [[nodiscard]] MeasurementCovariance innovation_covariance(const MeasurementCovariance& R) const {
    const Observation H = model_.observation();
    MeasurementCovariance S = detail::congruence(H, P_) + R;
    detail::symmetrize(S);
    return S;
  }
  /// Squared Mahalanobis distance `yᵀ S⁻¹ y` of a candidate measurement (compare with a χ²
  /// quantile with `kMeasurementDim` degrees of freedom); `nullopt` when S is not PD.
  [[nodiscard]] std::optional<double> mahalanobis_squared(const Measurement& z,
                                                          const MeasurementCovariance& R) const {
    const detail::SmallCholesky<kMeasurementDim> chol(innovation_covariance(R));
    if (!chol.ok()) return std::nullopt;
    return detail::mahalanobis_from_cholesky(chol, innovation(z));
  }
  /// Log-density of a candidate measurement under `N(H x, S)` (natural log); `nullopt` when S is
  /// not PD.
  [[nodiscard]] std::optional<double> log_likelihood(const Measurement& z,
                                                     const MeasurementCovariance& R) const {
    const detail::SmallCholesky<kMeasurementDim> chol(innovation_covariance(R));
    if (!chol.ok()) return std::nullopt;
    return detail::log_likelihood_from_cholesky(chol, innovation(z));
  }

 private:
  /// Tag selecting the explicit-prior constructor (a measurement may have the state's size).
  struct FromState {};

  KalmanFilter(FromState /*tag*/, const Model& model, const State& x0, const Covariance& P0, Timestamp t0)
      : model_(model), stamp_(t0) {
    detail::require_all_finite("KalmanFilter: initial state x0", x0);
    detail::require_all_finite("KalmanFilter: initial covariance P0", P0);
    detail::require_symmetric("KalmanFilter: initial covariance P0", P0);
    init(x0, P0);
  }

  void init(const State& x0, const Covariance& P0) {
    x_ = x0;
    P_ = P0;
    detail::symmetrize(P_);
    detail::hook_normalize_state(model_, x_);
    if (!x_.allFinite() || !P_.allFinite()) {
      raise_invalid("KalmanFilter: the model's initial state or covariance is not finite");
    }
    if (!detail::SmallCholesky<kStateDim>(P_).ok()) {
      raise_invalid("KalmanFilter: initial covariance must be positive definite (check R0 and "
                    "the model's initial variances)");
    }
  }

  Model model_;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
  Measurement last_innovation_ = Measurement::Zero();
  Timestamp stamp_{};
};

}  // namespace moth
