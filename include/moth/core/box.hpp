#pragma once
/// \file
/// The box value types that detections and tracks carry: `Box2`, an axis-aligned 2D box (image
/// boxes in pixels, or ground-plane footprints in metres), and `Box3`, a 3D box yawed about the
/// world z axis. Only the boxes and their own measures live here (layer 1); overlap algorithms
/// (intersection, IoU, GIoU, bird's-eye view) are free functions in `moth/geometry/box2.hpp` and
/// `moth/geometry/box3.hpp`, which include this header.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace moth {

/// An axis-aligned rectangle `[min, max]`. Image boxes use pixel coordinates (x right, y down),
/// with `min = (x1, y1)`, `max = (x2, y2)` as in the KITTI label format. An empty box has
/// `max < min` in some coordinate and zero area.
struct Box2 {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();

  /// From corner coordinates (x1, y1, x2, y2).
  [[nodiscard]] static Box2 from_corners(double x1, double y1, double x2, double y2) {
    return {Eigen::Vector2d(x1, y1), Eigen::Vector2d(x2, y2)};
  }
  /// From a centre and a (width, height).
  [[nodiscard]] static Box2 from_centre_size(const Eigen::Vector2d& c, const Eigen::Vector2d& s) {
    return {c - 0.5 * s, c + 0.5 * s};
  }
  [[nodiscard]] Eigen::Vector2d centre() const { return 0.5 * (min + max); }
  [[nodiscard]] Eigen::Vector2d size() const { return (max - min).cwiseMax(0.0); }
  [[nodiscard]] double width() const { return std::max(0.0, max.x() - min.x()); }
  [[nodiscard]] double height() const { return std::max(0.0, max.y() - min.y()); }
  [[nodiscard]] double area() const { return width() * height(); }
  [[nodiscard]] bool empty() const { return !(max.x() > min.x() && max.y() > min.y()); }
  [[nodiscard]] bool contains(const Eigen::Vector2d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  [[nodiscard]] bool all_finite() const { return min.allFinite() && max.allFinite(); }
  friend bool operator==(const Box2& a, const Box2& b) { return a.min == b.min && a.max == b.max; }
};

/// A box with centre `centre` (metres, the geometric centre, not the bottom), extents
/// `size = (length, width, height)` along its own x (heading), y and z axes, and heading `yaw`
/// (radians, about +z, counter-clockwise seen from above). `yaw = 0` gives an axis-aligned box.
struct Box3 {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double yaw = 0.0;

  [[nodiscard]] double volume() const {
    return std::max(0.0, size.x()) * std::max(0.0, size.y()) * std::max(0.0, size.z());
  }
  [[nodiscard]] double bottom() const { return centre.z() - 0.5 * size.z(); }
  [[nodiscard]] double top() const { return centre.z() + 0.5 * size.z(); }
  [[nodiscard]] bool all_finite() const {
    return centre.allFinite() && size.allFinite() && std::isfinite(yaw);
  }
  /// The four footprint corners in the xy plane, counter-clockwise.
  [[nodiscard]] std::array<Eigen::Vector2d, 4> footprint() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const Eigen::Vector2d ax(c * 0.5 * size.x(), s * 0.5 * size.x());
    const Eigen::Vector2d ay(-s * 0.5 * size.y(), c * 0.5 * size.y());
    const Eigen::Vector2d o = centre.head<2>();
    return {o + ax + ay, o - ax + ay, o - ax - ay, o + ax - ay};
  }
  /// True when `p` lies inside or on the boundary of the box.
  [[nodiscard]] bool contains(const Eigen::Vector3d& p, double eps = 1e-9) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const Eigen::Vector3d d = p - centre;
    const double lx = c * d.x() + s * d.y();
    const double ly = -s * d.x() + c * d.y();
    return std::abs(lx) <= 0.5 * size.x() + eps && std::abs(ly) <= 0.5 * size.y() + eps &&
           std::abs(d.z()) <= 0.5 * size.z() + eps;
  }
  /// The eight corners: footprint at the bottom, then at the top.
  [[nodiscard]] std::array<Eigen::Vector3d, 8> corners() const {
    const auto f = footprint();
    std::array<Eigen::Vector3d, 8> out;
    for (int i = 0; i < 4; ++i) {
      out[i] = Eigen::Vector3d(f[i].x(), f[i].y(), bottom());
      out[i + 4] = Eigen::Vector3d(f[i].x(), f[i].y(), top());
    }
    return out;
  }
};

}  // namespace moth
