#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "moth/sim/ground_truth.hpp"
#include "moth/sim/scenarios.hpp"

namespace {

using namespace moth::sim;
using Eigen::Vector3d;
using moth::Timestamp;

Timestamp at(double s) { return Timestamp::from_seconds(s); }

TEST(SimActors, PeopleAreBetween150And190TallWithFeetOnTheFloor) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Scenario sc = multi_person_room({.seed = seed, .people = 3, .duration = 10});
    for (double t = 0.0; t <= 10.0; t += 0.37) {
      const auto gt = ground_truth(sc.world, at(t));
      ASSERT_EQ(gt.size(), 3u);
      for (const auto& g : gt) {
        const auto* any = sc.world.find(g.id);
        ASSERT_NE(any, nullptr);
        const double h = std::get<Person>(*any).params().height;
        EXPECT_GE(h, 1.5);
        EXPECT_LE(h, 1.9);
        EXPECT_NEAR(g.box.bottom(), 0.0, 1e-9) << "stance foot must touch the floor";
        EXPECT_LE(g.box.size.z(), h + 1e-9);
        EXPECT_GE(g.box.size.z(), h - 0.06);
        EXPECT_GE(g.box.size.z(), 1.5 - 0.06);
        EXPECT_GT(g.box.size.x(), 0.15);
        EXPECT_LT(g.box.size.y(), 0.8);
        EXPECT_EQ(g.class_id, moth::classes::kPerson);
      }
    }
  }
}

TEST(SimActors, PersonGaitAndPathAgree) {
  PersonParams pp;
  pp.path.waypoints = {{{0, 0}, 0.0}, {{4, 0}, 2.0}, {{4, 3}, 0.0}};
  pp.path.speed = 1.0;
  const Person p(pp);
  // Moving: body velocity is the walking speed along the segment; limbs swing.
  auto g = truth_of(p, at(1.3));
  ASSERT_TRUE(g);
  EXPECT_NEAR((g->velocity - Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(g->centre.y(), 0.0, 0.05);
  EXPECT_NEAR(g->centre.x(), 1.3, 0.3);
  // Standing at the second waypoint for 2 s: zero velocity, no swing, full height.
  for (double t : {4.1, 5.0, 5.9}) {
    g = truth_of(p, at(t));
    EXPECT_NEAR(g->velocity.norm(), 0.0, 1e-12);
    EXPECT_NEAR(g->box.size.z(), 1.75, 1e-9);
    EXPECT_NEAR(g->centre.x(), 4.0, 0.15);
  }
  // Heading turns smoothly: no jump larger than the turn rate allows.
  double prev = p.heading(at(0.0));
  for (double t = 0.01; t < 9.0; t += 0.01) {
    const double h = p.heading(at(t));
    EXPECT_LT(std::abs(moth::wrap_angle(h - prev)), 0.05) << "t = " << t;
    prev = h;
  }
  EXPECT_NEAR(p.heading(at(8.5)), 3.14159265358979323846 / 2, 1e-9);
}

TEST(SimActors, BallBouncesLosesEnergyAndStops) {
  BallParams bp;
  bp.position = Vector3d(0, 0, 1.5);
  bp.velocity = Vector3d(2, 1, 3);
  bp.throw_time = 1.0;
  const Ball b(bp);
  EXPECT_FALSE(b.present(at(0.5)));
  EXPECT_GE(b.bounces(), 2);
  // Never below the floor; apex heights between impacts strictly decrease.
  std::vector<double> apexes;
  double prev_vz = 1.0, max_z = 0.0;
  for (double t = 1.0; t < b.rest_time() + 1.0; t += 1e-3) {
    const Vector3d c = b.centre(at(t));
    EXPECT_GE(c.z(), bp.radius - 1e-9);
    const double vz = b.velocity(at(t)).z();
    max_z = std::max(max_z, c.z());
    if (prev_vz > 0.0 && vz <= 0.0) apexes.push_back(c.z());
    prev_vz = vz;
  }
  ASSERT_GE(apexes.size(), 2u);
  for (std::size_t i = 1; i < apexes.size(); ++i) EXPECT_LT(apexes[i], apexes[i - 1]);
  EXPECT_NEAR(apexes[0], 1.5 + 9.0 / (2 * 9.81), 1e-3);  // first apex: z0 + vz²/2g
  // At rest: on the floor, zero velocity, stays put.
  const Vector3d rest = b.centre(at(b.rest_time() + 0.1));
  EXPECT_NEAR(rest.z(), bp.radius, 1e-9);
  EXPECT_EQ(b.velocity(at(b.rest_time() + 0.1)).norm(), 0.0);
  EXPECT_EQ(b.centre(at(b.rest_time() + 50.0)), rest);
  // Velocity is the derivative of the position during flight.
  const double t = 1.2, h = 1e-5;
  const Vector3d fd = (b.centre(at(t + h)) - b.centre(at(t - h))) / (2 * h);
  EXPECT_NEAR((fd - b.velocity(at(t))).norm(), 0.0, 1e-3);
}

TEST(SimActors, DroneIsQuadrotorSizedAndVelocityIsExact) {
  DroneParams dp;
  const Drone d(dp);
  for (double t = 0.0; t < 20.0; t += 1.3) {
    const auto g = truth_of(d, at(t));
    ASSERT_TRUE(g);
    EXPECT_GE(g->box.size.head<2>().maxCoeff(), 0.25);
    EXPECT_LE(g->box.size.head<2>().norm(), 0.55);
    EXPECT_LT(g->box.size.z(), 0.15);
    const double h = 1e-5;
    const Vector3d fd = (d.position(at(t + h)) - d.position(at(t - h))) / (2 * h);
    EXPECT_NEAR((fd - g->velocity).norm(), 0.0, 1e-4);
    EXPECT_TRUE(g->box.contains(d.position(at(t)), 1e-9));
  }
}

TEST(SimActors, RobotArmMovesSmoothlyOnAFixedBase) {
  RobotArmParams ap;
  ap.base = Vector3d(1, 2, 0);
  const RobotArm arm(ap);
  Vector3d prev_tip = arm.tip(at(0.0));
  std::vector<Shape> parts;
  double travelled = 0.0;
  for (double t = 0.01; t < 20.0; t += 0.01) {
    const Vector3d tip = arm.tip(at(t));
    EXPECT_LT((tip - prev_tip).norm(), 0.05) << "joint motion must be smooth";
    travelled += (tip - prev_tip).norm();
    prev_tip = tip;
  }
  EXPECT_GT(travelled, 2.0);
  for (double t : {0.0, 3.0, 11.0}) {
    parts.clear();
    arm.parts(at(t), parts);
    ASSERT_FALSE(parts.empty());
    const auto& base = std::get<Cylinder>(parts.front());
    EXPECT_EQ(base.axis_x, 1.0);
    EXPECT_EQ(base.axis_y, 2.0);
    const auto g = truth_of(arm, at(t));
    EXPECT_TRUE(g->box.contains(arm.tip(at(t)), 1e-9));
    EXPECT_NEAR(g->box.bottom(), 0.0, 1e-9);
    // No exact velocity: central difference of the box centre, consistent with a wider one.
    const auto a = truth_of(arm, at(t - 0.02)), b = truth_of(arm, at(t + 0.02));
    EXPECT_NEAR((g->velocity - (b->centre - a->centre) / 0.04).norm(), 0.0, 0.02);
  }
}

TEST(SimActors, InvalidParametersThrow) {
  PersonParams pp;
  pp.path.waypoints = {{{0, 0}, 0}, {{1, 0}, 0}};
  pp.height = 2.1;
  EXPECT_THROW(Person{pp}, moth::InvalidArgument);
  pp.height = 1.7;
  pp.path.waypoints.pop_back();
  EXPECT_THROW(Person{pp}, moth::InvalidArgument);
  pp.path.waypoints = {{{0, 0}, 0}, {{0, 0}, 0}};
  EXPECT_THROW(Person{pp}, moth::InvalidArgument);
  BallParams bp;
  bp.position.z() = 0.05;  // below floor + radius
  EXPECT_THROW(Ball{bp}, moth::InvalidArgument);
  bp = BallParams{};
  bp.restitution = 1.2;
  EXPECT_THROW(Ball{bp}, moth::InvalidArgument);
  DroneParams dp;
  dp.span = 5.0;
  EXPECT_THROW(Drone{dp}, moth::InvalidArgument);
  RobotArmParams ap;
  ap.upper_length = -1.0;
  EXPECT_THROW(RobotArm{ap}, moth::InvalidArgument);
  try {
    pp.path.waypoints = {{{0, 0}, 0}, {{1, 0}, 0}};
    pp.height = 1.2;
    Person bad(pp);
    FAIL() << "no throw";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("height"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1.2"), std::string::npos) << e.what();
  }
}

}  // namespace
