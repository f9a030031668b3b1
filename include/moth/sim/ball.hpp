#pragma once
/// \file
/// A thrown ball: ballistic flight under gravity, bounces on a horizontal floor losing energy,
/// then rolls to a stop and rests. The trajectory is precomputed analytically (no integration).

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/core/types.hpp"
#include "moth/sim/actor.hpp"
#include "moth/sim/shapes.hpp"

namespace moth::sim {

/// Parameters of a `Ball`.
struct BallParams {
  ActorId id = 1;
  Eigen::Vector3d position{0.0, 0.0, 1.5};  ///< Centre at the throw, m (z ≥ floor_z + radius).
  Eigen::Vector3d velocity{3.0, 0.0, 3.0};  ///< Velocity at the throw, m/s (|v| ≤ 50).
  double throw_time = 0.0;     ///< s; before it the ball is absent.
  double radius = 0.11;        ///< m, in [0.01, 1]
  double floor_z = 0.0;        ///< Floor height, m.
  double restitution = 0.6;    ///< Vertical speed kept per bounce, in [0, 0.95].
  double tangential_keep = 0.85;  ///< Horizontal speed kept per bounce, in [0, 1].
  double rest_speed = 0.4;     ///< Below this vertical rebound speed (m/s) the ball stops bouncing and rolls, in (0, 10].
  double rolling_deceleration = 0.8;  ///< m/s² while rolling, in (0, 20].
  double gravity = 9.81;       ///< m/s², in (0, 100].

  void validate() const {
    detail::require_actor_id("BallParams", id);
    if (!position.allFinite()) raise_invalid("BallParams.position must be finite");
    if (!velocity.allFinite() || velocity.norm() > 50.0) raise_invalid("BallParams.velocity must be finite with |v| <= 50 m/s");
    require_finite("BallParams.throw_time", throw_time);
    require_in_range("BallParams.radius", radius, 0.01, 1.0);
    require_finite("BallParams.floor_z", floor_z);
    if (position.z() < floor_z + radius) {
      raise_invalid("BallParams.position.z = ", position.z(), " must be >= floor_z + radius = ", floor_z + radius);
    }
    require_in_range("BallParams.restitution", restitution, 0.0, 0.95);
    require_in_range("BallParams.tangential_keep", tangential_keep, 0.0, 1.0);
    require_in_range("BallParams.rest_speed", rest_speed, 1e-6, 10.0);
    require_in_range("BallParams.rolling_deceleration", rolling_deceleration, 1e-6, 20.0);
    require_in_range("BallParams.gravity", gravity, 1e-6, 100.0);
  }
};

/// A ball (class `moth::classes::kBall`) with an exact piecewise trajectory.
class Ball {
 public:
  explicit Ball(BallParams params) : p_(std::move(params)) {
    p_.validate();
    Arc a{p_.throw_time, p_.position, p_.velocity};
    const double z_rest = p_.floor_z + p_.radius;
    for (int bounce = 0; bounce < 64; ++bounce) {
      const double h = a.p.z() - z_rest;
      const double vz = a.v.z();
      const double dt = (vz + std::sqrt(vz * vz + 2.0 * p_.gravity * h)) / p_.gravity;
      arcs_.push_back(a);
      Arc next;
      next.t = a.t + dt;
      next.p = a.p + a.v * dt;
      next.p.z() = z_rest;
      next.v = a.v * p_.tangential_keep;
      next.v.z() = -p_.restitution * (vz - p_.gravity * dt);
      a = next;
      if (a.v.z() < p_.rest_speed) break;
    }
    // Roll: constant deceleration along the horizontal velocity, then rest.
    roll_ = a;
    roll_.v.z() = 0.0;
    roll_time_ = roll_.v.norm() / p_.rolling_deceleration;
  }

  [[nodiscard]] ActorId id() const noexcept { return p_.id; }
  [[nodiscard]] ClassId class_id() const noexcept { return classes::kBall; }
  [[nodiscard]] const BallParams& params() const noexcept { return p_; }
  [[nodiscard]] bool present(Timestamp t) const noexcept { return t.seconds() >= p_.throw_time; }
  /// Heading of the ground-truth box: the direction of the throw's horizontal velocity.
  [[nodiscard]] double heading(Timestamp) const { return std::atan2(p_.velocity.y(), p_.velocity.x()); }
  /// Number of floor impacts before rolling.
  [[nodiscard]] int bounces() const noexcept { return static_cast<int>(arcs_.size()); }
  /// Time (s) the ball comes to rest.
  [[nodiscard]] double rest_time() const noexcept { return roll_.t + roll_time_; }

  /// Centre at `t`, m.
  [[nodiscard]] Eigen::Vector3d centre(Timestamp t) const { return state(t.seconds()).p; }
  /// Velocity at `t`, m/s (exact; at an impact instant, the post-impact value).
  [[nodiscard]] Eigen::Vector3d velocity(Timestamp t) const { return state(t.seconds()).v; }

  void parts(Timestamp t, std::vector<Shape>& out) const {
    out.emplace_back(Sphere{centre(t), p_.radius});
  }

 private:
  struct Arc {
    double t = 0.0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
  };
  [[nodiscard]] Arc state(double t) const {
    if (t < arcs_.front().t) return {t, arcs_.front().p, Eigen::Vector3d::Zero()};
    if (t < roll_.t) {
      std::size_t k = arcs_.size() - 1;
      while (k > 0 && arcs_[k].t > t) --k;
      const Arc& a = arcs_[k];
      const double dt = t - a.t;
      Arc s{t, a.p + a.v * dt, a.v};
      s.p.z() -= 0.5 * p_.gravity * dt * dt;
      s.v.z() -= p_.gravity * dt;
      return s;
    }
    const double dt = std::min(t - roll_.t, roll_time_);
    const double speed = roll_.v.norm();
    if (speed <= 0.0) return {t, roll_.p, Eigen::Vector3d::Zero()};
    const Eigen::Vector3d u = roll_.v / speed;
    const double s = speed * dt - 0.5 * p_.rolling_deceleration * dt * dt;
    return {t, roll_.p + u * s, u * std::max(0.0, speed - p_.rolling_deceleration * dt)};
  }

  BallParams p_;
  std::vector<Arc> arcs_;
  Arc roll_;
  double roll_time_ = 0.0;
};

}  // namespace moth::sim
