#pragma once
/// \file
/// A walking person: legs, torso, neck, head and arms as capsules, an ellipsoid and a sphere,
/// with a gait driven by the distance walked (legs and arms swing, the body bobs so the stance
/// foot stays on the floor).

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/core/types.hpp"
#include "moth/sim/actor.hpp"
#include "moth/sim/path.hpp"
#include "moth/sim/shapes.hpp"

namespace moth::sim {

/// Parameters of a `Person`.
struct PersonParams {
  ActorId id = 1;         ///< ≥ 1.
  double height = 1.75;   ///< Standing height, floor to top of head, m, in [1.5, 1.9].
  PathParams path;        ///< The walk (floor positions; the floor is z = `floor_z`).
  double floor_z = 0.0;   ///< Height of the floor the person walks on, m.
  double stride = 1.4;    ///< Distance per full gait cycle (two steps), m, in [0.5, 3].
  double leg_swing = 0.35;  ///< Peak leg swing from vertical at walking speed, rad, in [0, 0.7].
  /// The person exists for `appear_time ≤ t ≤ vanish_time` (seconds); outside it, `present` is
  /// false and the person casts no rays (entering/leaving a scene).
  double appear_time = -std::numeric_limits<double>::infinity();
  double vanish_time = std::numeric_limits<double>::infinity();

  void validate() const {
    detail::require_actor_id("PersonParams", id);
    require_in_range("PersonParams.height", height, 1.5, 1.9);
    path.validate();
    require_finite("PersonParams.floor_z", floor_z);
    require_in_range("PersonParams.stride", stride, 0.5, 3.0);
    require_in_range("PersonParams.leg_swing", leg_swing, 0.0, 0.7);
    if (!(appear_time <= vanish_time)) {
      raise_invalid("PersonParams.appear_time = ", appear_time, " must be <= vanish_time = ", vanish_time);
    }
  }
};

/// A walking person (class `moth::classes::kPerson`), 1.5–1.9 m tall, following a
/// `WaypointPath`. Body frame: x forward (the path heading), y left, z up, origin on the floor.
/// Proportions scale with height; the top of the head is at `height` when both legs are vertical
/// and at most ~3 % lower mid-stride.
class Person {
 public:
  explicit Person(PersonParams params) : p_(std::move(params)), path_((p_.validate(), p_.path)) {}

  [[nodiscard]] ActorId id() const noexcept { return p_.id; }
  [[nodiscard]] ClassId class_id() const noexcept { return classes::kPerson; }
  [[nodiscard]] const PersonParams& params() const noexcept { return p_; }
  [[nodiscard]] const WaypointPath& path() const noexcept { return path_; }

  [[nodiscard]] bool present(Timestamp t) const noexcept {
    const double s = t.seconds();
    return s >= p_.appear_time && s <= p_.vanish_time;
  }
  /// Facing direction at `t`, rad.
  [[nodiscard]] double heading(Timestamp t) const { return path_.at(t.seconds()).heading; }
  /// Walking velocity (the body's, not a limb's) at `t`, m/s, world frame.
  [[nodiscard]] Eigen::Vector3d velocity(Timestamp t) const {
    const auto s = path_.at(t.seconds());
    return {s.velocity.x(), s.velocity.y(), 0.0};
  }

  /// Appends the 7 body parts (legs, torso, neck, head, arms) at `t` (world frame).
  void parts(Timestamp t, std::vector<Shape>& out) const {
    const auto st = path_.at(t.seconds());
    const double k = p_.height / 1.75;  // proportions are for a 1.75 m person
    const double leg = 0.82 * k, leg_r = 0.065 * k;
    // Swing grows with speed up to the nominal walking speed; phase follows distance walked.
    const double amp = p_.leg_swing * std::min(1.0, st.speed / 1.0);
    const double theta = amp * std::sin(2.0 * 3.14159265358979323846 * st.distance / p_.stride);
    // Bob: the body drops so that the stance foot stays on the floor.
    const double drop = leg * (1.0 - std::cos(theta));
    const double c = std::cos(st.heading), s = std::sin(st.heading);
    const Eigen::Vector3d base(st.position.x(), st.position.y(), p_.floor_z - drop);
    auto W = [&](double x, double y, double z) {
      return Eigen::Vector3d(base.x() + c * x - s * y, base.y() + s * x + c * y, base.z() + z);
    };
    const double hip_z = leg + leg_r;
    for (int side : {1, -1}) {
      const double th = side * theta;
      const double y = side * 0.09 * k;
      out.emplace_back(Capsule{W(0.0, y, hip_z), W(leg * std::sin(th), y, hip_z - leg * std::cos(th)), leg_r});
    }
    out.emplace_back(Ellipsoid{W(0.0, 0.0, hip_z + 0.28 * k),
                               Eigen::Vector3d(0.12 * k, 0.19 * k, 0.30 * k), st.heading});
    out.emplace_back(Capsule{W(0.0, 0.0, 1.45 * k), W(0.0, 0.0, 1.56 * k), 0.05 * k});
    out.emplace_back(Sphere{W(0.01 * k, 0.0, 1.64 * k), 0.11 * k});
    const double arm = 0.60 * k, arm_r = 0.045 * k;
    for (int side : {1, -1}) {
      const double ph = -side * 0.7 * theta;  // arms swing against the legs
      const double y = side * 0.22 * k;
      out.emplace_back(Capsule{W(0.0, y, 1.40 * k), W(arm * std::sin(ph), y * 1.05, 1.40 * k - arm * std::cos(ph)), arm_r});
    }
  }

 private:
  PersonParams p_;
  WaypointPath path_;
};

}  // namespace moth::sim
