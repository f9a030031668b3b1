#pragma once
/// \file
/// A rectified stereo pair: disparity of the left camera with sub-pixel noise, invalid where the
/// right camera cannot see the left camera's surface (occlusion) or where it falls outside the
/// right image, and the depth implied by the noisy disparity (z = fx · baseline / d).
///
/// Frames: the rig pose is `T_world_left` (optical: x right, y down, z forward); the right camera
/// sits at +baseline along the left camera's x axis with the same orientation and intrinsics.
/// Glass gives no measurement, as in the other models.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>

#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sim/random.hpp"
#include "moth/sim/sensor.hpp"
#include "moth/sim/world.hpp"

namespace moth::sim {

/// Parameters of a `StereoCamera`.
struct StereoParams {
  int width = 640;   ///< pixels, in [1, 8192]
  int height = 480;  ///< pixels, in [1, 8192]
  double fx = 500.0, fy = 500.0;  ///< pixels, > 0
  double cx = 319.5, cy = 239.5;  ///< pixels
  double baseline = 0.12;     ///< m, in (0, 10]
  double min_range = 0.3;     ///< m, ≥ 0
  double max_range = 40.0;    ///< m, > min_range
  double disparity_noise = 0.1;  ///< σ of the disparity, pixels, in [0, 10]
  double min_disparity = 0.5;    ///< Disparities below this are invalid, pixels, ≥ 0
  double dropout_probability = 0.0;  ///< In [0, 1].

  void validate() const {
    require_in_range("StereoParams.width", width, 1, 8192);
    require_in_range("StereoParams.height", height, 1, 8192);
    require_positive("StereoParams.fx", fx);
    require_positive("StereoParams.fy", fy);
    require_finite("StereoParams.cx", cx);
    require_finite("StereoParams.cy", cy);
    require_in_range("StereoParams.baseline", baseline, 1e-6, 10.0);
    require_in_range("StereoParams.min_range", min_range, 0.0, 1000.0);
    require_in_range("StereoParams.max_range", max_range, min_range + 1e-6, 1000.0);
    require_in_range("StereoParams.disparity_noise", disparity_noise, 0.0, 10.0);
    require_in_range("StereoParams.min_disparity", min_disparity, 0.0, 1000.0);
    require_in_range("StereoParams.dropout_probability", dropout_probability, 0.0, 1.0);
  }
};

/// One stereo frame (left-camera images).
struct StereoFrame {
  Image<float> disparity;       ///< pixels; 0 = no measurement
  Image<float> depth;           ///< z-depth from the noisy disparity, m; 0 = no measurement
  Image<std::int32_t> labels;   ///< ActorId (≥ 1), kLabelStatic or kLabelNone
  Rigid3d T_world_left = Rigid3d::Identity();
  Timestamp stamp{};
};

/// The stereo model (a `RangeSensor`; its view is the left camera's).
class StereoCamera {
 public:
  explicit StereoCamera(StereoParams params) : p_(params) { p_.validate(); }
  [[nodiscard]] const StereoParams& params() const noexcept { return p_; }

  /// `T_left_right`: the right camera in the left camera's frame.
  [[nodiscard]] Rigid3d T_left_right() const {
    return make_rigid<double>(Eigen::Matrix3d::Identity(), Eigen::Vector3d(p_.baseline, 0.0, 0.0));
  }
  /// Unit ray of left pixel (u, v), left-camera frame.
  [[nodiscard]] Eigen::Vector3d ray(double u, double v) const {
    return Eigen::Vector3d((u - p_.cx) / p_.fx, (v - p_.cy) / p_.fy, 1.0).normalized();
  }
  /// True when `p_left` (left-camera frame) is in the left image and range.
  [[nodiscard]] bool in_view(const Eigen::Vector3d& p) const {
    if (!(p.z() > 0.0)) return false;
    const double u = p_.fx * p.x() / p.z() + p_.cx, v = p_.fy * p.y() / p.z() + p_.cy;
    const double r = p.norm();
    return u >= -0.5 && u < p_.width - 0.5 && v >= -0.5 && v < p_.height - 0.5 && r >= p_.min_range &&
           r <= p_.max_range;
  }

  /// Renders `scene` from `T_world_left`; two random draws per pixel in raster order.
  [[nodiscard]] StereoFrame render(const Scene& scene, const Rigid3d& T_world_left, Rng& rng) const {
    const int w = p_.width, h = p_.height;
    StereoFrame f;
    f.T_world_left = T_world_left;
    f.stamp = scene.stamp();
    f.disparity = Image<float>(w, h, 0.0f);
    f.depth = Image<float>(w, h, 0.0f);
    f.labels = Image<std::int32_t>(w, h, kLabelNone);
    const Eigen::Matrix3d R = T_world_left.linear();
    const Eigen::Vector3d left = T_world_left.translation();
    const Eigen::Vector3d right = T_world_left * Eigen::Vector3d(p_.baseline, 0.0, 0.0);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const double noise = rng.normal(), drop = rng.uniform();
        const Eigen::Vector3d d = ray(u, v);
        const auto hit = scene.cast(left, R * d, p_.max_range);
        if (!hit || hit->material == Material::kGlass || hit->distance < p_.min_range) continue;
        if (drop < p_.dropout_probability) continue;
        // The right camera must see the same surface point, inside its image.
        const Eigen::Vector3d to = hit->point - right;
        const double dist = to.norm();
        const auto seen = scene.cast(right, to / dist, dist * (1.0 + 1e-6) + 1e-6);
        if (!seen || seen->distance < dist - 1e-4 - 1e-6 * dist) continue;
        const double z = hit->distance * d.z();
        const double u_right = p_.fx * (d.x() * hit->distance - p_.baseline) / z + p_.cx;
        if (u_right < -0.5 || u_right >= w - 0.5) continue;
        const double disp = p_.fx * p_.baseline / z + p_.disparity_noise * noise;
        if (!(disp >= p_.min_disparity) || disp <= 0.0) continue;
        f.disparity(u, v) = static_cast<float>(disp);
        f.depth(u, v) = static_cast<float>(p_.fx * p_.baseline / disp);
        f.labels(u, v) = hit->is_actor() ? hit->actor : kLabelStatic;
      }
    }
    return f;
  }

  template <class W>
  [[nodiscard]] StereoFrame render(const W& world, const Rigid3d& T_world_left, Timestamp t, Rng& rng) const {
    return render(world.snapshot(t), T_world_left, rng);
  }

 private:
  StereoParams p_;
};

static_assert(RangeSensor<StereoCamera>);

}  // namespace moth::sim
