#pragma once
/// \file
/// `HashedOccupancyMap`: moth's own `OccupancyMap` backend. Voxels live in dense 8×8×8 blocks
/// found through an open-addressing hash of block coordinates (the layout of voxblox/wavemap
/// style maps: one hash probe per block, array indexing within it), with log-odds per voxel and a
/// per-voxel frame stamp that makes "each voxel updated once a frame" a comparison instead of a
/// set insertion. Beams are walked exactly (`traverse_voxels`, Amanatides–Woo).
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
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/geometry/voxel_key.hpp"
#include "moth/geometry/voxel_traversal.hpp"
#include "moth/map/occupancy_map.hpp"

#if defined(__GNUC__)
#define MOTH_HOT_INLINE [[gnu::always_inline]] inline
#else
#define MOTH_HOT_INLINE inline
#endif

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
    VoxelKey previous_end{kMaxVoxelCoordinate + 1, 0, 0};  // no key equals it
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = traits::point(points, i);
      if (!voxel_in_range(p, p_.resolution)) {
        ++skipped_;
        continue;
      }
      const auto [end, hit] = detail::cut_beam(origin, p, p_.max_range);
      const VoxelKey end_key = key_of(end);
      if (hit && one_per_voxel) {
        // Neighbouring pixels mostly end in the same voxel: compare keys before probing the map.
        if (end_key == previous_end) continue;
        previous_end = end_key;
        const Slot s = slot(end_key);
        if (s.block->stamp[s.index] == frame_ && s.block->frame_state[s.index] == kOcc) continue;
      }
      cast(origin, end, hit);
    }
    if (p_.artificial_endpoint_range > 0.0f) {
      for (const Eigen::Vector3f& d : no_return_directions) {
        if (!d.allFinite() || !(d.squaredNorm() > 0.0f)) {
          ++skipped_;
          continue;
        }
        cast(origin, origin + d.normalized() * p_.artificial_endpoint_range, false);
      }
    }
    if (p_.free_border == FreeBorderRule::kUnknownInMap) drop_free_bordering_unknown();
  }

  /// Applies the last observation: log-odds += hit/miss, clamped. The observation stays readable
  /// (`observed`, `for_each_observed`) until the next `observe`; committing it again has no
  /// further effect.
  void commit() {
    if (committed_) return;
    committed_ = true;
    for (const Touched& t : touched_) {
      Block& b = *blocks_[t.block];
      const std::uint8_t s = b.frame_state[t.index];
      if (s == kNone) continue;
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
           touched_.capacity() * sizeof(Touched);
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
  MOTH_HOT_INLINE Slot slot(const VoxelKey& k) {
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
  MOTH_HOT_INLINE void mark_at(Block& b, std::uint32_t block_index, int index, std::uint8_t state) {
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
  MOTH_HOT_INLINE void walk(const Eigen::Vector3f& from, const Eigen::Vector3f& to, Visit&& visit) {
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
  void drop_free_bordering_unknown() {
    static constexpr VoxelKey kFaces[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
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
          const VoxelKey n = key_at(b, i) + kFaces[f];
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
