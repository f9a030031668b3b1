#pragma once
/// \file
/// Facade of moth's `sensor/` area: camera models and the depth image → point cloud stage
/// (`DepthConverter`; Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via
/// Head-Mounted Displays", VAM-HRI 2023, Algorithm 1); depth ↔ disparity, 2D detectors
/// (`Detector2D`, `RecordedDetector`, the YOLO output decoder `YoloDecoder`), the
/// `StereoMatcher` concept (its SGBM model in `moth/opencv/stereo_sgbm_matcher.hpp`) and the
/// 2D → 3D lifters (`Lifter`: `MadLifter`, `UDisparityLifter`) of the UAV study, "Vision Based
/// Object Detection for UAV Applications" (its text names no authors and no year; its latest
/// cited access date is June 2025), with `near_surface_limit` to split a box's background off
/// before eqs. 1–2 (moth's addition). The `cv::Mat` entry point is in
/// `moth/opencv/depth.hpp`, the HOG people detector in
/// `moth/opencv/hog_people_detector.hpp`, the ONNX YOLO detector in
/// `moth/opencv/yolo_detector.hpp`; the ray-map and 2D box file formats in `moth/io/`
/// (moth::tools).
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/depth_clustering.hpp"
#include "moth/sensor/depth_converter.hpp"
#include "moth/sensor/depth_to_cloud.hpp"
#include "moth/sensor/detector_2d.hpp"
#include "moth/sensor/disparity.hpp"
#include "moth/sensor/ground_people_candidates.hpp"
#include "moth/sensor/lifter.hpp"
#include "moth/sensor/mad_lifter.hpp"
#include "moth/sensor/near_surface.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sensor/ray_map_camera.hpp"
#include "moth/sensor/recorded_detector.hpp"
#include "moth/sensor/stereo_matcher.hpp"
#include "moth/sensor/u_disparity.hpp"
#include "moth/sensor/voxel_downsample.hpp"
#include "moth/sensor/yolo_decoder.hpp"
