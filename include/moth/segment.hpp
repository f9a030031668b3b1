#pragma once
/// \file
/// Facade for segmentation: region growing over voxel sets.
#include "moth/segment/voxel_regions.hpp"
