#pragma once
/// \file
/// A pinhole time-of-flight / structured-light depth camera model, with ready-made
/// configurations for the HoloLens 2 long-throw and AHAT modes (the sensor of the HMD study:
/// Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via Head-Mounted Displays", VAM-HRI
/// 2023) and a Kinect-like 640×480 camera.
///
/// Sensor frame: optical (x right, y down, z forward), metres. Pixel (u, v) looks along
/// normalize((u − cx)/fx, (v − cy)/fy, 1): integer coordinates are pixel centres (OpenCV).
/// Measurement model, per pixel:
/// 1. the ray's first surface at range r ∈ [min_range, max_range] gives a return; glass, no
///    surface, or a range outside that interval give none;
/// 2. at depth discontinuities (a 4-neighbour's range differs by more than `edge_jump`), the
///    pixel becomes a *flying pixel* with probability `flying_pixel_probability`: its range is
///    drawn uniformly between its own and the neighbour's, and its label is `kLabelMixed`;
/// 3. range noise N(0, σ²) with σ = noise_a + noise_b · r² (ToF/structured-light noise grows
///    with range);
/// 4. dropout: no return with probability `dropout_probability`;
/// 5. phase wrapping: with `wrap_range > 0` the reported range is r mod wrap_range (AHAT aliases
///    beyond 1.055 m);
/// 6. the pixel value is the radial range (HoloLens research mode) or the z-depth (Kinect),
///    per `kind`; 0 means no measurement.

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

/// What a depth pixel stores.
enum class DepthKind : std::uint8_t {
  kRadial,  ///< Distance along the pixel's ray, m (HoloLens 2 research mode).
  kZ,       ///< Distance along the optical axis, m (Kinect, RealSense).
};

/// Parameters of a `DepthCamera`; see the file comment for the measurement model.
struct DepthCameraParams {
  int width = 320;   ///< pixels, in [1, 8192]
  int height = 288;  ///< pixels, in [1, 8192]
  double fx = 208.5, fy = 208.5;  ///< Focal lengths, pixels, > 0.
  double cx = 159.5, cy = 143.5;  ///< Principal point, pixels, finite.
  double min_range = 0.2;   ///< m, ≥ 0
  double max_range = 6.0;   ///< m, > min_range, ≤ 1000
  double noise_a = 0.003;   ///< Range noise σ at range 0, m, ≥ 0.
  double noise_b = 0.002;   ///< Range-noise growth, σ = a + b·r², 1/m, ≥ 0.
  double flying_pixel_probability = 0.3;  ///< In [0, 1].
  double edge_jump = 0.1;   ///< Range jump that makes a depth edge, m, > 0.
  double dropout_probability = 0.005;  ///< In [0, 1].
  double wrap_range = 0.0;  ///< Phase-wrap range, m (0 = no wrapping).
  double frame_rate = 5.0;  ///< Nominal frames per second, in (0, 1000].
  DepthKind kind = DepthKind::kRadial;

  void validate() const {
    require_in_range("DepthCameraParams.width", width, 1, 8192);
    require_in_range("DepthCameraParams.height", height, 1, 8192);
    require_positive("DepthCameraParams.fx", fx);
    require_positive("DepthCameraParams.fy", fy);
    require_finite("DepthCameraParams.cx", cx);
    require_finite("DepthCameraParams.cy", cy);
    require_in_range("DepthCameraParams.min_range", min_range, 0.0, 1000.0);
    require_in_range("DepthCameraParams.max_range", max_range, min_range + 1e-6, 1000.0);
    require_in_range("DepthCameraParams.noise_a", noise_a, 0.0, 1.0);
    require_in_range("DepthCameraParams.noise_b", noise_b, 0.0, 1.0);
    require_in_range("DepthCameraParams.flying_pixel_probability", flying_pixel_probability, 0.0, 1.0);
    require_positive("DepthCameraParams.edge_jump", edge_jump);
    require_in_range("DepthCameraParams.dropout_probability", dropout_probability, 0.0, 1.0);
    require_in_range("DepthCameraParams.wrap_range", wrap_range, 0.0, 1000.0);
    require_in_range("DepthCameraParams.frame_rate", frame_rate, 1e-6, 1000.0);
  }
  /// The same camera with every random effect off (exact ranges), for ground-truth checks.
  [[nodiscard]] DepthCameraParams noiseless() const {
    DepthCameraParams p = *this;
    p.noise_a = p.noise_b = 0.0;
    p.flying_pixel_probability = 0.0;
    p.dropout_probability = 0.0;
    return p;
  }
};

/// HoloLens 2 long-throw depth: 320×288, ~75° × 69° field of view, 5 Hz, returns to 6 m,
/// radial range.
[[nodiscard]] inline DepthCameraParams hololens2_long_throw() { return DepthCameraParams{}; }

/// HoloLens 2 AHAT (articulated hand tracking) depth: 512×512, ~100° field of view, 45 Hz, phase
/// wrapping at 1.055 m (surfaces farther away alias into [0, 1.055) m), returns to 3 m.
[[nodiscard]] inline DepthCameraParams hololens2_ahat() {
  DepthCameraParams p;
  p.width = p.height = 512;
  p.fx = p.fy = 217.0;
  p.cx = p.cy = 255.5;
  p.min_range = 0.1;
  p.max_range = 3.0;
  p.noise_a = 0.002;
  p.noise_b = 0.002;
  p.wrap_range = 1.055;
  p.frame_rate = 45.0;
  return p;
}

/// A Kinect/Asus-Xtion-like structured-light camera: 640×480, fx = fy = 525, 0.5–4.5 m, 30 Hz,
/// z-depth, σ ≈ 1 mm + 2.5 mm/m² · z².
[[nodiscard]] inline DepthCameraParams kinect_like() {
  DepthCameraParams p;
  p.width = 640;
  p.height = 480;
  p.fx = p.fy = 525.0;
  p.cx = 319.5;
  p.cy = 239.5;
  p.min_range = 0.5;
  p.max_range = 4.5;
  p.noise_a = 0.001;
  p.noise_b = 0.0025;
  p.flying_pixel_probability = 0.2;
  p.frame_rate = 30.0;
  p.kind = DepthKind::kZ;
  return p;
}

/// One rendered depth frame.
struct DepthFrame {
  Image<float> depth;            ///< m per `DepthKind`; 0 = no measurement.
  Image<std::int32_t> labels;    ///< ActorId (≥ 1), kLabelStatic, kLabelMixed or kLabelNone.
  Rigid3d T_world_sensor = Rigid3d::Identity();
  Timestamp stamp{};
};

/// The depth camera model (a `RangeSensor`).
class DepthCamera {
 public:
  explicit DepthCamera(DepthCameraParams params) : p_(params) { p_.validate(); }

  [[nodiscard]] const DepthCameraParams& params() const noexcept { return p_; }

  /// Unit ray of pixel (u, v) in the sensor frame.
  [[nodiscard]] Eigen::Vector3d ray(double u, double v) const {
    return Eigen::Vector3d((u - p_.cx) / p_.fx, (v - p_.cy) / p_.fy, 1.0).normalized();
  }
  /// Pixel coordinates of a sensor-frame point, or nullopt behind the camera.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p) const {
    if (!(p.z() > 0.0)) return std::nullopt;
    return Eigen::Vector2d(p_.fx * p.x() / p.z() + p_.cx, p_.fy * p.y() / p.z() + p_.cy);
  }
  /// Sensor-frame point of pixel (u, v) with measured value `depth` (per `kind`; 0 → origin).
  [[nodiscard]] Eigen::Vector3d back_project(int u, int v, double depth) const {
    const Eigen::Vector3d d = ray(u, v);
    return p_.kind == DepthKind::kRadial ? Eigen::Vector3d(d * depth) : Eigen::Vector3d(d * (depth / d.z()));
  }
  /// True when `p_sensor` projects into the image (within half a pixel of the border pixels)
  /// at a range in [min_range, max_range].
  [[nodiscard]] bool in_view(const Eigen::Vector3d& p_sensor) const {
    const auto uv = project(p_sensor);
    if (!uv) return false;
    const double r = p_sensor.norm();
    return uv->x() >= -0.5 && uv->x() < p_.width - 0.5 && uv->y() >= -0.5 && uv->y() < p_.height - 0.5 &&
           r >= p_.min_range && r <= p_.max_range;
  }

  /// Renders `scene` from `T_world_sensor`. Draws a fixed number of random values per pixel in
  /// raster order, so the same `rng` state gives the same frame.
  [[nodiscard]] DepthFrame render(const Scene& scene, const Rigid3d& T_world_sensor, Rng& rng) const {
    const int w = p_.width, h = p_.height;
    DepthFrame f;
    f.T_world_sensor = T_world_sensor;
    f.stamp = scene.stamp();
    f.depth = Image<float>(w, h, 0.0f);
    f.labels = Image<std::int32_t>(w, h, kLabelNone);
    Image<double> range(w, h, 0.0);  // clean range, 0 = none
    const Eigen::Matrix3d R = T_world_sensor.linear();
    const Eigen::Vector3d origin = T_world_sensor.translation();
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const auto hit = scene.cast(origin, R * ray(u, v), p_.max_range);
        if (!hit || hit->material == Material::kGlass || hit->distance < p_.min_range) continue;
        range(u, v) = hit->distance;
        f.labels(u, v) = hit->is_actor() ? hit->actor : kLabelStatic;
      }
    }
    constexpr int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const double fly = rng.uniform(), mix = rng.uniform();
        const double noise = rng.normal(), drop = rng.uniform();
        double r = range(u, v);
        if (r <= 0.0) continue;
        // Flying pixel: mix with the neighbour across the largest depth jump.
        double jump = 0.0, other = r;
        for (int k = 0; k < 4; ++k) {
          const int uu = u + kDu[k], vv = v + kDv[k];
          if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
          const double rn = range(uu, vv);
          if (rn > 0.0 && std::abs(rn - r) > jump) jump = std::abs(rn - r), other = rn;
        }
        if (jump > p_.edge_jump && fly < p_.flying_pixel_probability) {
          r += mix * (other - r);
          f.labels(u, v) = kLabelMixed;
        }
        r += (p_.noise_a + p_.noise_b * r * r) * noise;
        if (drop < p_.dropout_probability || !(r > 0.0)) {
          f.labels(u, v) = kLabelNone;
          continue;
        }
        if (p_.wrap_range > 0.0) r = std::fmod(r, p_.wrap_range);
        const double value = p_.kind == DepthKind::kRadial ? r : r * ray(u, v).z();
        if (!(value > 0.0)) {  // wrapped exactly onto 0: indistinguishable from no return
          f.labels(u, v) = kLabelNone;
          continue;
        }
        f.depth(u, v) = static_cast<float>(value);
      }
    }
    return f;
  }

  /// Renders `world` at `t` (takes a snapshot first).
  template <class W>
  [[nodiscard]] DepthFrame render(const W& world, const Rigid3d& T_world_sensor, Timestamp t, Rng& rng) const {
    return render(world.snapshot(t), T_world_sensor, rng);
  }

 private:
  DepthCameraParams p_;
};

static_assert(RangeSensor<DepthCamera>);

}  // namespace moth::sim
