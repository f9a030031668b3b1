#pragma once
/// \file
/// `BoxConstantVelocity`: AB3DMOT's 10-state model of a yawed 3D box moving with constant
/// velocity (Weng et al., "3D Multi-Object Tracking: A Baseline and New Evaluation Metrics",
/// IROS 2020). State `[x, y, z, yaw, l, w, h, vx, vy, vz]` (box centre in metres, yaw about +z in
/// radians, size in metres, velocity in m/s), measurement `[x, y, z, yaw, l, w, h]` — the fields
/// of `moth::Box3` in that order.
///
/// - Position: constant velocity with continuous white-noise acceleration, per-axis PSD `q`
///   (m²/s³): `Q = q·[[dt³/3, dt²/2], [dt²/2, dt]]`.
/// - Yaw and size: random walks, `Q = psd · dt` (rad²/s, m²/s).
/// - Angles: the state's yaw is kept in (-pi, pi]; the yaw residual of an innovation is wrapped to
///   (-pi, pi]; and, as AB3DMOT's orientation correction, a measured yaw that differs from the
///   predicted one by more than pi/2 is flipped by pi first (a box and its 180°-turned copy are
///   the same box, and detectors confuse front and back). Disable the flip with
///   `Params::orientation_correction = false` for detectors that report a true heading.

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "moth/core/error.hpp"
#include "moth/filter/kinematics.hpp"
#include "moth/geometry/transform.hpp"

namespace moth {

/// AB3DMOT's constant-velocity box model (see the file comment).
class BoxConstantVelocity {
 public:
  static constexpr int kStateDim = 10;
  static constexpr int kMeasurementDim = 7;
  static constexpr int kPositionDim = 3;
  /// Index of the yaw in state and measurement.
  static constexpr int kYaw = 3;
  /// Index of the first velocity entry in the state.
  static constexpr int kVelocity = 7;
  using State = Eigen::Matrix<double, kStateDim, 1>;
  using Covariance = Eigen::Matrix<double, kStateDim, kStateDim>;
  using Measurement = Eigen::Matrix<double, kMeasurementDim, 1>;
  using MeasurementCovariance = Eigen::Matrix<double, kMeasurementDim, kMeasurementDim>;
  using Observation = Eigen::Matrix<double, kMeasurementDim, kStateDim>;

  /// Model parameters.
  struct Params {
    /// Acceleration spectral density of x, y, z, m²/s³ (>= 0).
    Eigen::Vector3d acceleration_psd = Eigen::Vector3d::Constant(1.0);
    /// Yaw random-walk spectral density, rad²/s (>= 0).
    double yaw_psd = 0.01;
    /// Size (l, w, h) random-walk spectral density, m²/s (>= 0).
    double size_psd = 0.01;
    /// Variance of each velocity component at initialisation, m²/s² (> 0; large = unknown).
    double initial_velocity_variance = 100.0;
    /// Flip measured yaws that differ from the prediction by more than pi/2 (AB3DMOT).
    bool orientation_correction = true;

    /// Throws `InvalidArgument` naming the offending field.
    void validate() const {
      for (int i = 0; i < 3; ++i) {
        if (!(std::isfinite(acceleration_psd(i)) && acceleration_psd(i) >= 0.0)) {
          raise_invalid("BoxConstantVelocity: acceleration_psd(", i, ") = ", acceleration_psd(i),
                        " must be finite and >= 0 (m^2/s^3)");
        }
      }
      if (!(std::isfinite(yaw_psd) && yaw_psd >= 0.0)) {
        raise_invalid("BoxConstantVelocity: yaw_psd = ", yaw_psd,
                      " must be finite and >= 0 (rad^2/s)");
      }
      if (!(std::isfinite(size_psd) && size_psd >= 0.0)) {
        raise_invalid("BoxConstantVelocity: size_psd = ", size_psd,
                      " must be finite and >= 0 (m^2/s)");
      }
      require_positive("BoxConstantVelocity: initial_velocity_variance",
                       initial_velocity_variance);
    }
  };

  /// Default parameters.
  BoxConstantVelocity() : BoxConstantVelocity(Params{}) {}
  /// Validates `params` (throws `InvalidArgument`).
  explicit BoxConstantVelocity(const Params& params) : params_(params) { params_.validate(); }

  /// The parameters.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// `F(dt)`: centre moves with the velocity; yaw and size constant.
  [[nodiscard]] Covariance transition(double dt) const {
    Covariance F = Covariance::Identity();
    for (int i = 0; i < 3; ++i) F(i, kVelocity + i) = dt;
    return F;
  }
  /// `Q(dt)`, `dt >= 0` seconds (see the file comment).
  [[nodiscard]] Covariance process_noise(double dt) const {
    Covariance Q = Covariance::Zero();
    for (int i = 0; i < 3; ++i) {
      const double q = params_.acceleration_psd(i);
      Q(i, i) = q * dt * dt * dt / 3.0;
      Q(i, kVelocity + i) = Q(kVelocity + i, i) = q * dt * dt / 2.0;
      Q(kVelocity + i, kVelocity + i) = q * dt;
    }
    Q(kYaw, kYaw) = params_.yaw_psd * dt;
    for (int i = 4; i < 7; ++i) Q(i, i) = params_.size_psd * dt;
    return Q;
  }
  /// `H = [I₇ 0]`.
  [[nodiscard]] Observation observation() const {
    Observation H = Observation::Zero();
    H.leftCols<kMeasurementDim>().setIdentity();
    return H;
  }

  /// `MotionModel` interface: `F(dt) x` with the yaw normalised.
  [[nodiscard]] State predict(const State& x, double dt) const {
    State y = x;
    y.head<3>() += dt * x.tail<3>();
    normalize_state(y);
    return y;
  }
  /// `MotionModel` interface: `H x`.
  [[nodiscard]] Measurement measure(const State& x) const { return x.head<kMeasurementDim>(); }
  /// `MotionModel` interface: `Q(dt)`.
  [[nodiscard]] Covariance process_noise(const State& /*x*/, double dt) const {
    return process_noise(dt);
  }

  /// `[z; 0]` with the yaw wrapped.
  [[nodiscard]] State initial_state(const Measurement& z) const {
    State x = State::Zero();
    x.head<kMeasurementDim>() = z;
    normalize_state(x);
    return x;
  }
  /// `diag(R, initial_velocity_variance · I₃)`.
  [[nodiscard]] Covariance initial_covariance(const MeasurementCovariance& R) const {
    Covariance P = Covariance::Zero();
    P.topLeftCorner<kMeasurementDim, kMeasurementDim>() = R;
    P.bottomRightCorner<3, 3>().diagonal().setConstant(params_.initial_velocity_variance);
    return P;
  }
  /// The velocity of the centre, m/s.
  [[nodiscard]] Eigen::Vector3d velocity(const State& x) const { return x.tail<3>(); }

  /// Hook: wraps the yaw to (-pi, pi].
  void normalize_state(State& x) const { x(kYaw) = wrap_angle(x(kYaw)); }
  /// Hook: `a - b` with the yaw difference wrapped.
  [[nodiscard]] State state_residual(const State& a, const State& b) const {
    State d = a - b;
    d(kYaw) = wrap_angle(d(kYaw));
    return d;
  }
  /// Hook: `z - zhat` with the yaw difference wrapped.
  [[nodiscard]] Measurement measurement_residual(const Measurement& z,
                                                 const Measurement& zhat) const {
    Measurement d = z - zhat;
    d(kYaw) = wrap_angle(d(kYaw));
    return d;
  }
  /// Hook (AB3DMOT orientation correction): flips the measured yaw by pi when it differs from
  /// the state's by more than pi/2, so the residual lies in [-pi/2, pi/2].
  [[nodiscard]] Measurement correct_measurement(const Measurement& z, const State& x) const {
    Measurement c = z;
    if (params_.orientation_correction &&
        std::abs(wrap_angle(z(kYaw) - x(kYaw))) > std::numbers::pi / 2.0) {
      c(kYaw) = wrap_angle(z(kYaw) + std::numbers::pi);
    }
    return c;
  }

 private:
  Params params_;
};

}  // namespace moth
