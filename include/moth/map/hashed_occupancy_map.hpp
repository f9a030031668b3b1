#pragma once
/// \file
/// `HashedOccupancyMap`: moth's own `OccupancyMap` backend. Voxels live in dense 8×8×8 blocks
/// found through an open-addressing hash of block coordinates (the layout of voxblox/wavemap
/// style maps: one hash probe per block, array indexing within it), with log-odds per voxel and a
/// per-voxel frame stamp that makes "each voxel updated once a frame" a comparison instead of a
/// set insertion. Beams are walked exactly (`VoxelWalk` / `traverse_voxels`, Amanatides–Woo).
///
/// Memory stays bounded on long walks through `eviction_radius`: blocks farther than that from
/// the latest sensor origin are dropped (their voxels become unknown again).
///
/// Not thread-safe: one map per thread, or external locking.
///
/// The member definitions are in impl/hashed_occupancy_map_impl.hpp, included at the end of this
/// header. The map has no AVX2 code of its own: its batch kernels (`accepted_points_box`,
/// `voxel_grid_indices`) are in geometry/voxel_batch.hpp.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/inline.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/geometry/voxel_batch.hpp"
#include "moth/geometry/voxel_key.hpp"
#include "moth/geometry/voxel_traversal.hpp"
#include "moth/map/occupancy_map.hpp"

namespace moth {

/// How many beams a frame casts.
enum class BeamMode : std::uint8_t {
  /// One beam per point (OctoMap's default `insertPointCloud`).
  kEveryPoint,
  /// One beam per distinct endpoint voxel: a point whose voxel already ends a beam this frame
  /// casts none. Nearly the same free space for dense clouds at a fraction of the work (OctoMap's
  /// `discretize` mode casts to the voxel centre instead; this keeps the first point's beam).
  kOnePerEndpointVoxel,
};

/// Parameters of `HashedOccupancyMap`.
struct HashedOccupancyMapParams : OccupancyMapParams {
  BeamMode beams = BeamMode::kOnePerEndpointVoxel;
  /// Blocks whose centre lies farther than this (m) from the latest origin are evicted at the
  /// next `observe`. ≤ 0: never evict.
  float eviction_radius = 0.0f;
  /// A frame's beams are walked in a dense byte grid over their bounding box (one byte a voxel,
  /// reused between frames) when the box has at most this many voxels, and the result moved into
  /// the blocks once per voxel afterwards; larger frames walk the blocks directly. The result is
  /// the same either way (tested); the grid is faster, since a voxel is one byte at a computed
  /// index rather than a block lookup (timings: benchmarks/README.md). 0: always walk the blocks.
  ///
  /// In the grid, when no beam can be cut by `max_range` (no limit, or the frame's box lies
  /// within it), a frame is three flat passes: the box (`accepted_points_box`), every point's grid
  /// index (`voxel_grid_indices`, both eight or four points at a time), and one test a point of
  /// the endpoint's occupied bit, which collects the beams; the beams are then walked two at a
  /// time (`VoxelWalk`), so that two independent walks overlap their step latency.
  std::size_t max_scratch_voxels = std::size_t{1} << 23;

  void validate() const {
    OccupancyMapParams::validate();
    require_finite("HashedOccupancyMapParams.eviction_radius", eviction_radius);
  }
};

/// moth's hashed-block occupancy map (see the file comment). Models `OccupancyMap`.
class HashedOccupancyMap {
 public:
  static constexpr int kBlockBits = 3;
  static constexpr int kBlockEdge = 1 << kBlockBits;  ///< voxels along a block edge
  static constexpr int kBlockVoxels = kBlockEdge * kBlockEdge * kBlockEdge;

  explicit HashedOccupancyMap(const HashedOccupancyMapParams& params = {}) : p_(params) {
    p_.validate();
    l_hit_ = logit(p_.prob_hit);
    l_miss_ = logit(p_.prob_miss);
    l_min_ = logit(p_.clamp_min);
    l_max_ = logit(p_.clamp_max);
    l_thr_ = logit(p_.occupied_threshold);
    table_.assign(64, Entry{kEmpty, 0});
  }

  [[nodiscard]] const HashedOccupancyMapParams& params() const noexcept { return p_; }
  /// Voxel edge, m.
  [[nodiscard]] float resolution() const noexcept { return p_.resolution; }
  /// The voxel containing `p` (m).
  [[nodiscard]] VoxelKey key_of(const Eigen::Vector3f& p) const {
    return voxel_of(p, p_.resolution);
  }
  /// Centre of voxel `k`, m.
  [[nodiscard]] Eigen::Vector3f centre_of(const VoxelKey& k) const {
    return voxel_centre(k, p_.resolution);
  }

  /// Computes the frame's observation from `points` (map frame, m) seen from `origin`; the map
  /// itself is unchanged until `commit()`. Points that are not finite or lie beyond the key range
  /// are skipped and counted (`skipped_points()`). `no_return_directions` (unit vectors) give
  /// artificial endpoints when `artificial_endpoint_range > 0` and are ignored otherwise.
  /// Throws `InvalidArgument` for a non-finite or out-of-range origin.
  template <PointCloud C>
  void observe(const C& points, const Eigen::Vector3f& origin,
               std::span<const Eigen::Vector3f> no_return_directions = {});

  /// Applies the last observation: log-odds += hit/miss, clamped. The observation stays readable
  /// (`observed`, `for_each_observed`) until the next `observe`; committing it again has no
  /// further effect.
  void commit() {
    commit([](const VoxelKey&, Occupancy) { return true; });
  }
  /// Applies the voxels of the last observation for which `keep(key, Occupancy)` is true; the
  /// others leave the map unchanged. Same once-only rule as `commit()`.
  template <class Keep>
  void commit(Keep&& keep);

  /// observe + commit.
  template <PointCloud C>
  void integrate(const C& points, const Eigen::Vector3f& origin,
                 std::span<const Eigen::Vector3f> no_return_directions = {}) {
    observe(points, origin, no_return_directions);
    commit();
  }

  /// The map's occupancy of voxel `k`.
  [[nodiscard]] Occupancy state(const VoxelKey& k) const {
    const Block* b = find(block_of(k));
    if (b == nullptr) return Occupancy::kUnknown;
    const int i = local_index(k);
    if (!b->known[i]) return Occupancy::kUnknown;
    return b->log_odds[i] >= l_thr_ ? Occupancy::kOccupied : Occupancy::kFree;
  }
  /// Occupancy probability of voxel `k`, or 0.5 when unknown.
  [[nodiscard]] float probability(const VoxelKey& k) const {
    const Block* b = find(block_of(k));
    if (b == nullptr || !b->known[local_index(k)]) return 0.5f;
    return 1.0f / (1.0f + std::exp(-b->log_odds[local_index(k)]));
  }
  /// Voxel `k` in the last observation (kUnknown: not seen, or dropped by the border rule).
  [[nodiscard]] Occupancy observed(const VoxelKey& k) const {
    const Block* b = find(block_of(k));
    if (b == nullptr) return Occupancy::kUnknown;
    const int i = local_index(k);
    return b->stamp[i] == frame_ ? to_occupancy(b->frame_state[i]) : Occupancy::kUnknown;
  }
  /// Calls `f(key, Occupancy)` for each voxel of the last observation (until the next `observe`).
  template <class F>
  void for_each_observed(F&& f) const {
    for (const Touched& t : touched_) {
      const Block& b = *blocks_[t.block];
      const std::uint8_t s = b.frame_state[t.index];
      if (s != kNone) f(key_at(b, t.index), to_occupancy(s));
    }
  }
  /// Calls `f(key, Occupancy)` for every known voxel, block by block.
  template <class F>
  void for_each_voxel(F&& f) const {
    for (const auto& bp : blocks_) {
      for (int i = 0; i < kBlockVoxels; ++i) {
        if (bp->known[i])
          f(key_at(*bp, i), bp->log_odds[i] >= l_thr_ ? Occupancy::kOccupied : Occupancy::kFree);
      }
    }
  }

  /// Points skipped by the last `observe` (non-finite or out of range).
  [[nodiscard]] std::int64_t skipped_points() const noexcept { return skipped_; }
  /// Allocated blocks.
  [[nodiscard]] std::size_t block_count() const noexcept { return blocks_.size(); }
  /// Heap bytes held by blocks, hash table and scratch.
  [[nodiscard]] std::size_t memory_bytes() const noexcept {
    return blocks_.size() * (sizeof(Block) + sizeof(std::unique_ptr<Block>)) +
           table_.size() * sizeof(Entry) + touched_.capacity() * sizeof(Touched) +
           grid_.capacity() + point_index_.capacity() * sizeof(std::int32_t) +
           xyz_.capacity() * sizeof(float) + beam_ends_.capacity() * sizeof(Eigen::Vector3f);
  }
  /// Drops blocks whose centre is farther than `radius` (m) from `centre`.
  void evict_beyond(const Eigen::Vector3f& centre, float radius);
  /// Removes everything.
  void clear() {
    blocks_.clear();
    touched_.clear();
    table_.assign(64, Entry{kEmpty, 0});
    used_ = 0;
    invalidate_cache();
  }

 private:
  static constexpr std::uint8_t kNone = 0, kFreeState = 1, kOcc = 2;
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  struct Block {
    VoxelKey origin;  // block coordinates
    std::array<float, kBlockVoxels> log_odds{};
    std::array<std::uint32_t, kBlockVoxels> stamp{};
    std::array<std::uint8_t, kBlockVoxels> frame_state{};
    std::array<std::uint8_t, kBlockVoxels> known{};
  };
  struct Entry {
    std::uint64_t key;
    std::uint32_t block;
  };
  struct Touched {
    std::uint32_t block;
    std::uint16_t index;
  };
  struct Slot {
    Block* block;
    std::uint32_t block_index;
    int index;
  };
  // Dense scratch grid bits.
  static constexpr std::uint8_t kGridFree = 1, kGridOcc = 2, kGridDropped = 4;

  static Occupancy to_occupancy(std::uint8_t s) {
    return s == kOcc ? Occupancy::kOccupied
                     : (s == kFreeState ? Occupancy::kFree : Occupancy::kUnknown);
  }
  static VoxelKey block_of(const VoxelKey& k) {
    return {k.x >> kBlockBits, k.y >> kBlockBits, k.z >> kBlockBits};
  }
  static int local_index(const VoxelKey& k) {
    constexpr int m = kBlockEdge - 1;
    return (k.x & m) | ((k.y & m) << kBlockBits) | ((k.z & m) << (2 * kBlockBits));
  }
  static VoxelKey key_at(const Block& b, int i) {
    constexpr int m = kBlockEdge - 1;
    return {(b.origin.x << kBlockBits) | (i & m),
            (b.origin.y << kBlockBits) | ((i >> kBlockBits) & m),
            (b.origin.z << kBlockBits) | ((i >> (2 * kBlockBits)) & m)};
  }
  static std::size_t hash(std::uint64_t key) {
    // fmix64 (MurmurHash3's finaliser): every key bit reaches the low bits the table uses.
    key ^= key >> 33;
    key *= 0xff51afd7ed558ccdull;
    key ^= key >> 33;
    key *= 0xc4ceb9fe1a85ec53ull;
    key ^= key >> 33;
    return static_cast<std::size_t>(key);
  }
  [[nodiscard]] const Block* find(const VoxelKey& block_key) const {
    const std::uint64_t key = pack(block_key);
    const std::size_t mask = table_.size() - 1;
    for (std::size_t h = hash(key) & mask;; h = (h + 1) & mask) {
      if (table_[h].key == key) return blocks_[table_[h].block].get();
      if (table_[h].key == kEmpty) return nullptr;
    }
  }
  [[gnu::noinline]] inline std::uint32_t find_or_add(const VoxelKey& block_key);
  void rebuild_table(std::size_t capacity);
  // The voxel slot of `k`, creating its block. A direct-mapped cache of 8³ block slots (the
  // blocks of a 6.4 m cube at 0.1 m, wrapping) answers almost every lookup of a frame without
  // hashing: beams from one origin stay in its neighbourhood.
  MOTH_ALWAYS_INLINE Slot slot(const VoxelKey& k);
  static std::size_t cache_slot(const VoxelKey& bk) {
    constexpr int m = kCacheEdge - 1;
    return static_cast<std::size_t>((bk.x & m) | ((bk.y & m) << kCacheBits) |
                                    ((bk.z & m) << (2 * kCacheBits)));
  }
  void invalidate_cache() {
    for (CacheEntry& c : cache_) c.index = kNoBlock;
  }
  MOTH_ALWAYS_INLINE void mark_at(Block& b, std::uint32_t block_index, int index,
                                  std::uint8_t state);
  // The beam origin → end: every voxel before the end's free, the end's `hit ? occupied : free`.
  void cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& end, bool hit);
  // Visits the voxels from `from` to `to` (`traverse_voxels`) as `visit(block, block_index,
  // local_index)` until it returns false; consecutive voxels mostly share a block, which is then
  // reused without a lookup.
  template <class Visit>
  MOTH_ALWAYS_INLINE void walk(const Eigen::Vector3f& from, const Eigen::Vector3f& to,
                               Visit&& visit);
  // Calls f(end, key of end, hit) for each beam of the frame: points (cut at max_range), then
  // artificial endpoints; with one beam per endpoint voxel, runs of points ending in the same
  // voxel give one beam. Counts the skipped points.
  template <PointCloud C, class F>
  MOTH_ALWAYS_INLINE void for_each_beam(const C& points, const Eigen::Vector3f& origin,
                                        std::span<const Eigen::Vector3f> no_return_directions,
                                        F&& f);
  // Calls f(end, key of end) for each artificial endpoint (none when they are off); counts the
  // skipped directions.
  template <class F>
  MOTH_ALWAYS_INLINE void for_each_artificial_beam(
      const Eigen::Vector3f& origin, std::span<const Eigen::Vector3f> no_return_directions, F&& f);
  // The points as packed x, y, z floats: the cloud's own storage when it is laid out so
  // (`Cloud3f`, `Matrix3Xf`), else a copy in scratch.
  template <PointCloud C>
  const float* packed_xyz(const C& points);
  // Whether `max_range` may cut a beam to a point in `box`: false when the box's farthest corner
  // is within range (the norm is monotonic in each coordinate's magnitude, a margin covers
  // rounding).
  [[nodiscard]] bool beams_may_be_cut(const PointBox& box, const Eigen::Vector3f& origin) const;
  // Marks the voxels of the beams origin → ends[i] free in the grid (the ends' voxels included),
  // two walks in lockstep: the grid is or-ed into, so the order of the walks does not matter, and
  // two independent walks overlap their step latency.
  void walk_grid_interleaved(const Eigen::Vector3f& origin, std::span<const Eigen::Vector3f> ends);
  // Sizes the dense grid over [lo, hi] plus a one-voxel margin (so that every marked voxel's
  // face neighbours lie inside), aligned to blocks; false when it would exceed the limit.
  bool setup_grid(const VoxelKey& lo, const VoxelKey& hi);
  [[nodiscard]] std::int64_t grid_index(const VoxelKey& k) const {
    return k.x + g_nx_ * (k.y + g_ny_ * static_cast<std::int64_t>(k.z)) - g_base_;
  }
  // After the grid walk: the border rule on the grid, then the voxels moved into the blocks,
  // block by block, clearing the grid on the way.
  void finish_dense(bool border);
  // Calls f(grid index, key) for each non-zero grid voxel, block by block (rows of a block's
  // eight voxels are tested eight bytes at a time).
  template <class F>
  void for_each_grid_voxel(F&& f);
  // Whether voxel `k` is known in the map (one-block memo: neighbours mostly share a block).
  [[nodiscard]] bool known(const VoxelKey& k);

  void drop_free_bordering_unknown();

  HashedOccupancyMapParams p_;
  float l_hit_ = 0, l_miss_ = 0, l_min_ = 0, l_max_ = 0, l_thr_ = 0;
  std::vector<std::unique_ptr<Block>> blocks_;
  std::vector<Entry> table_;
  std::size_t used_ = 0;
  std::vector<Touched> touched_;
  std::vector<std::size_t> drop_;
  std::vector<std::uint8_t> grid_;  // dense scratch, all zero between frames
  std::vector<std::int32_t>
      point_index_;         // per point of a chunk of the frame: grid index, −1 = skipped
  std::vector<float> xyz_;  // the frame's points as packed floats, for other cloud types
  std::vector<Eigen::Vector3f>
      beam_ends_;  // the frame's beams in the grid, walked after they are collected
  VoxelKey g_lo_{};
  std::int64_t g_nx_ = 0, g_ny_ = 0, g_nz_ = 0, g_base_ = 0;
  const Block* known_memo_ = nullptr;
  VoxelKey known_memo_key_{};
  bool known_memo_valid_ = false;
  std::uint32_t frame_ = 0;
  static constexpr int kCacheBits = 3;
  static constexpr int kCacheEdge = 1 << kCacheBits;
  static constexpr std::uint32_t kNoBlock = ~std::uint32_t{0};
  struct CacheEntry {
    VoxelKey block{};
    std::uint32_t index = kNoBlock;
  };
  std::array<CacheEntry, kCacheEdge * kCacheEdge * kCacheEdge> cache_{};
  bool committed_ = false;
  std::int64_t skipped_ = 0;
};

static_assert(OccupancyMap<HashedOccupancyMap>);

}  // namespace moth

// Member definitions.
#include "moth/map/impl/hashed_occupancy_map_impl.hpp"
