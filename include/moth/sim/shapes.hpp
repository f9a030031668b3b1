#pragma once
/// \file
/// Geometric primitives of the simulated world and their exact ray intersections.
///
/// All primitives are in world coordinates (metres, z up). Solids (sphere, ellipsoid, yawed box,
/// vertical cylinder with caps, capsule) are closed convex sets; `intersect` returns the first
/// crossing of the surface with parameter in [t_min, t_max] — the entry point, or the exit point
/// when the ray starts inside. `Plane` is an infinite two-sided plane. Normals are unit outward
/// normals (for a plane, its stored normal).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

#include "moth/geometry/box3.hpp"

namespace moth::sim {

/// A ray `origin + t · dir`, `t ≥ 0` metres; `dir` must be unit length.
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d dir = Eigen::Vector3d::UnitZ();
  [[nodiscard]] Eigen::Vector3d at(double t) const { return origin + t * dir; }
};

/// Where a ray meets a surface: ray parameter `t` (metres along a unit ray) and the unit outward
/// normal there.
struct SurfaceHit {
  double t = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

/// An infinite plane through `point` with unit `normal`; "inside" is the half-space behind it
/// (n·(p − point) ≤ 0). Floors and ceilings.
struct Plane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

/// A sphere: centre (m), radius (m).
struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// An ellipsoid with semi-axes `radii` (m) along its own x, y, z axes, rotated by `yaw` (rad)
/// about +z. Body parts of people.
struct Ellipsoid {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();
  double yaw = 0.0;
};

/// A vertical (z-aligned) solid cylinder with flat caps: axis through `(axis_x, axis_y)`,
/// spanning `z_min ≤ z ≤ z_max`, radius `radius` (m). Pillars, rotor discs, robot bases.
struct Cylinder {
  double axis_x = 0.0;
  double axis_y = 0.0;
  double z_min = 0.0;
  double z_max = 1.0;
  double radius = 0.1;
};

/// A capsule: all points within `radius` of the segment `a`–`b` (m), any orientation.
/// Limbs and robot-arm links.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::UnitZ();
  double radius = 0.05;
};

/// Any primitive. A yawed box is a `moth::Box3` (centre, size (l, w, h), yaw).
using Shape = std::variant<Plane, Sphere, Ellipsoid, Cylinder, Capsule, Box3>;

namespace detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// The parameter interval [t0, t1] over which a line lies inside a convex solid, with the outward
/// normals at both ends.
struct Span {
  double t0 = -kInf;
  double t1 = kInf;
  Eigen::Vector3d n0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d n1 = Eigen::Vector3d::Zero();
  [[nodiscard]] bool empty() const { return !(t0 <= t1); }
};

/// Narrows `s` by the slab lo ≤ o + t·d ≤ hi along a direction whose outward normals are ∓axis.
inline void clip_slab(Span& s, double o, double d, double lo, double hi, const Eigen::Vector3d& axis) {
  if (d == 0.0) {
    if (o < lo || o > hi) s.t0 = kInf, s.t1 = -kInf;
    return;
  }
  double ta = (lo - o) / d, tb = (hi - o) / d;
  Eigen::Vector3d na = -axis, nb = axis;
  if (ta > tb) std::swap(ta, tb), std::swap(na, nb);
  if (ta > s.t0) s.t0 = ta, s.n0 = na;
  if (tb < s.t1) s.t1 = tb, s.n1 = nb;
}

/// The first surface crossing of a span inside [t_min, t_max].
[[nodiscard]] inline std::optional<SurfaceHit> first_crossing(const Span& s, double t_min,
                                                              double t_max) {
  if (s.empty()) return std::nullopt;
  if (s.t0 >= t_min && s.t0 <= t_max) return SurfaceHit{s.t0, s.n0};
  if (s.t1 >= t_min && s.t1 <= t_max) return SurfaceHit{s.t1, s.n1};
  return std::nullopt;
}

/// Roots of a·t² + 2·b·t + c = 0 (a > 0), or an empty span.
[[nodiscard]] inline bool quadratic_span(double a, double b, double c, double& t0, double& t1) {
  const double disc = b * b - a * c;
  if (disc < 0.0 || a <= 0.0) return false;
  const double sq = std::sqrt(disc);
  // Numerically stable form: avoid cancelling b against sq.
  const double q = b > 0.0 ? -(b + sq) : -(b - sq);
  if (q == 0.0) {
    t0 = t1 = 0.0;
    return true;
  }
  t0 = q / a;
  t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

[[nodiscard]] inline Span span_of(const Ray& r, const Sphere& s) {
  Span out;
  const Eigen::Vector3d oc = r.origin - s.centre;
  double t0, t1;
  if (!quadratic_span(r.dir.squaredNorm(), oc.dot(r.dir), oc.squaredNorm() - s.radius * s.radius, t0, t1)) {
    out.t0 = kInf, out.t1 = -kInf;
    return out;
  }
  out.t0 = t0, out.t1 = t1;
  out.n0 = (r.at(t0) - s.centre).normalized();
  out.n1 = (r.at(t1) - s.centre).normalized();
  return out;
}

/// Rotation by −yaw about z (world → local).
[[nodiscard]] inline Eigen::Vector3d unyaw(const Eigen::Vector3d& v, double c, double s) {
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
}
[[nodiscard]] inline Eigen::Vector3d yawed(const Eigen::Vector3d& v, double c, double s) {
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

/// Ellipsoid span with its yaw's cosine and sine precomputed.
[[nodiscard]] inline Span span_of(const Ray& r, const Ellipsoid& e, double c, double s) {
  Span out;
  const Eigen::Vector3d inv = e.radii.cwiseInverse();
  const Eigen::Vector3d o = unyaw(r.origin - e.centre, c, s).cwiseProduct(inv);
  const Eigen::Vector3d d = unyaw(r.dir, c, s).cwiseProduct(inv);
  double t0, t1;
  if (!quadratic_span(d.squaredNorm(), o.dot(d), o.squaredNorm() - 1.0, t0, t1)) {
    out.t0 = kInf, out.t1 = -kInf;
    return out;
  }
  // Outward normal: gradient of |D⁻¹Rᵀ(p − c)|², i.e. R D⁻¹ (unit-sphere point).
  out.t0 = t0, out.t1 = t1;
  out.n0 = yawed((o + t0 * d).cwiseProduct(inv), c, s).normalized();
  out.n1 = yawed((o + t1 * d).cwiseProduct(inv), c, s).normalized();
  return out;
}

/// Yawed-box span (slab test in the box frame) with the yaw's cosine and sine precomputed.
[[nodiscard]] inline Span span_of(const Ray& r, const Box3& b, double c, double s) {
  Span out;
  const Eigen::Vector3d o = unyaw(r.origin - b.centre, c, s);
  const Eigen::Vector3d d = unyaw(r.dir, c, s);
  const Eigen::Vector3d h = 0.5 * b.size;
  clip_slab(out, o.x(), d.x(), -h.x(), h.x(), Eigen::Vector3d(c, s, 0.0));
  clip_slab(out, o.y(), d.y(), -h.y(), h.y(), Eigen::Vector3d(-s, c, 0.0));
  clip_slab(out, o.z(), d.z(), -h.z(), h.z(), Eigen::Vector3d::UnitZ());
  return out;
}

[[nodiscard]] inline Span span_of(const Ray& r, const Ellipsoid& e) {
  return span_of(r, e, std::cos(e.yaw), std::sin(e.yaw));
}
[[nodiscard]] inline Span span_of(const Ray& r, const Box3& b) {
  return span_of(r, b, std::cos(b.yaw), std::sin(b.yaw));
}

/// Span of the infinite cylinder of radius `radius` around the line through `a` with unit
/// direction `w`.
[[nodiscard]] inline Span infinite_cylinder_span(const Ray& r, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& w, double radius) {
  Span out;
  const Eigen::Vector3d o = r.origin - a;
  const Eigen::Vector3d op = o - o.dot(w) * w;
  const Eigen::Vector3d dp = r.dir - r.dir.dot(w) * w;
  const double aa = dp.squaredNorm();
  const double cc = op.squaredNorm() - radius * radius;
  if (aa < 1e-18) {  // parallel to the axis: inside everywhere or nowhere
    if (cc > 0.0) out.t0 = kInf, out.t1 = -kInf;
    return out;
  }
  double t0, t1;
  if (!quadratic_span(aa, op.dot(dp), cc, t0, t1)) {
    out.t0 = kInf, out.t1 = -kInf;
    return out;
  }
  out.t0 = t0, out.t1 = t1;
  out.n0 = (op + t0 * dp).normalized();
  out.n1 = (op + t1 * dp).normalized();
  return out;
}

[[nodiscard]] inline Span span_of(const Ray& r, const Cylinder& cy) {
  const Eigen::Vector3d a(cy.axis_x, cy.axis_y, 0.0);
  Span out = infinite_cylinder_span(r, a, Eigen::Vector3d::UnitZ(), cy.radius);
  if (out.empty()) return out;
  clip_slab(out, r.origin.z(), r.dir.z(), cy.z_min, cy.z_max, Eigen::Vector3d::UnitZ());
  return out;
}

[[nodiscard]] inline Span span_of(const Ray& r, const Capsule& cap) {
  // A capsule is convex, so its span is the hull of the spans of its three convex pieces.
  Span out;
  out.t0 = kInf, out.t1 = -kInf;
  auto merge = [&out](const Span& s) {
    if (s.empty()) return;
    if (s.t0 < out.t0) out.t0 = s.t0, out.n0 = s.n0;
    if (s.t1 > out.t1) out.t1 = s.t1, out.n1 = s.n1;
  };
  merge(span_of(r, Sphere{cap.a, cap.radius}));
  merge(span_of(r, Sphere{cap.b, cap.radius}));
  const Eigen::Vector3d ab = cap.b - cap.a;
  const double len = ab.norm();
  if (len > 0.0) {
    const Eigen::Vector3d w = ab / len;
    Span body = infinite_cylinder_span(r, cap.a, w, cap.radius);
    if (!body.empty()) {
      // Clip to the segment's extent; the caps are the spheres, so the slab ends get no normal.
      Span slab;
      clip_slab(slab, (r.origin - cap.a).dot(w), r.dir.dot(w), 0.0, len, w);
      if (slab.t0 > body.t0) body.t0 = slab.t0;
      if (slab.t1 < body.t1) body.t1 = slab.t1;
      merge(body);
    }
  }
  return out;
}

/// The trigonometry of a primitive's yaw, computed once per snapshot instead of once per ray.
struct YawCache {
  double c = 1.0;
  double s = 0.0;
};
[[nodiscard]] inline YawCache yaw_cache(const Shape& shape) {
  double yaw = 0.0;
  if (const auto* b = std::get_if<Box3>(&shape)) yaw = b->yaw;
  if (const auto* e = std::get_if<Ellipsoid>(&shape)) yaw = e->yaw;
  return {std::cos(yaw), std::sin(yaw)};
}

}  // namespace detail

/// First crossing of `ray` with a plane in [t_min, t_max]; rays parallel to it never hit.
[[nodiscard]] inline std::optional<SurfaceHit> intersect(const Ray& ray, const Plane& p,
                                                         double t_min, double t_max) {
  const double denom = p.normal.dot(ray.dir);
  if (denom == 0.0) return std::nullopt;
  const double t = p.normal.dot(p.point - ray.origin) / denom;
  if (!(t >= t_min && t <= t_max)) return std::nullopt;
  return SurfaceHit{t, p.normal};
}

/// First crossing of `ray` with a solid primitive's surface in [t_min, t_max].
template <class Solid>
  requires(!std::is_same_v<Solid, Plane> && !std::is_same_v<Solid, Shape>)
[[nodiscard]] std::optional<SurfaceHit> intersect(const Ray& ray, const Solid& s, double t_min,
                                                  double t_max) {
  return detail::first_crossing(detail::span_of(ray, s), t_min, t_max);
}

/// First crossing of `ray` with any primitive in [t_min, t_max].
[[nodiscard]] inline std::optional<SurfaceHit> intersect(const Ray& ray, const Shape& shape,
                                                         double t_min, double t_max) {
  return std::visit([&](const auto& s) { return intersect(ray, s, t_min, t_max); }, shape);
}

namespace detail {
/// `intersect` with the yaw's trigonometry taken from `yc` (must be `yaw_cache(shape)`).
[[nodiscard]] inline std::optional<SurfaceHit> intersect_cached(const Ray& ray, const Shape& shape,
                                                                const YawCache& yc, double t_min,
                                                                double t_max) {
  if (const auto* b = std::get_if<Box3>(&shape)) return first_crossing(span_of(ray, *b, yc.c, yc.s), t_min, t_max);
  if (const auto* e = std::get_if<Ellipsoid>(&shape)) return first_crossing(span_of(ray, *e, yc.c, yc.s), t_min, t_max);
  return intersect(ray, shape, t_min, t_max);
}
}  // namespace detail

/// True when `p` lies in the closed solid (for a plane: on or behind it).
[[nodiscard]] inline bool contains(const Shape& shape, const Eigen::Vector3d& p) {
  struct Visitor {
    const Eigen::Vector3d& p;
    bool operator()(const Plane& s) const { return s.normal.dot(p - s.point) <= 0.0; }
    bool operator()(const Sphere& s) const { return (p - s.centre).squaredNorm() <= s.radius * s.radius; }
    bool operator()(const Ellipsoid& e) const {
      const Eigen::Vector3d l = detail::unyaw(p - e.centre, std::cos(e.yaw), std::sin(e.yaw));
      return l.cwiseQuotient(e.radii).squaredNorm() <= 1.0;
    }
    bool operator()(const Cylinder& c) const {
      const double dx = p.x() - c.axis_x, dy = p.y() - c.axis_y;
      return p.z() >= c.z_min && p.z() <= c.z_max && dx * dx + dy * dy <= c.radius * c.radius;
    }
    bool operator()(const Capsule& c) const {
      const Eigen::Vector3d ab = c.b - c.a;
      const double l2 = ab.squaredNorm();
      const double u = l2 > 0.0 ? std::clamp((p - c.a).dot(ab) / l2, 0.0, 1.0) : 0.0;
      return (p - (c.a + u * ab)).squaredNorm() <= c.radius * c.radius;
    }
    bool operator()(const Box3& b) const { return b.contains(p, 0.0); }
  };
  return std::visit(Visitor{p}, shape);
}

/// Support function h(u) = max over the solid of u·p (metres for unit `u`): the extent of the
/// solid along `u`. Infinite for a plane unless `u` is its normal direction. Gives exact tight
/// boxes of unions of parts.
[[nodiscard]] inline double support(const Shape& shape, const Eigen::Vector3d& u) {
  struct Visitor {
    const Eigen::Vector3d& u;
    double operator()(const Plane& s) const {
      const double along = u.dot(s.normal);
      if ((u - along * s.normal).squaredNorm() < 1e-24 && along > 0.0) return u.dot(s.point);
      return detail::kInf;
    }
    double operator()(const Sphere& s) const { return s.centre.dot(u) + s.radius * u.norm(); }
    double operator()(const Ellipsoid& e) const {
      const Eigen::Vector3d l = detail::unyaw(u, std::cos(e.yaw), std::sin(e.yaw));
      return e.centre.dot(u) + l.cwiseProduct(e.radii).norm();
    }
    double operator()(const Cylinder& c) const {
      return c.axis_x * u.x() + c.axis_y * u.y() + 0.5 * (c.z_min + c.z_max) * u.z() +
             c.radius * std::hypot(u.x(), u.y()) + 0.5 * (c.z_max - c.z_min) * std::abs(u.z());
    }
    double operator()(const Capsule& c) const {
      return std::max(c.a.dot(u), c.b.dot(u)) + c.radius * u.norm();
    }
    double operator()(const Box3& b) const {
      const Eigen::Vector3d l = detail::unyaw(u, std::cos(b.yaw), std::sin(b.yaw));
      return b.centre.dot(u) + 0.5 * l.cwiseAbs().dot(b.size);
    }
  };
  return std::visit(Visitor{u}, shape);
}

/// A sphere enclosing the solid (radius +∞ for a plane), for culling.
[[nodiscard]] inline Sphere bounding_sphere(const Shape& shape) {
  struct Visitor {
    Sphere operator()(const Plane& s) const { return {s.point, detail::kInf}; }
    Sphere operator()(const Sphere& s) const { return s; }
    Sphere operator()(const Ellipsoid& e) const { return {e.centre, e.radii.maxCoeff()}; }
    Sphere operator()(const Cylinder& c) const {
      return {Eigen::Vector3d(c.axis_x, c.axis_y, 0.5 * (c.z_min + c.z_max)),
              std::hypot(c.radius, 0.5 * (c.z_max - c.z_min))};
    }
    Sphere operator()(const Capsule& c) const {
      return {0.5 * (c.a + c.b), 0.5 * (c.b - c.a).norm() + c.radius};
    }
    Sphere operator()(const Box3& b) const { return {b.centre, 0.5 * b.size.norm()}; }
  };
  return std::visit(Visitor{}, shape);
}

/// Appends a few points strictly inside the solid (centre and points halfway to the surface along
/// its own axes), used to sample an actor's visibility. Planes add nothing.
inline void interior_points(const Shape& shape, std::vector<Eigen::Vector3d>& out) {
  struct Visitor {
    std::vector<Eigen::Vector3d>& out;
    void operator()(const Plane&) const {}
    void operator()(const Sphere& s) const { out.push_back(s.centre); }
    void operator()(const Ellipsoid& e) const {
      out.push_back(e.centre);
      const double c = std::cos(e.yaw), s = std::sin(e.yaw);
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        v[a] = 0.5 * e.radii[a];
        out.push_back(e.centre + detail::yawed(v, c, s));
        out.push_back(e.centre - detail::yawed(v, c, s));
      }
    }
    void operator()(const Cylinder& c) const {
      for (double f : {0.2, 0.5, 0.8}) {
        out.emplace_back(c.axis_x, c.axis_y, c.z_min + f * (c.z_max - c.z_min));
      }
    }
    void operator()(const Capsule& c) const {
      out.push_back(c.a);
      out.push_back(0.5 * (c.a + c.b));
      out.push_back(c.b);
    }
    void operator()(const Box3& b) const {
      out.push_back(b.centre);
      const double c = std::cos(b.yaw), s = std::sin(b.yaw);
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        v[a] = 0.25 * b.size[a];
        out.push_back(b.centre + detail::yawed(v, c, s));
        out.push_back(b.centre - detail::yawed(v, c, s));
      }
    }
  };
  std::visit(Visitor{out}, shape);
}

/// The tight box with heading `yaw` around a union of solids: exact, from support functions.
/// Empty input gives a zero box.
[[nodiscard]] inline Box3 tight_box(const std::vector<Shape>& parts, double yaw) {
  Box3 box;
  box.yaw = yaw;
  if (parts.empty()) return box;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d axes[3] = {{c, s, 0.0}, {-s, c, 0.0}, {0.0, 0.0, 1.0}};
  Eigen::Vector3d lo, hi, mid_local;
  for (int a = 0; a < 3; ++a) {
    double mx = -detail::kInf, mn = detail::kInf;
    for (const auto& p : parts) {
      mx = std::max(mx, support(p, axes[a]));
      mn = std::min(mn, -support(p, -axes[a]));
    }
    lo[a] = mn;
    hi[a] = mx;
  }
  box.size = hi - lo;
  mid_local = 0.5 * (hi + lo);
  box.centre = mid_local.x() * axes[0] + mid_local.y() * axes[1] + mid_local.z() * axes[2];
  return box;
}

}  // namespace moth::sim
