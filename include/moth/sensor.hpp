#pragma once
/// \file
/// Facade of moth's `sensor/` area: camera models and the depth image → point cloud stage
/// (`DepthConverter`; Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via
/// Head-Mounted Displays", VAM-HRI 2023, Algorithm 1). The `cv::Mat` entry point is in `moth/opencv/depth.hpp`; the
/// ray-map file format in `moth/io/ray_map.hpp` (moth::tools).
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/depth_clustering.hpp"
#include "moth/sensor/depth_converter.hpp"
#include "moth/sensor/depth_to_cloud.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sensor/ray_map_camera.hpp"
#include "moth/sensor/voxel_downsample.hpp"
