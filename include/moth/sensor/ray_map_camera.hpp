#pragma once
/// \file
/// A camera given by a per-pixel table of unit-plane coordinates, a `CameraModel`. This is what
/// HoloLens 2 research mode provides (`MapImagePointToCameraUnitPlane` evaluated at every pixel
/// centre) and what Algorithm 1 of Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via
/// Head-Mounted Displays", VAM-HRI 2023, calls the "pixel undistortion map": pixel (u, v) looks
/// along normalize(x, y, 1), and a NaN pair marks a pixel with no mapping.
///
/// Sensor frame: optical (x right, y down, z forward), metres. Pixels: integer = pixel centre.
/// `project` inverts the table: an initial guess from a pinhole fitted to the table, a greedy
/// descent over pixel centres to the closest ray, then Newton iteration on the bilinear
/// interpolation of the table for the sub-pixel position.

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/sensor/camera_model.hpp"

namespace moth {

/// A table-driven camera (see the file comment). Immutable after construction and safe to
/// share between threads.
class RayMapCamera {
 public:
  /// `unit_plane` holds `width × height` pairs (x, y) = (X/Z, Y/Z), row-major (index
  /// v·width + u); a pair of NaNs marks a pixel without a ray. Throws `InvalidArgument` when the
  /// size is outside [2, 16384] per side, the table has the wrong number of entries, or a pair
  /// is neither finite nor both-NaN (the message names the pixel).
  RayMapCamera(int width, int height, std::vector<Eigen::Vector2f> unit_plane)
      : w_(width), h_(height), table_(std::move(unit_plane)) {
    require_in_range("RayMapCamera: width", width, 2, 16384);
    require_in_range("RayMapCamera: height", height, 2, 16384);
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    if (table_.size() != n) {
      raise_invalid("RayMapCamera: table has ", table_.size(), " entries; expected width × height = ", width,
                    " × ", height, " = ", n);
    }
    rays_.resize(n);
    // Least-squares pinhole fit u = fx·x + cx, v = fy·y + cy for the initial guess of project().
    double su = 0, sx = 0, sxx = 0, sxu = 0, sv = 0, sy = 0, syy = 0, syv = 0;
    std::size_t valid = 0;
    for (int v = 0; v < h_; ++v) {
      for (int u = 0; u < w_; ++u) {
        const Eigen::Vector2f& p = table_[index(u, v)];
        const bool nx = std::isnan(p.x()), ny = std::isnan(p.y());
        if (nx && ny) {
          rays_[index(u, v)].setZero();
          continue;
        }
        if (nx || ny || !p.allFinite()) {
          raise_invalid("RayMapCamera: pixel (", u, ", ", v, ") has unit-plane coordinates (", p.x(), ", ", p.y(),
                        "); expected both finite, or both NaN for no ray");
        }
        rays_[index(u, v)] = Eigen::Vector3f(p.x(), p.y(), 1.0f).normalized();
        ++valid;
        su += u, sx += p.x(), sxx += double(p.x()) * p.x(), sxu += double(p.x()) * u;
        sv += v, sy += p.y(), syy += double(p.y()) * p.y(), syv += double(p.y()) * v;
      }
    }
    if (valid >= 2) {
      const double nv = double(valid);
      const double dx = nv * sxx - sx * sx, dy = nv * syy - sy * sy;
      if (dx > 0.0 && dy > 0.0) {
        fx_ = (nv * sxu - sx * su) / dx, cx_ = (su - fx_ * sx) / nv;
        fy_ = (nv * syv - sy * sv) / dy, cy_ = (sv - fy_ * sy) / nv;
      }
    }
    valid_ = valid;
  }

  /// Image width, pixels.
  [[nodiscard]] int width() const noexcept { return w_; }
  /// Image height, pixels.
  [[nodiscard]] int height() const noexcept { return h_; }
  /// Number of pixels that have a ray.
  [[nodiscard]] std::size_t valid_pixels() const noexcept { return valid_; }
  /// The table, row-major (v·width + u), NaN pairs for no ray.
  [[nodiscard]] std::span<const Eigen::Vector2f> unit_plane() const noexcept { return table_; }
  /// Unit-plane coordinates of pixel (u, v) (NaN pair = no ray); the caller keeps (u, v) inside
  /// the image.
  [[nodiscard]] const Eigen::Vector2f& unit_plane(int u, int v) const noexcept { return table_[index(u, v)]; }

  /// Unit ray of pixel (u, v), sensor frame (a table lookup); zero without a mapping or outside
  /// the image.
  [[nodiscard]] Eigen::Vector3f ray(int u, int v) const noexcept {
    if (u < 0 || v < 0 || u >= w_ || v >= h_) return Eigen::Vector3f::Zero();
    return rays_[index(u, v)];
  }

  /// Sub-pixel coordinates whose interpolated ray passes through `p_sensor` (m); nullopt behind
  /// the camera (z ≤ 0), outside the table (beyond half a pixel from the border pixels' centres)
  /// or where the table has no mapping. Accurate to ~1e-4 px where the table is smooth.
  [[nodiscard]] std::optional<Eigen::Vector2f> project(const Eigen::Vector3f& p_sensor) const {
    if (!(p_sensor.z() > 0.0f) || !p_sensor.allFinite() || valid_ == 0) return std::nullopt;
    const Eigen::Vector2d target(double(p_sensor.x()) / p_sensor.z(), double(p_sensor.y()) / p_sensor.z());
    // 1. Pinhole guess, clamped into the image.
    int u = clamp_int(fx_ * target.x() + cx_, w_), v = clamp_int(fy_ * target.y() + cy_, h_);
    // 2. Nearest pixel with a mapping, when the guess has none.
    if (!has_ray(u, v) && !nearest_valid(u, v)) return std::nullopt;
    // 3. Greedy descent over the 8-neighbourhood to the pixel centre with the closest ray.
    double best = dist2(u, v, target);
    for (int steps = 0; steps < w_ + h_; ++steps) {
      int bu = u, bv = v;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= w_ || vv >= h_ || !has_ray(uu, vv)) continue;
          const double d = dist2(uu, vv, target);
          if (d < best) best = d, bu = uu, bv = vv;
        }
      }
      if (bu == u && bv == v) break;
      u = bu, v = bv;
    }
    // 4. Newton on the bilinear interpolation, starting at the closest centre.
    Eigen::Vector2d uv(u, v);
    bool converged = false;
    for (int it = 0; it < 20; ++it) {
      const int i = std::clamp(static_cast<int>(std::floor(uv.x())), 0, w_ - 2);
      const int j = std::clamp(static_cast<int>(std::floor(uv.y())), 0, h_ - 2);
      if (!has_ray(i, j) || !has_ray(i + 1, j) || !has_ray(i, j + 1) || !has_ray(i + 1, j + 1)) break;
      const Eigen::Vector2d p00 = table_[index(i, j)].cast<double>(), p10 = table_[index(i + 1, j)].cast<double>();
      const Eigen::Vector2d p01 = table_[index(i, j + 1)].cast<double>(), p11 = table_[index(i + 1, j + 1)].cast<double>();
      const double a = uv.x() - i, b = uv.y() - j;
      const Eigen::Vector2d f = (1 - b) * ((1 - a) * p00 + a * p10) + b * ((1 - a) * p01 + a * p11);
      Eigen::Matrix2d J;
      J.col(0) = (1 - b) * (p10 - p00) + b * (p11 - p01);
      J.col(1) = (1 - a) * (p01 - p00) + a * (p11 - p10);
      const double det = J.determinant();
      if (!(std::abs(det) > 1e-18)) break;
      const Eigen::Vector2d step = J.inverse() * (target - f);
      uv += step;
      if (!uv.allFinite() || (uv - Eigen::Vector2d(u, v)).cwiseAbs().maxCoeff() > 2.0) break;
      if (step.cwiseAbs().maxCoeff() < 1e-5) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      uv = Eigen::Vector2d(u, v);
      // The closest centre is only an answer when the target is within about a pixel of it.
      if (best > 4.0 * local_spacing2(u, v)) return std::nullopt;
    }
    if (uv.x() < -0.5 || uv.y() < -0.5 || uv.x() > w_ - 0.5 || uv.y() > h_ - 0.5) return std::nullopt;
    return uv.cast<float>();
  }

 private:
  [[nodiscard]] std::size_t index(int u, int v) const noexcept {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(u);
  }
  [[nodiscard]] bool has_ray(int u, int v) const noexcept { return !std::isnan(table_[index(u, v)].x()); }
  [[nodiscard]] double dist2(int u, int v, const Eigen::Vector2d& target) const noexcept {
    return (table_[index(u, v)].cast<double>() - target).squaredNorm();
  }
  [[nodiscard]] static int clamp_int(double x, int n) noexcept {
    if (!(x > 0.0)) return 0;  // also NaN
    return x >= n - 1 ? n - 1 : static_cast<int>(std::lround(x));
  }
  // Squared unit-plane distance to the nearest mapped 4-neighbour (the local pixel pitch).
  [[nodiscard]] double local_spacing2(int u, int v) const noexcept {
    double s = std::numeric_limits<double>::infinity();
    constexpr int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int uu = u + kDu[k], vv = v + kDv[k];
      if (uu < 0 || vv < 0 || uu >= w_ || vv >= h_ || !has_ray(uu, vv)) continue;
      s = std::min(s, (table_[index(uu, vv)] - table_[index(u, v)]).cast<double>().squaredNorm());
    }
    return std::isfinite(s) ? s : 0.0;
  }
  // Moves (u, v) to the closest pixel with a mapping within 16 pixels (Chebyshev); false if none.
  [[nodiscard]] bool nearest_valid(int& u, int& v) const noexcept {
    for (int r = 1; r <= 16; ++r) {
      int best_d = std::numeric_limits<int>::max(), bu = -1, bv = -1;
      for (int vv = std::max(0, v - r); vv <= std::min(h_ - 1, v + r); ++vv) {
        for (int uu = std::max(0, u - r); uu <= std::min(w_ - 1, u + r); ++uu) {
          if (!has_ray(uu, vv)) continue;
          const int d = (uu - u) * (uu - u) + (vv - v) * (vv - v);
          if (d < best_d) best_d = d, bu = uu, bv = vv;
        }
      }
      if (bu >= 0) {
        u = bu, v = bv;
        return true;
      }
    }
    return false;
  }

  int w_;
  int h_;
  std::vector<Eigen::Vector2f> table_;  // row-major unit-plane coordinates, NaN = no ray
  std::vector<Eigen::Vector3f> rays_;   // row-major unit rays, zero = no ray
  std::size_t valid_ = 0;
  double fx_ = 1.0, fy_ = 1.0, cx_ = 0.0, cy_ = 0.0;  // fitted pinhole, for the initial guess
};

static_assert(check_camera_model<RayMapCamera>());

}  // namespace moth
