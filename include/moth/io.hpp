#pragma once
/// \file
/// Facade for file formats (part of moth::tools): class names, KITTI tracking labels/results,
/// AB3DMOT detections, seqmaps and the KITTI camera-frame box conversion.
#include "moth/io/class_names.hpp"
#include "moth/io/kitti.hpp"
#include "moth/io/kitti_box.hpp"
#include "moth/io/seqmap.hpp"
