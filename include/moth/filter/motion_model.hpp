#pragma once
/// \file
/// The `MotionModel` concept: the (possibly nonlinear) process and measurement model that
/// `moth::UnscentedKalmanFilter` runs on. Any user type with these members works; no base class.
///
/// A model must provide:
/// - `static constexpr int kStateDim, kMeasurementDim, kPositionDim` (`kPositionDim <=
///   kStateDim`; the first `kPositionDim` state entries are the position, metres);
/// - `State predict(const State& x, double dt) const` — the state `dt >= 0` seconds later;
/// - `Measurement measure(const State& x) const` — the noise-free measurement of `x`;
/// - `Covariance process_noise(const State& x, double dt) const` — additive process noise over
///   `dt` seconds around `x`;
/// - `State initial_state(const Measurement& z) const` and
///   `Covariance initial_covariance(const MeasurementCovariance& R) const` — the prior that a
///   first measurement implies (unobserved parts get the model's large initial variances);
/// - `Position velocity(const State& x) const` — the velocity in m/s in the position frame.
///
/// Optionally the hooks of `moth/filter/model_hooks.hpp` (angle residuals, normalisation,
/// measurement correction).

#include <concepts>

#include "moth/filter/model_hooks.hpp"

namespace moth {

namespace detail {

/// The dimensions every model declares, with sizes that make sense.
template <class M>
concept ModelDimensions = requires {
  { M::kStateDim } -> std::convertible_to<int>;
  { M::kMeasurementDim } -> std::convertible_to<int>;
  { M::kPositionDim } -> std::convertible_to<int>;
} && (M::kStateDim > 0) && (M::kMeasurementDim > 0) && (M::kPositionDim > 0) &&
                          (M::kPositionDim <= M::kStateDim);

/// Initialisation from a first measurement and velocity read-out, shared by both model concepts.
template <class M>
concept ModelPrior = requires(const M& m, const StateOf<M>& x, const MeasurementOf<M>& z,
                              const MeasurementCovarianceOf<M>& R) {
  { m.initial_state(z) } -> std::convertible_to<StateOf<M>>;
  { m.initial_covariance(R) } -> std::convertible_to<CovarianceOf<M>>;
  { m.velocity(x) } -> std::convertible_to<PositionOf<M>>;
};

}  // namespace detail

/// A process + measurement model usable by `UnscentedKalmanFilter` (see the file comment).
template <class M>
concept MotionModel =
    std::copy_constructible<M> && detail::ModelDimensions<M> && detail::ModelPrior<M> &&
    requires(const M& m, const StateOf<M>& x, double dt) {
      { m.predict(x, dt) } -> std::convertible_to<StateOf<M>>;
      { m.measure(x) } -> std::convertible_to<MeasurementOf<M>>;
      { m.process_noise(x, dt) } -> std::convertible_to<CovarianceOf<M>>;
    };

}  // namespace moth
