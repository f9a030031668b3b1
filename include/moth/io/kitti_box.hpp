#pragma once
/// \file
/// KITTI's 3D box convention and its exact conversion to moth's z-up `Box3`.
///
/// KITTI (labels, PointRCNN detections, AB3DMOT results) gives a 3D box in the rectified
/// reference camera frame `camera`: x right, y down, z forward, metres. `(x, y, z)` is the centre
/// of the box's BOTTOM face, `h, w, l` its height, width and length, and `ry` a rotation about
/// camera +y. The devkit's `compute_box_3d` builds the corners as
/// `R_y(ry) * (±l/2, {0, -h}, ±w/2) + (x, y, z)`, so the length axis (the heading) points along
/// `R_y(ry) * (1, 0, 0) = (cos ry, 0, -sin ry)`: camera +x at `ry = 0` (the AB3DMOT convention).
///
/// moth works in a z-up frame. For KITTI it is the `zup` frame: same origin as `camera`, axes
/// forward, left, up:
///
///     x_zup = z_cam,   y_zup = -x_cam,   z_zup = -y_cam          (R_zup_camera, det +1)
///
/// A KITTI box maps to `Box3{centre, size, yaw}` with
///
///     centre = (z, -x, h/2 - y)        (the bottom centre raised by h/2 along -y_cam = +z_zup)
///     size   = (l, w, h)               (heading, lateral, vertical extents)
///     yaw    = wrap(-ry - pi/2)
///
/// The yaw follows from the heading: (cos ry, 0, -sin ry) in `camera` is (-sin ry, -cos ry, 0) in
/// `zup`, whose angle about +z is -ry - pi/2. The width axis (camera R_y(ry)*(0,0,1)) lands on
/// Box3's lateral axis, so the eight corners agree as a set, and IoU is frame-independent.
/// KITTI has no ego-motion data here, so `zup` is also the tracking frame of each sequence.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <numbers>

#include "moth/geometry/box3.hpp"
#include "moth/geometry/transform.hpp"

namespace moth::io {

/// A 3D box in KITTI's camera convention (see the file comment): `h, w, l` in metres (height,
/// width, length), `(x, y, z)` the bottom-face centre in the camera frame (x right, y down,
/// z forward), `ry` the rotation about camera +y in radians (heading along camera +x at 0).
/// KITTI's DontCare labels carry sentinels (h = w = l = -1000, x = -10, y = z = ry = -1): such
/// boxes are kept verbatim but have no geometric meaning.
struct KittiBox3 {
  double h = 0.0;   ///< Height, metres (extent along camera -y).
  double w = 0.0;   ///< Width, metres (extent along the box's lateral axis).
  double l = 0.0;   ///< Length, metres (extent along the heading).
  double x = 0.0;   ///< Bottom centre, camera x (right), metres.
  double y = 0.0;   ///< Bottom centre, camera y (down), metres.
  double z = 0.0;   ///< Bottom centre, camera z (forward), metres.
  double ry = 0.0;  ///< Rotation about camera +y, radians.

  /// True when every field is finite.
  [[nodiscard]] bool all_finite() const {
    return std::isfinite(h) && std::isfinite(w) && std::isfinite(l) && std::isfinite(x) &&
           std::isfinite(y) && std::isfinite(z) && std::isfinite(ry);
  }
  /// Field-wise equality.
  friend bool operator==(const KittiBox3&, const KittiBox3&) = default;
};

/// The rotation `R_zup_camera` taking KITTI camera coordinates (x right, y down, z forward) to
/// moth's z-up frame (x forward, y left, z up): `p_zup = R_zup_camera * p_camera`.
[[nodiscard]] inline Eigen::Matrix3d kitti_R_zup_camera() {
  Eigen::Matrix3d R;
  R << 0.0, 0.0, 1.0,  //
      -1.0, 0.0, 0.0,  //
      0.0, -1.0, 0.0;
  return R;
}

/// A point in KITTI camera coordinates expressed in moth's z-up frame (exact: a permutation
/// with sign changes).
[[nodiscard]] inline Eigen::Vector3d kitti_camera_to_zup(const Eigen::Vector3d& p_camera) {
  return {p_camera.z(), -p_camera.x(), -p_camera.y()};
}

/// A point in moth's z-up frame expressed in KITTI camera coordinates (inverse of
/// `kitti_camera_to_zup`, exact).
[[nodiscard]] inline Eigen::Vector3d zup_to_kitti_camera(const Eigen::Vector3d& p_zup) {
  return {-p_zup.y(), -p_zup.z(), p_zup.x()};
}

/// The moth `Box3` (z-up frame, geometric centre, size (l, w, h), yaw about +z in (-pi, pi]) of
/// a KITTI box. Exact in position and size; yaw is `wrap_angle(-ry - pi/2)`.
[[nodiscard]] inline Box3 to_box3(const KittiBox3& b) {
  Box3 out;
  out.centre = Eigen::Vector3d(b.z, -b.x, 0.5 * b.h - b.y);
  out.size = Eigen::Vector3d(b.l, b.w, b.h);
  out.yaw = wrap_angle(-b.ry - 0.5 * std::numbers::pi);
  return out;
}

/// The KITTI box of a moth `Box3` given in the z-up frame: the inverse of `to_box3`, with `ry`
/// wrapped to (-pi, pi]. `to_kitti_box3(to_box3(b))` equals `b` up to rounding (a few ulps in
/// `y` and `ry`; exact in the other fields), with `ry` taken modulo 2 pi.
[[nodiscard]] inline KittiBox3 to_kitti_box3(const Box3& b) {
  KittiBox3 out;
  out.h = b.size.z();
  out.w = b.size.y();
  out.l = b.size.x();
  out.x = -b.centre.y();
  out.y = 0.5 * b.size.z() - b.centre.z();
  out.z = b.centre.x();
  out.ry = wrap_angle(-b.yaw - 0.5 * std::numbers::pi);
  return out;
}

/// The eight corners of a KITTI box in camera coordinates, in the devkit's `compute_box_3d`
/// order: bottom face (y offset 0) then top face (y offset -h), each as
/// (+l/2, +w/2), (+l/2, -w/2), (-l/2, -w/2), (-l/2, +w/2) in the box's (length, width) axes.
/// Useful for projecting a box into the image with the camera's P matrix.
[[nodiscard]] inline std::array<Eigen::Vector3d, 8> kitti_corners_camera(const KittiBox3& b) {
  constexpr std::array<double, 8> kSx{1, 1, -1, -1, 1, 1, -1, -1};
  constexpr std::array<double, 8> kSz{1, -1, -1, 1, 1, -1, -1, 1};
  const double c = std::cos(b.ry), s = std::sin(b.ry);
  std::array<Eigen::Vector3d, 8> out;
  for (std::size_t i = 0; i < 8; ++i) {
    const double lx = 0.5 * b.l * kSx[i];
    const double ly = i < 4 ? 0.0 : -b.h;
    const double lz = 0.5 * b.w * kSz[i];
    // R_y(ry) = [c 0 s; 0 1 0; -s 0 c].
    out[i] = Eigen::Vector3d(c * lx + s * lz + b.x, ly + b.y, -s * lx + c * lz + b.z);
  }
  return out;
}

}  // namespace moth::io
