#pragma once
/// \file
/// `UnscentedKalmanFilter<Model>`: the unscented Kalman filter over any `MotionModel` (Julier &
/// Uhlmann 1997; scaled unscented transform of Wan & van der Merwe, "The Unscented Kalman Filter
/// for Nonlinear Estimation", 2000), with additive process and measurement noise, variable time
/// steps and angle-aware means through the model's hooks. Models `moth::Filter`. The HMD study
/// tracks cluster centroids with a UKF (constant velocity in 2D): `UnscentedKalmanFilter<
/// ConstantVelocity<2>>`, or `UnscentedKalmanFilter<CoordinatedTurn>` for turning targets.
///
/// Scaled unscented transform with `n = kStateDim`, `λ = α²(n + κ) − n`, `c = n + λ`:
/// sigma points `χ₀ = x`, `χ±i = x ± √c Lᵢ` (`L` the Cholesky factor of `P`), weights
/// `Wm₀ = λ/c`, `Wc₀ = λ/c + 1 − α² + β`, `Wmᵢ = Wcᵢ = 1/(2c)`. Means are taken relative to the
/// first sigma point through the model's residual hooks, so wrapped angles average correctly.
///
/// Update: `S = Pzz + R`, `K = Pxz S⁻¹`, `x ← x ⊕ K y`, `P ← P − K S Kᵀ`, symmetrised. (The
/// Joseph form needs an observation matrix; for a linear model `P − K S Kᵀ` equals it in exact
/// arithmetic.) The filter keeps P positive definite as an invariant: the sigma points of the
/// new estimate are drawn (Cholesky of P) before it is accepted, and a failure returns
/// `Status::kNotPositiveDefinite` with the filter unchanged.

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/filter/impl/filter_checks.hpp"
#include "moth/filter/model_hooks.hpp"
#include "moth/filter/motion_model.hpp"

namespace moth {

/// Parameters of the scaled unscented transform (Wan & van der Merwe 2000).
struct UnscentedParams {
  /// Spread of the sigma points around the mean, in (0, 1]. Small values (1e-3) keep the points
  /// local for strongly nonlinear models; 1 (default) spreads them by √(n + κ) σ.
  double alpha = 1.0;
  /// Prior knowledge of the distribution's kurtosis, >= 0; 2 is optimal for Gaussians.
  double beta = 2.0;
  /// Secondary scaling, > −n (n = state size); 0 is the usual choice.
  double kappa = 0.0;

  /// Throws `InvalidArgument` naming the offending field for a state of size `state_dim`.
  void validate(int state_dim) const {
    if (!(std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0)) {
      raise_invalid("UnscentedParams: alpha = ", alpha, " is out of range; allowed (0, 1]");
    }
    if (!(std::isfinite(beta) && beta >= 0.0)) {
      raise_invalid("UnscentedParams: beta = ", beta, " must be finite and >= 0");
    }
    if (!(std::isfinite(kappa) && kappa > -static_cast<double>(state_dim))) {
      raise_invalid("UnscentedParams: kappa = ", kappa, " is out of range; allowed (",
                    -state_dim, ", inf) for state size ", state_dim);
    }
  }
};

/// Unscented Kalman filter over the motion model `ModelT` (see the file comment).
/// Invariants: the covariance is exactly symmetric and positive definite; the state is
/// normalised by the model's `normalize_state` hook; the cached sigma points and predicted
/// measurement statistics belong to the current estimate.
template <MotionModel ModelT>
class UnscentedKalmanFilter {
 public:
  using Model = ModelT;
  static constexpr int kStateDim = Model::kStateDim;
  static constexpr int kMeasurementDim = Model::kMeasurementDim;
  static constexpr int kPositionDim = Model::kPositionDim;
  /// Number of sigma points, `2n + 1`.
  static constexpr int kSigmaPoints = 2 * kStateDim + 1;
  using State = StateOf<Model>;
  using Covariance = CovarianceOf<Model>;
  using Measurement = MeasurementOf<Model>;
  using MeasurementCovariance = MeasurementCovarianceOf<Model>;
  using Position = PositionOf<Model>;

  /// Initialises from a first measurement `z0` with covariance `R0` at `t0` through the model's
  /// prior. Throws `InvalidArgument` for non-finite input, asymmetric `R0`, invalid `params`, or
  /// an initial covariance that is not positive definite.
  UnscentedKalmanFilter(const Model& model, const Measurement& z0, const MeasurementCovariance& R0,
                        Timestamp t0, const UnscentedParams& params = {})
      : model_(model), params_(params), stamp_(t0) {
    detail::require_all_finite("UnscentedKalmanFilter: initial measurement z0", z0);
    detail::require_all_finite("UnscentedKalmanFilter: initial measurement covariance R0", R0);
    detail::require_symmetric("UnscentedKalmanFilter: initial measurement covariance R0", R0);
    init(model_.initial_state(z0), model_.initial_covariance(R0));
  }

  /// A filter with an explicit prior `N(x0, P0)` at `t0`. Throws `InvalidArgument` when `x0` or
  /// `P0` is non-finite, `P0` asymmetric or not positive definite, or `params` invalid.
  [[nodiscard]] static UnscentedKalmanFilter from_state(const Model& model, const State& x0,
                                                        const Covariance& P0, Timestamp t0,
                                                        const UnscentedParams& params = {}) {
    return UnscentedKalmanFilter(FromState{}, model, x0, P0, t0, params);
  }

  /// Moves the estimate to time `t` by the unscented transform of the model's `predict`.
  /// `t == stamp()` changes nothing; `t < stamp()` throws `InvalidArgument`. Returns
  /// `kNotPositiveDefinite` or `kNotFinite` (filter unchanged) on numerical failure.
  Status predict(Timestamp t) {
    detail::require_not_earlier("UnscentedKalmanFilter::predict", t, stamp_);
    if (t == stamp_) return Status::kOk;
    const double dt = (t - stamp_).seconds();
    SigmaStates Y;
    for (int i = 0; i < kSigmaPoints; ++i) Y.col(i) = model_.predict(sigma_.col(i), dt);
    if (!Y.allFinite()) return Status::kNotFinite;
    State x = state_mean(Y);
    Covariance P = model_.process_noise(x_, dt);
    for (int i = 0; i < kSigmaPoints; ++i) {
      const State d = detail::hook_state_residual(model_, State(Y.col(i)), x);
      P += weight_c(i) * detail::mul(d, d.transpose());
    }
    const Status s = accept(x, P);
    if (s == Status::kOk) stamp_ = t;
    return s;
  }

  /// The filter predicted to `t` (this one unchanged), or `std::nullopt` on numerical failure.
  /// Throws like `predict` for `t < stamp()`.
  [[nodiscard]] std::optional<UnscentedKalmanFilter> predicted(Timestamp t) const {
    UnscentedKalmanFilter copy(*this);
    if (copy.predict(t) != Status::kOk) return std::nullopt;
    return copy;
  }

  /// Fuses measurement `z` with covariance `R`, taken at `stamp()`. Throws `InvalidArgument`
  /// for non-finite `z`/`R` or asymmetric `R`. Returns `kNotPositiveDefinite` when
  /// `S = Pzz + R` or the updated covariance is not positive definite, `kNotFinite` when the
  /// result would not be finite; in both cases the filter is unchanged.
  Status update(const Measurement& z, const MeasurementCovariance& R) {
    detail::require_all_finite("UnscentedKalmanFilter::update: measurement z", z);
    detail::require_all_finite("UnscentedKalmanFilter::update: measurement covariance R", R);
    detail::require_symmetric("UnscentedKalmanFilter::update: measurement covariance R", R);
    const Measurement y = innovation(z);
    const MeasurementCovariance S = innovation_covariance(R);
    const detail::SmallCholesky<kMeasurementDim> chol(S);
    if (!chol.ok()) return Status::kNotPositiveDefinite;
    // K = Pxz S⁻¹ = (S⁻¹ Pxzᵀ)ᵀ.
    const Eigen::Matrix<double, kMeasurementDim, kStateDim> PxzT = Pxz_.transpose();
    const Eigen::Matrix<double, kStateDim, kMeasurementDim> K = chol.solve(PxzT).transpose();
    const State x = x_ + detail::mul(K, y);
    const Covariance P = P_ - detail::congruence(K, S);
    const Status s = accept(x, P);
    if (s == Status::kOk) last_innovation_ = y;
    return s;
  }

  /// The motion model.
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  /// The unscented-transform parameters.
  [[nodiscard]] const UnscentedParams& params() const noexcept { return params_; }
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
  /// Unscented-transform mean of the measurement of the current estimate.
  [[nodiscard]] const Measurement& predicted_measurement() const noexcept { return zhat_; }
  /// Innovation of the last successful update (zero before the first one).
  [[nodiscard]] const Measurement& last_innovation() const noexcept { return last_innovation_; }

  /// Innovation `z ⊖ ẑ` of a candidate measurement (after the model's measurement correction).
  [[nodiscard]] Measurement innovation(const Measurement& z) const {
    const Measurement zc = detail::hook_correct_measurement(model_, z, x_);
    return detail::hook_measurement_residual(model_, zc, zhat_);
  }
  /// Innovation covariance `Pzz + R` (symmetrised).
  [[nodiscard]] MeasurementCovariance innovation_covariance(const MeasurementCovariance& R) const {
    MeasurementCovariance S = Pzz_ + R;
    detail::symmetrize(S);
    return S;
  }
  /// Squared Mahalanobis distance `yᵀ S⁻¹ y` of a candidate measurement; `nullopt` when S is not
  /// positive definite.
  [[nodiscard]] std::optional<double> mahalanobis_squared(const Measurement& z,
                                                          const MeasurementCovariance& R) const {
    const detail::SmallCholesky<kMeasurementDim> chol(innovation_covariance(R));
    if (!chol.ok()) return std::nullopt;
    return detail::mahalanobis_from_cholesky(chol, innovation(z));
  }
  /// Log-density of a candidate measurement under `N(ẑ, S)`; `nullopt` when S is not PD.
  [[nodiscard]] std::optional<double> log_likelihood(const Measurement& z,
                                                     const MeasurementCovariance& R) const {
    const detail::SmallCholesky<kMeasurementDim> chol(innovation_covariance(R));
    if (!chol.ok()) return std::nullopt;
    return detail::log_likelihood_from_cholesky(chol, innovation(z));
  }

 private:
  /// Tag selecting the explicit-prior constructor (a measurement may have the state's size).
  struct FromState {};

  using SigmaStates = Eigen::Matrix<double, kStateDim, kSigmaPoints>;
  using SigmaMeasurements = Eigen::Matrix<double, kMeasurementDim, kSigmaPoints>;

  UnscentedKalmanFilter(FromState /*tag*/, const Model& model, const State& x0, const Covariance& P0, Timestamp t0,
                        const UnscentedParams& params)
      : model_(model), params_(params), stamp_(t0) {
    detail::require_all_finite("UnscentedKalmanFilter: initial state x0", x0);
    detail::require_all_finite("UnscentedKalmanFilter: initial covariance P0", P0);
    detail::require_symmetric("UnscentedKalmanFilter: initial covariance P0", P0);
    init(x0, P0);
  }

  void init(const State& x0, const Covariance& P0) {
    params_.validate(kStateDim);
    const double n = static_cast<double>(kStateDim);
    scale_ = params_.alpha * params_.alpha * (n + params_.kappa);  // c = n + λ
    const double lambda = scale_ - n;
    wm0_ = lambda / scale_;
    wc0_ = wm0_ + 1.0 - params_.alpha * params_.alpha + params_.beta;
    wi_ = 1.0 / (2.0 * scale_);
    if (!x0.allFinite() || !P0.allFinite()) {
      raise_invalid("UnscentedKalmanFilter: the model's initial state or covariance is not finite");
    }
    if (accept(x0, P0) != Status::kOk) {
      raise_invalid("UnscentedKalmanFilter: initial covariance must be positive definite (check "
                    "R0 and the model's initial variances)");
    }
  }

  [[nodiscard]] double weight_m(int i) const noexcept { return i == 0 ? wm0_ : wi_; }
  [[nodiscard]] double weight_c(int i) const noexcept { return i == 0 ? wc0_ : wi_; }

  /// Weighted mean of states, relative to the first column so that wrapped angles average.
  [[nodiscard]] State state_mean(const SigmaStates& Y) const {
    const State ref = Y.col(0);
    State acc = State::Zero();
    for (int i = 1; i < kSigmaPoints; ++i) {
      acc += weight_m(i) * detail::hook_state_residual(model_, State(Y.col(i)), ref);
    }
    State mean = ref + acc;
    detail::hook_normalize_state(model_, mean);
    return mean;
  }

  /// Makes `(x, P)` the estimate if P is positive definite and everything is finite: draws the
  /// sigma points and the predicted measurement statistics for it. Otherwise changes nothing.
  Status accept(State x, Covariance P) {
    detail::symmetrize(P);
    detail::hook_normalize_state(model_, x);
    if (!x.allFinite() || !P.allFinite()) return Status::kNotFinite;
    const detail::SmallCholesky<kStateDim> chol(P);
    if (!chol.ok()) return Status::kNotPositiveDefinite;
    const Covariance L = std::sqrt(scale_) * chol.matrix_l();
    SigmaStates X;
    X.col(0) = x;
    for (int i = 0; i < kStateDim; ++i) {
      State plus = x + L.col(i);
      State minus = x - L.col(i);
      detail::hook_normalize_state(model_, plus);
      detail::hook_normalize_state(model_, minus);
      X.col(1 + i) = plus;
      X.col(1 + kStateDim + i) = minus;
    }
    SigmaMeasurements Z;
    for (int i = 0; i < kSigmaPoints; ++i) Z.col(i) = model_.measure(X.col(i));
    const Measurement zref = Z.col(0);
    Measurement zacc = Measurement::Zero();
    for (int i = 1; i < kSigmaPoints; ++i) {
      zacc += weight_m(i) * detail::hook_measurement_residual(model_, Measurement(Z.col(i)), zref);
    }
    const Measurement zhat = zref + zacc;
    MeasurementCovariance Pzz = MeasurementCovariance::Zero();
    Eigen::Matrix<double, kStateDim, kMeasurementDim> Pxz =
        Eigen::Matrix<double, kStateDim, kMeasurementDim>::Zero();
    for (int i = 0; i < kSigmaPoints; ++i) {
      const Measurement dz = detail::hook_measurement_residual(model_, Measurement(Z.col(i)), zhat);
      const State dx = detail::hook_state_residual(model_, State(X.col(i)), x);
      Pzz += weight_c(i) * detail::mul(dz, dz.transpose());
      Pxz += weight_c(i) * detail::mul(dx, dz.transpose());
    }
    if (!Z.allFinite() || !Pzz.allFinite() || !Pxz.allFinite()) return Status::kNotFinite;
    x_ = x;
    P_ = P;
    sigma_ = X;
    zhat_ = zhat;
    Pzz_ = Pzz;
    Pxz_ = Pxz;
    return Status::kOk;
  }

  Model model_;
  UnscentedParams params_;
  double scale_ = 1.0;
  double wm0_ = 0.0;
  double wc0_ = 0.0;
  double wi_ = 0.0;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
  SigmaStates sigma_ = SigmaStates::Zero();
  Measurement zhat_ = Measurement::Zero();
  MeasurementCovariance Pzz_ = MeasurementCovariance::Zero();
  Eigen::Matrix<double, kStateDim, kMeasurementDim> Pxz_ =
      Eigen::Matrix<double, kStateDim, kMeasurementDim>::Zero();
  Measurement last_innovation_ = Measurement::Zero();
  Timestamp stamp_{};
};

}  // namespace moth
