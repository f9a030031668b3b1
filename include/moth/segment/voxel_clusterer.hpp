#pragma once
/// \file
/// The `VoxelClusterer` concept: the stage of the voxel pipeline that groups a frame's dynamic
/// voxels into objects. `RegionGrowingClusterer` (moth/segment/voxel_regions.hpp: connected
/// components under the 6/18/26-neighbourhood, small ones discarded) is the model moth ships.

#include <concepts>
#include <span>
#include <vector>

#include "moth/geometry/voxel_key.hpp"
#include "moth/segment/voxel_cluster.hpp"

namespace moth {

/// A clusterer of voxel sets. Required member:
/// - `c.cluster(voxels, resolution)`: the clusters of `voxels` (world-frame keys on a grid of
///   edge `resolution`, metres; duplicates allowed) as a `std::vector<VoxelCluster>`, each with
///   its voxels, extent and centroid, in a deterministic order.
template <class C>
concept VoxelClusterer = requires(C& c, std::span<const VoxelKey> voxels, float resolution) {
  { c.cluster(voxels, resolution) } -> std::convertible_to<std::vector<VoxelCluster>>;
};

}  // namespace moth
