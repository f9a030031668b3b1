#pragma once
/// \file
/// The `MotionDetector` concept: the stage of the voxel pipeline that compares an occupancy map
/// before a frame with the frame's observation and names the voxels that moved.
/// `MotionDifferencer` (moth/map/motion_differencer.hpp: the six transitions of Azim & Aycard,
/// "Detection, classification and tracking of moving objects in a 3D environment", IV 2012, with
/// the staleness, floor and free-border rules of the HMD study) is the model moth ships.

#include <concepts>
#include <cstdint>
#include <optional>
#include <span>

#include "moth/geometry/voxel_key.hpp"
#include "moth/map/occupancy_map.hpp"

namespace moth {

/// A motion detector over occupancy map `Map`. Required members:
/// - `d.update(map)`: called once a frame between `map.observe(...)` and `map.commit(...)`, so
///   the map's `state` is the state before the frame and `observed` is the frame's observation;
/// - `d.dynamic_voxels()`: this frame's dynamic voxels (world-frame keys at the map's
///   resolution), as a contiguous range of `VoxelKey`;
/// - `d.holds(key)`: whether the detector wants `key`'s occupied observation kept out of the map
///   (a person who stops stays dynamic); `false` for every key is valid;
/// - `d.floor_level()`: the estimated floor voxel level (z index), or `std::nullopt`.
template <class D, class Map>
concept MotionDetector = OccupancyMap<Map> &&
    requires(D& d, const D& cd, const Map& map, const VoxelKey& key) {
  d.update(map);
  { cd.dynamic_voxels() } -> std::convertible_to<std::span<const VoxelKey>>;
  { cd.holds(key) } -> std::convertible_to<bool>;
  { cd.floor_level() } -> std::convertible_to<std::optional<std::int32_t>>;
};

}  // namespace moth
