#pragma once
/// \file
/// Exact voxel traversal of a line segment (Amanatides & Woo, "A Fast Voxel Traversal Algorithm
/// for Ray Tracing", Eurographics 1987): visits, in order from `start` to `end`, every voxel of
/// the `voxel_of` grid that the segment passes through, each once, starting with the voxel of
/// `start` and ending with the voxel of `end`. This is the beam of the occupancy maps' inverse
/// sensor model.
///
/// Exactness: a voxel is visited iff the segment crosses its interior. Where the segment passes
/// exactly through an edge or corner of the grid (a measure-zero event for real data), one of
/// the voxels sharing it is visited, so that consecutive voxels always share a face (the walk is
/// 6-connected) and the walk always ends in the voxel of `end`.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <type_traits>

#include "moth/geometry/voxel_key.hpp"

namespace moth {

/// Calls `visit(const VoxelKey&)` for each voxel on the segment `start → end` (metres), grid
/// edge `resolution` (metres, > 0). If `visit` returns `bool`, `false` stops the walk. Both points
/// must satisfy `voxel_in_range` (not checked here; the maps check). Returns the number of voxels
/// visited.
template <class Scalar, class Visit>
std::int64_t traverse_voxels(const Eigen::Matrix<Scalar, 3, 1>& start, const Eigen::Matrix<Scalar, 3, 1>& end,
                             Scalar resolution, Visit&& visit) {
  // Double precision inside whatever the input: crossing parameters of long rays at fine
  // resolutions need it, and the walk costs a few additions a voxel either way.
  const double inv = 1.0 / static_cast<double>(resolution);
  const double s[3] = {static_cast<double>(start.x()) * inv, static_cast<double>(start.y()) * inv,
                       static_cast<double>(start.z()) * inv};
  const double e[3] = {static_cast<double>(end.x()) * inv, static_cast<double>(end.y()) * inv,
                       static_cast<double>(end.z()) * inv};
  std::int32_t cur[3], last[3], step[3];
  double t_max[3], t_delta[3];
  std::int64_t remaining = 0;
  // The first and last voxels are `voxel_of` in the caller's precision, so that the walk ends
  // exactly where a map computing the endpoint's key expects it.
  const VoxelKey first = voxel_of(start, resolution), final_key = voxel_of(end, resolution);
  const std::int32_t first_c[3] = {first.x, first.y, first.z}, last_c[3] = {final_key.x, final_key.y, final_key.z};
  for (int a = 0; a < 3; ++a) {
    cur[a] = first_c[a];
    last[a] = last_c[a];
    const double d = e[a] - s[a];
    step[a] = last[a] > cur[a] ? 1 : (last[a] < cur[a] ? -1 : 0);
    remaining += std::abs(static_cast<std::int64_t>(last[a]) - cur[a]);
    if (step[a] == 0) {
      t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
    } else {
      // Segment parameter t ∈ [0, 1] at the first boundary crossing along this axis, and between
      // crossings.
      const double boundary = static_cast<double>(step[a] > 0 ? cur[a] + 1 : cur[a]);
      t_max[a] = (boundary - s[a]) / d;
      t_delta[a] = static_cast<double>(step[a]) / d;
    }
  }
  auto call = [&](const VoxelKey& k) -> bool {
    if constexpr (std::is_same_v<std::invoke_result_t<Visit&, const VoxelKey&>, bool>) {
      return visit(k);
    } else {
      visit(k);
      return true;
    }
  };
  std::int64_t visited = 1;
  if (!call(VoxelKey{cur[0], cur[1], cur[2]})) return visited;
  // Exactly `remaining` face steps reach the end voxel; an axis that has arrived never steps
  // again, so rounding in t_max cannot walk past the end. The state lives in scalars updated
  // with selects (the axis sequence is unpredictable: branches would mispredict).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  const double dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
  std::int32_t cx = cur[0], cy = cur[1], cz = cur[2];
  for (; remaining > 0; --remaining) {
    // The axis with the nearest crossing; ties go to the lower axis.
    const bool bx = !(ty < tx) && !(tz < tx);
    const bool by = !bx && !(tz < ty);
    const bool bz = !bx && !by;
    cx += bx ? step[0] : 0;
    cy += by ? step[1] : 0;
    cz += bz ? step[2] : 0;
    tx = bx ? (cx == last[0] ? kInf : tx + dx) : tx;
    ty = by ? (cy == last[1] ? kInf : ty + dy) : ty;
    tz = bz ? (cz == last[2] ? kInf : tz + dz) : tz;
    ++visited;
    if (!call(VoxelKey{cx, cy, cz})) return visited;
  }
  return visited;
}

}  // namespace moth
