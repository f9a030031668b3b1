#pragma once
/// \file
/// Facade for file formats (part of moth::tools): class names, KITTI tracking labels/results,
/// AB3DMOT detections, seqmaps, the KITTI camera-frame box conversion and per-pixel ray maps.
#include "moth/io/class_names.hpp"
#include "moth/io/kitti.hpp"
#include "moth/io/kitti_box.hpp"
#include "moth/io/ray_map.hpp"
#include "moth/io/seqmap.hpp"
