#pragma once
/// \file
/// Depth ↔ disparity for a rectified stereo rig: `z = f · B / d`, with the focal length `f`
/// (pixels, the rectified cameras' shared fx), the baseline `B` (metres, left to right camera
/// along the left camera's x axis) and the disparity `d` (pixels, left column minus right
/// column, > 0 for a point in front of the rig). Used by the 3D lifters
/// (moth/sensor/mad_lifter.hpp, moth/sensor/u_disparity.hpp) of the UAV study, "Vision Based
/// Object Detection for UAV Applications" (its text names no authors and no year; its latest
/// cited access date is June 2025), whose ZED 2i stereo camera gives both.
///
/// Invalid values map to 0 both ways: a disparity ≤ 0 or NaN has no depth, a depth ≤ 0, NaN or
/// infinite has no disparity. An RGB-D camera has no baseline; any positive `B` works there as
/// a reparametrisation of inverse depth (the U-disparity's bins are then `f·B/z` pixels wide).

#include <cmath>
#include <cstdint>
#include <limits>

#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"

namespace moth {

/// A rectified stereo rig's geometry, as far as disparity needs it.
struct StereoRig {
  double baseline = 0.0;      ///< Metres, finite and > 0 (a ZED 2i: 0.12).
  double focal_length = 0.0;  ///< Pixels, finite and > 0 (the rectified fx).

  /// Throws `InvalidArgument` naming the field out of range.
  void validate() const {
    require_positive("StereoRig.baseline", baseline);
    require_positive("StereoRig.focal_length", focal_length);
  }
  /// `f · B`, pixel·metres: `z = fb() / d`.
  [[nodiscard]] double fb() const noexcept { return baseline * focal_length; }
};

/// Depth (z, metres) of disparity `d` (pixels); 0 when `d` is ≤ 0 or NaN.
[[nodiscard]] inline float depth_from_disparity(float d, const StereoRig& rig) noexcept {
  return d > 0.0f ? static_cast<float>(rig.fb() / d) : 0.0f;
}

/// Disparity (pixels) of depth `z` (metres); 0 when `z` is ≤ 0, NaN or infinite.
[[nodiscard]] inline float disparity_from_depth(float z, const StereoRig& rig) noexcept {
  return z > 0.0f && z <= std::numeric_limits<float>::max() ? static_cast<float>(rig.fb() / z)
                                                            : 0.0f;
}

/// A disparity image (pixels; 0 = none) from a depth image of `T` (`float` or `uint16_t`)
/// whose values times `metres_per_unit` are z-depth in metres. Throws `InvalidArgument` for an
/// invalid rig or scale.
template <class T>
[[nodiscard]] Image<float> disparity_image(ImageView<const T> depth, double metres_per_unit,
                                           const StereoRig& rig) {
  rig.validate();
  require_positive("disparity_image: metres_per_unit", metres_per_unit);
  Image<float> out(depth.width(), depth.height(), 0.0f);
  const float scale = static_cast<float>(metres_per_unit);
  for (int v = 0; v < depth.height(); ++v) {
    const T* row = depth.row(v);
    for (int u = 0; u < depth.width(); ++u) {
      out(u, v) = disparity_from_depth(static_cast<float>(row[u]) * scale, rig);
    }
  }
  return out;
}

/// A z-depth image (metres; 0 = none) from a disparity image (pixels). Throws
/// `InvalidArgument` for an invalid rig.
[[nodiscard]] inline Image<float> depth_image(ImageView<const float> disparity,
                                              const StereoRig& rig) {
  rig.validate();
  Image<float> out(disparity.width(), disparity.height(), 0.0f);
  for (int v = 0; v < disparity.height(); ++v) {
    const float* row = disparity.row(v);
    for (int u = 0; u < disparity.width(); ++u) out(u, v) = depth_from_disparity(row[u], rig);
  }
  return out;
}

}  // namespace moth
