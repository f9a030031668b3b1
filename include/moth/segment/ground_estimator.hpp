#pragma once
/// \file
/// The `GroundEstimator` concept and its result: the first stage of point-cloud people detection
/// (Yan, Duckett & Bellotto, "Online learning for 3D LiDAR-based human detection", Autonomous
/// Robots 2020, remove the ground with a height threshold; Bösing, Puljiz & Hein, "MOTH: Moving
/// Object Tracking via Head-Mounted Displays", VAM-HRI 2023, section 6, replace it by the largest
/// plane roughly perpendicular to gravity because an HMD's floor height is unknown).
///
/// Frames: the cloud is in a z-up frame (gravity along −z): a level sensor's own frame (Velodyne:
/// x forward, y left, z up) or the world frame. Units: metres, radians.
///
/// Models: `RansacGroundPlane` (moth/segment/ransac_ground.hpp) for any cloud,
/// `RangeImageGround` (moth/segment/range_image_ground.hpp) for spinning-LiDAR scans.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "moth/core/point_cloud.hpp"

namespace moth {

/// A plane `normal · p + offset = 0` in the cloud's frame; `normal` is unit length and points up
/// (`normal.z() >= 0`), so `signed_distance` is the height above the plane (m).
struct GroundPlane {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float offset = 0.0f;  ///< m; the plane passes through `-offset * normal`.

  /// Height of `p` above the plane along its normal, m (negative below).
  [[nodiscard]] float signed_distance(const Eigen::Vector3f& p) const {
    return normal.dot(p) + offset;
  }
  /// Angle between the normal and +z, rad, in [0, π/2].
  [[nodiscard]] float tilt() const;
  /// Height of the plane where it crosses the z axis of the frame, m (for a sensor-frame cloud
  /// minus the sensor's mounting height); NaN for a vertical plane.
  [[nodiscard]] float height_at_origin() const {
    return normal.z() != 0.0f ? -offset / normal.z() : std::numeric_limits<float>::quiet_NaN();
  }
};

/// What a `GroundEstimator` returns for one cloud.
struct GroundSegmentation {
  /// One entry per input point: 1 = ground, 0 = not ground or not finite.
  std::vector<std::uint8_t> is_ground;
  /// The ground plane (a least-squares fit to the ground points); nullopt when none was found
  /// (empty cloud, fewer than three finite points, no plane within the model's limits).
  std::optional<GroundPlane> plane;
  std::size_t ground_points = 0;   ///< Number of ones in `is_ground`.
  std::size_t invalid_points = 0;  ///< Points with a NaN or infinite coordinate (never ground).
};

/// A ground estimator for clouds of type `C`. Required member:
/// - `g.estimate(cloud)`: a `GroundSegmentation` with `is_ground.size() == size(cloud)`.
/// Non-finite points are skipped, counted in `invalid_points` and never ground; an empty cloud
/// gives an empty mask and no plane. Deterministic: the same cloud gives the same result.
template <class G, class C = Cloud3f>
concept GroundEstimator = PointCloud<C> && requires(const G& g, const C& cloud) {
  { g.estimate(cloud) } -> std::convertible_to<GroundSegmentation>;
};

inline float GroundPlane::tilt() const {
  return std::acos(std::min(1.0f, std::abs(normal.z()) / std::max(normal.norm(), 1e-30f)));
}

}  // namespace moth
