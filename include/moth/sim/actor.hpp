#pragma once
/// \file
/// The `Actor` concept: anything that moves through the simulated world with a known shape.

#include <concepts>
#include <cstdint>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/core/types.hpp"
#include "moth/sim/shapes.hpp"

namespace moth::sim {

/// Identifier of an actor in a world; actors have ids ≥ 1 (label images use 0 for static
/// structure and negative values for "no return").
using ActorId = std::int32_t;

/// A moving object of the simulated world with ground truth.
///
/// - `id()`: its `ActorId` (≥ 1), `class_id()`: its `moth::classes` label;
/// - `present(t)`: whether it exists at time `t` (people may appear and vanish);
/// - `parts(t, out)`: appends its solid parts at `t` in world coordinates;
/// - `heading(t)`: yaw (rad) of its ground-truth box at `t`.
///
/// Shapes must be deterministic functions of time: the same `t` always gives the same parts.
template <class A>
concept Actor = requires(const A& a, Timestamp t, std::vector<Shape>& out) {
  { a.id() } -> std::convertible_to<ActorId>;
  { a.class_id() } -> std::convertible_to<ClassId>;
  { a.present(t) } -> std::convertible_to<bool>;
  a.parts(t, out);
  { a.heading(t) } -> std::convertible_to<double>;
};

namespace detail {
/// Throws unless `id ≥ 1`.
inline void require_actor_id(const char* who, ActorId id) {
  if (id < 1) raise_invalid(who, ".id = ", id, " must be >= 1");
}
}  // namespace detail

}  // namespace moth::sim
