#pragma once
/// \file
/// `cv::Mat` depth images into `moth::DepthToCloud`, without copying pixels: `CV_16UC1` is read
/// as `uint16_t` (scaled by `depth_scale`), `CV_32FC1` as `float` (scaled by `float_scale`).
/// Regions of interest (non-contiguous matrices) are fine.

#include <opencv2/core/mat.hpp>

#include "moth/core/error.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/opencv/image_view.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/depth_to_cloud.hpp"

namespace moth {

/// Converts the depth image `depth` (`CV_16UC1` or `CV_32FC1`, the camera's size) seen from
/// `T_world_sensor` into `out` with `stage` (see `DepthToCloud::convert`). Throws
/// `InvalidArgument` for any other matrix type (naming it and the two accepted ones), and as
/// `DepthToCloud::convert` for the size, the pose and the units.
template <CameraModel C>
void convert(DepthToCloud<C>& stage, const cv::Mat& depth, const Rigid3d& T_world_sensor, DepthCloud& out) {
  switch (depth.type()) {
    case CV_16UC1: stage.convert(image_view<std::uint16_t>(depth), T_world_sensor, out); return;
    case CV_32FC1: stage.convert(image_view<float>(depth), T_world_sensor, out); return;
    default:
      raise_invalid("convert(DepthToCloud, cv::Mat): depth image has type ", cv_type_name(depth.type()),
                    "; expected CV_16UC1 (uint16, scaled by depth_scale) or CV_32FC1 (float, scaled by float_scale)");
  }
}

}  // namespace moth
