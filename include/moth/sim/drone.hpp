#pragma once
/// \file
/// A small quadrotor flying a smooth 3D Lissajous path: a box body, four arms and four rotor
/// discs, about 0.3–0.5 m across. The body stays level (no tilt), so every part is a primitive
/// whose ground-truth box is yawed only.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/core/types.hpp"
#include "moth/sim/actor.hpp"
#include "moth/sim/shapes.hpp"

namespace moth::sim {

/// Parameters of a `Drone`. Path: p(t) = centre + amplitude ∘ sin(2π·frequency·t + phase).
struct DroneParams {
  ActorId id = 1;
  Eigen::Vector3d centre{0.0, 0.0, 2.0};     ///< m
  Eigen::Vector3d amplitude{3.0, 2.0, 0.5};  ///< m, each ≥ 0
  Eigen::Vector3d frequency{0.05, 0.08, 0.11};  ///< Hz, each in [0, 2]
  Eigen::Vector3d phase{0.0, 1.0, 0.0};      ///< rad
  double yaw0 = 0.0;       ///< rad
  double yaw_rate = 0.3;   ///< rad/s, |·| ≤ 10
  double span = 0.4;       ///< Rotor tip to rotor tip across a diagonal, m, in [0.15, 1.5]

  void validate() const {
    detail::require_actor_id("DroneParams", id);
    if (!centre.allFinite()) raise_invalid("DroneParams.centre must be finite");
    if (!amplitude.allFinite() || amplitude.minCoeff() < 0.0) raise_invalid("DroneParams.amplitude must be finite and >= 0");
    if (!frequency.allFinite() || frequency.minCoeff() < 0.0 || frequency.maxCoeff() > 2.0) {
      raise_invalid("DroneParams.frequency must be in [0, 2] Hz");
    }
    if (!phase.allFinite()) raise_invalid("DroneParams.phase must be finite");
    require_finite("DroneParams.yaw0", yaw0);
    require_in_range("DroneParams.yaw_rate", yaw_rate, -10.0, 10.0);
    require_in_range("DroneParams.span", span, 0.15, 1.5);
  }
};

/// A quadrotor (class `moth::classes::kDrone`).
class Drone {
 public:
  explicit Drone(DroneParams params) : p_(std::move(params)) { p_.validate(); }

  [[nodiscard]] ActorId id() const noexcept { return p_.id; }
  [[nodiscard]] ClassId class_id() const noexcept { return classes::kDrone; }
  [[nodiscard]] const DroneParams& params() const noexcept { return p_; }
  [[nodiscard]] bool present(Timestamp) const noexcept { return true; }
  [[nodiscard]] double heading(Timestamp t) const { return p_.yaw0 + p_.yaw_rate * t.seconds(); }

  /// Body centre at `t`, m.
  [[nodiscard]] Eigen::Vector3d position(Timestamp t) const {
    const Eigen::Vector3d w = 2.0 * kPi * p_.frequency;
    const double s = t.seconds();
    return p_.centre + p_.amplitude.cwiseProduct((w * s + p_.phase).array().sin().matrix());
  }
  /// Exact velocity at `t`, m/s.
  [[nodiscard]] Eigen::Vector3d velocity(Timestamp t) const {
    const Eigen::Vector3d w = 2.0 * kPi * p_.frequency;
    const double s = t.seconds();
    return p_.amplitude.cwiseProduct(w).cwiseProduct((w * s + p_.phase).array().cos().matrix());
  }

  /// Appends the body box, four arm capsules and four rotor discs.
  void parts(Timestamp t, std::vector<Shape>& out) const {
    const Eigen::Vector3d c = position(t);
    const double yaw = heading(t);
    const double rotor_r = 0.2 * p_.span;
    const double arm = 0.5 * p_.span - rotor_r;
    out.emplace_back(Box3{c, Eigen::Vector3d(0.4 * p_.span, 0.4 * p_.span, 0.18 * p_.span), yaw});
    for (int k = 0; k < 4; ++k) {
      const double a = yaw + kPi / 4.0 + k * kPi / 2.0;
      const Eigen::Vector3d r = c + Eigen::Vector3d(arm * std::cos(a), arm * std::sin(a), 0.05 * p_.span);
      out.emplace_back(Capsule{c + Eigen::Vector3d(0.0, 0.0, 0.05 * p_.span), r, 0.03 * p_.span});
      out.emplace_back(Cylinder{r.x(), r.y(), r.z() + 0.02 * p_.span, r.z() + 0.06 * p_.span, rotor_r});
    }
  }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  DroneParams p_;
};

}  // namespace moth::sim
