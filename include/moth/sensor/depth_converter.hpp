#pragma once
/// \file
/// The `DepthConverter` concept: the first stage of a depth pipeline, one depth image and the
/// sensor's pose in, one world-frame `DepthCloud` out. `DepthToCloud<Camera>`
/// (moth/sensor/depth_to_cloud.hpp: image-space clustering, range limits, per-pixel rays,
/// camera → world, voxel-centroid downsampling) is the model moth ships; a user's own converter
/// (another filter chain, a GPU path, recorded clouds) plugs into `VoxelMotionPipeline` the same
/// way.

#include <concepts>
#include <cstdint>

#include "moth/core/image_view.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sensor/depth_to_cloud.hpp"

namespace moth {

/// A depth-to-cloud converter. Required members:
/// - `c.convert(depth, T_world_sensor, out)` for `ImageView<const std::uint16_t>` and
///   `ImageView<const float>` depth images: fills `out` (points in the world frame, metres;
///   `out.origin` the sensor origin in the world frame; `out.no_return_directions` unit vectors,
///   possibly empty) and throws `InvalidArgument` for an image of the wrong size, a non-finite or
///   non-rigid pose, or depth in the wrong unit, leaving the converter's state unchanged.
template <class C>
concept DepthConverter = requires(C& c, ImageView<const std::uint16_t> depth_u16,
                                  ImageView<const float> depth_f32, const Rigid3d& T_world_sensor,
                                  DepthCloud& out) {
  c.convert(depth_u16, T_world_sensor, out);
  c.convert(depth_f32, T_world_sensor, out);
};

}  // namespace moth
