#pragma once
/// \file
/// Ray-map files: a `moth::RayMapCamera`'s per-pixel unit-plane table as text, e.g. exported
/// once from a HoloLens 2 with research mode's `MapImagePointToCameraUnitPlane` at every pixel
/// centre. Part of `moth::tools`.
///
/// Format (ASCII, '\n' or "\r\n" line ends):
/// - line 1: `moth-ray-map 1 <width> <height>` (magic, format version 1, pixels, each ≥ 2);
/// - then exactly width × height lines `x y`, row-major (pixel (u, v) on line 2 + v·width + u):
///   the unit-plane coordinates (X/Z, Y/Z) of the pixel's ray, or `nan nan` for a pixel without
///   a mapping. Trailing blank lines are allowed; nothing else.

#include <filesystem>

#include "moth/sensor/ray_map_camera.hpp"

namespace moth::io {

/// Reads a ray-map file. Throws `InvalidArgument` "<file>:<line>: <reason>" for a wrong magic or
/// version, bad sizes, a line without exactly two numbers, a non-numeric or infinite value, a
/// half-NaN pair, too few lines (truncated) or extra lines; and naming the file when it cannot
/// be read.
[[nodiscard]] RayMapCamera read_ray_map(const std::filesystem::path& path);

/// Writes `camera`'s table to `path` (shortest round-trip decimal digits, so reading gives the
/// same floats). Throws `InvalidArgument` naming the file when it cannot be written.
void write_ray_map(const std::filesystem::path& path, const RayMapCamera& camera);

}  // namespace moth::io
