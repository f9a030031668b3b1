#pragma once
/// \file
/// A robot arm on a fixed base: a cylindrical base, a vertical column and two links ending in a
/// gripper, with joint angles that are smooth (sinusoidal) functions of time.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/core/types.hpp"
#include "moth/sim/actor.hpp"
#include "moth/sim/shapes.hpp"

namespace moth::sim {

/// One joint's trajectory: q(t) = mean + amplitude · sin(2π · frequency · t + phase), radians.
struct JointMotion {
  double mean = 0.0;       ///< rad
  double amplitude = 0.0;  ///< rad, ≥ 0
  double frequency = 0.1;  ///< Hz, ≥ 0
  double phase = 0.0;      ///< rad
  [[nodiscard]] double at(double t) const {
    return mean + amplitude * std::sin(2.0 * 3.14159265358979323846 * frequency * t + phase);
  }
};

/// Parameters of a `RobotArm`. Joints: 0 = base yaw about +z; 1 = shoulder pitch of the upper
/// link from vertical; 2 = elbow pitch of the forearm relative to the upper link.
struct RobotArmParams {
  ActorId id = 1;
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  ///< Floor point under the base centre, m.
  double base_radius = 0.18;    ///< m, in [0.05, 1]
  double base_height = 0.25;    ///< m, in [0.05, 2]
  double column_height = 0.45;  ///< Base top to shoulder, m, in [0, 2]
  double upper_length = 0.55;   ///< m, in [0.1, 2]
  double fore_length = 0.45;    ///< m, in [0.1, 2]
  double link_radius = 0.06;    ///< m, in [0.01, 0.3]
  double gripper_radius = 0.07; ///< m, in [0.01, 0.3]
  std::array<JointMotion, 3> joints{{{0.0, 1.2, 0.05, 0.0}, {0.7, 0.4, 0.11, 0.5}, {0.9, 0.5, 0.17, 1.0}}};

  void validate() const {
    detail::require_actor_id("RobotArmParams", id);
    if (!base.allFinite()) raise_invalid("RobotArmParams.base must be finite");
    require_in_range("RobotArmParams.base_radius", base_radius, 0.05, 1.0);
    require_in_range("RobotArmParams.base_height", base_height, 0.05, 2.0);
    require_in_range("RobotArmParams.column_height", column_height, 0.0, 2.0);
    require_in_range("RobotArmParams.upper_length", upper_length, 0.1, 2.0);
    require_in_range("RobotArmParams.fore_length", fore_length, 0.1, 2.0);
    require_in_range("RobotArmParams.link_radius", link_radius, 0.01, 0.3);
    require_in_range("RobotArmParams.gripper_radius", gripper_radius, 0.01, 0.3);
    for (const auto& j : joints) {
      require_finite("RobotArmParams.joints[].mean", j.mean);
      require_in_range("RobotArmParams.joints[].amplitude", j.amplitude, 0.0, 3.2);
      require_in_range("RobotArmParams.joints[].frequency", j.frequency, 0.0, 5.0);
      require_finite("RobotArmParams.joints[].phase", j.phase);
    }
  }
};

/// An articulated arm (class `moth::classes::kRobotArm`) of linked capsules on a fixed base.
class RobotArm {
 public:
  explicit RobotArm(RobotArmParams params) : p_(std::move(params)) { p_.validate(); }

  [[nodiscard]] ActorId id() const noexcept { return p_.id; }
  [[nodiscard]] ClassId class_id() const noexcept { return classes::kRobotArm; }
  [[nodiscard]] const RobotArmParams& params() const noexcept { return p_; }
  [[nodiscard]] bool present(Timestamp) const noexcept { return true; }
  /// The base yaw joint, rad.
  [[nodiscard]] double heading(Timestamp t) const { return p_.joints[0].at(t.seconds()); }
  /// Joint angles (yaw, shoulder, elbow) at `t`, rad.
  [[nodiscard]] std::array<double, 3> joint_angles(Timestamp t) const {
    const double s = t.seconds();
    return {p_.joints[0].at(s), p_.joints[1].at(s), p_.joints[2].at(s)};
  }
  /// Gripper centre at `t`, world metres (forward kinematics).
  [[nodiscard]] Eigen::Vector3d tip(Timestamp t) const { return chain(t)[2]; }

  /// Appends base, column, upper link, forearm and gripper at `t`.
  void parts(Timestamp t, std::vector<Shape>& out) const {
    const auto c = chain(t);
    const Eigen::Vector3d& b = p_.base;
    out.emplace_back(Cylinder{b.x(), b.y(), b.z(), b.z() + p_.base_height, p_.base_radius});
    const Eigen::Vector3d column_foot(b.x(), b.y(), b.z() + p_.base_height);
    if (p_.column_height > 0.0) out.emplace_back(Capsule{column_foot, c[0], p_.link_radius});
    out.emplace_back(Capsule{c[0], c[1], p_.link_radius});
    out.emplace_back(Capsule{c[1], c[2], 0.8 * p_.link_radius});
    out.emplace_back(Sphere{c[2], p_.gripper_radius});
  }

 private:
  /// Shoulder, elbow and gripper positions.
  [[nodiscard]] std::array<Eigen::Vector3d, 3> chain(Timestamp t) const {
    const auto q = joint_angles(t);
    auto dir = [&](double pitch) {
      return Eigen::Vector3d(std::sin(pitch) * std::cos(q[0]), std::sin(pitch) * std::sin(q[0]), std::cos(pitch));
    };
    const Eigen::Vector3d shoulder = p_.base + Eigen::Vector3d(0.0, 0.0, p_.base_height + p_.column_height);
    const Eigen::Vector3d elbow = shoulder + p_.upper_length * dir(q[1]);
    return {shoulder, elbow, elbow + p_.fore_length * dir(q[1] + q[2])};
  }

  RobotArmParams p_;
};

}  // namespace moth::sim
