#pragma once
/// \file
/// Voxel-centroid downsampling (paper 000, Algorithm 1 line 13: "downsample for a more uniform
/// point density"): one output point per occupied voxel of the grid floor(p / voxel_size), the
/// centroid of the input points in it. Output order is deterministic: voxels in the order of
/// their first input point. Runs in O(n) with a flat open-addressing hash table whose storage is
/// reused across calls (the grid is aligned with the cloud's frame, so clouds of consecutive
/// frames in the world frame share voxels).
///
/// Producers with points in arrays (`DepthToCloud`, one span of a depth row at a time) use
/// `add_points`: per block of `kBlock` points the grid check and the voxel indices are computed
/// in loops the compiler vectorises, then consecutive points of one voxel (neighbouring pixels
/// usually share one) are summed in registers and added to the voxel's accumulator once per
/// stretch, instead of one hash-table look-up and read-modify-write per point. Centroids,
/// their order and `points_in_voxel` are those of `add`, except for the summation order: a
/// stretch is summed first (in double), then added to the voxel's sum — differences are at
/// the level of double rounding, far below a float's resolution.

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "moth/core/assert.hpp"
#include "moth/core/error.hpp"
#include "moth/core/inline.hpp"
#include "moth/core/point_cloud.hpp"

namespace moth {

/// Voxel-centroid downsampler with reusable scratch storage (see the file comment). Use one
/// instance from one thread at a time.
class VoxelDownsampler {
 public:
  /// Largest |floor(coordinate / voxel_size)| the packed 21-bit-per-axis voxel key can hold.
  static constexpr std::int64_t kMaxVoxelIndex = (std::int64_t{1} << 20) - 1;
  /// Points per block of `add_points`.
  static constexpr std::size_t kBlock = 64;

  /// Replaces `out` with the centroids of the occupied voxels of `in` (metres, any frame;
  /// `out` must not be `in`). Throws `InvalidArgument` when `voxel_size` is not finite and > 0,
  /// or when a point is non-finite or lies beyond `kMaxVoxelIndex` voxels from the origin
  /// (e.g. ±1 km at 1 mm voxels).
  void downsample(const Cloud3f& in, float voxel_size, Cloud3f& out) {
    MOTH_ASSERT(&in != &out, "voxel_centroid_downsample: in and out must be different clouds");
    begin(voxel_size, in.size());
    for (const Eigen::Vector3f& p : in) add(p);
    finish(out);
  }

  /// Streaming form, for producers that generate points one by one (no intermediate cloud):
  /// `begin`, then `add` each point, then `finish`. `expected_points` only sizes storage.
  /// Throws `InvalidArgument` when `voxel_size` is not finite and > 0.
  void begin(float voxel_size, std::size_t expected_points) {
    require_positive("voxel_centroid_downsample: voxel_size", voxel_size);
    voxel_ = voxel_size;
    inv_ = 1.0f / voxel_size;
    acc_.clear();
    added_ = 0;
    last_key_ = kEmpty;
    last_acc_ = 0;
    prepare_table(expected_points);
  }
  /// Adds one point (metres). Throws `InvalidArgument` for a non-finite point or one beyond
  /// `kMaxVoxelIndex` voxels from the origin.
  [[gnu::always_inline]] void add(const Eigen::Vector3f& p) {
    const float sx = p.x() * inv_, sy = p.y() * inv_, sz = p.z() * inv_;
    constexpr float kLim = static_cast<float>(kMaxVoxelIndex);
    if (!(std::abs(sx) < kLim && std::abs(sy) < kLim && std::abs(sz) < kLim)) out_of_grid(added_, p, voxel_);
    const std::uint64_t key = pack(floor_int(sx), floor_int(sy), floor_int(sz));
    // Consecutive points (neighbouring pixels of a depth image) usually share a voxel.
    if (key != last_key_) {
      last_key_ = key;
      last_acc_ = find_or_insert(key);
    }
    Accumulator& a = acc_[last_acc_];
    a.x += p.x(), a.y += p.y(), a.z += p.z();
    ++a.n;
    ++added_;
  }
  /// Adds `n` points given as coordinate arrays (metres; point k = (`x[k]`, `y[k]`, `z[k]`)),
  /// the same as `add` on each in order but in blocks the compiler vectorises: voxel keys and
  /// the grid check per block, then each stretch of consecutive points in one voxel is summed
  /// in registers and added to its voxel once. Only the summation order differs from `add`
  /// (see the file comment). Throws `InvalidArgument` for a non-finite point or one beyond
  /// `kMaxVoxelIndex` voxels from the origin; the points before it in its block of `kBlock`
  /// are then not added.
  MOTH_ALWAYS_INLINE void add_points(const float* x, const float* y, const float* z, std::size_t n) {
    for (std::size_t k = 0; k < n; k += kBlock) {
      const std::size_t m = n - k < kBlock ? n - k : kBlock;
      add_block(x + k, y + k, z + k, m);
    }
  }

  /// Replaces `out` with the centroids of the voxels added since `begin`, in first-seen order.
  void finish(Cloud3f& out) {
    out.resize(acc_.size());
    for (std::size_t k = 0; k < acc_.size(); ++k) {
      const Accumulator& a = acc_[k];
      const double inv_n = 1.0 / static_cast<double>(a.n);
      out[k] = Eigen::Vector3f(static_cast<float>(a.x * inv_n), static_cast<float>(a.y * inv_n),
                               static_cast<float>(a.z * inv_n));
      keys_[a.slot] = kEmpty;  // leave the table empty for the next call, touching only used slots
    }
    last_voxels_ = acc_.size();
    last_key_ = kEmpty;
  }

  /// Number of input points that fell into each output voxel in the last call, in output order.
  [[nodiscard]] std::size_t points_in_voxel(std::size_t k) const noexcept {
    return static_cast<std::size_t>(acc_[k].n);
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  // floor() in 32 bits for |s| < 2^20 (vectorises; equals floor_int there).
  [[nodiscard]] static std::int32_t floor_int32(float s) noexcept {
    const auto q = static_cast<std::int32_t>(s);
    return q - static_cast<std::int32_t>(s < static_cast<float>(q));
  }

  // Adds the sums of `count` consecutive points of voxel `key` to its accumulator.
  void flush(std::uint64_t key, double sx, double sy, double sz, std::size_t count) {
    if (key != last_key_) {
      last_key_ = key;
      last_acc_ = find_or_insert(key);
    }
    Accumulator& a = acc_[last_acc_];
    a.x += sx, a.y += sy, a.z += sz;
    a.n += static_cast<std::int64_t>(count);
  }

  // `add_points` for 1 ≤ m ≤ kBlock points.
  MOTH_ALWAYS_INLINE void add_block(const float* x, const float* y, const float* z, std::size_t m) {
    constexpr float kLim = static_cast<float>(kMaxVoxelIndex);
    const float inv = inv_;
    // The grid check first, so that the key loop only ever casts in-range values (the cast is
    // undefined for the others). Both loops are branch-free and vectorise.
    int bad = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const float sx = x[k] * inv, sy = y[k] * inv, sz = z[k] * inv;
      bad |= int(!(std::abs(sx) < kLim)) | int(!(std::abs(sy) < kLim)) | int(!(std::abs(sz) < kLim));
    }
    if (bad != 0) {
      for (std::size_t k = 0; k < m; ++k) {
        const float sx = x[k] * inv, sy = y[k] * inv, sz = z[k] * inv;
        if (!(std::abs(sx) < kLim && std::abs(sy) < kLim && std::abs(sz) < kLim))
          out_of_grid(added_ + k, Eigen::Vector3f(x[k], y[k], z[k]), voxel_);
      }
    }
    std::int32_t qx[kBlock], qy[kBlock], qz[kBlock];
    for (std::size_t k = 0; k < m; ++k) {
      qx[k] = floor_int32(x[k] * inv), qy[k] = floor_int32(y[k] * inv), qz[k] = floor_int32(z[k] * inv);
    }
    // Consecutive points of one voxel are summed in registers; the voxel's accumulator is
    // updated once per stretch, when the key changes.
    std::uint64_t key = pack(qx[0], qy[0], qz[0]);
    double sx = 0.0, sy = 0.0, sz = 0.0;
    std::size_t first = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint64_t kk = pack(qx[k], qy[k], qz[k]);
      if (kk != key) {
        flush(key, sx, sy, sz, k - first);
        key = kk, first = k;
        sx = sy = sz = 0.0;
      }
      sx += static_cast<double>(x[k]), sy += static_cast<double>(y[k]), sz += static_cast<double>(z[k]);
    }
    flush(key, sx, sy, sz, m - first);
    added_ += m;
  }

  struct Accumulator {
    double x, y, z;  // sums, metres
    std::int64_t n;
    std::uint64_t key;
    std::uint64_t slot;
  };

  // floor() for |s| < 2^20 without SSE4.1's roundss: truncate, then step down for negatives.
  [[nodiscard]] static std::int64_t floor_int(float s) noexcept {
    const auto q = static_cast<std::int64_t>(s);
    return q - static_cast<std::int64_t>(s < static_cast<float>(q));
  }
  [[nodiscard]] static std::uint64_t pack(std::int64_t qx, std::int64_t qy, std::int64_t qz) noexcept {
    constexpr std::int64_t kOff = std::int64_t{1} << 20;
    const auto f = [](std::int64_t q) { return static_cast<std::uint64_t>(q + kOff); };
    return (f(qx) << 42) | (f(qy) << 21) | f(qz);  // bit 63 stays clear, so never kEmpty
  }
  [[nodiscard]] static std::uint64_t hash(std::uint64_t key) noexcept {
    key ^= key >> 29;
    key *= 0x9E3779B97F4A7C15ull;
    return key ^ (key >> 32);
  }
  // Index into acc_ of `key`'s voxel, adding it when new. The table stays at most half full.
  [[gnu::noinline]] std::size_t find_or_insert(std::uint64_t key) {
    std::uint64_t mask = keys_.size() - 1;
    std::uint64_t slot = hash(key) & mask;
    while (keys_[slot] != key && keys_[slot] != kEmpty) slot = (slot + 1) & mask;
    if (keys_[slot] == key) return slot_acc_[slot];
    if (2 * (acc_.size() + 1) > keys_.size()) {
      rehash(2 * keys_.size());
      mask = keys_.size() - 1;
      slot = hash(key) & mask;
      while (keys_[slot] != kEmpty) slot = (slot + 1) & mask;
    }
    keys_[slot] = key;
    slot_acc_[slot] = static_cast<std::uint32_t>(acc_.size());
    acc_.push_back(Accumulator{0.0, 0.0, 0.0, 0, key, slot});
    return acc_.size() - 1;
  }
  void rehash(std::size_t capacity) {
    keys_.assign(capacity, kEmpty);
    slot_acc_.assign(capacity, 0);
    const std::uint64_t mask = capacity - 1;
    for (std::size_t k = 0; k < acc_.size(); ++k) {
      std::uint64_t slot = hash(acc_[k].key) & mask;
      while (keys_[slot] != kEmpty) slot = (slot + 1) & mask;
      keys_[slot] = acc_[k].key;
      slot_acc_[slot] = static_cast<std::uint32_t>(k);
      acc_[k].slot = slot;
    }
  }
  // Sizes the table for ~4× the previous call's voxel count, so that it stays cache-resident
  // (voxels are usually far fewer than points); it grows by rehashing when needed.
  void prepare_table(std::size_t n) {
    const std::size_t want = std::bit_ceil(std::max<std::size_t>(4 * last_voxels_, 1024));
    if (keys_.size() < want || keys_.size() > 8 * want) {
      keys_.assign(want, kEmpty);
      slot_acc_.assign(want, 0);
    }
    acc_.reserve(std::min<std::size_t>(n, std::max<std::size_t>(2 * last_voxels_, 1024)));
  }
  [[noreturn, gnu::cold]] static void out_of_grid(std::size_t i, const Eigen::Vector3f& p, float voxel_size) {
    raise_invalid("voxel_centroid_downsample: point ", i, " = (", p.x(), ", ", p.y(), ", ", p.z(),
                  ") is non-finite or beyond ", kMaxVoxelIndex, " voxels of ", voxel_size, " m from the origin");
  }

  std::vector<std::uint64_t> keys_;      // open-addressing table, kEmpty = free slot
  std::vector<std::uint32_t> slot_acc_;  // slot -> index into acc_
  std::vector<Accumulator> acc_;         // per voxel, in first-seen order
  std::size_t last_voxels_ = 0;          // voxels of the previous call, for table sizing
  float voxel_ = 1.0f, inv_ = 1.0f;      // voxel edge (m) and its inverse
  std::uint64_t last_key_ = kEmpty;      // voxel of the previous point
  std::size_t last_acc_ = 0;             // its index into acc_
  std::size_t added_ = 0;                // points added since begin()
};

/// Convenience form of `VoxelDownsampler::downsample` (allocates its scratch each call; keep a
/// `VoxelDownsampler` for per-frame use).
inline void voxel_centroid_downsample(const Cloud3f& in, float voxel_size, Cloud3f& out) {
  VoxelDownsampler().downsample(in, voxel_size, out);
}

}  // namespace moth
