#pragma once
/// \file
/// Facade for segmentation: voxel clusters, the `VoxelClusterer` concept and region
/// growing over voxel sets.
#include "moth/segment/voxel_cluster.hpp"
#include "moth/segment/voxel_clusterer.hpp"
#include "moth/segment/voxel_regions.hpp"
