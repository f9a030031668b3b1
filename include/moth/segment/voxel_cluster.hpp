#pragma once
/// \file
/// `VoxelCluster`: a connected set of voxels with its extent, the value the voxel clusterers
/// (`VoxelClusterer`, moth/segment/voxel_clusterer.hpp) produce and the cluster classifiers
/// (`ClusterClassifier`, moth/classify/cluster_classifier.hpp) read.

#include <Eigen/Core>
#include <vector>

#include "moth/geometry/voxel_key.hpp"

namespace moth {

/// A connected set of voxels with its extent (world frame, z up, metres).
struct VoxelCluster {
  std::vector<VoxelKey> voxels;  ///< Sorted.
  /// Mean of the voxel centres; a pipeline may refine it to the mean of the points inside.
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f min = Eigen::Vector3f::Zero();  ///< Lower corner of the voxels' hull.
  Eigen::Vector3f max = Eigen::Vector3f::Zero();  ///< Upper corner.
  /// Edge lengths of the axis-aligned box, m.
  [[nodiscard]] Eigen::Vector3f size() const { return max - min; }
};

}  // namespace moth
