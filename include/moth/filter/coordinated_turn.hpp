#pragma once
/// \file
/// `CoordinatedTurn`: the nonlinear constant-turn-rate-and-velocity (CTRV) model on the ground
/// plane, for `UnscentedKalmanFilter`. State `[x, y, v, yaw, omega]` (m, m, m/s, rad, rad/s),
/// measurement `[x, y]` (m). Objects move along circular arcs of radius `v / omega`; `omega = 0`
/// is a straight line (handled without division by zero). A person walking (the HMD study's
/// targets) or a car turning is closer to this than to constant velocity.
///
/// Process noise: continuous white noise on the speed (acceleration PSD `q_a`, m²/s³) and on the
/// turn rate (yaw-acceleration PSD `q_w`, rad²/s³), discretised as for a kinematic chain and
/// projected on the heading at the start of the step (the heading change within one step is
/// neglected in Q only): with `u = (cos yaw, sin yaw)`,
/// `Q_pp = q_a dt³/3 u uᵀ`, `Q_pv = q_a dt²/2 u`, `Q_vv = q_a dt`,
/// `Q_yaw,yaw = q_w dt³/3`, `Q_yaw,omega = q_w dt²/2`, `Q_omega,omega = q_w dt`.

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "moth/core/error.hpp"
#include "moth/geometry/transform.hpp"

namespace moth {

/// Constant turn rate and velocity model (see the file comment). Models `MotionModel`.
class CoordinatedTurn {
 public:
  static constexpr int kStateDim = 5;
  static constexpr int kMeasurementDim = 2;
  static constexpr int kPositionDim = 2;
  /// State indices.
  static constexpr int kSpeed = 2;
  static constexpr int kYaw = 3;
  static constexpr int kTurnRate = 4;
  using State = Eigen::Matrix<double, kStateDim, 1>;
  using Covariance = Eigen::Matrix<double, kStateDim, kStateDim>;
  using Measurement = Eigen::Vector2d;
  using MeasurementCovariance = Eigen::Matrix2d;

  /// Model parameters.
  struct Params {
    /// Speed-change (longitudinal acceleration) spectral density, m²/s³ (>= 0).
    double acceleration_psd = 1.0;
    /// Turn-rate-change (yaw acceleration) spectral density, rad²/s³ (>= 0).
    double yaw_acceleration_psd = 0.1;
    /// Speed variance at initialisation, m²/s² (> 0).
    double initial_speed_variance = 25.0;
    /// Heading variance at initialisation, rad² (> 0; the default, (pi/2)², is "unknown").
    double initial_yaw_variance = std::numbers::pi * std::numbers::pi / 4.0;
    /// Turn-rate variance at initialisation, rad²/s² (> 0).
    double initial_turn_rate_variance = 0.25;

    /// Throws `InvalidArgument` naming the offending field.
    void validate() const {
      if (!(std::isfinite(acceleration_psd) && acceleration_psd >= 0.0)) {
        raise_invalid("CoordinatedTurn: acceleration_psd = ", acceleration_psd,
                      " must be finite and >= 0 (m^2/s^3)");
      }
      if (!(std::isfinite(yaw_acceleration_psd) && yaw_acceleration_psd >= 0.0)) {
        raise_invalid("CoordinatedTurn: yaw_acceleration_psd = ", yaw_acceleration_psd,
                      " must be finite and >= 0 (rad^2/s^3)");
      }
      require_positive("CoordinatedTurn: initial_speed_variance", initial_speed_variance);
      require_positive("CoordinatedTurn: initial_yaw_variance", initial_yaw_variance);
      require_positive("CoordinatedTurn: initial_turn_rate_variance", initial_turn_rate_variance);
    }
  };

  /// Default parameters.
  CoordinatedTurn() : CoordinatedTurn(Params{}) {}
  /// Validates `params` (throws `InvalidArgument`).
  explicit CoordinatedTurn(const Params& params) : params_(params) { params_.validate(); }

  /// The parameters.
  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// The state `dt` seconds later along the circular arc (straight line for `omega = 0`).
  [[nodiscard]] State predict(const State& x, double dt) const {
    const double v = x(kSpeed);
    const double yaw = x(kYaw);
    const double theta = x(kTurnRate) * dt;
    // Displacement = v dt · [cos yaw · sinc θ − sin yaw · cosc θ, sin yaw · sinc θ + cos yaw ·
    // cosc θ] with sinc θ = sin θ / θ and cosc θ = (1 − cos θ) / θ; the series avoids 0/0.
    double sinc = 0.0;
    double cosc = 0.0;
    if (std::abs(theta) < 1e-4) {
      const double t2 = theta * theta;
      sinc = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
      cosc = theta / 2.0 - theta * t2 / 24.0;
    } else {
      sinc = std::sin(theta) / theta;
      cosc = (1.0 - std::cos(theta)) / theta;
    }
    const double c = std::cos(yaw);
    const double s = std::sin(yaw);
    State y = x;
    y(0) += v * dt * (c * sinc - s * cosc);
    y(1) += v * dt * (s * sinc + c * cosc);
    y(kYaw) = wrap_angle(yaw + theta);
    return y;
  }
  /// The position `[x, y]`.
  [[nodiscard]] Measurement measure(const State& x) const { return x.head<2>(); }
  /// `Q(x, dt)` (see the file comment), `dt >= 0` seconds.
  [[nodiscard]] Covariance process_noise(const State& x, double dt) const {
    const Eigen::Vector2d u(std::cos(x(kYaw)), std::sin(x(kYaw)));
    const double qa = params_.acceleration_psd;
    const double qw = params_.yaw_acceleration_psd;
    const double dt2 = dt * dt;
    const double dt3 = dt2 * dt;
    Covariance Q = Covariance::Zero();
    Q.topLeftCorner<2, 2>() = qa * dt3 / 3.0 * u * u.transpose();
    Q.block<2, 1>(0, kSpeed) = qa * dt2 / 2.0 * u;
    Q.block<1, 2>(kSpeed, 0) = qa * dt2 / 2.0 * u.transpose();
    Q(kSpeed, kSpeed) = qa * dt;
    Q(kYaw, kYaw) = qw * dt3 / 3.0;
    Q(kYaw, kTurnRate) = Q(kTurnRate, kYaw) = qw * dt2 / 2.0;
    Q(kTurnRate, kTurnRate) = qw * dt;
    return Q;
  }

  /// Position measured; speed, heading and turn rate zero with the initial variances.
  [[nodiscard]] State initial_state(const Measurement& z) const {
    State x = State::Zero();
    x.head<2>() = z;
    return x;
  }
  /// `diag(R, σv², σyaw², σω²)`.
  [[nodiscard]] Covariance initial_covariance(const MeasurementCovariance& R) const {
    Covariance P = Covariance::Zero();
    P.topLeftCorner<2, 2>() = R;
    P(kSpeed, kSpeed) = params_.initial_speed_variance;
    P(kYaw, kYaw) = params_.initial_yaw_variance;
    P(kTurnRate, kTurnRate) = params_.initial_turn_rate_variance;
    return P;
  }
  /// Velocity `v · (cos yaw, sin yaw)`, m/s.
  [[nodiscard]] Eigen::Vector2d velocity(const State& x) const {
    return x(kSpeed) * Eigen::Vector2d(std::cos(x(kYaw)), std::sin(x(kYaw)));
  }

  /// Hook: wraps the heading to (-pi, pi].
  void normalize_state(State& x) const { x(kYaw) = wrap_angle(x(kYaw)); }
  /// Hook: `a - b` with the heading difference wrapped.
  [[nodiscard]] State state_residual(const State& a, const State& b) const {
    State d = a - b;
    d(kYaw) = wrap_angle(d(kYaw));
    return d;
  }

 private:
  Params params_;
};

}  // namespace moth
