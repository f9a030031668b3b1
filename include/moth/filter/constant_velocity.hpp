#pragma once
/// \file
/// `ConstantVelocity<Dim>`: the constant-velocity (double-integrator) model in `Dim` = 2 or 3
/// axes, measuring position. State `[p; v]` (metres, m/s), measurement `p`.
///
/// - `ConstantVelocity<2>` (x, y, vx, vy): ground-plane tracking as in the HMD study (MOTH,
///   §clustering: "tracking is done in 2D ... constant object velocity"), with a KF or the UKF.
/// - `ConstantVelocity<3>` (x, y, z, vx, vy, vz): the UAV study's model, `F` and `H` exactly its
///   equations (5) and (6).
///
/// Process noise is the continuous white-noise-acceleration model with per-axis spectral density
/// `q` (m²/s³): per axis `Q = q·[[dt³/3, dt²/2], [dt²/2, dt]]` (see `moth/filter/kinematics.hpp`).
/// Models both `LinearMotionModel` and `MotionModel`.

#include <Eigen/Core>
#include <cmath>

#include "moth/core/error.hpp"
#include "moth/filter/kinematics.hpp"

namespace moth {

/// Constant-velocity model in `Dim` axes (see the file comment).
template <int Dim>
class ConstantVelocity {
  static_assert(Dim == 2 || Dim == 3, "ConstantVelocity<Dim>: Dim must be 2 or 3");

 public:
  static constexpr int kStateDim = 2 * Dim;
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
    /// Acceleration spectral density per axis, m²/s³ (>= 0; 0 = exactly constant velocity).
    Axes acceleration_psd = Axes::Constant(1.0);
    /// Variance of each velocity component at initialisation, m²/s² (> 0; large = unknown).
    double initial_velocity_variance = 100.0;

    /// Throws `InvalidArgument` naming the offending field.
    void validate() const {
      for (int i = 0; i < Dim; ++i) {
        if (!(std::isfinite(acceleration_psd(i)) && acceleration_psd(i) >= 0.0)) {
          raise_invalid("ConstantVelocity: acceleration_psd(", i, ") = ", acceleration_psd(i),
                        " must be finite and >= 0 (m^2/s^3)");
        }
      }
      require_positive("ConstantVelocity: initial_velocity_variance", initial_velocity_variance);
    }
  };

  /// Default parameters (q = 1 m²/s³ on every axis, initial velocity variance 100 m²/s²).
  ConstantVelocity() : ConstantVelocity(Params{}) {}
  /// Validates `params` (throws `InvalidArgument`).
  explicit ConstantVelocity(const Params& params) : params_(params) { params_.validate(); }

  /// The parameters.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// `F(dt)`: `p += v dt` (UAV study eq. (5) for `Dim = 3`).
  [[nodiscard]] Covariance transition(double dt) const { return kinematic_transition<Dim, 2>(dt); }
  /// `Q(dt)` of the continuous white-noise-acceleration model, `dt >= 0` seconds.
  [[nodiscard]] Covariance process_noise(double dt) const {
    return kinematic_process_noise<Dim, 2>(dt, params_.acceleration_psd);
  }
  /// `H = [I 0]` (UAV study eq. (6) for `Dim = 3`).
  [[nodiscard]] Observation observation() const {
    Observation H = Observation::Zero();
    H.template leftCols<Dim>().setIdentity();
    return H;
  }

  /// `MotionModel` interface: `F(dt) x`.
  [[nodiscard]] State predict(const State& x, double dt) const {
    State y = x;
    y.template head<Dim>() += dt * x.template tail<Dim>();
    return y;
  }
  /// `MotionModel` interface: `H x`.
  [[nodiscard]] Measurement measure(const State& x) const { return x.template head<Dim>(); }
  /// `MotionModel` interface: `Q(dt)` (independent of the state).
  [[nodiscard]] Covariance process_noise(const State& /*x*/, double dt) const {
    return process_noise(dt);
  }

  /// `[z; 0]`: position measured, velocity unknown.
  [[nodiscard]] State initial_state(const Measurement& z) const {
    State x = State::Zero();
    x.template head<Dim>() = z;
    return x;
  }
  /// `diag(R, initial_velocity_variance · I)`.
  [[nodiscard]] Covariance initial_covariance(const MeasurementCovariance& R) const {
    Covariance P = Covariance::Zero();
    P.template topLeftCorner<Dim, Dim>() = R;
    P.template bottomRightCorner<Dim, Dim>().diagonal().setConstant(
        params_.initial_velocity_variance);
    return P;
  }
  /// The velocity entries, m/s.
  [[nodiscard]] Measurement velocity(const State& x) const { return x.template tail<Dim>(); }

 private:
  Params params_;
};

}  // namespace moth
