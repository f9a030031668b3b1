#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "moth/sim/random.hpp"
#include "moth/sim/shapes.hpp"

namespace {

using namespace moth::sim;
using Eigen::Vector3d;

Ray ray_to(const Vector3d& o, const Vector3d& d) { return Ray{o, d.normalized()}; }

TEST(SimShapes, AnalyticSphere) {
  const Sphere s{Vector3d(0, 0, 5), 1.0};
  auto h = intersect(ray_to({0, 0, 0}, {0, 0, 1}), s, 0.0, 100.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 4.0, 1e-12);
  EXPECT_NEAR((h->normal - Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  auto inside = intersect(ray_to({0, 0, 5}, {0, 0, 1}), s, 0.0, 100.0);  // exit
  ASSERT_TRUE(inside);
  EXPECT_NEAR(inside->t, 1.0, 1e-12);
  EXPECT_NEAR(inside->normal.z(), 1.0, 1e-12);
  EXPECT_FALSE(intersect(ray_to({0, 0, 0}, {0, 0, 1}), s, 0.0, 3.9));
  EXPECT_FALSE(intersect(ray_to({0, 2, 0}, {0, 0, 1}), s, 0.0, 100.0));
  EXPECT_FALSE(intersect(ray_to({0, 0, 0}, {0, 0, -1}), s, 0.0, 100.0));
}

TEST(SimShapes, AnalyticYawedBoxCylinderCapsuleEllipsoidPlane) {
  const double pi = 3.14159265358979323846;
  // A cube yawed 45° shows its vertical edge to a ray along +x.
  const moth::Box3 cube{Vector3d(3, 0, 0), Vector3d(2, 2, 2), pi / 4};
  auto hb = intersect(ray_to({0, 0, 0}, {1, 0, 0}), cube, 0.0, 10.0);
  ASSERT_TRUE(hb);
  EXPECT_NEAR(hb->t, 3.0 - std::sqrt(2.0), 1e-12);
  const moth::Box3 slab{Vector3d(0, 0, 2), Vector3d(1, 1, 1), 0.3};
  auto top = intersect(ray_to({0.1, 0.1, 5}, {0, 0, -1}), slab, 0.0, 10.0);
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->t, 2.5, 1e-12);
  EXPECT_NEAR(top->normal.z(), 1.0, 1e-12);

  const Cylinder cyl{2.0, 0.0, 0.0, 1.0, 0.5};
  auto side = intersect(ray_to({0, 0, 0.5}, {1, 0, 0}), cyl, 0.0, 10.0);
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->t, 1.5, 1e-12);
  EXPECT_NEAR(side->normal.x(), -1.0, 1e-12);
  auto cap = intersect(ray_to({2.1, 0, 3}, {0, 0, -1}), cyl, 0.0, 10.0);
  ASSERT_TRUE(cap);
  EXPECT_NEAR(cap->t, 2.0, 1e-12);
  EXPECT_NEAR(cap->normal.z(), 1.0, 1e-12);
  EXPECT_FALSE(intersect(ray_to({0, 0, 1.5}, {1, 0, 0}), cyl, 0.0, 10.0));  // passes above

  const Capsule capsule{Vector3d(0, 0, 0), Vector3d(0, 0, 1), 0.2};
  auto hc = intersect(ray_to({0, 0, 5}, {0, 0, -1}), capsule, 0.0, 10.0);
  ASSERT_TRUE(hc);
  EXPECT_NEAR(hc->t, 3.8, 1e-12);
  auto hs = intersect(ray_to({-3, 0, 0.5}, {1, 0, 0}), capsule, 0.0, 10.0);
  ASSERT_TRUE(hs);
  EXPECT_NEAR(hs->t, 2.8, 1e-12);
  // Slanted capsule: a ray perpendicular to its axis through the midpoint.
  const Capsule slanted{Vector3d(-1, -1, 0), Vector3d(1, 1, 0), 0.3};
  auto hsl = intersect(ray_to({0, 0, 4}, {0, 0, -1}), slanted, 0.0, 10.0);
  ASSERT_TRUE(hsl);
  EXPECT_NEAR(hsl->t, 3.7, 1e-12);

  // Yaw 90° turns the ellipsoid's local y semi-axis (2) onto world x.
  const Ellipsoid e{Vector3d::Zero(), Vector3d(1, 2, 3), pi / 2};
  auto he = intersect(ray_to({10, 0, 0}, {-1, 0, 0}), e, 0.0, 100.0);
  ASSERT_TRUE(he);
  EXPECT_NEAR(he->t, 8.0, 1e-12);
  EXPECT_NEAR(he->normal.x(), 1.0, 1e-9);
  auto hez = intersect(ray_to({0, 0, -10}, {0, 0, 1}), e, 0.0, 100.0);
  ASSERT_TRUE(hez);
  EXPECT_NEAR(hez->t, 7.0, 1e-12);

  const Plane floor{Vector3d::Zero(), Vector3d::UnitZ()};
  auto hp = intersect(ray_to({0, 0, 2}, {1, 0, -1}), floor, 0.0, 10.0);
  ASSERT_TRUE(hp);
  EXPECT_NEAR(hp->t, 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(intersect(ray_to({0, 0, 2}, {1, 0, 0}), floor, 0.0, 10.0));
  EXPECT_FALSE(intersect(ray_to({0, 0, 2}, {0, 0, 1}), floor, 0.0, 10.0));
}

/// Random solids of every kind near the origin.
Shape random_shape(Rng& r, int kind) {
  auto v = [&](double a) { return Vector3d(r.uniform(-a, a), r.uniform(-a, a), r.uniform(-a, a)); };
  switch (kind) {
    case 0: return Sphere{v(1.0), r.uniform(0.2, 1.0)};
    case 1: return Ellipsoid{v(1.0), Vector3d(r.uniform(0.2, 1), r.uniform(0.2, 1), r.uniform(0.2, 1)), r.uniform(-3, 3)};
    case 2: {
      const double z = r.uniform(-1, 0.5);
      return Cylinder{r.uniform(-1, 1), r.uniform(-1, 1), z, z + r.uniform(0.2, 1.5), r.uniform(0.1, 0.8)};
    }
    case 3: return Capsule{v(1.0), v(1.0), r.uniform(0.05, 0.5)};
    case 4: return moth::Box3{v(1.0), Vector3d(r.uniform(0.2, 2), r.uniform(0.2, 2), r.uniform(0.2, 2)), r.uniform(-3, 3)};
    default: return Plane{v(1.0), v(1.0).normalized()};
  }
}

// Property: against brute-force ray marching, the analytic first crossing is where the inside /
// outside state first changes; the hit point is on the surface; the normal points outward.
TEST(SimShapes, IntersectionMatchesRayMarching) {
  Rng r(2024);
  const double step = 2e-3, t_max = 8.0;
  int hits = 0;
  for (int kind = 0; kind < 6; ++kind) {
    for (int trial = 0; trial < 200; ++trial) {
      const Shape s = random_shape(r, kind);
      // Aim near the shape so that about half the rays hit.
      const Vector3d o(r.uniform(-4, 4), r.uniform(-4, 4), r.uniform(-4, 4));
      const Vector3d target(r.uniform(-1.2, 1.2), r.uniform(-1.2, 1.2), r.uniform(-1.2, 1.2));
      const Ray ray = ray_to(o, target - o);
      const auto h = intersect(ray, s, 0.0, t_max);
      const bool start_inside = contains(s, ray.origin);
      double t_bf = -1.0;
      for (double t = step; t <= t_max; t += step) {
        if (contains(s, ray.at(t)) != start_inside) {
          t_bf = t;
          break;
        }
      }
      if (!h) {
        EXPECT_LT(t_bf, 0.0) << "kind " << kind << " trial " << trial << ": marching found a crossing at " << t_bf;
        continue;
      }
      ++hits;
      if (t_bf >= 0.0) {
        EXPECT_NEAR(h->t, t_bf, step) << "kind " << kind << " trial " << trial;
      } else {
        // Marching may step over a chord shorter than the step; the analytic hit must then be
        // within one step of the ray's end or on such a sliver.
        EXPECT_TRUE(contains(s, ray.at(h->t + 1e-7)) != contains(s, ray.at(h->t - 1e-7)) || h->t > t_max - step);
      }
      const Vector3d p = ray.at(h->t);
      EXPECT_NE(contains(s, p + 1e-6 * h->normal), contains(s, p - 1e-6 * h->normal))
          << "kind " << kind << " trial " << trial << ": hit point not on the surface";
      EXPECT_FALSE(contains(s, p + 1e-6 * h->normal)) << "normal must point outward";
      EXPECT_NEAR(h->normal.norm(), 1.0, 1e-9);
    }
  }
  EXPECT_GT(hits, 300);
}

// Property: the support function bounds every interior point and is attained (tight box).
TEST(SimShapes, TightBoxContainsAndTouchesParts) {
  Rng r(11);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Shape> parts;
    const int n = 1 + static_cast<int>(r.uniform_index(4));
    for (int i = 0; i < n; ++i) parts.push_back(random_shape(r, static_cast<int>(r.uniform_index(5))));
    const double yaw = r.uniform(-3, 3);
    const moth::Box3 box = tight_box(parts, yaw);
    // Sample interior points by rejection in the bounding spheres.
    std::vector<Vector3d> inside;
    for (const auto& p : parts) {
      const Sphere b = bounding_sphere(p);
      for (int k = 0; k < 3000; ++k) {
        const Vector3d q = b.centre + b.radius * Vector3d(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1));
        if (contains(p, q)) inside.push_back(q);
      }
    }
    ASSERT_FALSE(inside.empty());
    const double c = std::cos(yaw), s = std::sin(yaw);
    const Vector3d axes[3] = {{c, s, 0}, {-s, c, 0}, {0, 0, 1}};
    for (int a = 0; a < 3; ++a) {
      double mx = -1e9, mn = 1e9;
      for (const auto& q : inside) {
        EXPECT_TRUE(box.contains(q, 1e-9));
        mx = std::max(mx, q.dot(axes[a]));
        mn = std::min(mn, q.dot(axes[a]));
      }
      const double lo = box.centre.dot(axes[a]) - 0.5 * box.size[a];
      const double hi = box.centre.dot(axes[a]) + 0.5 * box.size[a];
      EXPECT_NEAR(mx, hi, 0.1 * box.size[a]) << "box not tight";
      EXPECT_NEAR(mn, lo, 0.1 * box.size[a]) << "box not tight";
    }
  }
}

TEST(SimShapes, InteriorPointsAreInside) {
  Rng r(12);
  for (int trial = 0; trial < 200; ++trial) {
    const Shape s = random_shape(r, static_cast<int>(r.uniform_index(5)));
    std::vector<Vector3d> pts;
    interior_points(s, pts);
    ASSERT_FALSE(pts.empty());
    for (const auto& p : pts) EXPECT_TRUE(contains(s, p));
  }
}

}  // namespace
