#pragma once
/// \file
/// Overlap of axis-aligned 2D boxes: intersection, IoU and generalised IoU. The `Box2` value
/// type itself is in `moth/core/box.hpp` (included here), so detections and tracks carry it
/// without depending on this layer.

#include <Eigen/Core>
#include <algorithm>

#include "moth/core/box.hpp"

namespace moth {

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
