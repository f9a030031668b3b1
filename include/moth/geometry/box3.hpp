#pragma once
/// \file
/// Oriented 3D boxes that rotate about the world z axis only (yawed boxes): exact intersection
/// volume, IoU, bird's-eye-view IoU and generalised IoU. The `Box3` value type itself is in
/// `moth/core/box.hpp` (included here), so detections and tracks carry it without depending on
/// this layer.
///
/// Exactness: a yawed box is a prism, so the intersection of two of them is the intersection of
/// their ground-plane footprints (two convex quadrilaterals, clipped exactly with
/// Sutherland–Hodgman) times the overlap of their z intervals. No sampling or approximation.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "moth/core/box.hpp"

namespace moth {

namespace detail {

/// A convex polygon of at most `kMax` vertices, counter-clockwise.
struct ConvexPolygon {
  static constexpr int kMax = 16;
  std::array<Eigen::Vector2d, kMax> v;
  int n = 0;
};

[[nodiscard]] inline double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

[[nodiscard]] inline double polygon_area(const ConvexPolygon& p) {
  double a = 0.0;
  for (int i = 0; i < p.n; ++i) a += cross2(p.v[i], p.v[(i + 1) % p.n]);
  return 0.5 * std::abs(a);
}

/// Sutherland–Hodgman: clips convex `subject` by convex counter-clockwise `clip`.
[[nodiscard]] inline ConvexPolygon clip_convex(const ConvexPolygon& subject,
                                               const std::array<Eigen::Vector2d, 4>& clip) {
  ConvexPolygon out = subject;
  for (int e = 0; e < 4 && out.n > 0; ++e) {
    const Eigen::Vector2d a = clip[e];
    const Eigen::Vector2d b = clip[(e + 1) % 4];
    const Eigen::Vector2d ab = b - a;
    ConvexPolygon in = out;
    out.n = 0;
    for (int i = 0; i < in.n; ++i) {
      const Eigen::Vector2d& p = in.v[i];
      const Eigen::Vector2d& q = in.v[(i + 1) % in.n];
      const double sp = cross2(ab, p - a);
      const double sq = cross2(ab, q - a);
      // A vertex on the edge line counts as inside, so shared edges do not lose area.
      if (sp >= 0.0) out.v[out.n++] = p;
      if ((sp >= 0.0) != (sq >= 0.0)) {
        const double t = sp / (sp - sq);
        out.v[out.n++] = p + t * (q - p);
      }
      if (out.n >= ConvexPolygon::kMax - 1) break;  // cannot happen for two quadrilaterals
    }
  }
  return out;
}

/// Area of the convex hull of a set of 2D points (Andrew's monotone chain).
template <std::size_t N>
[[nodiscard]] double convex_hull_area(std::array<Eigen::Vector2d, N> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::array<Eigen::Vector2d, 2 * N> h;
  int k = 0;
  for (std::size_t i = 0; i < N; ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (int i = static_cast<int>(N) - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  double a = 0.0;
  for (int i = 0; i + 1 < k; ++i) a += cross2(h[i], h[i + 1]);
  return 0.5 * std::abs(a);
}

}  // namespace detail

/// Exact area of the overlap of the two footprints (bird's-eye view), square metres.
[[nodiscard]] inline double footprint_intersection_area(const Box3& a, const Box3& b) {
  if (a.size.head<2>().minCoeff() <= 0.0 || b.size.head<2>().minCoeff() <= 0.0) return 0.0;
  detail::ConvexPolygon p;
  const auto fa = a.footprint();
  for (const auto& c : fa) p.v[p.n++] = c;
  return detail::polygon_area(detail::clip_convex(p, b.footprint()));
}

/// Exact intersection volume of two yawed boxes, cubic metres.
[[nodiscard]] inline double intersection_volume(const Box3& a, const Box3& b) {
  const double dz = std::min(a.top(), b.top()) - std::max(a.bottom(), b.bottom());
  if (!(dz > 0.0)) return 0.0;
  return footprint_intersection_area(a, b) * dz;
}

/// Exact 3D intersection over union in [0, 1]; 0 when both boxes have no volume.
[[nodiscard]] inline double iou(const Box3& a, const Box3& b) {
  const double inter = intersection_volume(a, b);
  const double uni = a.volume() + b.volume() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

/// Bird's-eye-view IoU of the footprints in [0, 1].
[[nodiscard]] inline double iou_bev(const Box3& a, const Box3& b) {
  const double inter = footprint_intersection_area(a, b);
  const double uni = a.size.x() * a.size.y() + b.size.x() * b.size.y() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

/// Generalised 3D IoU in [-1, 1] with the enclosing volume taken as the convex hull of both
/// footprints times the union of the z intervals (the definition AB3DMOT uses for `giou_3d`).
[[nodiscard]] inline double giou(const Box3& a, const Box3& b) {
  const double inter = intersection_volume(a, b);
  const double uni = a.volume() + b.volume() - inter;
  std::array<Eigen::Vector2d, 8> pts;
  const auto fa = a.footprint();
  const auto fb = b.footprint();
  std::copy(fa.begin(), fa.end(), pts.begin());
  std::copy(fb.begin(), fb.end(), pts.begin() + 4);
  const double hz = std::max(a.top(), b.top()) - std::min(a.bottom(), b.bottom());
  const double c = detail::convex_hull_area(pts) * hz;
  if (!(c > 0.0)) return 0.0;
  const double i = uni > 0.0 ? inter / uni : 0.0;
  return i - (c - uni) / c;
}

}  // namespace moth
