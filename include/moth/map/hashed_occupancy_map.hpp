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
  /// the same either way (tested); the grid is faster (a long-throw frame with a beam per point:
  /// 15 → 10 ms, before the batched passes below). 0: always walk the blocks.
  ///
  /// In the grid, when no beam can be cut by `max_range` (no limit, or the frame's box lies
  /// within it), a frame is three flat passes: the box (`accepted_points_box`), every point's grid
  /// index (`voxel_grid_indices`, both eight or four points at a time), and one test a point of
  /// the endpoint's occupied bit, which collects the beams; the beams are then walked two at a
  /// time (`VoxelWalk`). Simulated HoloLens 2 frames, one beam per endpoint voxel: long throw
  /// 2.05 → 0.67 ms, AHAT 2.92 → 0.58 ms a frame (OctoMap's fastest mode: 4.1 and 3.3 ms).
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
  [[nodiscard]] VoxelKey key_of(const Eigen::Vector3f& p) const { return voxel_of(p, p_.resolution); }
  /// Centre of voxel `k`, m.
  [[nodiscard]] Eigen::Vector3f centre_of(const VoxelKey& k) const { return voxel_centre(k, p_.resolution); }

  /// Computes the frame's observation from `points` (map frame, m) seen from `origin`; the map
  /// itself is unchanged until `commit()`. Points that are not finite or lie beyond the key range
  /// are skipped and counted (`skipped_points()`). `no_return_directions` (unit vectors) give
  /// artificial endpoints when `artificial_endpoint_range > 0` and are ignored otherwise.
  /// Throws `InvalidArgument` for a non-finite or out-of-range origin.
  template <PointCloud C>
  void observe(const C& points, const Eigen::Vector3f& origin,
               std::span<const Eigen::Vector3f> no_return_directions = {}) {
    if (!voxel_in_range(origin, p_.resolution)) {
      raise_invalid("HashedOccupancyMap::observe: origin (", origin.x(), ", ", origin.y(), ", ", origin.z(),
                    ") is not finite or beyond the map's key range");
    }
    if (p_.eviction_radius > 0.0f) evict_beyond(origin, p_.eviction_radius);
    ++frame_;
    touched_.clear();
    committed_ = false;
    skipped_ = 0;
    const std::size_t n = traits::size(points);
    const bool one_per_voxel = p_.beams != BeamMode::kEveryPoint;
    // Pass 1: the box the beams can reach (points and origin; artificial endpoints lie within
    // their range of the origin). Skipped points are replaced by the origin, branch-free.
    const float* const xyz = packed_xyz(points);
    const PointBox box = accepted_points_box(xyz, n, origin, p_.resolution);
    Eigen::Vector3f lo = box.lo, hi = box.hi;
    if (p_.artificial_endpoint_range > 0.0f && !no_return_directions.empty()) {
      lo = lo.cwiseMin(origin - Eigen::Vector3f::Constant(p_.artificial_endpoint_range));
      hi = hi.cwiseMax(origin + Eigen::Vector3f::Constant(p_.artificial_endpoint_range));
    }
    const bool border = p_.free_border == FreeBorderRule::kUnknownInMap;
    if (voxel_in_range(lo, p_.resolution) && voxel_in_range(hi, p_.resolution) &&
        setup_grid(key_of(lo), key_of(hi))) {
      // The beams are collected first (setting the endpoints' occupied bits, which alone decide
      // which points cast with one beam per endpoint voxel), then walked in the grid.
      std::uint8_t* const g = grid_.data();
      beam_ends_.clear();
      if (!beams_may_be_cut(box, origin)) {
        // Pass 2: the grid index of every point's voxel; pass 3: the beams, one test a point
        // before any walking (with one beam per endpoint voxel, most points end in a voxel
        // already occupied this frame). In chunks, so the indices stay in the L1 cache.
        const VoxelGridShape shape{g_lo_, static_cast<std::int32_t>(g_nx_), static_cast<std::int32_t>(g_ny_),
                                   static_cast<std::int32_t>(g_nz_)};
        constexpr std::size_t kChunk = 2048;
        point_index_.resize(std::min(n, kChunk));
        std::int32_t* const index = point_index_.data();
        for (std::size_t begin = 0; begin < n; begin += kChunk) {
          const std::size_t count = std::min(kChunk, n - begin);
          const float* const chunk = xyz + 3 * begin;
          skipped_ += static_cast<std::int64_t>(voxel_grid_indices(chunk, count, p_.resolution, shape, index));
          for (std::size_t i = 0; i < count; ++i) {
            const std::int32_t e = index[i];
            if (e < 0 || (one_per_voxel && (g[e] & kGridOcc) != 0)) continue;
            g[e] |= kGridOcc;
            beam_ends_.emplace_back(chunk[3 * i], chunk[3 * i + 1], chunk[3 * i + 2]);
          }
        }
        for_each_artificial_beam(origin, no_return_directions,
                                 [&](const Eigen::Vector3f& end, const VoxelKey&) { beam_ends_.push_back(end); });
      } else {
        // Beams that `max_range` may cut: point by point.
        for_each_beam(points, origin, no_return_directions,
                      [&](const Eigen::Vector3f& end, const VoxelKey& key, bool hit) {
                        if (hit) {
                          const std::int64_t e = grid_index(key);
                          if (one_per_voxel && (g[e] & kGridOcc) != 0) return;
                          g[e] |= kGridOcc;
                        }
                        beam_ends_.push_back(end);
                      });
      }
      walk_grid_interleaved(origin, beam_ends_);  // free bits, or-ed: occupied wins
      finish_dense(border);
      return;
    }
    // Frames too large for the grid: straight into the blocks.
    for_each_beam(points, origin, no_return_directions, [&](const Eigen::Vector3f& end, const VoxelKey& key, bool hit) {
      if (hit && one_per_voxel) {
        const Slot s = slot(key);
        if (s.block->stamp[s.index] == frame_ && s.block->frame_state[s.index] == kOcc) return;
      }
      cast(origin, end, hit);
    });
    if (border) drop_free_bordering_unknown();
  }

  /// Applies the last observation: log-odds += hit/miss, clamped. The observation stays readable
  /// (`observed`, `for_each_observed`) until the next `observe`; committing it again has no
  /// further effect.
  void commit() {
    commit([](const VoxelKey&, Occupancy) { return true; });
  }
  /// Applies the voxels of the last observation for which `keep(key, Occupancy)` is true; the
  /// others leave the map unchanged. Same once-only rule as `commit()`.
  template <class Keep>
  void commit(Keep&& keep) {
    if (committed_) return;
    committed_ = true;
    for (const Touched& t : touched_) {
      Block& b = *blocks_[t.block];
      const std::uint8_t s = b.frame_state[t.index];
      if (s == kNone || !keep(key_at(b, t.index), to_occupancy(s))) continue;
      float lo = b.known[t.index] ? b.log_odds[t.index] : 0.0f;
      lo += s == kOcc ? l_hit_ : l_miss_;
      b.log_odds[t.index] = std::clamp(lo, l_min_, l_max_);
      b.known[t.index] = 1;
    }
  }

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
        if (bp->known[i]) f(key_at(*bp, i), bp->log_odds[i] >= l_thr_ ? Occupancy::kOccupied : Occupancy::kFree);
      }
    }
  }

  /// Points skipped by the last `observe` (non-finite or out of range).
  [[nodiscard]] std::int64_t skipped_points() const noexcept { return skipped_; }
  /// Allocated blocks.
  [[nodiscard]] std::size_t block_count() const noexcept { return blocks_.size(); }
  /// Heap bytes held by blocks, hash table and scratch.
  [[nodiscard]] std::size_t memory_bytes() const noexcept {
    return blocks_.size() * (sizeof(Block) + sizeof(std::unique_ptr<Block>)) + table_.size() * sizeof(Entry) +
           touched_.capacity() * sizeof(Touched) + grid_.capacity() + point_index_.capacity() * sizeof(std::int32_t) +
           xyz_.capacity() * sizeof(float) + beam_ends_.capacity() * sizeof(Eigen::Vector3f);
  }
  /// Drops blocks whose centre is farther than `radius` (m) from `centre`.
  void evict_beyond(const Eigen::Vector3f& centre, float radius) {
    const float r2 = radius * radius;
    const float block_size = p_.resolution * static_cast<float>(kBlockEdge);
    const auto far = [&](const std::unique_ptr<Block>& b) {
      const Eigen::Vector3f c = (b->origin.vector().cast<float>() + Eigen::Vector3f::Constant(0.5f)) * block_size;
      return (c - centre).squaredNorm() > r2;
    };
    if (std::none_of(blocks_.begin(), blocks_.end(), far)) return;
    touched_.clear();  // indices into blocks_ would dangle
    std::erase_if(blocks_, far);
    rebuild_table(table_.size());
    invalidate_cache();
  }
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
    return s == kOcc ? Occupancy::kOccupied : (s == kFreeState ? Occupancy::kFree : Occupancy::kUnknown);
  }
  static VoxelKey block_of(const VoxelKey& k) { return {k.x >> kBlockBits, k.y >> kBlockBits, k.z >> kBlockBits}; }
  static int local_index(const VoxelKey& k) {
    constexpr int m = kBlockEdge - 1;
    return (k.x & m) | ((k.y & m) << kBlockBits) | ((k.z & m) << (2 * kBlockBits));
  }
  static VoxelKey key_at(const Block& b, int i) {
    constexpr int m = kBlockEdge - 1;
    return {(b.origin.x << kBlockBits) | (i & m), (b.origin.y << kBlockBits) | ((i >> kBlockBits) & m),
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
  [[gnu::noinline]] std::uint32_t find_or_add(const VoxelKey& block_key) {
    const std::uint64_t key = pack(block_key);
    std::size_t mask = table_.size() - 1;
    for (std::size_t h = hash(key) & mask;; h = (h + 1) & mask) {
      if (table_[h].key == key) return table_[h].block;
      if (table_[h].key == kEmpty) break;
    }
    if (2 * (used_ + 1) > table_.size()) rebuild_table(table_.size() * 2);
    auto b = std::make_unique<Block>();
    b->origin = block_key;
    blocks_.push_back(std::move(b));
    const auto index = static_cast<std::uint32_t>(blocks_.size() - 1);
    mask = table_.size() - 1;
    std::size_t h = hash(key) & mask;
    while (table_[h].key != kEmpty) h = (h + 1) & mask;
    table_[h] = {key, index};
    ++used_;
    return index;
  }
  void rebuild_table(std::size_t capacity) {
    while (capacity < 2 * blocks_.size() + 2) capacity *= 2;
    table_.assign(capacity, Entry{kEmpty, 0});
    const std::size_t mask = capacity - 1;
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const std::uint64_t key = pack(blocks_[b]->origin);
      std::size_t h = hash(key) & mask;
      while (table_[h].key != kEmpty) h = (h + 1) & mask;
      table_[h] = {key, static_cast<std::uint32_t>(b)};
    }
    used_ = blocks_.size();
  }
  // The voxel slot of `k`, creating its block. A direct-mapped cache of 8³ block slots (the
  // blocks of a 6.4 m cube at 0.1 m, wrapping) answers almost every lookup of a frame without
  // hashing: beams from one origin stay in its neighbourhood.
  MOTH_ALWAYS_INLINE Slot slot(const VoxelKey& k) {
    const VoxelKey bk = block_of(k);
    CacheEntry& c = cache_[cache_slot(bk)];
    if (c.block != bk || c.index == kNoBlock) {
      c.block = bk;
      c.index = find_or_add(bk);  // cold: out of line
    }
    return {blocks_[c.index].get(), c.index, local_index(k)};
  }
  static std::size_t cache_slot(const VoxelKey& bk) {
    constexpr int m = kCacheEdge - 1;
    return static_cast<std::size_t>((bk.x & m) | ((bk.y & m) << kCacheBits) | ((bk.z & m) << (2 * kCacheBits)));
  }
  void invalidate_cache() {
    for (CacheEntry& c : cache_) c.index = kNoBlock;
  }
  MOTH_ALWAYS_INLINE void mark_at(Block& b, std::uint32_t block_index, int index, std::uint8_t state) {
    if (b.stamp[index] != frame_) {
      b.stamp[index] = frame_;
      b.frame_state[index] = state;
      touched_.push_back({block_index, static_cast<std::uint16_t>(index)});
    } else if (state == kOcc) {
      b.frame_state[index] = kOcc;  // occupied wins within a frame
    }
  }
  // The beam origin → end: every voxel before the end's free, the end's `hit ? occupied : free`.
  void cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& end, bool hit) {
    Block* last_block = nullptr;
    std::uint32_t last_bi = 0;
    int last_i = 0;
    walk(origin, end, [&](Block& b, std::uint32_t bi, int i) {
      if (last_block != nullptr) mark_at(*last_block, last_bi, last_i, kFreeState);
      last_block = &b;
      last_bi = bi;
      last_i = i;
      return true;
    });
    mark_at(*last_block, last_bi, last_i, hit ? kOcc : kFreeState);
  }
  // Visits the voxels from `from` to `to` (`traverse_voxels`) as `visit(block, block_index,
  // local_index)` until it returns false; consecutive voxels mostly share a block, which is then
  // reused without a lookup.
  template <class Visit>
  MOTH_ALWAYS_INLINE void walk(const Eigen::Vector3f& from, const Eigen::Vector3f& to, Visit&& visit) {
    VoxelKey block = block_of(key_of(from));
    Slot s = slot(key_of(from));
    traverse_voxels(from, to, p_.resolution, [&](const VoxelKey& k) -> bool {
      const VoxelKey bk = block_of(k);
      if (bk != block) {
        s = slot(k);
        block = bk;
      } else {
        s.index = local_index(k);
      }
      return visit(*s.block, s.block_index, s.index);
    });
  }
  // Calls f(end, key of end, hit) for each beam of the frame: points (cut at max_range), then
  // artificial endpoints; with one beam per endpoint voxel, runs of points ending in the same
  // voxel give one beam. Counts the skipped points.
  template <PointCloud C, class F>
  MOTH_ALWAYS_INLINE void for_each_beam(const C& points, const Eigen::Vector3f& origin,
                                        std::span<const Eigen::Vector3f> no_return_directions, F&& f) {
    const std::size_t n = traits::size(points);
    const bool one_per_voxel = p_.beams != BeamMode::kEveryPoint;
    const float inv_res = 1.0f / p_.resolution;
    const bool cut = p_.max_range > 0.0f;
    VoxelKey previous_end{kMaxVoxelCoordinate + 1, 0, 0};  // no key equals it
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = traits::point(points, i);
      if (!voxel_in_range(p, p_.resolution)) {
        ++skipped_;
        continue;
      }
      Eigen::Vector3f end = p;
      bool hit = true;
      if (cut) {
        const detail::BeamEnd c = detail::cut_beam(origin, p, p_.max_range);
        end = c.end;
        hit = c.hit;
      }
      const VoxelKey key = detail::voxel_of_scaled(end, inv_res);
      if (hit && one_per_voxel) {
        // Neighbouring pixels mostly end in the same voxel: compare keys before anything else.
        if (key == previous_end) continue;
        previous_end = key;
      }
      f(end, key, hit);
    }
    for_each_artificial_beam(origin, no_return_directions,
                             [&](const Eigen::Vector3f& end, const VoxelKey& key) { f(end, key, false); });
  }
  // Calls f(end, key of end) for each artificial endpoint (none when they are off); counts the
  // skipped directions.
  template <class F>
  MOTH_ALWAYS_INLINE void for_each_artificial_beam(const Eigen::Vector3f& origin,
                                                   std::span<const Eigen::Vector3f> no_return_directions, F&& f) {
    if (p_.artificial_endpoint_range <= 0.0f) return;
    const float inv_res = 1.0f / p_.resolution;
    for (const Eigen::Vector3f& d : no_return_directions) {
      if (!d.allFinite() || !(d.squaredNorm() > 0.0f)) {
        ++skipped_;
        continue;
      }
      const Eigen::Vector3f end = origin + d.normalized() * p_.artificial_endpoint_range;
      if (!voxel_in_range(end, p_.resolution)) {
        ++skipped_;
        continue;
      }
      f(end, detail::voxel_of_scaled(end, inv_res));
    }
  }
  // The points as packed x, y, z floats: the cloud's own storage when it is laid out so
  // (`Cloud3f`, `Matrix3Xf`), else a copy in scratch.
  template <PointCloud C>
  const float* packed_xyz(const C& points) {
    if constexpr (std::is_same_v<C, Cloud3f>) {
      return points.empty() ? nullptr : points.data()->data();
    } else if constexpr (std::is_same_v<C, Eigen::Matrix3Xf>) {
      return points.data();
    } else {
      const std::size_t n = traits::size(points);
      xyz_.resize(3 * n);
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f p = traits::point(points, i);
        xyz_[3 * i] = p.x(), xyz_[3 * i + 1] = p.y(), xyz_[3 * i + 2] = p.z();
      }
      return xyz_.data();
    }
  }
  // Whether `max_range` may cut a beam to a point in `box`: false when the box's farthest corner
  // is within range (the norm is monotonic in each coordinate's magnitude, a margin covers
  // rounding).
  [[nodiscard]] bool beams_may_be_cut(const PointBox& box, const Eigen::Vector3f& origin) const {
    if (!(p_.max_range > 0.0f)) return false;
    const Eigen::Vector3f far = (box.lo - origin).cwiseAbs().cwiseMax((box.hi - origin).cwiseAbs());
    return !(far.norm() <= 0.9999f * p_.max_range);
  }
  // Marks the voxels of the beams origin → ends[i] free in the grid (the ends' voxels included),
  // two walks in lockstep: the grid is or-ed into, so the order of the walks does not matter, and
  // two independent walks overlap their step latency.
  void walk_grid_interleaved(const Eigen::Vector3f& origin, std::span<const Eigen::Vector3f> ends) {
    std::uint8_t* const g = grid_.data();
    const std::int64_t sy = g_nx_, sz = g_nx_ * g_ny_;
    const std::int64_t origin_index = grid_index(key_of(origin));
    if (!ends.empty()) g[origin_index] |= kGridFree;
    auto finish = [&](VoxelWalk& w) {
      while (w.remaining() > 0) {
        w.step();
        g[w.index()] |= kGridFree;
      }
    };
    std::size_t i = 0;
    for (; i + 2 <= ends.size(); i += 2) {
      VoxelWalk a(origin, ends[i], p_.resolution), b(origin, ends[i + 1], p_.resolution);
      a.track_index(origin_index, 1, sy, sz);
      b.track_index(origin_index, 1, sy, sz);
      for (std::int64_t k = std::min(a.remaining(), b.remaining()); k > 0; --k) {
        a.step();
        b.step();
        g[a.index()] |= kGridFree;
        g[b.index()] |= kGridFree;
      }
      finish(a);
      finish(b);
    }
    if (i < ends.size()) {
      VoxelWalk a(origin, ends[i], p_.resolution);
      a.track_index(origin_index, 1, sy, sz);
      finish(a);
    }
  }
  // Sizes the dense grid over [lo, hi] plus a one-voxel margin (so that every marked voxel's
  // face neighbours lie inside), aligned to blocks; false when it would exceed the limit.
  bool setup_grid(const VoxelKey& lo, const VoxelKey& hi) {
    constexpr int kMask = kBlockEdge - 1;
    g_lo_ = {(lo.x - 1) & ~kMask, (lo.y - 1) & ~kMask, (lo.z - 1) & ~kMask};
    const VoxelKey g_hi{((hi.x + 1) | kMask) + 1, ((hi.y + 1) | kMask) + 1, ((hi.z + 1) | kMask) + 1};  // exclusive
    g_nx_ = static_cast<std::int64_t>(g_hi.x) - g_lo_.x;
    g_ny_ = static_cast<std::int64_t>(g_hi.y) - g_lo_.y;
    g_nz_ = static_cast<std::int64_t>(g_hi.z) - g_lo_.z;
    const double cells = static_cast<double>(g_nx_) * static_cast<double>(g_ny_) * static_cast<double>(g_nz_);
    const double limit = std::min(static_cast<double>(p_.max_scratch_voxels),
                                  static_cast<double>(std::numeric_limits<std::int32_t>::max()));  // int32 indices
    if (!(cells <= limit)) return false;
    const auto size = static_cast<std::size_t>(g_nx_ * g_ny_ * g_nz_);
    if (grid_.size() < size) grid_.assign(size, 0);  // kept all-zero between frames
    g_base_ = g_lo_.x + g_nx_ * (g_lo_.y + g_ny_ * static_cast<std::int64_t>(g_lo_.z));
    return true;
  }
  [[nodiscard]] std::int64_t grid_index(const VoxelKey& k) const {
    return k.x + g_nx_ * (k.y + g_ny_ * static_cast<std::int64_t>(k.z)) - g_base_;
  }
  // After the grid walk: the border rule on the grid, then the voxels moved into the blocks,
  // block by block, clearing the grid on the way.
  void finish_dense(bool border) {
    std::uint8_t* const g = grid_.data();
    const std::int64_t sy = g_nx_, sz = g_nx_ * g_ny_;
    if (border) {
      known_memo_valid_ = false;  // blocks may have come and gone since the last frame
      const std::int64_t offsets[6] = {1, -1, sy, -sy, sz, -sz};  // kFaceNeighbours in the grid
      for_each_grid_voxel([&](std::int64_t i, const VoxelKey& k) {
        if ((g[i] & (kGridFree | kGridOcc)) != kGridFree) return;
        for (int f = 0; f < 6; ++f) {
          if ((g[i + offsets[f]] & (kGridFree | kGridOcc)) != 0) continue;  // seen this frame
          if (!known(k + kFaceNeighbours[f])) {
            g[i] |= kGridDropped;  // a bit of its own: still "seen" for its neighbours
            return;
          }
        }
      });
    }
    std::uint32_t block_index = kNoBlock;
    VoxelKey block_key{};
    for_each_grid_voxel([&](std::int64_t i, const VoxelKey& k) {
      const std::uint8_t bits = g[i];
      g[i] = 0;
      if ((bits & kGridDropped) != 0 || (bits & (kGridFree | kGridOcc)) == 0) return;
      const VoxelKey bk = block_of(k);
      if (block_index == kNoBlock || bk != block_key) {
        block_key = bk;
        block_index = slot(k).block_index;
      }
      Block& b = *blocks_[block_index];
      const int li = local_index(k);
      b.stamp[li] = frame_;
      b.frame_state[li] = (bits & kGridOcc) != 0 ? kOcc : kFreeState;
      touched_.push_back({block_index, static_cast<std::uint16_t>(li)});
    });
  }
  // Calls f(grid index, key) for each non-zero grid voxel, block by block (rows of a block's
  // eight voxels are tested eight bytes at a time).
  template <class F>
  void for_each_grid_voxel(F&& f) {
    const std::uint8_t* const g = grid_.data();
    for (std::int64_t z0 = 0; z0 < g_nz_; z0 += kBlockEdge) {
      for (std::int64_t y0 = 0; y0 < g_ny_; y0 += kBlockEdge) {
        for (std::int64_t x0 = 0; x0 < g_nx_; x0 += kBlockEdge) {
          for (std::int64_t z = z0; z < z0 + kBlockEdge; ++z) {
            for (std::int64_t y = y0; y < y0 + kBlockEdge; ++y) {
              const std::int64_t row = x0 + g_nx_ * (y + g_ny_ * z);
              std::uint64_t word;
              std::memcpy(&word, g + row, sizeof word);
              if (word == 0) continue;
              for (std::int64_t x = 0; x < kBlockEdge; ++x) {
                if (g[row + x] == 0) continue;
                f(row + x, VoxelKey{static_cast<std::int32_t>(g_lo_.x + x0 + x), static_cast<std::int32_t>(g_lo_.y + y),
                                    static_cast<std::int32_t>(g_lo_.z + z)});
              }
            }
          }
        }
      }
    }
  }
  // Whether voxel `k` is known in the map (one-block memo: neighbours mostly share a block).
  [[nodiscard]] bool known(const VoxelKey& k) {
    const VoxelKey bk = block_of(k);
    if (!(known_memo_valid_ && bk == known_memo_key_)) {
      known_memo_key_ = bk;
      known_memo_ = find(bk);
      known_memo_valid_ = true;
    }
    return known_memo_ != nullptr && known_memo_->known[local_index(k)] != 0;
  }

  void drop_free_bordering_unknown() {
    static constexpr int kOffsets[6] = {1, -1, kBlockEdge, -kBlockEdge, kBlockEdge * kBlockEdge, -kBlockEdge * kBlockEdge};
    constexpr int kMask = kBlockEdge - 1;
    drop_.clear();
    for (std::size_t t = 0; t < touched_.size(); ++t) {
      const Block& b = *blocks_[touched_[t].block];
      const int i = touched_[t].index;
      if (b.frame_state[i] != kFreeState) continue;
      const int local[3] = {i & kMask, (i >> kBlockBits) & kMask, (i >> (2 * kBlockBits)) & kMask};
      for (int f = 0; f < 6; ++f) {
        const int axis = f / 2;
        const bool inside = (f % 2 == 0) ? local[axis] < kMask : local[axis] > 0;
        const Block* nb;
        int ni;
        if (inside) {  // five of six neighbours, usually: same block, no hashing
          nb = &b;
          ni = i + kOffsets[f];
        } else {
          const VoxelKey n = key_at(b, i) + kFaceNeighbours[f];
          nb = find(block_of(n));
          ni = local_index(n);
        }
        const bool seen_now = nb != nullptr && nb->stamp[ni] == frame_ && nb->frame_state[ni] != kNone;
        const bool known = nb != nullptr && nb->known[ni];
        if (!seen_now && !known) {
          drop_.push_back(t);
          break;
        }
      }
    }
    // Dropped after the scan, so every voxel is judged against the same observation.
    for (const std::size_t t : drop_) blocks_[touched_[t].block]->frame_state[touched_[t].index] = kNone;
  }

  HashedOccupancyMapParams p_;
  float l_hit_ = 0, l_miss_ = 0, l_min_ = 0, l_max_ = 0, l_thr_ = 0;
  std::vector<std::unique_ptr<Block>> blocks_;
  std::vector<Entry> table_;
  std::size_t used_ = 0;
  std::vector<Touched> touched_;
  std::vector<std::size_t> drop_;
  std::vector<std::uint8_t> grid_;  // dense scratch, all zero between frames
  std::vector<std::int32_t> point_index_;  // per point of a chunk of the frame: grid index, −1 = skipped
  std::vector<float> xyz_;                 // the frame's points as packed floats, for other cloud types
  std::vector<Eigen::Vector3f> beam_ends_;  // the frame's beams in the grid, walked after they are collected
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
