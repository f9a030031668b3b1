#pragma once
/// \file
/// Member definitions of `HashedOccupancyMap` (a frame's observation in the dense grid or in the
/// blocks, the beam walks, the border rule, the block hash table; see
/// moth/map/hashed_occupancy_map.hpp). Included at the end of that header; not a header of its
/// own.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/geometry/voxel_batch.hpp"
#include "moth/geometry/voxel_key.hpp"
#include "moth/geometry/voxel_traversal.hpp"
#include "moth/map/hashed_occupancy_map.hpp"
#include "moth/map/occupancy_map.hpp"

namespace moth {

template <PointCloud C>
inline void HashedOccupancyMap::observe(const C& points, const Eigen::Vector3f& origin,
                                        std::span<const Eigen::Vector3f> no_return_directions) {
  if (!voxel_in_range(origin, p_.resolution)) {
    raise_invalid("HashedOccupancyMap::observe: origin (", origin.x(), ", ", origin.y(), ", ",
                  origin.z(), ") is not finite or beyond the map's key range");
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
      const VoxelGridShape shape{g_lo_, static_cast<std::int32_t>(g_nx_),
                                 static_cast<std::int32_t>(g_ny_),
                                 static_cast<std::int32_t>(g_nz_)};
      constexpr std::size_t kChunk = 2048;
      point_index_.resize(std::min(n, kChunk));
      std::int32_t* const index = point_index_.data();
      for (std::size_t begin = 0; begin < n; begin += kChunk) {
        const std::size_t count = std::min(kChunk, n - begin);
        const float* const chunk = xyz + 3 * begin;
        skipped_ += static_cast<std::int64_t>(
            voxel_grid_indices(chunk, count, p_.resolution, shape, index));
        for (std::size_t i = 0; i < count; ++i) {
          const std::int32_t e = index[i];
          if (e < 0 || (one_per_voxel && (g[e] & kGridOcc) != 0)) continue;
          g[e] |= kGridOcc;
          beam_ends_.emplace_back(chunk[3 * i], chunk[3 * i + 1], chunk[3 * i + 2]);
        }
      }
      for_each_artificial_beam(
          origin, no_return_directions,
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
  for_each_beam(points, origin, no_return_directions,
                [&](const Eigen::Vector3f& end, const VoxelKey& key, bool hit) {
                  if (hit && one_per_voxel) {
                    const Slot s = slot(key);
                    if (s.block->stamp[s.index] == frame_ && s.block->frame_state[s.index] == kOcc)
                      return;
                  }
                  cast(origin, end, hit);
                });
  if (border) drop_free_bordering_unknown();
}

template <class Keep>
inline void HashedOccupancyMap::commit(Keep&& keep) {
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

inline void HashedOccupancyMap::evict_beyond(const Eigen::Vector3f& centre, float radius) {
  const float r2 = radius * radius;
  const float block_size = p_.resolution * static_cast<float>(kBlockEdge);
  const auto far = [&](const std::unique_ptr<Block>& b) {
    const Eigen::Vector3f c =
        (b->origin.vector().cast<float>() + Eigen::Vector3f::Constant(0.5f)) * block_size;
    return (c - centre).squaredNorm() > r2;
  };
  if (std::none_of(blocks_.begin(), blocks_.end(), far)) return;
  touched_.clear();  // indices into blocks_ would dangle
  std::erase_if(blocks_, far);
  rebuild_table(table_.size());
  invalidate_cache();
}

// Declared inline (and noinline) in the class: GCC rejects `inline` after `noinline`.
std::uint32_t HashedOccupancyMap::find_or_add(const VoxelKey& block_key) {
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

inline void HashedOccupancyMap::rebuild_table(std::size_t capacity) {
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

MOTH_ALWAYS_INLINE HashedOccupancyMap::Slot HashedOccupancyMap::slot(const VoxelKey& k) {
  const VoxelKey bk = block_of(k);
  CacheEntry& c = cache_[cache_slot(bk)];
  if (c.block != bk || c.index == kNoBlock) {
    c.block = bk;
    c.index = find_or_add(bk);  // cold: out of line
  }
  return {blocks_[c.index].get(), c.index, local_index(k)};
}

MOTH_ALWAYS_INLINE void HashedOccupancyMap::mark_at(Block& b, std::uint32_t block_index, int index,
                                                    std::uint8_t state) {
  if (b.stamp[index] != frame_) {
    b.stamp[index] = frame_;
    b.frame_state[index] = state;
    touched_.push_back({block_index, static_cast<std::uint16_t>(index)});
  } else if (state == kOcc) {
    b.frame_state[index] = kOcc;  // occupied wins within a frame
  }
}

inline void HashedOccupancyMap::cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& end,
                                     bool hit) {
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

template <class Visit>
MOTH_ALWAYS_INLINE void HashedOccupancyMap::walk(const Eigen::Vector3f& from,
                                                 const Eigen::Vector3f& to, Visit&& visit) {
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

template <PointCloud C, class F>
MOTH_ALWAYS_INLINE void HashedOccupancyMap::for_each_beam(
    const C& points, const Eigen::Vector3f& origin,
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
      const BeamEnd c = cut_beam(origin, p, p_.max_range);
      end = c.end;
      hit = c.hit;
    }
    const VoxelKey key = voxel_of_scaled(end, inv_res);
    if (hit && one_per_voxel) {
      // Neighbouring pixels mostly end in the same voxel: compare keys before anything else.
      if (key == previous_end) continue;
      previous_end = key;
    }
    f(end, key, hit);
  }
  for_each_artificial_beam(
      origin, no_return_directions,
      [&](const Eigen::Vector3f& end, const VoxelKey& key) { f(end, key, false); });
}

template <class F>
MOTH_ALWAYS_INLINE void HashedOccupancyMap::for_each_artificial_beam(
    const Eigen::Vector3f& origin, std::span<const Eigen::Vector3f> no_return_directions, F&& f) {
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
    f(end, voxel_of_scaled(end, inv_res));
  }
}

template <PointCloud C>
inline const float* HashedOccupancyMap::packed_xyz(const C& points) {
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

inline bool HashedOccupancyMap::beams_may_be_cut(const PointBox& box,
                                                 const Eigen::Vector3f& origin) const {
  if (!(p_.max_range > 0.0f)) return false;
  const Eigen::Vector3f far = (box.lo - origin).cwiseAbs().cwiseMax((box.hi - origin).cwiseAbs());
  return !(far.norm() <= 0.9999f * p_.max_range);
}

inline void HashedOccupancyMap::walk_grid_interleaved(const Eigen::Vector3f& origin,
                                                      std::span<const Eigen::Vector3f> ends) {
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

inline bool HashedOccupancyMap::setup_grid(const VoxelKey& lo, const VoxelKey& hi) {
  constexpr int kMask = kBlockEdge - 1;
  g_lo_ = {(lo.x - 1) & ~kMask, (lo.y - 1) & ~kMask, (lo.z - 1) & ~kMask};
  const VoxelKey g_hi{((hi.x + 1) | kMask) + 1, ((hi.y + 1) | kMask) + 1,
                      ((hi.z + 1) | kMask) + 1};  // exclusive
  g_nx_ = static_cast<std::int64_t>(g_hi.x) - g_lo_.x;
  g_ny_ = static_cast<std::int64_t>(g_hi.y) - g_lo_.y;
  g_nz_ = static_cast<std::int64_t>(g_hi.z) - g_lo_.z;
  const double cells =
      static_cast<double>(g_nx_) * static_cast<double>(g_ny_) * static_cast<double>(g_nz_);
  const double limit =
      std::min(static_cast<double>(p_.max_scratch_voxels),
               static_cast<double>(std::numeric_limits<std::int32_t>::max()));  // int32 indices
  if (!(cells <= limit)) return false;
  const auto size = static_cast<std::size_t>(g_nx_ * g_ny_ * g_nz_);
  if (grid_.size() < size) grid_.assign(size, 0);  // kept all-zero between frames
  g_base_ = g_lo_.x + g_nx_ * (g_lo_.y + g_ny_ * static_cast<std::int64_t>(g_lo_.z));
  return true;
}

inline void HashedOccupancyMap::finish_dense(bool border) {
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

template <class F>
inline void HashedOccupancyMap::for_each_grid_voxel(F&& f) {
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
              f(row + x, VoxelKey{static_cast<std::int32_t>(g_lo_.x + x0 + x),
                                  static_cast<std::int32_t>(g_lo_.y + y),
                                  static_cast<std::int32_t>(g_lo_.z + z)});
            }
          }
        }
      }
    }
  }
}

inline bool HashedOccupancyMap::known(const VoxelKey& k) {
  const VoxelKey bk = block_of(k);
  if (!(known_memo_valid_ && bk == known_memo_key_)) {
    known_memo_key_ = bk;
    known_memo_ = find(bk);
    known_memo_valid_ = true;
  }
  return known_memo_ != nullptr && known_memo_->known[local_index(k)] != 0;
}

inline void HashedOccupancyMap::drop_free_bordering_unknown() {
  static constexpr int kOffsets[6] = {
      1, -1, kBlockEdge, -kBlockEdge, kBlockEdge * kBlockEdge, -kBlockEdge * kBlockEdge};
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
      const bool seen_now =
          nb != nullptr && nb->stamp[ni] == frame_ && nb->frame_state[ni] != kNone;
      const bool known = nb != nullptr && nb->known[ni];
      if (!seen_now && !known) {
        drop_.push_back(t);
        break;
      }
    }
  }
  // Dropped after the scan, so every voxel is judged against the same observation.
  for (const std::size_t t : drop_)
    blocks_[touched_[t].block]->frame_state[touched_[t].index] = kNone;
}

}  // namespace moth
