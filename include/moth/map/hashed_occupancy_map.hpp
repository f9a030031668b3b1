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
#include <memory>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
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
    skipped_ = 0;
    const std::size_t n = traits::size(points);
    const float range_limit = p_.max_range > 0.0f ? p_.max_range : -1.0f;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = traits::point(points, i);
      if (!voxel_in_range(p, p_.resolution)) {
        ++skipped_;
        continue;
      }
      Eigen::Vector3f end = p;
      bool hit = true;
      if (range_limit > 0.0f) {
        const float len = (p - origin).norm();
        if (len > range_limit) {
          end = origin + (p - origin) * (range_limit / len);
          hit = false;
        }
      }
      const VoxelKey end_key = key_of(end);
      if (hit && p_.beams == BeamMode::kOnePerEndpointVoxel) {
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

  /// Applies the last observation: log-odds += hit/miss, clamped. Calling it twice for one
  /// observation has no further effect.
  void commit() {
    for (const Touched& t : touched_) {
      Block& b = *blocks_[t.block];
      const std::uint8_t s = b.frame_state[t.index];
      if (s == kNone) continue;
      float lo = b.known[t.index] ? b.log_odds[t.index] : 0.0f;
      lo += s == kOcc ? l_hit_ : l_miss_;
      b.log_odds[t.index] = std::clamp(lo, l_min_, l_max_);
      b.known[t.index] = 1;
    }
    touched_.clear();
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
  /// Calls `f(key, Occupancy)` for each voxel of the last observation (until `commit()`).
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
    cache_key_ = kEmpty;
  }
  /// Removes everything.
  void clear() {
    blocks_.clear();
    touched_.clear();
    table_.assign(64, Entry{kEmpty, 0});
    used_ = 0;
    cache_key_ = kEmpty;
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
    key *= 0x9E3779B97F4A7C15ull;
    return static_cast<std::size_t>(key ^ (key >> 32));
  }

  [[nodiscard]] const Block* find(const VoxelKey& block_key) const {
    const std::uint64_t key = pack(block_key);
    const std::size_t mask = table_.size() - 1;
    for (std::size_t h = hash(key) & mask;; h = (h + 1) & mask) {
      if (table_[h].key == key) return blocks_[table_[h].block].get();
      if (table_[h].key == kEmpty) return nullptr;
    }
  }
  std::uint32_t find_or_add(const VoxelKey& block_key) {
    const std::uint64_t key = pack(block_key);
    std::size_t mask = table_.size() - 1;
    for (std::size_t h = hash(key) & mask;; h = (h + 1) & mask) {
      if (table_[h].key == key) return table_[h].block;
      if (table_[h].key == kEmpty) break;
    }
    auto b = std::make_unique<Block>();
    b->origin = block_key;
    blocks_.push_back(std::move(b));
    const auto index = static_cast<std::uint32_t>(blocks_.size() - 1);
    if (2 * (used_ + 1) > table_.size()) rebuild_table(table_.size() * 2);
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
  // The voxel slot of `k`, creating its block; consecutive beam voxels mostly share a block, so
  // the last block is cached.
  Slot slot(const VoxelKey& k) {
    const VoxelKey bk = block_of(k);
    const std::uint64_t packed = pack(bk);
    if (packed != cache_key_) {
      cache_index_ = find_or_add(bk);
      cache_key_ = packed;
    }
    return {blocks_[cache_index_].get(), cache_index_, local_index(k)};
  }
  void mark(const VoxelKey& k, std::uint8_t state) {
    const Slot s = slot(k);
    Block& b = *s.block;
    if (b.stamp[s.index] != frame_) {
      b.stamp[s.index] = frame_;
      b.frame_state[s.index] = state;
      touched_.push_back({s.block_index, static_cast<std::uint16_t>(s.index)});
    } else if (state == kOcc) {
      b.frame_state[s.index] = kOcc;  // occupied wins within a frame
    }
  }
  void cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& end, bool hit) {
    const VoxelKey end_key = key_of(end);
    traverse_voxels(origin, end, p_.resolution, [&](const VoxelKey& k) {
      if (k != end_key) mark(k, kFreeState);
    });
    mark(end_key, hit ? kOcc : kFreeState);
  }
  void drop_free_bordering_unknown() {
    static constexpr VoxelKey kFaces[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    drop_.clear();
    for (std::size_t t = 0; t < touched_.size(); ++t) {
      const Block& b = *blocks_[touched_[t].block];
      if (b.frame_state[touched_[t].index] != kFreeState) continue;
      const VoxelKey k = key_at(b, touched_[t].index);
      for (const VoxelKey& d : kFaces) {
        const VoxelKey n = k + d;
        const Block* nb = find(block_of(n));
        const int ni = local_index(n);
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
  std::uint64_t cache_key_ = kEmpty;
  std::uint32_t cache_index_ = 0;
  std::int64_t skipped_ = 0;
};

static_assert(OccupancyMap<HashedOccupancyMap>);

}  // namespace moth
