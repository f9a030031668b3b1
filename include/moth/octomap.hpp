#pragma once
/// \file
/// Facade for the OctoMap adapter (link moth::octomap): an `OccupancyMap` over `octomap::OcTree`.
#include "moth/octomap/octomap_occupancy_map.hpp"
