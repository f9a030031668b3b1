#pragma once
/// \file
/// `ConstantAcceleration<Dim>`: the constant-acceleration (triple-integrator) model in `Dim` = 2
/// or 3 axes, measuring position. State `[p; v; a]` (m, m/s, m/s²), measurement `p`.
///
/// Process noise is the continuous white-noise-jerk model with per-axis spectral density `q`
/// (m²/s⁵): per axis `Q = q·[[dt⁵/20, dt⁴/8, dt³/6], [dt⁴/8, dt³/3, dt²/2], [dt³/6, dt²/2, dt]]`
/// (see `moth/filter/kinematics.hpp`). Models both `LinearMotionModel` and `MotionModel`.

#include <Eigen/Core>
#include <cmath>

#include "moth/core/error.hpp"
#include "moth/filter/kinematics.hpp"

namespace moth {

/// Constant-acceleration model in `Dim` axes (see the file comment).
template <int Dim>
class ConstantAcceleration {
  static_assert(Dim == 2 || Dim == 3, "ConstantAcceleration<Dim>: Dim must be 2 or 3");

 public:
  static constexpr int kStateDim = 3 * Dim;
  static constexpr int kMeasurementDim = Dim;
  static constexpr int kPositionDim = Dim;
  using State = Eigen::Matrix<double, kStateDim, 1>;
  using Covariance = Eigen::Matrix<double, kStateDim, kStateDim>;
  using Measurement = Eigen::Matrix<double, Dim, 1>;
  using MeasurementCovariance = Eigen::Matrix<double, Dim, Dim>;
  using Observation = Eigen::Matrix<double, Dim, kStateDim>;
  using Axes = Eigen::Matrix<double, Dim, 1>;

  /// Model parameters.
  struct Params {
    /// Jerk spectral density per axis, m²/s⁵ (>= 0).
    Axes jerk_psd = Axes::Constant(1.0);
    /// Variance of each velocity component at initialisation, m²/s² (> 0).
    double initial_velocity_variance = 100.0;
    /// Variance of each acceleration component at initialisation, m²/s⁴ (> 0).
    double initial_acceleration_variance = 10.0;

    /// Throws `InvalidArgument` naming the offending field.
    void validate() const {
      for (int i = 0; i < Dim; ++i) {
        if (!(std::isfinite(jerk_psd(i)) && jerk_psd(i) >= 0.0)) {
          raise_invalid("ConstantAcceleration: jerk_psd(", i, ") = ", jerk_psd(i),
                        " must be finite and >= 0 (m^2/s^5)");
        }
      }
      require_positive("ConstantAcceleration: initial_velocity_variance",
                       initial_velocity_variance);
      require_positive("ConstantAcceleration: initial_acceleration_variance",
                       initial_acceleration_variance);
    }
  };

  /// Default parameters.
  ConstantAcceleration() : ConstantAcceleration(Params{}) {}
  /// Validates `params` (throws `InvalidArgument`).
  explicit ConstantAcceleration(const Params& params) : params_(params) { params_.validate(); }

  /// The parameters.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// `F(dt)`: `p += v dt + a dt²/2`, `v += a dt`.
  [[nodiscard]] Covariance transition(double dt) const { return kinematic_transition<Dim, 3>(dt); }
  /// `Q(dt)` of the continuous white-noise-jerk model, `dt >= 0` seconds.
  [[nodiscard]] Covariance process_noise(double dt) const {
    return kinematic_process_noise<Dim, 3>(dt, params_.jerk_psd);
  }
  /// `H = [I 0 0]`.
  [[nodiscard]] Observation observation() const {
    Observation H = Observation::Zero();
    H.template leftCols<Dim>().setIdentity();
    return H;
  }

  /// `MotionModel` interface: `F(dt) x`.
  [[nodiscard]] State predict(const State& x, double dt) const {
    return transition(dt).lazyProduct(x);
  }
  /// `MotionModel` interface: `H x`.
  [[nodiscard]] Measurement measure(const State& x) const { return x.template head<Dim>(); }
  /// `MotionModel` interface: `Q(dt)`.
  [[nodiscard]] Covariance process_noise(const State& /*x*/, double dt) const {
    return process_noise(dt);
  }

  /// `[z; 0; 0]`.
  [[nodiscard]] State initial_state(const Measurement& z) const {
    State x = State::Zero();
    x.template head<Dim>() = z;
    return x;
  }
  /// `diag(R, σv² I, σa² I)`.
  [[nodiscard]] Covariance initial_covariance(const MeasurementCovariance& R) const {
    Covariance P = Covariance::Zero();
    P.template topLeftCorner<Dim, Dim>() = R;
    P.diagonal().template segment<Dim>(Dim).setConstant(params_.initial_velocity_variance);
    P.diagonal().template tail<Dim>().setConstant(params_.initial_acceleration_variance);
    return P;
  }
  /// The velocity entries, m/s.
  [[nodiscard]] Measurement velocity(const State& x) const {
    return x.template segment<Dim>(Dim);
  }

 private:
  Params params_;
};

}  // namespace moth
