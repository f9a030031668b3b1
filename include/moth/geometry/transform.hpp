#pragma once
/// \file
/// Rigid transforms on Eigen. Naming convention: `T_a_b` maps coordinates expressed in frame `b`
/// into frame `a` (so `p_world = T_world_sensor * p_sensor`, and `T_a_c = T_a_b * T_b_c`).
/// moth's world frame is right-handed with z up; sensor frames follow the optical convention
/// (x right, y down, z forward) unless a type says otherwise.

#include <Eigen/Geometry>
#include <cmath>
#include <string_view>

#include "moth/core/error.hpp"

namespace moth {

/// A rigid transform (rotation + translation) in single precision, for per-point work.
using Rigid3f = Eigen::Transform<float, 3, Eigen::Isometry>;
/// A rigid transform in double precision, for poses and filters.
using Rigid3d = Eigen::Transform<double, 3, Eigen::Isometry>;

/// Builds a rigid transform from a rotation and a translation.
template <class Scalar>
[[nodiscard]] Eigen::Transform<Scalar, 3, Eigen::Isometry> make_rigid(
    const Eigen::Matrix<Scalar, 3, 3>& R, const Eigen::Matrix<Scalar, 3, 1>& t) {
  Eigen::Transform<Scalar, 3, Eigen::Isometry> T = Eigen::Transform<Scalar, 3, Eigen::Isometry>::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

/// A rotation of `yaw` radians about +z followed by translation `t`.
template <class Scalar>
[[nodiscard]] Eigen::Transform<Scalar, 3, Eigen::Isometry> make_rigid_yaw(
    Scalar yaw, const Eigen::Matrix<Scalar, 3, 1>& t) {
  return make_rigid<Scalar>(
      Eigen::AngleAxis<Scalar>(yaw, Eigen::Matrix<Scalar, 3, 1>::UnitZ()).toRotationMatrix(), t);
}

/// True when every coefficient is finite and the linear part is a proper rotation
/// (orthonormal within `tol`, determinant +1).
template <class Scalar>
[[nodiscard]] bool is_valid_rigid(const Eigen::Transform<Scalar, 3, Eigen::Isometry>& T,
                                  Scalar tol = Scalar(1e-4)) {
  if (!T.matrix().allFinite()) return false;
  const Eigen::Matrix<Scalar, 3, 3> R = T.linear();
  const Scalar orth = (R.transpose() * R - Eigen::Matrix<Scalar, 3, 3>::Identity()).cwiseAbs().maxCoeff();
  return orth <= tol && std::abs(R.determinant() - Scalar(1)) <= tol;
}

/// Throws `InvalidArgument` naming `name` when `T` is not a finite, proper rigid transform.
template <class Scalar>
void require_valid_rigid(std::string_view name,
                         const Eigen::Transform<Scalar, 3, Eigen::Isometry>& T) {
  if (!T.matrix().allFinite()) raise_invalid(name, " contains non-finite values");
  if (!is_valid_rigid(T)) raise_invalid(name, " is not a rigid transform (rotation not orthonormal)");
}

/// Heading of a rotation about the world z axis, in radians in (-pi, pi]: the angle of the
/// rotated x axis projected on the xy plane.
template <class Scalar>
[[nodiscard]] Scalar yaw_of(const Eigen::Matrix<Scalar, 3, 3>& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

/// Wraps an angle to (-pi, pi].
template <class Scalar>
[[nodiscard]] Scalar wrap_angle(Scalar a) {
  constexpr Scalar kPi = Scalar(3.14159265358979323846);
  a = std::fmod(a + kPi, Scalar(2) * kPi);
  if (a <= Scalar(0)) a += Scalar(2) * kPi;
  return a - kPi;
}

}  // namespace moth
