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
/// 6-connected) and the walk always ends in the voxel of `end`. The crossing parameters are set
/// up in double precision and then stepped in 2^-54 fixed point, so sums along a beam are exact
/// and a step is integer compares and selects. GCC still emits some of the selects as branches;
/// a mask-only step was slower in the hashed map's grid walk (register pressure with two walks in
/// lockstep; timings: benchmarks/README.md).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <type_traits>

#include "moth/core/inline.hpp"
#include "moth/geometry/voxel_key.hpp"

namespace moth {

/// One exact voxel walk along a segment (the algorithm of `traverse_voxels`, which is written
/// with it), advanced one voxel at a time by the caller. Several walks can so be interleaved:
/// each step depends on the previous one (compare, select, add on the crossing parameters), so a
/// single walk is bound by that latency, while independent walks overlap. The walk optionally
/// tracks a linear index of the current voxel in a dense grid (`track_index`).
class VoxelWalk {
 public:
  VoxelWalk() = default;
  /// Starts at the voxel of `start`, towards the voxel of `end` (m; both must satisfy
  /// `voxel_in_range`, not checked here), grid edge `resolution` (m, > 0).
  template <class Scalar>
  MOTH_ALWAYS_INLINE VoxelWalk(const Eigen::Matrix<Scalar, 3, 1>& start, const Eigen::Matrix<Scalar, 3, 1>& end,
                               Scalar resolution) {
    // Double precision inside whatever the input: crossing parameters of long rays at fine
    // resolutions need it, and the walk costs a few additions a voxel either way.
    const double inv = 1.0 / static_cast<double>(resolution);
    const double s[3] = {static_cast<double>(start.x()) * inv, static_cast<double>(start.y()) * inv,
                         static_cast<double>(start.z()) * inv};
    const double e[3] = {static_cast<double>(end.x()) * inv, static_cast<double>(end.y()) * inv,
                         static_cast<double>(end.z()) * inv};
    // The first and last voxels are `voxel_of` in the caller's precision, so that the walk ends
    // exactly where a map computing the endpoint's key expects it.
    const VoxelKey first = voxel_of(start, resolution), final_key = voxel_of(end, resolution);
    const std::int32_t first_c[3] = {first.x, first.y, first.z}, last_c[3] = {final_key.x, final_key.y, final_key.z};
    double t_max[3], t_delta[3];
    remaining_ = 0;
    std::int64_t steps[3];
    for (int a = 0; a < 3; ++a) {
      step_[a] = last_c[a] > first_c[a] ? 1 : (last_c[a] < first_c[a] ? -1 : 0);
      steps[a] = std::abs(static_cast<std::int64_t>(last_c[a]) - first_c[a]);
      remaining_ += steps[a];
      if (step_[a] == 0) {
        t_max[a] = t_delta[a] = 0.0;  // never used: set to kInf below
      } else {
        // Segment parameter t ∈ [0, 1] at the first boundary crossing along this axis, and
        // between crossings.
        const double inv_d = 1.0 / (e[a] - s[a]);  // one division an axis: short beams are mostly set-up
        const double boundary = static_cast<double>(step_[a] > 0 ? first_c[a] + 1 : first_c[a]);
        t_max[a] = (boundary - s[a]) * inv_d;
        t_delta[a] = static_cast<double>(step_[a]) * inv_d;
      }
    }
    tx_ = step_[0] == 0 ? kInf : fixed(t_max[0]);
    ty_ = step_[1] == 0 ? kInf : fixed(t_max[1]);
    tz_ = step_[2] == 0 ? kInf : fixed(t_max[2]);
    dx_ = fixed(t_delta[0]), dy_ = fixed(t_delta[1]), dz_ = fixed(t_delta[2]);
    // The parameter an axis reaches with its last step: the sums are exact, so it arrives exactly
    // when the parameter equals it (no coordinate compare in the step).
    ex_ = tx_ + steps[0] * dx_, ey_ = ty_ + steps[1] * dy_, ez_ = tz_ + steps[2] * dz_;
    cx_ = first.x, cy_ = first.y, cz_ = first.z;
  }

  /// Tracks the voxel's index in a dense grid from now on: `index` is the current voxel's, and a
  /// unit step along +x, +y, +z adds `sx`, `sy`, `sz`.
  MOTH_ALWAYS_INLINE void track_index(std::int64_t index, std::int64_t sx, std::int64_t sy, std::int64_t sz) {
    index_ = index;
    ix_ = step_[0] * sx, iy_ = step_[1] * sy, iz_ = step_[2] * sz;
  }

  /// The current voxel.
  [[nodiscard]] VoxelKey key() const noexcept { return {cx_, cy_, cz_}; }
  /// The current voxel's grid index (see `track_index`).
  [[nodiscard]] std::int64_t index() const noexcept { return index_; }
  /// Face steps left to the end voxel; 0 at the end.
  [[nodiscard]] std::int64_t remaining() const noexcept { return remaining_; }

  /// Moves to the next voxel; the walk must not be at its end (`remaining() > 0`).
  MOTH_ALWAYS_INLINE void step() noexcept {
    // Exactly `remaining` face steps reach the end voxel; an axis that has arrived never steps
    // again, so rounding in t_max cannot walk past the end. The state lives in scalars updated
    // with selects (the axis sequence is unpredictable: branches would mispredict). The axis with
    // the nearest crossing goes; ties go to the lower axis.
    const bool bx = (tx_ <= ty_) & (tx_ <= tz_);
    const bool by = !bx & (ty_ <= tz_);
    const bool bz = !(bx | by);
    cx_ += bx ? step_[0] : 0;
    cy_ += by ? step_[1] : 0;
    cz_ += bz ? step_[2] : 0;
    index_ += bx ? ix_ : (by ? iy_ : iz_);
    // The sums in unsigned arithmetic: an axis that has arrived holds kInf, and its (unused) sum
    // must not be a signed overflow.
    const auto sum = [](std::int64_t t, std::int64_t d) {
      return static_cast<std::int64_t>(static_cast<std::uint64_t>(t) + static_cast<std::uint64_t>(d));
    };
    const std::int64_t nx = sum(tx_, dx_), ny = sum(ty_, dy_), nz = sum(tz_, dz_);
    tx_ = bx ? (nx == ex_ ? kInf : nx) : tx_;
    ty_ = by ? (ny == ey_ ? kInf : ny) : ty_;
    tz_ = bz ? (nz == ez_ ? kInf : nz) : tz_;
    --remaining_;
  }

 private:
  // Crossing parameters in fixed point, t · 2^54: integer compares and selects keep the step's
  // dependency chain short (GCC turned the double-precision selects into branches, which the
  // unpredictable axis sequence mispredicts), and the sums are exact, so no rounding accumulates
  // along long beams. t ≥ 128 (NaN and ±inf included) saturates to kFar = 2^61: it occurs only
  // for an axis's single crossing with a tiny extent (float and double keys disagreeing at a
  // boundary), and kFar stays below kInf, the mark of an axis that has arrived, so such an axis
  // still takes its step before the walk ends. Sums stay below 2^63: an axis with a saturated
  // delta has one step.
  static constexpr int kFixedBits = 54;
  static constexpr std::int64_t kFar = std::int64_t{1} << 61;
  static constexpr std::int64_t kInf = std::numeric_limits<std::int64_t>::max();
  [[nodiscard]] static std::int64_t fixed(double t) noexcept {
    constexpr double kScale = static_cast<double>(std::int64_t{1} << kFixedBits);
    return (t < 128.0 && t > -128.0) ? static_cast<std::int64_t>(t * kScale) : kFar;
  }
  std::int64_t tx_ = 0, ty_ = 0, tz_ = 0, dx_ = 0, dy_ = 0, dz_ = 0, ex_ = 0, ey_ = 0, ez_ = 0;
  std::int64_t remaining_ = 0, index_ = 0, ix_ = 0, iy_ = 0, iz_ = 0;
  std::int32_t cx_ = 0, cy_ = 0, cz_ = 0;
  std::int32_t step_[3] = {0, 0, 0};
};

/// Calls `visit(const VoxelKey&)` for each voxel on the segment `start → end` (metres), grid
/// edge `resolution` (metres, > 0). If `visit` returns `bool`, `false` stops the walk. Both points
/// must satisfy `voxel_in_range` (not checked here; the maps check). Returns the number of voxels
/// visited.
template <class Scalar, class Visit>
std::int64_t traverse_voxels(const Eigen::Matrix<Scalar, 3, 1>& start, const Eigen::Matrix<Scalar, 3, 1>& end,
                             Scalar resolution, Visit&& visit) {
  auto call = [&](const VoxelKey& k) -> bool {
    if constexpr (std::is_same_v<std::invoke_result_t<Visit&, const VoxelKey&>, bool>) {
      return visit(k);
    } else {
      visit(k);
      return true;
    }
  };
  VoxelWalk walk(start, end, resolution);
  std::int64_t visited = 1;
  if (!call(walk.key())) return visited;
  while (walk.remaining() > 0) {
    walk.step();
    ++visited;
    if (!call(walk.key())) return visited;
  }
  return visited;
}

}  // namespace moth
