#pragma once
/// \file
/// Voxel-centroid downsampling (Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via
/// Head-Mounted Displays", VAM-HRI 2023, Algorithm 1 line 13: "downsample for a more uniform
/// point density"): one output point per occupied voxel of the grid floor(p / voxel_size), the
/// centroid of the input points in it. Output order is deterministic: voxels in the order of
/// their first input point. Runs in O(n) with a flat open-addressing hash table whose storage is
/// reused across calls (the grid is aligned with the cloud's frame, so clouds of consecutive
/// frames in the world frame share voxels).
///
/// Sums. A point's position inside its voxel, s − floor(s) with s = coordinate / voxel_size, is
/// summed per voxel in fixed point (23 fraction bits, exact for |s| ≥ 1); the centroid is
/// (floor(s) + mean fraction) · voxel_size, within 1e-6 m of the exact double-precision
/// centroid at the scales of depth sensors (tested against it). Integer sums do not depend on
/// their order, so every way of adding points below gives the same centroids, bit for bit.
///
/// Producers with points in arrays (`DepthToCloud`, one span of a depth row at a time) use
/// `add_points`: per block of `kBlock` points the grid check, the voxel indices, the fractions
/// and their prefix sums are computed without branches (portable loops the compiler
/// vectorises, or AVX2 intrinsics), and the voxel changes between consecutive points become a
/// bit mask. Each stretch of consecutive points in one voxel (neighbouring pixels usually
/// share one) is then added to its accumulator once, as a difference of prefix sums, instead of
/// one hash-table look-up and read-modify-write per point; a direct-mapped cache of 4096 recent
/// voxels (unique within any 64 × 8 × 8 voxels: 64 along x, the axis image rows run along, so a
/// depth row's voxels are still cached when the next row revisits them) answers most look-ups
/// before the hash table. A
/// stretch that the next block (or the producer's next span) continues is added once.
/// `add_block_unchecked_avx2` takes points straight from a producer's AVX2 registers.
///
/// The member definitions are in impl/voxel_downsample_impl.hpp (portable code) and
/// impl/voxel_downsample_avx2.hpp (AVX2 kernels), included at the end of this header.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "moth/core/assert.hpp"
#include "moth/core/error.hpp"
#include "moth/core/inline.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/core/simd.hpp"
#include "moth/geometry/voxel_key.hpp"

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
    pending_n_ = 0;
    cache_.fill(CacheEntry{kEmpty, 0});
    prepare_table(expected_points);
  }
  /// Adds one point (metres). Throws `InvalidArgument` for a non-finite point or one beyond
  /// `kMaxVoxelIndex` voxels from the origin.
  MOTH_ALWAYS_INLINE void add(const Eigen::Vector3f& p) {
    const float sx = p.x() * inv_, sy = p.y() * inv_, sz = p.z() * inv_;
    if (!(in_grid(sx) && in_grid(sy) && in_grid(sz))) out_of_grid(added_, p, voxel_);
    flush_pending();  // keeps the first-seen order of the voxels
    const std::int32_t qx = floor_to_int(sx), qy = floor_to_int(sy), qz = floor_to_int(sz);
    Accumulator& a = acc_[acc_index(qx, qy, qz)];
    a.fx += fraction(sx, qx), a.fy += fraction(sy, qy), a.fz += fraction(sz, qz);
    ++a.n;
    ++added_;
  }
  /// Adds `n` points given as coordinate arrays (metres; point k = (`x[k]`, `y[k]`, `z[k]`)),
  /// the same as `add` on each in order (the same centroids, bit for bit) but in blocks of
  /// `kBlock`: voxel indices, fractions and their prefix sums per block in loops without
  /// branches (AVX2 intrinsics for `Isa == SimdIsa::kAvx2`, which the caller must have checked
  /// with `simd_isa_available`), then one accumulator update per stretch of consecutive points
  /// in one voxel. Throws `InvalidArgument` for a non-finite point or one beyond
  /// `kMaxVoxelIndex` voxels from the origin; the points before it in its block of `kBlock`
  /// are then not added.
  template <SimdIsa Isa = SimdIsa::kScalar>
  MOTH_ALWAYS_INLINE void add_points(const float* x, const float* y, const float* z,
                                     std::size_t n) {
    for (std::size_t k = 0; k < n; k += kBlock) {
      const std::size_t m = n - k < kBlock ? n - k : kBlock;
#ifdef MOTH_SIMD_AVX2
      if constexpr (Isa == SimdIsa::kAvx2) {
        block_avx2(x + k, y + k, z + k, m);
      } else {
        block_scalar(x + k, y + k, z + k, m);
      }
#else
      block_scalar(x + k, y + k, z + k, m);
#endif
      add_stretches(m);
    }
  }

#ifdef MOTH_SIMD_AVX2
  /// For AVX2 producers that compute points in registers (`DepthToCloud`): adds the m ≤ `kBlock`
  /// points that `source` gives eight at a time, as `add_points` would: `source.full(j, x, y, z)`
  /// sets points j .. j + 7 (j = 0, 8, ...), `source.partial(j, live, x, y, z)` the last
  /// live < 8 (the other lanes may hold anything); both must be `MOTH_TARGET_AVX2` and inline.
  /// The caller guarantees that the processor has AVX2 and that every point is finite and
  /// within `kMaxVoxelIndex` − 1 voxels of the origin (no check is made; debug builds assert it).
  template <class Source>
  MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void add_block_unchecked_avx2(const Source& source,
                                                                    std::size_t m) {
    MOTH_ASSERT(m >= 1 && m <= kBlock,
                "VoxelDownsampler::add_block_unchecked_avx2: 1 <= m <= kBlock");
#ifdef NDEBUG
    constexpr bool kCheck = false;
#else
    constexpr bool kCheck = true;
#endif
    [[maybe_unused]] const bool inside = block_avx2_impl<kCheck>(source, m);
    MOTH_ASSERT(inside, "VoxelDownsampler::add_block_unchecked_avx2: a point is beyond the grid");
    add_stretches(m);
  }
#endif

  /// Replaces `out` with the centroids of the voxels added since `begin`, in first-seen order.
  void finish(Cloud3f& out);

  /// Number of input points that fell into each output voxel in the last call, in output order.
  [[nodiscard]] std::size_t points_in_voxel(std::size_t k) const noexcept {
    return static_cast<std::size_t>(acc_[k].n);
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static constexpr std::int64_t kKeyOffset = std::int64_t{1} << 20;
  static constexpr std::uint64_t kKeyMask = (std::uint64_t{1} << 21) - 1;
  // A point's position in its voxel, s − floor(s) ∈ [0, 1] in voxel units (s = coordinate /
  // voxel), is summed in fixed point with 23 fraction bits: exact for |s| ≥ 1, where s − floor(s)
  // is a multiple of 2^-23, and within 2^-23 voxel below. Integer sums do not depend on the
  // summation order, so every path (per point, scalar blocks, AVX2 blocks) gives the same sums.
  static constexpr float kFractionOne = 8388608.0f;  // 2^23
  // Index slot of the cached accumulator per q: unique within any 64 × 8 × 8 voxels.
  static constexpr std::size_t kCacheSize = 4096;
  static constexpr std::int32_t kNoVoxel = std::numeric_limits<std::int32_t>::min();  // |q| < 2^20

  [[nodiscard]] static bool in_grid(float s) noexcept {
    return std::abs(s) < static_cast<float>(kMaxVoxelIndex);  // false for NaN and ±inf
  }
  // (s − q) · 2^23, truncated; q = floor(s). Exact in float: s − q by Sterbenz for |s| ≥ 1, the
  // scaling by a power of two.
  [[nodiscard]] static std::uint32_t fraction(float s, std::int32_t q) noexcept {
    return static_cast<std::uint32_t>(
        static_cast<std::int32_t>((s - static_cast<float>(q)) * kFractionOne));
  }

  struct Accumulator {
    std::int64_t fx, fy, fz;  // sums of fraction(), 2^-23 voxel units
    std::int64_t n;
    std::uint64_t key;
    std::uint64_t slot;
  };
  struct CacheEntry {
    std::uint64_t key;
    std::uint32_t acc;
  };

  [[nodiscard]] static std::uint64_t pack(std::int32_t qx, std::int32_t qy,
                                          std::int32_t qz) noexcept {
    const auto f = [](std::int32_t q) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(q) + kKeyOffset);
    };
    return (f(qx) << 42) | (f(qy) << 21) | f(qz);  // bit 63 stays clear, so never kEmpty
  }
  // Index into acc_ of voxel (qx, qy, qz): from the direct-mapped cache of recently used voxels
  // (neighbouring points hit it), else from the hash table.
  MOTH_ALWAYS_INLINE std::size_t acc_index(std::int32_t qx, std::int32_t qy, std::int32_t qz);

  // Block scratch of `add_points` (m ≤ kBlock points): q_[c][kPad + k] = floor(s) of point k's
  // coordinate c, q_[c][kPad − 1] = the pending stretch's (or kNoVoxel); e_[c][k] = sum of
  // fraction() of points [0, k);
  // starts_ bit k = point k starts a stretch (differs in voxel from point k − 1; bit 0 is clear
  // only when point 0 continues the pending stretch of the last block).
  static constexpr std::size_t kPad = 8;

  // The grid check first, so that the key loop only ever casts in-range values (the cast is
  // undefined for the others).
  void check_block(const float* x, const float* y, const float* z, std::size_t m) const;
  MOTH_ALWAYS_INLINE void block_scalar(const float* x, const float* y, const float* z,
                                       std::size_t m);
#ifdef MOTH_SIMD_AVX2
  // One coordinate of eight points of `block_avx2`: s = coordinate · inv (lanes past the block
  // are 0), stores q = floor(s) at `q` and the inclusive prefix sums of the fractions (plus
  // `carry`, the sum of the earlier vectors, broadcast) at `e`; `absmax` collects the largest
  // |s| as bits (NaN above +inf) when kCheck, `same` the lanes whose q equals the previous
  // point's.
  struct Avx2Coord;
  template <bool kCheck>
  MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE static void coord_avx2(__m256 s, Avx2Coord& c, __m256i& same,
                                                             std::int32_t* q_out,
                                                             std::uint32_t* e_out);
  // Points j .. j + 7 of `block_avx2_impl` (kTail: the last, partial vector).
  template <bool kCheck, bool kTail, class Source>
  MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void step_avx2(const Source& source, std::size_t j,
                                                     std::size_t m, __m256 inv, Avx2Coord& cx,
                                                     Avx2Coord& cy, Avx2Coord& cz,
                                                     std::uint64_t& starts);
  // The scratch of a block of m ≤ kBlock points that `source` gives eight at a time:
  // `source.full(j, x, y, z)` points j .. j + 7, `source.partial(j, live, x, y, z)` the last
  // live < 8 of them (other lanes: anything). Returns false when kCheck and a point is beyond
  // the grid (or not finite).
  template <bool kCheck, class Source>
  MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE bool block_avx2_impl(const Source& source, std::size_t m);
  // Source of `block_avx2_impl`: coordinate arrays (lanes past the block are not read).
  struct ArraysAvx2;
  MOTH_TARGET_AVX2 void block_avx2(const float* x, const float* y, const float* z, std::size_t m);
#endif

  // One accumulator update per stretch of the block in the scratch, except that the block's
  // last stretch stays pending: the next block's first points may continue it (blocks and
  // producers' spans split stretches), so it is added with them, once. Pending sums live in
  // registers during the loop.
  MOTH_ALWAYS_INLINE void add_stretches(std::size_t m);
  // Adds the pending stretch to its voxel.
  MOTH_ALWAYS_INLINE void flush_pending() {
    if (pending_n_ == 0) return;
    add_to_voxel(pending_q_[0], pending_q_[1], pending_q_[2], pending_f_[0], pending_f_[1],
                 pending_f_[2], pending_n_);
    pending_n_ = 0;
  }
  // Adds n points with fraction sums (fx, fy, fz) to voxel (qx, qy, qz).
  MOTH_ALWAYS_INLINE void add_to_voxel(std::int32_t qx, std::int32_t qy, std::int32_t qz,
                                       std::uint64_t fx, std::uint64_t fy, std::uint64_t fz,
                                       std::int64_t n) {
    Accumulator& acc = acc_[acc_index(qx, qy, qz)];
    acc.fx += static_cast<std::int64_t>(fx), acc.fy += static_cast<std::int64_t>(fy);
    acc.fz += static_cast<std::int64_t>(fz), acc.n += n;
  }

  [[nodiscard]] static std::uint64_t hash(std::uint64_t key) noexcept {
    key ^= key >> 29;
    key *= 0x9E3779B97F4A7C15ull;
    return key ^ (key >> 32);
  }
  // Index into acc_ of `key`'s voxel, adding it when new. The table stays at most half full.
  [[gnu::noinline]] inline std::size_t find_or_insert(std::uint64_t key);
  void rehash(std::size_t capacity);
  // Sizes the table for ~4× the previous call's voxel count, so that it stays cache-resident
  // (voxels are usually far fewer than points); it grows by rehashing when needed.
  void prepare_table(std::size_t n);
  [[noreturn, gnu::cold]] static void out_of_grid(std::size_t i, const Eigen::Vector3f& p,
                                                  float voxel_size);

  std::vector<std::uint64_t> keys_;             // open-addressing table, kEmpty = free slot
  std::vector<std::uint32_t> slot_acc_;         // slot -> index into acc_
  std::vector<Accumulator> acc_;                // per voxel, in first-seen order
  std::array<CacheEntry, kCacheSize> cache_{};  // recently used voxels (see acc_index)
  std::size_t last_voxels_ = 0;                 // voxels of the previous call, for table sizing
  float voxel_ = 1.0f, inv_ = 1.0f;             // voxel edge (m) and its inverse
  std::size_t added_ = 0;                       // points added since begin()
  // Block scratch (see kPad).
  alignas(32) std::int32_t q_[3][kPad + kBlock] = {};
  alignas(32) std::uint32_t e_[3][kBlock + 8] = {};
  std::uint64_t starts_ = 0;
  // The last stretch of the last block, not yet in its accumulator (see add_stretches); none
  // when pending_n_ is 0.
  std::int32_t pending_q_[3] = {0, 0, 0};
  std::uint64_t pending_f_[3] = {0, 0, 0};
  std::int64_t pending_n_ = 0;
};

/// Convenience form of `VoxelDownsampler::downsample` (allocates its scratch each call; keep a
/// `VoxelDownsampler` for per-frame use).
inline void voxel_centroid_downsample(const Cloud3f& in, float voxel_size, Cloud3f& out) {
  VoxelDownsampler().downsample(in, voxel_size, out);
}

}  // namespace moth

// Member definitions: the AVX2 kernels (compiled only where MOTH_SIMD_AVX2) and the portable code.
#include "moth/sensor/impl/voxel_downsample_avx2.hpp"
#include "moth/sensor/impl/voxel_downsample_impl.hpp"
