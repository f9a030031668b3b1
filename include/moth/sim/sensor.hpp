#pragma once
/// \file
/// The `RangeSensor` concept (sensor models are policies), label-image values, and ray-cast
/// visibility of actors from a sensor.

#include <Eigen/Core>
#include <concepts>
#include <cstdint>
#include <vector>

#include "moth/core/timestamp.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sim/actor.hpp"
#include "moth/sim/random.hpp"
#include "moth/sim/world.hpp"

namespace moth::sim {

/// Label of a pixel/point with no measurement (no surface, glass, out of range, dropout).
inline constexpr std::int32_t kLabelNone = -1;
/// Label of a measurement that mixes two surfaces (a flying pixel at a depth edge).
inline constexpr std::int32_t kLabelMixed = -2;
/// Label of a measurement on static structure. Actor measurements carry the `ActorId` (≥ 1).
inline constexpr std::int32_t kLabelStatic = 0;

/// A simulated range sensor:
/// - `s.render(scene, T_world_sensor, rng)` renders one frame of a `Scene` from the pose
///   `T_world_sensor` (the sensor's frame documented by the model), drawing noise from `rng`;
/// - `s.in_view(p_sensor)` says whether a point in the sensor frame (m) is inside its field of
///   view and range, which `visibility` uses.
template <class S>
concept RangeSensor = requires(const S& s, const Scene& scene, const Rigid3d& T_world_sensor,
                               Rng& rng, const Eigen::Vector3d& p_sensor) {
  s.render(scene, T_world_sensor, rng);
  { s.in_view(p_sensor) } -> std::convertible_to<bool>;
};

/// Renders `world` at time `t`: `sensor.render(world.snapshot(t), T_world_sensor, rng)`.
template <RangeSensor S, class W>
[[nodiscard]] auto render(const S& sensor, const W& world, const Rigid3d& T_world_sensor, Timestamp t, Rng& rng) {
  return sensor.render(world.snapshot(t), T_world_sensor, rng);
}

/// How much of an actor a sensor sees, by ray casting (not just the frustum): for each interior
/// sample point of the actor's parts that lies in the sensor's view, a ray from the sensor origin
/// towards it; the sample is visible when that ray's first surface is the actor itself (glass or
/// any other surface in front hides it).
struct Visibility {
  int samples = 0;   ///< Interior sample points of the actor.
  int in_view = 0;   ///< Of those, inside the field of view and range.
  int visible = 0;   ///< Of those, with an unobstructed line of sight.
  /// Visible fraction of all samples, in [0, 1].
  [[nodiscard]] double fraction() const noexcept {
    return samples > 0 ? static_cast<double>(visible) / samples : 0.0;
  }
  /// True when any sample is visible.
  [[nodiscard]] bool is_visible() const noexcept { return visible > 0; }
};

/// Visibility of actor `id` in `scene` from a sensor at `T_world_sensor`; all zero when the actor
/// is absent.
template <RangeSensor S>
[[nodiscard]] Visibility visibility(const Scene& scene, ActorId id, const S& sensor,
                                    const Rigid3d& T_world_sensor) {
  Visibility v;
  const Scene::ActorEntry* a = scene.find(id);
  if (a == nullptr) return v;
  std::vector<Eigen::Vector3d> samples;
  for (const auto& part : scene.parts(*a)) interior_points(part, samples);
  const Rigid3d T_sensor_world = T_world_sensor.inverse();
  const Eigen::Vector3d origin = T_world_sensor.translation();
  v.samples = static_cast<int>(samples.size());
  for (const auto& p : samples) {
    if (!sensor.in_view(T_sensor_world * p)) continue;
    ++v.in_view;
    const Eigen::Vector3d d = p - origin;
    const double dist = d.norm();
    if (dist <= 0.0) continue;
    const auto hit = scene.cast(origin, d / dist, dist + 1e-6);
    if (hit && hit->actor == id) ++v.visible;
  }
  return v;
}

}  // namespace moth::sim
