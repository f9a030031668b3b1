#pragma once
/// \file
/// `OctomapOccupancyMap`: an `OccupancyMap` backend on OctoMap's `octomap::OcTree` (Hornung et
/// al., "OctoMap: an efficient probabilistic 3D mapping framework based on octrees", Auton. Robots
/// 2013), for users who already keep their maps in OctoMap, and as the reference moth's own
/// `HashedOccupancyMap` is checked and measured against.
///
/// Grid: moth's `VoxelKey` k is OctoMap's key k + 2^15 on every axis, at the same resolution, so
/// both maps share voxel boundaries (see moth/geometry/voxel_key.hpp). OctoMap keys are 16 bits,
/// so this backend covers |k| < 2^15 voxels a side (±3.27 km at 0.1 m).
///
/// A frame's observation is held as OctoMap's two key sets (free, occupied), computed either by
/// OctoMap itself (`OctomapInsertion::kComputeUpdate`, what `OcTree::insertPointCloud` does) or
/// by moth's exact beam walk (`OctomapInsertion::kMothBeams`, the same observation as
/// `HashedOccupancyMap` with `BeamMode::kEveryPoint`). `commit()` applies it with lazy updates
/// and then refreshes the inner nodes, so the tree is always consistent for OctoMap's own
/// queries between frames.
///
/// Not thread-safe: one map per thread, or external locking.

#include <octomap/OcTree.h>
#include <octomap/OcTreeKey.h>
#include <octomap/Pointcloud.h>

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/geometry/voxel_key.hpp"
#include "moth/geometry/voxel_traversal.hpp"
#include "moth/map/occupancy_map.hpp"

namespace moth {

/// How `OctomapOccupancyMap::observe` turns a point cloud into the frame's free and occupied
/// voxels.
enum class OctomapInsertion : std::uint8_t {
  /// OctoMap's `OcTree::computeUpdate` (its own 3D DDA, one beam per point), exactly what
  /// `insertPointCloud(scan, origin, max_range)` would apply. A beam cut at `max_range` frees
  /// the voxels before its cut point but not the cut point's voxel (OctoMap's convention);
  /// artificial endpoints are cast the same way.
  kComputeUpdate,
  /// moth's exact beam walk (`traverse_voxels`, one beam per point): the same observation as
  /// `HashedOccupancyMap` with `BeamMode::kEveryPoint`, voxel for voxel.
  kMothBeams,
};

/// Parameters of `OctomapOccupancyMap`: the shared occupancy-map parameters (resolution,
/// log-odds model, border rule, ranges) plus the insertion mode.
struct OctomapOccupancyMapParams : OccupancyMapParams {
  OctomapInsertion insertion = OctomapInsertion::kComputeUpdate;  ///< how beams are walked
};

/// Offset between moth's signed voxel coordinates and OctoMap's unsigned 16-bit keys
/// (OctoMap's `tree_max_val` at its default depth of 16).
inline constexpr std::int32_t kOctomapKeyOffset = 32768;

/// True when every coordinate of `k` satisfies |c| < `kOctomapKeyOffset`, i.e. `k` has an
/// OctoMap key.
[[nodiscard]] constexpr bool has_octomap_key(const VoxelKey& k) noexcept {
  constexpr std::int32_t m = kOctomapKeyOffset;
  return k.x > -m && k.x < m && k.y > -m && k.y < m && k.z > -m && k.z < m;
}

/// OctoMap key of moth voxel `k` (each coordinate + 2^15). Throws `InvalidArgument` unless
/// |coordinate| < 2^15 on every axis.
[[nodiscard]] inline octomap::OcTreeKey to_octomap_key(const VoxelKey& k) {
  if (!has_octomap_key(k)) {
    raise_invalid("to_octomap_key: voxel (", k.x, ", ", k.y, ", ", k.z, ") is outside OctoMap's key range; allowed |coordinate| < ",
                  kOctomapKeyOffset);
  }
  return {static_cast<octomap::key_type>(k.x + kOctomapKeyOffset), static_cast<octomap::key_type>(k.y + kOctomapKeyOffset),
          static_cast<octomap::key_type>(k.z + kOctomapKeyOffset)};
}

/// moth voxel of OctoMap key `k` (each coordinate − 2^15).
[[nodiscard]] inline VoxelKey from_octomap_key(const octomap::OcTreeKey& k) noexcept {
  return {static_cast<std::int32_t>(k[0]) - kOctomapKeyOffset, static_cast<std::int32_t>(k[1]) - kOctomapKeyOffset,
          static_cast<std::int32_t>(k[2]) - kOctomapKeyOffset};
}

/// An `OccupancyMap` stored in an `octomap::OcTree` of the same resolution and log-odds model
/// (see the file comment). The tree is configured from the parameters with `setProbHit`,
/// `setProbMiss`, `setClampingThresMin/Max` and `setOccupancyThres`, so OctoMap's own queries on
/// `octree()` agree with `state()`.
class OctomapOccupancyMap {
 public:
  /// Throws `InvalidArgument` for invalid parameters (`OccupancyMapParams::validate`).
  explicit OctomapOccupancyMap(const OctomapOccupancyMapParams& params = {})
      : p_(validated(params)), tree_(static_cast<double>(p_.resolution)) {
    tree_.setProbHit(static_cast<double>(p_.prob_hit));
    tree_.setProbMiss(static_cast<double>(p_.prob_miss));
    tree_.setClampingThresMin(static_cast<double>(p_.clamp_min));
    tree_.setClampingThresMax(static_cast<double>(p_.clamp_max));
    tree_.setOccupancyThres(static_cast<double>(p_.occupied_threshold));
  }
  /// The shared parameters `params` with insertion mode `insertion`.
  OctomapOccupancyMap(const OccupancyMapParams& params, OctomapInsertion insertion)
      : OctomapOccupancyMap(OctomapOccupancyMapParams{params, insertion}) {}

  /// The parameters the map was built with.
  [[nodiscard]] const OctomapOccupancyMapParams& params() const noexcept { return p_; }
  /// Voxel edge, m.
  [[nodiscard]] float resolution() const noexcept { return p_.resolution; }
  /// The voxel containing `p` (map frame, m).
  [[nodiscard]] VoxelKey key_of(const Eigen::Vector3f& p) const { return voxel_of(p, p_.resolution); }
  /// Centre of voxel `k`, m.
  [[nodiscard]] Eigen::Vector3f centre_of(const VoxelKey& k) const { return voxel_centre(k, p_.resolution); }

  /// The underlying tree, for OctoMap's own queries, ray casts and file output. Leaf log-odds
  /// and inner nodes are up to date after every `commit()`. Changing it through the non-const
  /// accessor changes the map (and what the border rule counts as known).
  [[nodiscard]] const octomap::OcTree& octree() const noexcept { return tree_; }
  /// Mutable access to the tree (e.g. `prune()`, `readBinary`), see above.
  [[nodiscard]] octomap::OcTree& octree() noexcept { return tree_; }

  /// Computes the frame's observation from `points` (map frame, m) seen from `origin` (map
  /// frame, m) with the configured insertion mode; the map is unchanged until `commit()`.
  /// Points that are not finite or outside OctoMap's key range are skipped and counted
  /// (`skipped_points()`). `no_return_directions` (unit vectors, map frame) give artificial
  /// endpoints when `artificial_endpoint_range > 0` and are ignored otherwise. Then the border
  /// rule drops free voxels (`FreeBorderRule::kUnknownInMap`: a face neighbour neither observed
  /// this frame nor present in the tree). Throws `InvalidArgument` for a non-finite origin or
  /// one outside the key range.
  template <PointCloud C>
  void observe(const C& points, const Eigen::Vector3f& origin,
               std::span<const Eigen::Vector3f> no_return_directions = {}) {
    if (!in_key_range(origin)) {
      raise_invalid("OctomapOccupancyMap::observe: origin (", origin.x(), ", ", origin.y(), ", ", origin.z(),
                    ") is not finite or beyond OctoMap's key range (|coordinate| < ", key_range_limit(), " m)");
    }
    free_.clear();
    occupied_.clear();
    skipped_ = 0;
    pending_ = true;
    const std::size_t n = traits::size(points);
    if (p_.insertion == OctomapInsertion::kComputeUpdate) {
      scan_.clear();
      scan_.reserve(n);
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f p = traits::point(points, i);
        if (!in_key_range(p)) {
          ++skipped_;
          continue;
        }
        scan_.push_back(p.x(), p.y(), p.z());
      }
      const double max_range = p_.max_range > 0.0f ? static_cast<double>(p_.max_range) : -1.0;
      tree_.computeUpdate(scan_, to_point3d(origin), free_, occupied_, max_range);
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f p = traits::point(points, i);
        if (!in_key_range(p)) {
          ++skipped_;
          continue;
        }
        const auto [end, hit] = cut_beam(origin, p, p_.max_range);
        cast(origin, end, hit);
      }
    }
    if (p_.artificial_endpoint_range > 0.0f) {
      for (const Eigen::Vector3f& d : no_return_directions) {
        if (!d.allFinite() || !(d.squaredNorm() > 0.0f)) {
          ++skipped_;
          continue;
        }
        const Eigen::Vector3f end = origin + d.normalized() * p_.artificial_endpoint_range;
        if (!in_key_range(end)) {
          ++skipped_;
          continue;
        }
        if (p_.insertion == OctomapInsertion::kComputeUpdate) {
          if (tree_.computeRayKeys(to_point3d(origin), to_point3d(end), ray_)) free_.insert(ray_.begin(), ray_.end());
        } else {
          cast(origin, end, false);
        }
      }
    }
    // Occupied wins within a frame: each voxel is updated once, as a hit (OctoMap's rule;
    // computeUpdate already did this for the beams, not for the artificial endpoints).
    for (const octomap::OcTreeKey& k : occupied_) free_.erase(k);
    if (p_.free_border == FreeBorderRule::kUnknownInMap) drop_free_bordering_unknown();
  }

  /// Applies the last observation: `updateNode(key, occupied, lazy = true)` for each voxel
  /// (log-odds += hit/miss, clamped), then `updateInnerOccupancy()`. Calling it twice for one
  /// observation has no further effect. The observation stays readable (`observed`,
  /// `for_each_observed`) until the next `observe`.
  void commit() {
    commit([](const VoxelKey&, Occupancy) { return true; });
  }
  /// Applies the voxels of the last observation for which `keep(key, Occupancy)` is true; the
  /// others leave the tree unchanged. Same once-only rule as `commit()`.
  template <class Keep>
  void commit(Keep&& keep) {
    if (!pending_) return;
    pending_ = false;
    for (const octomap::OcTreeKey& k : free_) {
      if (keep(from_octomap_key(k), Occupancy::kFree)) tree_.updateNode(k, false, true);
    }
    for (const octomap::OcTreeKey& k : occupied_) {
      if (keep(from_octomap_key(k), Occupancy::kOccupied)) tree_.updateNode(k, true, true);
    }
    tree_.updateInnerOccupancy();
  }

  /// observe + commit.
  template <PointCloud C>
  void integrate(const C& points, const Eigen::Vector3f& origin,
                 std::span<const Eigen::Vector3f> no_return_directions = {}) {
    observe(points, origin, no_return_directions);
    commit();
  }

  /// The map's occupancy of voxel `k` (a tree search; a pruned leaf answers for the voxels it
  /// covers). Throws `InvalidArgument` when `k` has no OctoMap key (|coordinate| ≥ 2^15).
  [[nodiscard]] Occupancy state(const VoxelKey& k) const {
    const octomap::OcTreeNode* node = tree_.search(to_octomap_key(k));
    if (node == nullptr) return Occupancy::kUnknown;
    return tree_.isNodeOccupied(node) ? Occupancy::kOccupied : Occupancy::kFree;
  }
  /// Occupancy probability of voxel `k`, or 0.5 when unknown. Throws like `state`.
  [[nodiscard]] float probability(const VoxelKey& k) const {
    const octomap::OcTreeNode* node = tree_.search(to_octomap_key(k));
    return node == nullptr ? 0.5f : static_cast<float>(node->getOccupancy());
  }
  /// Voxel `k` in the last observation (kUnknown: not seen, or dropped by the border rule).
  /// Throws like `state`.
  [[nodiscard]] Occupancy observed(const VoxelKey& k) const {
    const octomap::OcTreeKey key = to_octomap_key(k);
    if (occupied_.find(key) != occupied_.end()) return Occupancy::kOccupied;
    if (free_.find(key) != free_.end()) return Occupancy::kFree;
    return Occupancy::kUnknown;
  }
  /// Calls `f(key, Occupancy)` for each voxel of the last observation, each once (free voxels
  /// first, in hash order).
  template <class F>
  void for_each_observed(F&& f) const {
    for (const octomap::OcTreeKey& k : free_) f(from_octomap_key(k), Occupancy::kFree);
    for (const octomap::OcTreeKey& k : occupied_) f(from_octomap_key(k), Occupancy::kOccupied);
  }
  /// Calls `f(key, Occupancy)` for every known voxel: the tree's leaves, a pruned leaf expanded
  /// into the full-resolution voxels it covers (all with its occupancy).
  template <class F>
  void for_each_voxel(F&& f) const {
    const unsigned max_depth = tree_.getTreeDepth();
    for (auto it = tree_.begin_leafs(), end = tree_.end_leafs(); it != end; ++it) {
      const Occupancy s = tree_.isNodeOccupied(*it) ? Occupancy::kOccupied : Occupancy::kFree;
      const octomap::OcTreeKey key = it.getKey();
      const unsigned depth = it.getDepth();
      if (depth >= max_depth) {
        f(from_octomap_key(key), s);
        continue;
      }
      // A leaf at depth d covers 2^(max_depth − d) keys an axis; its iterator key is the centre
      // key (lower corner + half the size), so masking the low bits gives the lower corner.
      const std::int32_t size = std::int32_t{1} << (max_depth - depth);
      const VoxelKey lo = from_octomap_key(key);
      const VoxelKey base{((lo.x + kOctomapKeyOffset) & ~(size - 1)) - kOctomapKeyOffset,
                          ((lo.y + kOctomapKeyOffset) & ~(size - 1)) - kOctomapKeyOffset,
                          ((lo.z + kOctomapKeyOffset) & ~(size - 1)) - kOctomapKeyOffset};
      for (std::int32_t z = 0; z < size; ++z) {
        for (std::int32_t y = 0; y < size; ++y) {
          for (std::int32_t x = 0; x < size; ++x) f(VoxelKey{base.x + x, base.y + y, base.z + z}, s);
        }
      }
    }
  }

  /// Points (and no-return directions) skipped by the last `observe`: not finite or outside the
  /// key range.
  [[nodiscard]] std::int64_t skipped_points() const noexcept { return skipped_; }
  /// Free and occupied voxels in the last observation.
  [[nodiscard]] std::size_t observed_count() const noexcept { return free_.size() + occupied_.size(); }
  /// Removes everything (tree and observation).
  void clear() {
    tree_.clear();
    free_.clear();
    occupied_.clear();
    pending_ = false;
  }

 private:
  static const OctomapOccupancyMapParams& validated(const OctomapOccupancyMapParams& p) {
    p.validate();
    if (p.insertion != OctomapInsertion::kComputeUpdate && p.insertion != OctomapInsertion::kMothBeams) {
      raise_invalid("OctomapOccupancyMapParams.insertion = ", static_cast<int>(p.insertion),
                    " is not an OctomapInsertion value");
    }
    return p;
  }
  static octomap::point3d to_point3d(const Eigen::Vector3f& p) { return {p.x(), p.y(), p.z()}; }
  // |coordinate| bound, m, that keeps both moth's float key and OctoMap's double key of a point
  // inside (−2^15, 2^15) voxels.
  [[nodiscard]] float key_range_limit() const noexcept {
    return static_cast<float>(kOctomapKeyOffset - 2) * p_.resolution;
  }
  [[nodiscard]] bool in_key_range(const Eigen::Vector3f& p) const noexcept {
    return p.allFinite() && p.cwiseAbs().maxCoeff() < key_range_limit();
  }

  // One beam as `HashedOccupancyMap` casts it: every walked voxel but the end's is free, the
  // end's voxel is occupied for a hit and free otherwise. The segment stays inside the key range
  // because both of its ends do.
  void cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& end, bool hit) {
    const VoxelKey end_key = key_of(end);
    traverse_voxels(origin, end, p_.resolution, [&](const VoxelKey& k) {
      if (k != end_key) free_.insert(offset_key(k));
    });
    (hit ? occupied_ : free_).insert(offset_key(end_key));
  }
  static octomap::OcTreeKey offset_key(const VoxelKey& k) noexcept {
    return {static_cast<octomap::key_type>(k.x + kOctomapKeyOffset), static_cast<octomap::key_type>(k.y + kOctomapKeyOffset),
            static_cast<octomap::key_type>(k.z + kOctomapKeyOffset)};
  }

  // True when a face neighbour of `k` is neither in this frame's observation nor in the tree
  // (or outside the key range).
  [[nodiscard]] bool borders_unknown(const octomap::OcTreeKey& k) const {
    for (unsigned axis = 0; axis < 3; ++axis) {
      for (const int step : {1, -1}) {
        const int c = static_cast<int>(k[axis]) + step;
        if (c < 0 || c >= 2 * kOctomapKeyOffset) return true;
        octomap::OcTreeKey n = k;
        n[axis] = static_cast<octomap::key_type>(c);
        const bool known = free_.find(n) != free_.end() || occupied_.find(n) != occupied_.end() ||
                           tree_.search(n) != nullptr;
        if (!known) return true;
      }
    }
    return false;
  }
  void drop_free_bordering_unknown() {
    drop_.clear();
    for (const octomap::OcTreeKey& k : free_) {
      if (borders_unknown(k)) drop_.push_back(k);
    }
    // Dropped after the scan, so every voxel is judged against the same observation.
    for (const octomap::OcTreeKey& k : drop_) free_.erase(k);
  }

  OctomapOccupancyMapParams p_;
  octomap::OcTree tree_;
  octomap::KeySet free_, occupied_;
  octomap::Pointcloud scan_;  // scratch for kComputeUpdate
  octomap::KeyRay ray_;       // scratch for artificial endpoints
  std::vector<octomap::OcTreeKey> drop_;
  std::int64_t skipped_ = 0;
  bool pending_ = false;
};

static_assert(OccupancyMap<OctomapOccupancyMap>);

}  // namespace moth
