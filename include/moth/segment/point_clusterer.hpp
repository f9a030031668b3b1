#pragma once
/// \file
/// The `PointClusterer` concept and its result: the second stage of point-cloud people detection,
/// after ground removal (Yan, Duckett & Bellotto, "Online learning for 3D LiDAR-based human
/// detection", Autonomous Robots 2020; Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via
/// Head-Mounted Displays", VAM-HRI 2023, section 6).
///
/// Frames and units: any frame, metres; `AdaptiveClusterer` needs a z-up frame around the sensor.
///
/// Models: `EuclideanClusterer` (moth/segment/euclidean_clusterer.hpp, fixed tolerance) and
/// `AdaptiveClusterer` (moth/segment/adaptive_clusterer.hpp, a tolerance growing with range).

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"

namespace moth {

/// Point indices of one cluster, ascending.
using PointIndices = std::vector<std::uint32_t>;

/// What a `PointClusterer` returns for one cloud.
struct PointClusters {
  /// The clusters, each ascending, ordered by their smallest index (deterministic: a function of
  /// the cloud's points and order only).
  std::vector<PointIndices> clusters;
  std::size_t invalid_points = 0;  ///< Points with a NaN or infinite coordinate (skipped).
  std::size_t masked_points = 0;   ///< Points skipped because the mask said so.
  std::size_t dropped_points = 0;  ///< Clustered points whose cluster was too small or too large,
                                   ///< or (adaptive) beyond the outermost slice.
};

/// A point clusterer for clouds of type `C`. Required members:
/// - `c.cluster(cloud, skip)`: the clusters of the finite points `i` of `cloud` with
///   `skip.empty() || !skip[i]` (e.g. `skip` = a `GroundSegmentation::is_ground`), as
///   `PointClusters`; `skip` must be empty or have one entry per point (else `InvalidArgument`).
/// An empty cloud gives no clusters; non-finite points are skipped and counted.
template <class Clusterer, class C = Cloud3f>
concept PointClusterer = PointCloud<C> &&
    requires(const Clusterer& c, const C& cloud, std::span<const std::uint8_t> skip) {
  { c.cluster(cloud, skip) } -> std::convertible_to<PointClusters>;
};

namespace detail {

/// Throws unless `skip` is empty or has `n` entries.
inline void require_mask_size(const char* who, std::size_t skip, std::size_t n) {
  if (skip != 0 && skip != n) {
    raise_invalid(who, ": skip mask has ", skip,
                  " entries; it must be empty or have one per point (", n, ")");
  }
}

}  // namespace detail

}  // namespace moth
