#pragma once
/// \file
/// Optional hooks a motion model may provide to handle angles (or other non-Euclidean state
/// parts) and measurement ambiguities. A model that has none of them is treated as living in
/// plain Rⁿ. Filters call the hooks through the `moth::detail::hook_*` dispatchers below, which
/// fall back to vector arithmetic when a hook is absent (detected with `requires`, no virtuals).
///
/// | hook (const member function)                         | default    | used for                       |
/// |------------------------------------------------------|------------|--------------------------------|
/// | `State state_residual(const State& a, const State& b)` | `a - b`  | sigma-point means/covariances  |
/// | `void normalize_state(State& x)`                     | nothing    | wrap angles after every change |
/// | `Measurement measurement_residual(const Measurement& z, const Measurement& zhat)` | `z - zhat` | innovations (angle wrapping) |
/// | `Measurement correct_measurement(const Measurement& z, const State& x)` | `z` | resolving ambiguities before the residual (AB3DMOT's orientation correction) |
///
/// `State` and `Measurement` are `Eigen::Matrix<double, kStateDim, 1>` and
/// `Eigen::Matrix<double, kMeasurementDim, 1>` of the model.

#include <Eigen/Core>
#include <concepts>

namespace moth {

/// Column vector of a model's state (`kStateDim` entries, double).
template <class Model>
using StateOf = Eigen::Matrix<double, Model::kStateDim, 1>;
/// Covariance of a model's state.
template <class Model>
using CovarianceOf = Eigen::Matrix<double, Model::kStateDim, Model::kStateDim>;
/// Column vector of a model's measurement (`kMeasurementDim` entries, double).
template <class Model>
using MeasurementOf = Eigen::Matrix<double, Model::kMeasurementDim, 1>;
/// Covariance of a model's measurement.
template <class Model>
using MeasurementCovarianceOf =
    Eigen::Matrix<double, Model::kMeasurementDim, Model::kMeasurementDim>;
/// Column vector of a model's position (`kPositionDim` entries, metres).
template <class Model>
using PositionOf = Eigen::Matrix<double, Model::kPositionDim, 1>;

namespace detail {

/// `a ⊖ b` in the model's state space.
template <class Model>
[[nodiscard]] StateOf<Model> hook_state_residual(const Model& m, const StateOf<Model>& a,
                                                 const StateOf<Model>& b) {
  if constexpr (requires {
                  { m.state_residual(a, b) } -> std::convertible_to<StateOf<Model>>;
                }) {
    return m.state_residual(a, b);
  } else {
    return a - b;
  }
}

/// Brings `x` back to its canonical range (e.g. angles to (-pi, pi]).
template <class Model>
void hook_normalize_state(const Model& m, StateOf<Model>& x) {
  if constexpr (requires { m.normalize_state(x); }) m.normalize_state(x);
}

/// `z ⊖ zhat` in the model's measurement space.
template <class Model>
[[nodiscard]] MeasurementOf<Model> hook_measurement_residual(const Model& m,
                                                             const MeasurementOf<Model>& z,
                                                             const MeasurementOf<Model>& zhat) {
  if constexpr (requires {
                  { m.measurement_residual(z, zhat) } -> std::convertible_to<MeasurementOf<Model>>;
                }) {
    return m.measurement_residual(z, zhat);
  } else {
    return z - zhat;
  }
}

/// The measurement `z` re-expressed as the equivalent measurement closest to state `x`.
template <class Model>
[[nodiscard]] MeasurementOf<Model> hook_correct_measurement(const Model& m,
                                                            const MeasurementOf<Model>& z,
                                                            const StateOf<Model>& x) {
  if constexpr (requires {
                  { m.correct_measurement(z, x) } -> std::convertible_to<MeasurementOf<Model>>;
                }) {
    return m.correct_measurement(z, x);
  } else {
    return z;
  }
}

}  // namespace detail
}  // namespace moth
