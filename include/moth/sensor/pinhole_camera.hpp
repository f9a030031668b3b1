#pragma once
/// \file
/// A pinhole camera with Brown–Conrady lens distortion (radial k1, k2, k3 and tangential p1, p2,
/// in OpenCV's order and convention), a `CameraModel`. Rays are precomputed at construction,
/// so `ray(u, v)` is a table lookup; `project` applies the distortion in closed form.
///
/// Sensor frame: optical (x right, y down, z forward), metres. Pixels: integer = pixel centre.
/// With undistorted unit-plane coordinates (x, y) = (X/Z, Y/Z) and r² = x² + y²:
///   x_d = x·(1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2x²)
///   y_d = y·(1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2y²) + 2 p2 x y
///   u = fx·x_d + cx,  v = fy·y_d + cy.
/// The model holds only where the radial map r ↦ r·(1 + k1 r² + k2 r⁴ + k3 r⁶) is increasing
/// (beyond that, strong distortion folds the image back on itself); `project` returns nullopt
/// outside that disc, and pixels whose undistorted ray would lie outside it have no ray.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/sensor/camera_model.hpp"

namespace moth {

/// Intrinsic calibration of a `PinholeCamera` (OpenCV's camera matrix and distortion
/// coefficients `k1 k2 p1 p2 k3`).
struct PinholeIntrinsics {
  int width = 0;    ///< Image width, pixels, in [1, 16384].
  int height = 0;   ///< Image height, pixels, in [1, 16384].
  double fx = 0.0;  ///< Focal length along u, pixels, finite and > 0.
  double fy = 0.0;  ///< Focal length along v, pixels, finite and > 0.
  double cx = 0.0;  ///< Principal point u, pixels, finite.
  double cy = 0.0;  ///< Principal point v, pixels, finite.
  double k1 = 0.0;  ///< Radial distortion, r² term, finite.
  double k2 = 0.0;  ///< Radial distortion, r⁴ term, finite.
  double p1 = 0.0;  ///< Tangential distortion, finite.
  double p2 = 0.0;  ///< Tangential distortion, finite.
  double k3 = 0.0;  ///< Radial distortion, r⁶ term, finite.

  /// Throws `InvalidArgument` naming the first field out of its range.
  void validate() const {
    require_in_range("PinholeIntrinsics.width", width, 1, 16384);
    require_in_range("PinholeIntrinsics.height", height, 1, 16384);
    require_positive("PinholeIntrinsics.fx", fx);
    require_positive("PinholeIntrinsics.fy", fy);
    require_finite("PinholeIntrinsics.cx", cx);
    require_finite("PinholeIntrinsics.cy", cy);
    require_finite("PinholeIntrinsics.k1", k1);
    require_finite("PinholeIntrinsics.k2", k2);
    require_finite("PinholeIntrinsics.p1", p1);
    require_finite("PinholeIntrinsics.p2", p2);
    require_finite("PinholeIntrinsics.k3", k3);
  }
  /// True when every distortion coefficient is zero.
  [[nodiscard]] bool undistorted() const noexcept {
    return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0;
  }
};

/// A distorted pinhole camera (see the file comment), a `CameraModel`. Immutable after
/// construction and safe to share between threads.
class PinholeCamera {
 public:
  /// Validates `intrinsics` and precomputes every pixel's unit ray, undistorting by Newton
  /// iteration to 1e-6 px. Throws `InvalidArgument` for invalid intrinsics.
  explicit PinholeCamera(const PinholeIntrinsics& intrinsics) : k_(intrinsics) {
    k_.validate();
    r2_limit_ = monotonic_r2_limit();
    const int w = k_.width, h = k_.height;
    rays_.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const auto xy = unit_plane(u, v);
        rays_[index(u, v)] = xy ? Eigen::Vector3f(Eigen::Vector3d(xy->x(), xy->y(), 1.0).normalized().cast<float>())
                                : Eigen::Vector3f(Eigen::Vector3f::Zero());
      }
    }
  }

  /// Image width, pixels.
  [[nodiscard]] int width() const noexcept { return k_.width; }
  /// Image height, pixels.
  [[nodiscard]] int height() const noexcept { return k_.height; }
  /// The calibration this camera was built from.
  [[nodiscard]] const PinholeIntrinsics& intrinsics() const noexcept { return k_; }

  /// The camera's linear map (see `ReportsLinearPinhole`) when the lens has no distortion
  /// (every coefficient zero), else nullopt.
  [[nodiscard]] std::optional<LinearPinhole> linear_pinhole() const noexcept {
    if (!k_.undistorted()) return std::nullopt;
    return LinearPinhole{k_.fx, k_.fy, k_.cx, k_.cy};
  }

  /// Unit ray of pixel (u, v), sensor frame (a table lookup); zero outside the image or where
  /// undistortion fails (outside the monotonic disc).
  [[nodiscard]] Eigen::Vector3f ray(int u, int v) const noexcept {
    if (u < 0 || v < 0 || u >= k_.width || v >= k_.height) return Eigen::Vector3f::Zero();
    return rays_[index(u, v)];
  }

  /// Row v's `width()` rays (`ExposesRayRows`: `ray_row(v)[u]` is `ray(u, v)`), 0 ≤ v < height().
  [[nodiscard]] const Eigen::Vector3f* ray_row(int v) const noexcept {
    return rays_.data() + index(0, v);
  }

  /// Pixel coordinates of sensor-frame point `p_sensor` (m), with distortion applied; nullopt
  /// when `z ≤ 0` or the point lies outside the disc where the distortion is monotonic. The
  /// result may lie outside the image.
  [[nodiscard]] std::optional<Eigen::Vector2f> project(const Eigen::Vector3f& p_sensor) const {
    if (!(p_sensor.z() > 0.0f) || !p_sensor.allFinite()) return std::nullopt;
    const double x = double(p_sensor.x()) / double(p_sensor.z());
    const double y = double(p_sensor.y()) / double(p_sensor.z());
    if (x * x + y * y > r2_limit_) return std::nullopt;
    const Eigen::Vector2d d = distort(Eigen::Vector2d(x, y));
    return Eigen::Vector2f(static_cast<float>(k_.fx * d.x() + k_.cx), static_cast<float>(k_.fy * d.y() + k_.cy));
  }

  /// Applies the distortion to undistorted unit-plane coordinates (x, y) = (X/Z, Y/Z).
  [[nodiscard]] Eigen::Vector2d distort(const Eigen::Vector2d& xy) const noexcept {
    const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k_.k1 + r2 * (k_.k2 + r2 * k_.k3));
    return {x * radial + 2.0 * k_.p1 * x * y + k_.p2 * (r2 + 2.0 * x * x),
            y * radial + k_.p1 * (r2 + 2.0 * y * y) + 2.0 * k_.p2 * x * y};
  }

  /// Undistorted unit-plane coordinates of (sub)pixel (u, v) by Newton iteration on
  /// `distort`, converged to 1e-6 px; nullopt when it does not converge inside the monotonic
  /// disc. `ray` is this, normalised, precomputed for every pixel centre.
  [[nodiscard]] std::optional<Eigen::Vector2d> unit_plane(double u, double v) const {
    const Eigen::Vector2d target((u - k_.cx) / k_.fx, (v - k_.cy) / k_.fy);
    if (k_.undistorted()) return target;
    const double to_px = std::max(k_.fx, k_.fy), tol = 1e-6 / to_px;
    Eigen::Vector2d xy = target;
    for (int it = 0; it < 50; ++it) {
      const Eigen::Vector2d residual = distort(xy) - target;
      if (residual.cwiseAbs().maxCoeff() <= tol) {
        if (xy.squaredNorm() > r2_limit_) return std::nullopt;
        return xy;
      }
      const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
      const double radial = 1.0 + r2 * (k_.k1 + r2 * (k_.k2 + r2 * k_.k3));
      const double g = k_.k1 + r2 * (2.0 * k_.k2 + 3.0 * k_.k3 * r2);  // d radial / d r²
      const double j00 = radial + 2.0 * g * x * x + 2.0 * k_.p1 * y + 6.0 * k_.p2 * x;
      const double j01 = 2.0 * g * x * y + 2.0 * k_.p1 * x + 2.0 * k_.p2 * y;
      const double j11 = radial + 2.0 * g * y * y + 6.0 * k_.p1 * y + 2.0 * k_.p2 * x;
      const double det = j00 * j11 - j01 * j01;
      if (!(std::abs(det) > 1e-12)) return std::nullopt;
      xy.x() -= (j11 * residual.x() - j01 * residual.y()) / det;
      xy.y() -= (j00 * residual.y() - j01 * residual.x()) / det;
      if (!xy.allFinite() || xy.squaredNorm() > 4.0 * r2_limit_ + 4.0) return std::nullopt;
    }
    return std::nullopt;
  }

  /// Largest r² = x² + y² (unit plane) that `project` accepts: where the radial distortion
  /// stops increasing, or 1e4 (≈ 89.4° off axis) when it never does.
  [[nodiscard]] double max_unit_plane_r2() const noexcept { return r2_limit_; }

 private:
  [[nodiscard]] std::size_t index(int u, int v) const noexcept {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(k_.width) + static_cast<std::size_t>(u);
  }

  // First r at which d/dr [r (1 + k1 r² + k2 r⁴ + k3 r⁶)] drops to 5 % of its value at the
  // centre; scanned finely, so folds of strongly distorted lenses are excluded.
  [[nodiscard]] double monotonic_r2_limit() const noexcept {
    constexpr double kMaxR = 100.0, kStep = 1e-3;
    for (double r = 0.0; r < kMaxR; r += kStep * std::max(1.0, r)) {
      const double r2 = r * r;
      const double slope = 1.0 + r2 * (3.0 * k_.k1 + r2 * (5.0 * k_.k2 + r2 * 7.0 * k_.k3));
      if (slope <= 0.05) return std::max(r2, 1e-12);
    }
    return kMaxR * kMaxR;
  }

  PinholeIntrinsics k_;
  double r2_limit_ = 0.0;
  std::vector<Eigen::Vector3f> rays_;  // row-major, unit or zero
};

static_assert(check_camera_model<PinholeCamera>());
static_assert(ReportsLinearPinhole<PinholeCamera>);
static_assert(ExposesRayRows<PinholeCamera>);

}  // namespace moth
