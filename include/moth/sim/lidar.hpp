#pragma once
/// \file
/// A spinning multi-channel LiDAR model: `channels` rings at fixed elevations, `azimuth_steps`
/// firings per revolution, range noise and dropout, no return from glass or beyond range.
/// The revolution is instantaneous (no motion distortion within a scan).
///
/// Sensor frame: x forward, y left, z up (Velodyne convention, *not* optical), metres; azimuth
/// counter-clockwise from +x, elevation up from the xy plane, radians.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sim/random.hpp"
#include "moth/sim/sensor.hpp"
#include "moth/sim/world.hpp"

namespace moth::sim {

/// Parameters of a `Lidar`.
struct LidarParams {
  std::vector<double> elevations;  ///< One per ring, rad, each in [−π/2, π/2]; at least one.
  int azimuth_steps = 1024;        ///< Firings per revolution, in [1, 100000].
  double min_range = 0.5;          ///< m, ≥ 0
  double max_range = 100.0;        ///< m, > min_range, ≤ 1000
  double range_noise = 0.02;       ///< σ of the range, m, ≥ 0
  double dropout_probability = 0.0;  ///< In [0, 1].
  double frame_rate = 10.0;        ///< Revolutions per second, in (0, 1000].

  void validate() const {
    if (elevations.empty()) raise_invalid("LidarParams.elevations must not be empty");
    for (double e : elevations) require_in_range("LidarParams.elevations[]", e, -1.5707963267948966, 1.5707963267948966);
    require_in_range("LidarParams.azimuth_steps", azimuth_steps, 1, 100000);
    require_in_range("LidarParams.min_range", min_range, 0.0, 1000.0);
    require_in_range("LidarParams.max_range", max_range, min_range + 1e-6, 1000.0);
    require_in_range("LidarParams.range_noise", range_noise, 0.0, 10.0);
    require_in_range("LidarParams.dropout_probability", dropout_probability, 0.0, 1.0);
    require_in_range("LidarParams.frame_rate", frame_rate, 1e-6, 1000.0);
  }
};

/// A 16-ring LiDAR like the Velodyne VLP-16: ±15° in 2° steps, 0.2° azimuth (1800 steps),
/// 100 m, 3 cm noise.
[[nodiscard]] inline LidarParams vlp16_like() {
  LidarParams p;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (int i = 0; i < 16; ++i) p.elevations.push_back((-15.0 + 2.0 * i) * kDeg);
  p.azimuth_steps = 1800;
  p.range_noise = 0.03;
  return p;
}

/// A 64-ring LiDAR like the Velodyne HDL-64E (KITTI): elevations −24.8°…+2° evenly, 2000 steps,
/// 120 m, 2 cm noise.
[[nodiscard]] inline LidarParams hdl64_like() {
  LidarParams p;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (int i = 0; i < 64; ++i) p.elevations.push_back((-24.8 + 26.8 * i / 63.0) * kDeg);
  p.azimuth_steps = 2000;
  p.max_range = 120.0;
  return p;
}

/// One LiDAR return.
struct LidarPoint {
  Eigen::Vector3f point = Eigen::Vector3f::Zero();  ///< Sensor frame, m.
  float range = 0.0f;     ///< m (noisy).
  float azimuth = 0.0f;   ///< rad
  std::int32_t ring = 0;  ///< Index into `elevations`.
  std::int32_t label = kLabelStatic;  ///< ActorId (≥ 1) or kLabelStatic.
};

/// One revolution: returns in firing order (azimuth-major, ring-minor).
struct LidarScan {
  std::vector<LidarPoint> points;
  Rigid3d T_world_sensor = Rigid3d::Identity();
  Timestamp stamp{};
};

/// The spinning LiDAR model (a `RangeSensor`).
class Lidar {
 public:
  explicit Lidar(LidarParams params) : p_(std::move(params)) { p_.validate(); }
  [[nodiscard]] const LidarParams& params() const noexcept { return p_; }

  /// Unit direction of ring `ring` at azimuth `az` (rad), sensor frame.
  [[nodiscard]] Eigen::Vector3d direction(int ring, double az) const {
    const double el = p_.elevations[static_cast<std::size_t>(ring)];
    return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  }
  /// True when `p_sensor` lies within the rings' elevation span (± half the mean spacing) and
  /// range.
  [[nodiscard]] bool in_view(const Eigen::Vector3d& p_sensor) const {
    const double r = p_sensor.norm();
    if (!(r >= p_.min_range && r <= p_.max_range)) return false;
    double lo = p_.elevations[0], hi = lo;
    for (double e : p_.elevations) lo = std::min(lo, e), hi = std::max(hi, e);
    const double half = p_.elevations.size() > 1 ? 0.5 * (hi - lo) / static_cast<double>(p_.elevations.size() - 1) : 0.01;
    const double el = std::asin(std::clamp(p_sensor.z() / r, -1.0, 1.0));
    return el >= lo - half && el <= hi + half;
  }

  /// Renders one revolution. Draws two random values per firing, in firing order.
  [[nodiscard]] LidarScan render(const Scene& scene, const Rigid3d& T_world_sensor, Rng& rng) const {
    LidarScan scan;
    scan.T_world_sensor = T_world_sensor;
    scan.stamp = scene.stamp();
    const Eigen::Matrix3d R = T_world_sensor.linear();
    const Eigen::Vector3d origin = T_world_sensor.translation();
    constexpr double kTwoPi = 6.283185307179586476925;
    const int rings = static_cast<int>(p_.elevations.size());
    for (int a = 0; a < p_.azimuth_steps; ++a) {
      const double az = kTwoPi * a / p_.azimuth_steps;
      for (int ring = 0; ring < rings; ++ring) {
        const double noise = rng.normal(), drop = rng.uniform();
        const Eigen::Vector3d d = direction(ring, az);
        const auto hit = scene.cast(origin, R * d, p_.max_range);
        if (!hit || hit->material == Material::kGlass || hit->distance < p_.min_range) continue;
        if (drop < p_.dropout_probability) continue;
        const double r = hit->distance + p_.range_noise * noise;
        if (!(r > 0.0)) continue;
        LidarPoint pt;
        pt.point = (d * r).cast<float>();
        pt.range = static_cast<float>(r);
        pt.azimuth = static_cast<float>(az);
        pt.ring = ring;
        pt.label = hit->is_actor() ? hit->actor : kLabelStatic;
        scan.points.push_back(pt);
      }
    }
    return scan;
  }

  template <class W>
  [[nodiscard]] LidarScan render(const W& world, const Rigid3d& T_world_sensor, Timestamp t, Rng& rng) const {
    return render(world.snapshot(t), T_world_sensor, rng);
  }

 private:
  LidarParams p_;
};

static_assert(RangeSensor<Lidar>);

}  // namespace moth::sim
