#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "moth/sim/random.hpp"
#include "moth/sim/scenarios.hpp"
#include "moth/sim/world.hpp"

namespace {

using namespace moth::sim;
using Eigen::Vector3d;
using moth::Timestamp;

TEST(SimWorld, NearestSurfaceWinsAndCarriesItsSource) {
  World w;
  const auto floor = w.add_static(Plane{Vector3d::Zero(), Vector3d::UnitZ()});
  const auto far_wall = w.add_static(moth::Box3{Vector3d(5, 0, 1), Vector3d(0.2, 4, 2), 0.0});
  const auto glass = w.add_static(moth::Box3{Vector3d(3, 2, 1), Vector3d(0.02, 1, 2), 0.0}, Material::kGlass);
  BallParams bp;
  bp.id = 7;
  bp.position = Vector3d(2.0, 0.0, 1.0);
  bp.velocity = Vector3d::Zero();
  bp.radius = 0.2;
  w.add_actor(Ball(bp));
  const Timestamp t = Timestamp::from_seconds(0.0);

  auto h = w.cast(Vector3d(0, 0, 1), Vector3d::UnitX(), 10.0, t);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->actor, 7);
  EXPECT_EQ(h->class_id, moth::classes::kBall);
  EXPECT_TRUE(h->is_actor());
  EXPECT_NEAR(h->distance, 1.8, 1e-9);

  h = w.cast(Vector3d(0, 0.5, 1), Vector3d::UnitX(), 10.0, t);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->static_id, far_wall);
  EXPECT_EQ(h->actor, 0);
  EXPECT_NEAR(h->distance, 4.9, 1e-9);
  EXPECT_FALSE(w.cast(Vector3d(0, 0.5, 1), Vector3d::UnitX(), 4.0, t)) << "max_range ignored";

  h = w.cast(Vector3d(0, 2, 1), Vector3d::UnitX(), 10.0, t);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->static_id, glass);
  EXPECT_EQ(h->material, Material::kGlass);

  h = w.cast(Vector3d(0, 0, 1), Vector3d(1, 0, -1).normalized(), 10.0, t);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->static_id, floor);
  EXPECT_NEAR(h->point.z(), 0.0, 1e-12);
  EXPECT_FALSE(w.cast(Vector3d(0, 0, 1), Vector3d::UnitZ(), 10.0, t));
}

TEST(SimWorld, RejectsBadActorIds) {
  World w;
  PersonParams pp;
  pp.path.waypoints = {{{0, 0}, 0}, {{1, 0}, 0}};
  w.add_actor(Person(pp));
  EXPECT_THROW(w.add_actor(Person(pp)), moth::InvalidArgument);  // duplicate id 1
  pp.id = 0;
  EXPECT_THROW(w.add_actor(Person(pp)), moth::InvalidArgument);
}

// Property: culling by bounding spheres never changes the answer of a brute-force cast over
// every primitive.
TEST(SimWorld, CullingMatchesBruteForce) {
  const Scenario sc = multi_person_room({.seed = 3, .people = 4, .duration = 20});
  Rng r(8);
  for (double ts : {1.0, 7.5, 13.0}) {
    const Scene scene = sc.world.snapshot(Timestamp::from_seconds(ts));
    ASSERT_EQ(scene.actors().size(), 4u);
    int actor_hits = 0;
    for (int i = 0; i < 3000; ++i) {
      const Vector3d o(r.uniform(0.5, 9.5), r.uniform(0.5, 7.5), r.uniform(0.2, 2.5));
      // Aim at a random person half the time so that actors are exercised.
      Vector3d d;
      if (i % 2 == 0) {
        const auto& a = scene.actors()[static_cast<std::size_t>(i / 2) % scene.actors().size()];
        d = (a.box.centre + Vector3d(r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3), r.uniform(-0.9, 0.9)) - o).normalized();
      } else {
        d = Vector3d(r.normal(), r.normal(), r.normal()).normalized();
      }
      const auto fast = scene.cast(o, d, 30.0);
      std::optional<double> best;
      int best_actor = 0;
      const Ray ray{o, d};
      for (const auto& e : sc.world.statics()) {
        if (auto h = intersect(ray, e.shape, 1e-9, best.value_or(30.0))) best = h->t, best_actor = 0;
      }
      for (const auto& a : scene.actors()) {
        for (const auto& p : scene.parts(a)) {
          if (auto h = intersect(ray, p, 1e-9, best.value_or(30.0))) best = h->t, best_actor = a.id;
        }
      }
      ASSERT_EQ(fast.has_value(), best.has_value());
      if (!best) continue;
      EXPECT_NEAR(fast->distance, *best, 1e-9);
      EXPECT_EQ(fast->actor, best_actor);
      actor_hits += best_actor > 0;
    }
    EXPECT_GT(actor_hits, 300);
  }
}

TEST(SimWorld, AbsentActorsCastNothing) {
  const Scenario sc = hmd_study_scene();
  EXPECT_TRUE(sc.world.snapshot(Timestamp::from_seconds(10.0)).actors().empty());
  EXPECT_EQ(sc.world.snapshot(Timestamp::from_seconds(100.0)).actors().size(), 1u);
}

}  // namespace
