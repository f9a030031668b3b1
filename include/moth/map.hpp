#pragma once
/// \file
/// Facade for occupancy maps and motion detection by occupancy differencing: the
/// `OccupancyMap` concept, moth's hashed-block backend, the six-case differencer. The OctoMap
/// backend is in `moth/octomap.hpp` (link moth::octomap).
#include "moth/map/hashed_occupancy_map.hpp"
#include "moth/map/motion_detector.hpp"
#include "moth/map/motion_differencer.hpp"
#include "moth/map/occupancy_map.hpp"
