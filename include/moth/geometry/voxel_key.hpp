#pragma once
/// \file
/// Integer voxel coordinates on a regular grid of edge `resolution` metres anchored at the
/// origin: voxel (x, y, z) covers [x·res, (x+1)·res) × [y·res, (y+1)·res) × [z·res, (z+1)·res).
/// This is OctoMap's grid too (its keys are these coordinates plus 2^15), so maps of equal
/// resolution share voxel boundaries.

#include <Eigen/Core>
#include <cmath>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "moth/core/inline.hpp"

namespace moth {

/// A voxel's integer grid coordinates.
struct VoxelKey {
  std::int32_t x = 0, y = 0, z = 0;

  friend constexpr auto operator<=>(const VoxelKey&, const VoxelKey&) = default;
  friend constexpr VoxelKey operator+(VoxelKey a, VoxelKey b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  /// The voxel's lower corner in grid units.
  [[nodiscard]] Eigen::Vector3i vector() const { return {x, y, z}; }
};

/// Largest |coordinate| a key may have, so that `pack` (21 bits a coordinate) stays unique:
/// ±104 km at 0.1 m. (OctoMap's own keys reach only ±2^15 voxels: ±3.2 km at 0.1 m.)
inline constexpr std::int32_t kMaxVoxelCoordinate = (1 << 20) - 1;

/// The six face neighbours' offsets, in the order +x, −x, +y, −y, +z, −z.
inline constexpr VoxelKey kFaceNeighbours[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

/// floor(v) as an integer, for finite v with |v| < 2^31 (v in grid units, e.g. metres times
/// the reciprocal of the voxel edge): equal to `static_cast<std::int32_t>(std::floor(v))`,
/// without floor's library call on baseline x86-64, which has no SSE4.1 rounding instruction.
/// The voxel index of every grid in moth (`voxel_of`, `VoxelDownsampler`).
template <class Scalar>
[[nodiscard]] MOTH_ALWAYS_INLINE std::int32_t floor_to_int(Scalar v) noexcept {
  const auto i = static_cast<std::int32_t>(v);
  return i - static_cast<std::int32_t>(v < static_cast<Scalar>(i));
}

/// `voxel_of` with the reciprocal of the resolution precomputed: `inv_resolution` is
/// `Scalar(1) / resolution` (1/m), computed as `voxel_of` computes it, so the keys are the same.
/// For loops over many points (`p` in metres, finite and within the key range, see
/// `voxel_in_range`), where the division would otherwise be repeated per point.
template <class Scalar>
[[nodiscard]] MOTH_ALWAYS_INLINE VoxelKey voxel_of_scaled(const Eigen::Matrix<Scalar, 3, 1>& p,
                                                          Scalar inv_resolution) {
  return {floor_to_int(p.x() * inv_resolution), floor_to_int(p.y() * inv_resolution),
          floor_to_int(p.z() * inv_resolution)};
}

/// The voxel containing `p` (metres) at `resolution` (metres): floor(p · (1 / resolution)) per
/// axis, computed in `Scalar` (as OctoMap, which multiplies by the reciprocal too). `p` must be
/// finite and within the key range (callers check; see `voxel_in_range`).
template <class Scalar>
[[nodiscard]] MOTH_ALWAYS_INLINE VoxelKey voxel_of(const Eigen::Matrix<Scalar, 3, 1>& p, Scalar resolution) {
  return voxel_of_scaled(p, Scalar(1) / resolution);
}

/// True when `p` is finite and its voxel's coordinates fit `kMaxVoxelCoordinate`.
template <class Scalar>
[[nodiscard]] MOTH_ALWAYS_INLINE bool voxel_in_range(const Eigen::Matrix<Scalar, 3, 1>& p, Scalar resolution) {
  const Scalar limit = static_cast<Scalar>(kMaxVoxelCoordinate) * resolution;
  // Written so that NaN fails every comparison (no separate finiteness test).
  return std::abs(p.x()) < limit && std::abs(p.y()) < limit && std::abs(p.z()) < limit;
}

/// Centre of voxel `k`, metres.
[[nodiscard]] inline Eigen::Vector3f voxel_centre(const VoxelKey& k, float resolution) {
  return {(static_cast<float>(k.x) + 0.5f) * resolution, (static_cast<float>(k.y) + 0.5f) * resolution,
          (static_cast<float>(k.z) + 0.5f) * resolution};
}

/// Packs a key into 64 bits (21 bits a coordinate, offset binary); unique within the key range.
[[nodiscard]] constexpr std::uint64_t pack(const VoxelKey& k) noexcept {
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
  constexpr std::int64_t kOffset = std::int64_t{1} << 20;
  return ((static_cast<std::uint64_t>(k.x + kOffset) & kMask) << 42) |
         ((static_cast<std::uint64_t>(k.y + kOffset) & kMask) << 21) |
         (static_cast<std::uint64_t>(k.z + kOffset) & kMask);
}

/// Hash of a key for unordered containers (a 64-bit mix of the packed key).
struct VoxelKeyHash {
  [[nodiscard]] std::size_t operator()(const VoxelKey& k) const noexcept {
    std::uint64_t h = pack(k) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    return static_cast<std::size_t>(h);
  }
};

}  // namespace moth
