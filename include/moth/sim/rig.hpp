#pragma once
/// \file
/// Sensor rigs: policies that give the sensor pose `T_world_sensor` (a `Rigid3d`; optical sensor
/// frame: x right, y down, z forward) at any time. A static tripod, a head-mounted display worn by
/// a walking, looking-around person and then put down on a table (the HMD study's protocol,
/// Bösing, Puljiz & Hein, VAM-HRI 2023, section 7), and a camera on a flying drone.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <variant>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sim/drone.hpp"
#include "moth/sim/path.hpp"

namespace moth::sim {

/// A sensor rig: anything with `Rigid3d pose(Timestamp) const` returning `T_world_sensor`.
template <class R>
concept Rig = requires(const R& r, Timestamp t) {
  { r.pose(t) } -> std::convertible_to<Rigid3d>;
};

/// `T_world_sensor` of an optical-frame sensor at `eye` looking along `forward` (world frame,
/// any length > 0, not vertical) with the image's up direction towards world +z.
[[nodiscard]] inline Rigid3d look_along(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward) {
  const Eigen::Vector3d z = forward.normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.squaredNorm() < 1e-12) raise_invalid("look_along: forward must not be vertical");
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return make_rigid<double>(R, eye);
}

/// `T_world_sensor` of an optical-frame sensor at `eye` looking at `target` (world frame).
[[nodiscard]] inline Rigid3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  return look_along(eye, target - eye);
}

/// `T_world_sensor` at `eye` with heading `yaw` (rad about +z) and `pitch` (rad, > 0 looks up).
[[nodiscard]] inline Rigid3d look_yaw_pitch(const Eigen::Vector3d& eye, double yaw, double pitch) {
  return look_along(eye, Eigen::Vector3d(std::cos(pitch) * std::cos(yaw),
                                         std::cos(pitch) * std::sin(yaw), std::sin(pitch)));
}

/// A rig that never moves.
class StaticRig {
 public:
  /// Throws `InvalidArgument` unless `T_world_sensor` is a finite rigid transform.
  explicit StaticRig(const Rigid3d& T_world_sensor) : T_(T_world_sensor) {
    require_valid_rigid("StaticRig: T_world_sensor", T_world_sensor);
  }
  [[nodiscard]] Rigid3d pose(Timestamp) const noexcept { return T_; }

 private:
  Rigid3d T_;
};

/// Parameters of a `HeadMountedRig`.
struct HeadMountedRigParams {
  PathParams walk;            ///< Where the wearer walks while mapping (see `WaypointPath`).
  double eye_height = 1.65;   ///< Sensor height above `floor_z` while worn, m, in [1, 2.2].
  double floor_z = 0.0;       ///< m
  double look_yaw_amplitude = 0.6;  ///< Looking around: yaw swing about the walking heading, rad, in [0, 3].
  double look_yaw_period = 7.0;     ///< s, in [0.5, 120]
  double pitch_mean = -0.2;         ///< Mean pitch, rad (< 0 looks down), in [-1.2, 1.2].
  double pitch_amplitude = 0.15;    ///< rad, in [0, 0.5]
  double pitch_period = 5.3;        ///< s, in [0.5, 120]
  double bob_amplitude = 0.02;      ///< Vertical head bob while walking, m, in [0, 0.1]
  double step_length = 0.7;         ///< Distance per step (one bob cycle), m, in [0.2, 2]
  /// Time the headset is taken off and put on the table, s (+∞: worn throughout).
  double put_down_time = 80.0;
  double put_down_duration = 2.0;   ///< s, in [0, 30]
  /// Pose on the table, `T_world_sensor`, reached at `put_down_time + put_down_duration`.
  Rigid3d T_world_table = Rigid3d::Identity();

  void validate() const {
    walk.validate();
    require_in_range("HeadMountedRigParams.eye_height", eye_height, 1.0, 2.2);
    require_finite("HeadMountedRigParams.floor_z", floor_z);
    require_in_range("HeadMountedRigParams.look_yaw_amplitude", look_yaw_amplitude, 0.0, 3.0);
    require_in_range("HeadMountedRigParams.look_yaw_period", look_yaw_period, 0.5, 120.0);
    require_in_range("HeadMountedRigParams.pitch_mean", pitch_mean, -1.2, 1.2);
    require_in_range("HeadMountedRigParams.pitch_amplitude", pitch_amplitude, 0.0, 0.5);
    require_in_range("HeadMountedRigParams.pitch_period", pitch_period, 0.5, 120.0);
    require_in_range("HeadMountedRigParams.bob_amplitude", bob_amplitude, 0.0, 0.1);
    require_in_range("HeadMountedRigParams.step_length", step_length, 0.2, 2.0);
    if (std::isnan(put_down_time)) raise_invalid("HeadMountedRigParams.put_down_time must not be NaN");
    require_in_range("HeadMountedRigParams.put_down_duration", put_down_duration, 0.0, 30.0);
    require_valid_rigid("HeadMountedRigParams.T_world_table", T_world_table);
  }
};

/// A head-mounted sensor: follows the wearer's walk at eye height, looking around (yaw and pitch
/// oscillations) with a head bob per step; from `put_down_time` it moves smoothly (smoothstep,
/// slerp) onto the table pose and stays exactly there — static — from
/// `put_down_time + put_down_duration` on.
class HeadMountedRig {
 public:
  explicit HeadMountedRig(HeadMountedRigParams params)
      : p_(std::move(params)), walk_((p_.validate(), p_.walk)) {}

  [[nodiscard]] const HeadMountedRigParams& params() const noexcept { return p_; }
  /// Time (s) from which the pose is the table pose.
  [[nodiscard]] double static_from() const noexcept { return p_.put_down_time + p_.put_down_duration; }

  [[nodiscard]] Rigid3d pose(Timestamp t) const {
    const double s = t.seconds();
    if (s >= static_from()) return p_.T_world_table;
    if (s <= p_.put_down_time) return worn(s);
    const Rigid3d a = worn(p_.put_down_time);
    double f = (s - p_.put_down_time) / p_.put_down_duration;
    f = f * f * (3.0 - 2.0 * f);
    const Eigen::Quaterniond qa(a.linear()), qb(p_.T_world_table.linear());
    return make_rigid<double>(qa.slerp(f, qb).toRotationMatrix(),
                              (1.0 - f) * a.translation() + f * p_.T_world_table.translation());
  }

 private:
  [[nodiscard]] Rigid3d worn(double s) const {
    constexpr double kTwoPi = 6.283185307179586476925;
    const auto st = walk_.at(s);
    const double bob = p_.bob_amplitude * std::min(1.0, st.speed) *
                       std::sin(kTwoPi * st.distance / p_.step_length);
    const double yaw = st.heading + p_.look_yaw_amplitude * std::sin(kTwoPi * s / p_.look_yaw_period);
    const double pitch = p_.pitch_mean + p_.pitch_amplitude * std::sin(kTwoPi * s / p_.pitch_period);
    const Eigen::Vector3d eye(st.position.x(), st.position.y(), p_.floor_z + p_.eye_height + bob);
    return look_yaw_pitch(eye, yaw, pitch);
  }

  HeadMountedRigParams p_;
  WaypointPath walk_;
};

/// Parameters of a `DroneRig`.
struct DroneRigParams {
  DroneParams flight;          ///< The carrier's flight (its `id` is unused; `span` ignored).
  double camera_pitch = -0.3;  ///< Camera pitch relative to level, rad (< 0 looks down), in [-1.5, 1.5].

  void validate() const {
    flight.validate();
    require_in_range("DroneRigParams.camera_pitch", camera_pitch, -1.5, 1.5);
  }
};

/// A camera on a flying drone: position from the drone's Lissajous path, looking along the
/// drone's heading with a fixed pitch.
class DroneRig {
 public:
  explicit DroneRig(DroneRigParams params) : p_(std::move(params)), carrier_((p_.validate(), p_.flight)) {}
  [[nodiscard]] const DroneRigParams& params() const noexcept { return p_; }
  [[nodiscard]] Rigid3d pose(Timestamp t) const {
    return look_yaw_pitch(carrier_.position(t), carrier_.heading(t), p_.camera_pitch);
  }

 private:
  DroneRigParams p_;
  Drone carrier_;
};

/// Any of moth's rigs, itself a `Rig`.
class AnyRig {
 public:
  AnyRig(StaticRig r) : r_(std::move(r)) {}       // NOLINT: implicit by design
  AnyRig(HeadMountedRig r) : r_(std::move(r)) {}  // NOLINT
  AnyRig(DroneRig r) : r_(std::move(r)) {}        // NOLINT
  [[nodiscard]] Rigid3d pose(Timestamp t) const {
    return std::visit([t](const auto& r) { return r.pose(t); }, r_);
  }
  /// The held rig, e.g. `std::get_if<HeadMountedRig>(&rig.get())`.
  [[nodiscard]] const std::variant<StaticRig, HeadMountedRig, DroneRig>& get() const noexcept { return r_; }

 private:
  std::variant<StaticRig, HeadMountedRig, DroneRig> r_;
};

}  // namespace moth::sim
