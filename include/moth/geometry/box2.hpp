#pragma once
/// \file
/// Axis-aligned 2D boxes: image boxes in pixels, or ground-plane footprints in metres.

#include <Eigen/Core>
#include <algorithm>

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

/// The overlap of two boxes (empty when they do not overlap).
[[nodiscard]] inline Box2 intersection(const Box2& a, const Box2& b) {
  return {a.min.cwiseMax(b.min), a.max.cwiseMin(b.max)};
}

/// Area of the overlap of two boxes.
[[nodiscard]] inline double intersection_area(const Box2& a, const Box2& b) {
  return intersection(a, b).area();
}

/// Intersection over union in [0, 1]; 0 when both boxes are empty.
[[nodiscard]] inline double iou(const Box2& a, const Box2& b) {
  const double inter = intersection_area(a, b);
  const double uni = a.area() + b.area() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

/// Generalised IoU (Rezatofighi et al., CVPR 2019) in [-1, 1]: IoU minus the fraction of the
/// smallest enclosing box not covered by the union.
[[nodiscard]] inline double giou(const Box2& a, const Box2& b) {
  const double inter = intersection_area(a, b);
  const double uni = a.area() + b.area() - inter;
  const Box2 hull{a.min.cwiseMin(b.min), a.max.cwiseMax(b.max)};
  const double c = hull.area();
  if (c <= 0.0) return 0.0;
  const double i = uni > 0.0 ? inter / uni : 0.0;
  return i - (c - uni) / c;
}

}  // namespace moth
