#pragma once
/// \file
/// The `Filter` concept: the uniform interface of moth's recursive state estimators
/// (`KalmanFilter<Model>`, `UnscentedKalmanFilter<Model>`), which `Tracker<Filter, ...>` holds
/// one of per track.
///
/// Semantics every policy follows:
/// - Construction `F(model, z0, R0, t0)` initialises from a first measurement and its
///   covariance at time `t0`; unobserved state parts (velocity, ...) get the model's large
///   initial variances. Non-finite input throws `InvalidArgument`.
/// - `predict(t)` moves the estimate to time `t` (variable `dt = t - stamp()`); `t == stamp()` is
///   a no-op, `t < stamp()` throws `InvalidArgument`. Numerical failure returns a `Status` other
///   than `kOk` and leaves the filter unchanged. `predicted(t)` is the const variant (for gating
///   and costs): the predicted copy, or `std::nullopt` on numerical failure.
/// - `update(z, R)` fuses a measurement taken at `stamp()` (predict first). Non-finite or
///   asymmetric `z`/`R` throw `InvalidArgument`; a non-positive-definite innovation covariance
///   returns `Status::kNotPositiveDefinite` and leaves the filter unchanged. The covariance is
///   kept exactly symmetric and positive definite.
/// - `innovation(z)`, `innovation_covariance(R)`, `mahalanobis_squared(z, R)`,
///   `log_likelihood(z, R)` evaluate a candidate measurement against the current estimate
///   without changing it (χ² gating, association costs); the last two return `std::nullopt` when
///   the innovation covariance is not positive definite.
/// - `position()` is the first `kPositionDim` state entries (metres), `velocity()` the velocity
///   in the same frame (m/s).

#include <Eigen/Core>
#include <concepts>
#include <optional>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"

namespace moth {

namespace detail {

/// The nested types and dimensions a filter declares.
template <class F>
concept FilterTypes = requires {
  typename F::Model;
  typename F::State;
  typename F::Covariance;
  typename F::Measurement;
  typename F::MeasurementCovariance;
  { F::kStateDim } -> std::convertible_to<int>;
  { F::kMeasurementDim } -> std::convertible_to<int>;
  { F::kPositionDim } -> std::convertible_to<int>;
} && std::same_as<typename F::State, Eigen::Matrix<double, F::kStateDim, 1>> &&
    std::same_as<typename F::Covariance, Eigen::Matrix<double, F::kStateDim, F::kStateDim>> &&
    std::same_as<typename F::Measurement, Eigen::Matrix<double, F::kMeasurementDim, 1>> &&
    std::same_as<typename F::MeasurementCovariance,
                 Eigen::Matrix<double, F::kMeasurementDim, F::kMeasurementDim>> &&
    (F::kPositionDim > 0) && (F::kPositionDim <= F::kStateDim);

/// Construction from a model, a first measurement with covariance, and its time.
template <class F>
concept FilterConstruction =
    std::copy_constructible<F> &&
    std::constructible_from<F, const typename F::Model&, const typename F::Measurement&,
                            const typename F::MeasurementCovariance&, Timestamp>;

/// Time and measurement steps.
template <class F>
concept FilterSteps = requires(F& f, const F& cf, const typename F::Measurement& z,
                               const typename F::MeasurementCovariance& R, Timestamp t) {
  { f.predict(t) } -> std::same_as<Status>;
  { cf.predicted(t) } -> std::same_as<std::optional<F>>;
  { f.update(z, R) } -> std::same_as<Status>;
};

/// Read-only access to the estimate and gating quantities.
template <class F>
concept FilterAccess = requires(const F& cf, const typename F::Measurement& z,
                                const typename F::MeasurementCovariance& R) {
  { cf.model() } -> std::convertible_to<const typename F::Model&>;
  { cf.state() } -> std::convertible_to<const typename F::State&>;
  { cf.covariance() } -> std::convertible_to<const typename F::Covariance&>;
  { cf.position() } -> std::convertible_to<Eigen::Matrix<double, F::kPositionDim, 1>>;
  { cf.velocity() } -> std::convertible_to<Eigen::Matrix<double, F::kPositionDim, 1>>;
  { cf.stamp() } -> std::same_as<Timestamp>;
  { cf.predicted_measurement() } -> std::convertible_to<typename F::Measurement>;
  { cf.last_innovation() } -> std::convertible_to<typename F::Measurement>;
  { cf.innovation(z) } -> std::convertible_to<typename F::Measurement>;
  { cf.innovation_covariance(R) } -> std::convertible_to<typename F::MeasurementCovariance>;
  { cf.mahalanobis_squared(z, R) } -> std::same_as<std::optional<double>>;
  { cf.log_likelihood(z, R) } -> std::same_as<std::optional<double>>;
};

}  // namespace detail

/// A recursive state estimator with moth's uniform interface (see the file comment).
template <class F>
concept Filter = detail::FilterTypes<F> && detail::FilterConstruction<F> &&
                 detail::FilterSteps<F> && detail::FilterAccess<F>;

}  // namespace moth
