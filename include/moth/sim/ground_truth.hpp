#pragma once
/// \file
/// Ground truth of a simulated world per instant: each present actor's id, class, box centre,
/// tight yawed box and velocity.

#include <Eigen/Core>
#include <optional>
#include <variant>
#include <vector>

#include "moth/core/timestamp.hpp"
#include "moth/core/types.hpp"
#include "moth/geometry/box3.hpp"
#include "moth/sim/actor.hpp"
#include "moth/sim/shapes.hpp"
#include "moth/sim/world.hpp"

namespace moth::sim {

/// One actor's ground truth at one instant (world frame).
struct ActorTruth {
  ActorId id = 0;
  ClassId class_id = kUnknownClass;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    ///< Centre of `box`, m.
  Box3 box;                                            ///< Tight yawed box around the shape.
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s (see `truth_of`).
};

/// Half-width of the central difference used for velocities of actors without an exact one.
inline constexpr Duration kTruthVelocityStep = Duration::from_ns(5'000'000);

/// Ground truth of actor `a` at `t`, or nullopt when it is not present. The velocity is the
/// actor's own `velocity(t)` when it has one (people: walking velocity; ball, drone: exact),
/// otherwise the central difference of the box centre over ±5 ms.
template <Actor A>
[[nodiscard]] std::optional<ActorTruth> truth_of(const A& a, Timestamp t) {
  if (!a.present(t)) return std::nullopt;
  std::vector<Shape> parts;
  auto box_at = [&](Timestamp s) {
    parts.clear();
    a.parts(s, parts);
    return tight_box(parts, a.heading(s));
  };
  ActorTruth out;
  out.id = a.id();
  out.class_id = a.class_id();
  out.box = box_at(t);
  out.centre = out.box.centre;
  if constexpr (requires { { a.velocity(t) } -> std::convertible_to<Eigen::Vector3d>; }) {
    out.velocity = a.velocity(t);
  } else {
    const Timestamp lo = t - kTruthVelocityStep, hi = t + kTruthVelocityStep;
    out.velocity = (box_at(hi).centre - box_at(lo).centre) / (hi - lo).seconds();
  }
  return out;
}

/// Ground truth of every actor present at `t`, in the world's actor order.
template <Actor... Kinds>
[[nodiscard]] std::vector<ActorTruth> ground_truth(const BasicWorld<Kinds...>& world, Timestamp t) {
  std::vector<ActorTruth> out;
  for (const auto& any : world.actors()) {
    std::visit([&](const auto& a) {
      if (auto g = truth_of(a, t)) out.push_back(*g);
    }, any);
  }
  return out;
}

}  // namespace moth::sim
