#pragma once
/// \file
/// A building-sized simulated scene for long runs (the soak run, `moth-soak`): a straight
/// corridor with rooms on both sides, furniture in each room, people walking in the corridor and
/// in the rooms (some leave their room and come back), and a head-mounted rig whose wearer walks
/// closed laps through the corridor and every room and ends where it started.
///
/// Layout (world frame, z-up, metres; the building spans [0, length] × [0, width]):
///
///       y ^   north rooms:  y ∈ [room_depth + corridor_width, width]
///         |   corridor:     y ∈ [room_depth, room_depth + corridor_width], x ∈ [0, length]
///         |   south rooms:  y ∈ [0, room_depth]
///         +------> x        room i spans x ∈ [i · room_length, (i + 1) · room_length]
///
/// Each room has a 1 m doorway into the corridor at its centre. Walls are split into pieces of
/// at most 2.5 m so that `snapshot_near` can leave out the ones a sensor cannot reach: the
/// simulator casts every ray against every static element of a `Scene`, and a building has
/// hundreds of them.
///
/// The wearer's lap: from the corridor in front of the first pair of doorways (x = half a room
/// length) into each south room (a loop inside, out again) and on east along the corridor, then
/// west through the north rooms and back to the start. Its speed is chosen so that a whole
/// number of laps fills the duration, so the rig comes back to where it started at the end (when
/// one lap fits at `max_wearer_speed`).
///
/// The lap is closed where it crosses the corridor between the first two rooms, as it crosses
/// between the last two at the east end, so that the junction of two laps is a stretch of walk
/// like any other. A start at the corridor's west end would add a spur walked out and back (3 m
/// to the end wall, a U-turn, 3 m back) at each junction only: there a short-range map (AHAT,
/// 4 m eviction) holds the whole corridor end seen both ways plus the room just left, some 10 %
/// more known voxels than anywhere else on the lap, and a run's first lap starts there with an
/// empty map, so only the later laps show it.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/sim/path.hpp"
#include "moth/sim/person.hpp"
#include "moth/sim/random.hpp"
#include "moth/sim/rig.hpp"
#include "moth/sim/scenarios.hpp"
#include "moth/sim/shapes.hpp"
#include "moth/sim/world.hpp"

namespace moth::sim {

/// Parameters of `building_walk`.
struct BuildingParams {
  std::uint64_t seed = kDefaultSeed;  ///< Furniture, people's walks.
  int rooms_per_side = 5;             ///< in [1, 20]
  double room_length = 8.0;           ///< Along x, m, in [5, 20].
  double room_depth = 8.0;            ///< Along y, m, in [5, 20].
  double corridor_width = 2.4;        ///< m, in [1.5, 6].
  double height = 2.8;                ///< Floor to ceiling, m, in [2.3, 5].
  int people = 10;                    ///< in [0, 64]
  /// Time the walks cover, s, in [1, 36000]: from 0 on, the wearer walks whole laps until then.
  double duration = 3600.0;
  double wearer_speed = 1.0;       ///< Nominal walking speed of the wearer, m/s, in [0.3, 2].
  double max_wearer_speed = 2.0;   ///< Fastest the wearer walks to fit one lap, m/s, in [0.3, 5].

  void validate() const {
    require_in_range("BuildingParams.rooms_per_side", rooms_per_side, 1, 20);
    require_in_range("BuildingParams.room_length", room_length, 5.0, 20.0);
    require_in_range("BuildingParams.room_depth", room_depth, 5.0, 20.0);
    require_in_range("BuildingParams.corridor_width", corridor_width, 1.5, 6.0);
    require_in_range("BuildingParams.height", height, 2.3, 5.0);
    require_in_range("BuildingParams.people", people, 0, 64);
    require_in_range("BuildingParams.duration", duration, 1.0, 36000.0);
    require_in_range("BuildingParams.wearer_speed", wearer_speed, 0.3, 2.0);
    require_in_range("BuildingParams.max_wearer_speed", max_wearer_speed, 0.3, 5.0);
  }
};

/// What `building_walk` builds.
struct Building {
  World world;                 ///< Walls, floor, ceiling, furniture and people (ids 1…n).
  HeadMountedRig rig;          ///< The wearer's headset (worn throughout).
  Eigen::Vector2d size = Eigen::Vector2d::Zero();  ///< The building spans [0, x] × [0, y], m.
  Eigen::Vector2d start = Eigen::Vector2d::Zero(); ///< Where each lap starts and ends, m.
  double lap_length = 0.0;     ///< m
  int laps = 0;                ///< Whole laps within the duration.
  double wearer_speed = 0.0;   ///< m/s, as chosen to fit the laps.
  /// Time the wearer is back at `start` after the last lap, s (≤ duration when the laps fit).
  double end_time = 0.0;
};

namespace detail {

/// Appends `p` unless it repeats the last point (paths reject repeated waypoints).
inline void push_waypoint(std::vector<Waypoint>& w, const Eigen::Vector2d& p, double pause = 0.0) {
  if (!w.empty() && (w.back().position - p).norm() < 1e-3) {
    w.back().pause += pause;
    return;
  }
  w.push_back({p, pause});
}

/// Walks `wps` at `speed` until past `until` (s), repeating them (back and forth when `bounce`).
inline PathParams repeat_walk(const std::vector<Waypoint>& wps, double speed, double until) {
  PathParams pp;
  pp.speed = speed;
  double t = 0.0;
  std::size_t i = 0;
  int dir = 1;
  while (t <= until + 10.0 || pp.waypoints.size() < 2) {
    const std::size_t before = pp.waypoints.size();
    const Eigen::Vector2d prev = before > 0 ? pp.waypoints.back().position : wps[i].position;
    push_waypoint(pp.waypoints, wps[i].position, wps[i].pause);
    t += (wps[i].position - prev).norm() / speed + wps[i].pause;
    if (wps.size() == 1) break;
    if (i + 1 == wps.size()) dir = -1;
    if (i == 0) dir = 1;
    i = static_cast<std::size_t>(static_cast<int>(i) + dir);
  }
  return pp;
}

}  // namespace detail

/// Builds the building, its people and the wearer's walk (see the file comment), deterministic
/// for equal parameters. Throws `InvalidArgument` for invalid parameters.
[[nodiscard]] inline Building building_walk(const BuildingParams& p) {
  p.validate();
  Rng rng(p.seed);
  const int n = p.rooms_per_side;
  const double L = n * p.room_length, D = p.room_depth, C = p.corridor_width, H = p.height;
  const double W = 2.0 * D + C, yc = D + 0.5 * C, t = 0.15;
  const double door = 1.0, door_h = 2.1;

  World world;
  world.add_static(Plane{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});
  world.add_static(Plane{Eigen::Vector3d(0.0, 0.0, H), -Eigen::Vector3d::UnitZ()});
  // An axis-aligned wall along x (horizontal) or y centred on `at`, from `a` to `b`, between
  // heights z0 and z1, in pieces of at most 2.5 m (see the file comment).
  auto wall = [&](bool along_x, double at, double a, double b, double z0, double z1) {
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a) / 2.5)));
    const double step = (b - a) / pieces;
    for (int k = 0; k < pieces; ++k) {
      const double m = a + (k + 0.5) * step;
      const Eigen::Vector3d centre = along_x ? Eigen::Vector3d(m, at, 0.5 * (z0 + z1))
                                             : Eigen::Vector3d(at, m, 0.5 * (z0 + z1));
      const Eigen::Vector3d size = along_x ? Eigen::Vector3d(step, t, z1 - z0)
                                           : Eigen::Vector3d(t, step, z1 - z0);
      world.add_static(Box3{centre, size, 0.0});
    }
  };
  // Outer walls.
  wall(true, -0.5 * t, -t, L + t, 0.0, H);
  wall(true, W + 0.5 * t, -t, L + t, 0.0, H);
  wall(false, -0.5 * t, 0.0, W, 0.0, H);
  wall(false, L + 0.5 * t, 0.0, W, 0.0, H);
  // Corridor walls with a doorway (and its lintel) per room, and the walls between rooms.
  for (const double y : {D, D + C}) {
    for (int i = 0; i < n; ++i) {
      const double x0 = i * p.room_length, x1 = x0 + p.room_length, xc = 0.5 * (x0 + x1);
      wall(true, y, x0, xc - 0.5 * door, 0.0, H);
      wall(true, y, xc + 0.5 * door, x1, 0.0, H);
      wall(true, y, xc - 0.5 * door, xc + 0.5 * door, door_h, H);
    }
  }
  for (int i = 1; i < n; ++i) {
    wall(false, i * p.room_length, 0.0, D - 0.5 * t, 0.0, H);
    wall(false, i * p.room_length, D + C + 0.5 * t, W, 0.0, H);
  }
  // Furniture along each room's outer wall and a side wall: a desk, a cabinet, a shelf.
  for (int side = 0; side < 2; ++side) {
    for (int i = 0; i < n; ++i) {
      const double x0 = i * p.room_length, x1 = x0 + p.room_length;
      const double outer = side == 0 ? 0.0 : W, inward = side == 0 ? 1.0 : -1.0;
      const double desk_x = rng.uniform(x0 + 1.5, x1 - 1.5);
      world.add_static(Box3{Eigen::Vector3d(desk_x, outer + inward * 0.5, 0.375),
                            Eigen::Vector3d(1.6, 0.8, 0.75), 0.0});
      const bool west = rng.uniform() < 0.5;
      const double cab_x = west ? x0 + 0.35 : x1 - 0.35;
      const double cab_y = outer + inward * rng.uniform(2.0, D - 2.5);
      world.add_static(Box3{Eigen::Vector3d(cab_x, cab_y, 0.9), Eigen::Vector3d(0.5, 1.2, 1.8), 0.0});
      // A bin beside the doorway (clear of the walk through it).
      const double xc = 0.5 * (x0 + x1), bin_x = rng.uniform() < 0.5 ? xc - rng.uniform(1.5, 3.0) : xc + rng.uniform(1.5, 3.0);
      world.add_static(Cylinder{bin_x, outer + inward * (D - 0.6), 0.0, 1.1, 0.25});
    }
  }

  // The wearer's lap (see the file comment): waypoints along the corridor's centre line, through
  // each doorway's centre, and a loop 1.5 m inside each room's walls; it starts and ends on the
  // corridor's centre line in front of the first rooms' doorways.
  std::vector<Waypoint> lap;
  const Eigen::Vector2d start(0.5 * p.room_length, yc);
  detail::push_waypoint(lap, start);
  auto visit = [&](int i, bool south) {
    const double xc = (i + 0.5) * p.room_length, s = south ? -1.0 : 1.0;
    const double near = south ? D - 1.0 : D + C + 1.0;         // just inside the doorway
    const double far = south ? 2.0 : W - 2.0;                  // short of the outer wall
    const double a = 0.5 * p.room_length - 1.5;
    detail::push_waypoint(lap, {xc, yc});
    detail::push_waypoint(lap, {xc, near});
    const double y_in = near + s * 1.5;
    if (south) {
      for (const Eigen::Vector2d& q : {Eigen::Vector2d(xc - a, y_in), Eigen::Vector2d(xc - a, far),
                                      Eigen::Vector2d(xc + a, far), Eigen::Vector2d(xc + a, y_in)})
        detail::push_waypoint(lap, q);
    } else {
      for (const Eigen::Vector2d& q : {Eigen::Vector2d(xc + a, y_in), Eigen::Vector2d(xc + a, far),
                                      Eigen::Vector2d(xc - a, far), Eigen::Vector2d(xc - a, y_in)})
        detail::push_waypoint(lap, q);
    }
    detail::push_waypoint(lap, {xc, near});
    detail::push_waypoint(lap, {xc, yc});
  };
  for (int i = 0; i < n; ++i) visit(i, true);
  for (int i = n - 1; i >= 0; --i) visit(i, false);
  detail::push_waypoint(lap, start);
  double lap_length = 0.0;
  for (std::size_t i = 1; i < lap.size(); ++i) lap_length += (lap[i].position - lap[i - 1].position).norm();

  const int laps = std::max(1, static_cast<int>(std::floor(p.duration * p.wearer_speed / lap_length + 0.5)));
  const double speed = std::clamp(laps * lap_length / p.duration, 0.3, p.max_wearer_speed);
  HeadMountedRigParams hp;
  hp.walk.speed = speed;
  hp.walk.start_time = 0.0;
  for (int k = 0; k < laps; ++k) {
    for (std::size_t i = k == 0 ? 0 : 1; i < lap.size(); ++i) detail::push_waypoint(hp.walk.waypoints, lap[i].position);
  }
  hp.put_down_time = std::numeric_limits<double>::infinity();

  // People: every third walks the corridor end to end and back, the others stay in a room
  // (random points 1.2 m inside its walls), now and then stepping out into the corridor.
  for (int k = 0; k < p.people; ++k) {
    PersonParams pp;
    pp.id = static_cast<ActorId>(k + 1);
    pp.height = rng.uniform(1.5, 1.9);
    const double speed_k = rng.uniform(0.7, 1.4);
    std::vector<Waypoint> wps;
    if (k % 3 == 0) {
      const double y = yc + rng.uniform(-0.4, 0.4);
      wps.push_back({{rng.uniform(0.8, 2.0), y}, rng.uniform(0.0, 3.0)});
      wps.push_back({{L - rng.uniform(0.8, 2.0), y}, rng.uniform(0.0, 3.0)});
    } else {
      const int room = static_cast<int>(rng.uniform() * 2 * n) % (2 * n);
      const bool south = room < n;
      const double x0 = (room % n) * p.room_length, xc = x0 + 0.5 * p.room_length;
      const double y0 = south ? 0.0 : D + C, y1 = south ? D : W;
      const double near = south ? D - 1.0 : D + C + 1.0;
      for (int w = 0; w < 24; ++w) {
        if (rng.uniform() < 0.15) {  // out into the corridor and back in
          wps.push_back({{xc, near}, 0.0});
          wps.push_back({{xc + rng.uniform(-2.0, 2.0), yc}, rng.uniform(0.0, 4.0)});
          wps.push_back({{xc, near}, 0.0});
        } else {
          wps.push_back({{rng.uniform(x0 + 1.2, x0 + p.room_length - 1.2), rng.uniform(y0 + 1.2, y1 - 1.2)},
                         rng.uniform() < 0.3 ? rng.uniform(0.5, 5.0) : 0.0});
        }
      }
    }
    pp.path = detail::repeat_walk(wps, speed_k, p.duration);
    world.add_actor(Person(pp));
  }

  Building b{std::move(world), HeadMountedRig(hp), Eigen::Vector2d(L, W), start, lap_length, laps, speed,
             laps * lap_length / speed};
  return b;
}

/// What a sensor can reach, for `snapshot_near`: its position, maximum range and, optionally,
/// a view cone enclosing its field of view.
struct SensorReach {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< Sensor position, world frame, m.
  double radius = 0.0;                                ///< Maximum range, m.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    ///< Unit viewing direction, world frame.
  /// Half-angle of a cone around `axis` that holds every pixel's ray, rad; ≥ π: no cone.
  double half_angle = 3.14159265358979323846;
};

/// The `SensorReach` of a pinhole depth camera at `T_world_sensor` (optical frame) with
/// maximum range `max_range` (m), image `width` × `height` and intrinsics `fx, fy, cx, cy`
/// (pixels): the cone through the image corners' rays.
[[nodiscard]] inline SensorReach pinhole_reach(const Rigid3d& T_world_sensor, double max_range, int width, int height,
                                               double fx, double fy, double cx, double cy) {
  double cos_min = 1.0;
  for (const double u : {-0.5, width - 0.5}) {
    for (const double v : {-0.5, height - 0.5}) {
      cos_min = std::min(cos_min, Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0).normalized().z());
    }
  }
  return {T_world_sensor.translation(), max_range, T_world_sensor.linear().col(2).normalized(), std::acos(cos_min)};
}

/// `world` at time `t` with only the static elements and actors whose bounding spheres `reach`
/// can touch (within its radius of its centre and inside its cone; planes always): what the
/// sensor can see, for a fraction of `world.snapshot(t)`'s ray-casting cost in a large scene.
/// Static ids are those of `world`.
template <Actor... Kinds>
[[nodiscard]] Scene snapshot_near(const BasicWorld<Kinds...>& world, Timestamp t, const SensorReach& reach) {
  Scene scene(t);
  const bool cone = reach.half_angle < 3.14159265358979323846;
  auto near = [&](const Shape& s) {
    const Sphere b = bounding_sphere(s);
    if (!(b.radius < detail::kInf)) return true;
    const Eigen::Vector3d d = b.centre - reach.centre;
    const double dist = d.norm();
    if (dist - b.radius > reach.radius) return false;
    if (!cone || dist <= b.radius) return true;
    // The sphere meets the cone when its centre lies within half_angle + asin(r / dist) of the
    // axis.
    const double angle = std::acos(std::clamp(d.dot(reach.axis) / dist, -1.0, 1.0));
    return angle - std::asin(b.radius / dist) <= reach.half_angle;
  };
  const auto& statics = world.statics();
  for (std::size_t i = 0; i < statics.size(); ++i) {
    if (near(statics[i].shape)) scene.add_static(statics[i], static_cast<std::int32_t>(i));
  }
  std::vector<Shape> parts;
  for (const auto& any : world.actors()) {
    std::visit(
        [&](const auto& a) {
          if (!a.present(t)) return;
          parts.clear();
          a.parts(t, parts);
          if (std::any_of(parts.begin(), parts.end(), near)) scene.add_actor(a.id(), a.class_id(), a.heading(t), parts);
        },
        any);
  }
  return scene;
}

}  // namespace moth::sim
