#pragma once
/// \file
/// The `OccupancyMap` concept: a probabilistic voxel map built from range beams (the voxel grid of
/// the HMD study, Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via Head-Mounted
/// Displays", VAM-HRI 2023, after Azim & Aycard, IV 2012), with moth's own backend
/// (`HashedOccupancyMap`, moth/map/hashed_occupancy_map.hpp) and an OctoMap one
/// (`OctomapOccupancyMap`, moth/octomap/octomap_occupancy_map.hpp).
///
/// A frame is integrated in two steps so that a change detector can compare the map before and
/// after it: `observe(points, origin)` computes the frame's *observation* — the voxels this frame's
/// beams saw free or occupied, each once — without touching the map; `commit()` applies it.
/// `integrate` does both. The study's "no map updates" configuration observes without committing.
///
/// Inverse sensor model (beam based): every voxel a beam from `origin` to a point crosses is free,
/// the point's voxel is occupied; within one frame occupied wins over free (OctoMap's rule, so
/// each voxel is updated at most once a frame). Log-odds updates with clamping as in OctoMap
/// (Hornung et al., Auton. Robots 2013), with OctoMap's default probabilities.

#include <Eigen/Core>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <span>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/geometry/voxel_key.hpp"

namespace moth {

/// A voxel's occupancy.
enum class Occupancy : std::uint8_t {
  kUnknown,   ///< never observed (or evicted)
  kFree,      ///< occupancy probability below the threshold
  kOccupied,  ///< occupancy probability at or above the threshold
};

/// Which free voxels of a frame are not counted as free: the study's fix for a sensor with a
/// limited field of view, whose edge beams "clear" voxels that hold an obstacle just outside the
/// view (the HMD study, section 5, Fig. 2).
enum class FreeBorderRule : std::uint8_t {
  kKeepAll,        ///< every crossed voxel is free (plain beam model)
  kUnknownInMap,   ///< drop free voxels with a face neighbour that is unknown both in the map and
                   ///< in this frame (the study's rule: "free voxels that border unknown voxels")
};

/// Parameters shared by the occupancy-map backends.
struct OccupancyMapParams {
  float resolution = 0.1f;         ///< Voxel edge, m, in [0.005, 10] (the study: 0.1 m).
  float prob_hit = 0.7f;           ///< P(occupied | endpoint), in (0.5, 1) (OctoMap default).
  float prob_miss = 0.4f;          ///< P(occupied | crossed), in (0, 0.5) (OctoMap default).
  float clamp_min = 0.1192f;       ///< Lower probability clamp, in (0, 0.5) (OctoMap default).
  float clamp_max = 0.971f;        ///< Upper probability clamp, in (0.5, 1) (OctoMap default).
  float occupied_threshold = 0.5f; ///< Occupied iff P ≥ this, in (0, 1).
  /// Beams longer than this (m) are cut here: crossed voxels free, no endpoint. ≤ 0: no limit.
  float max_range = -1.0f;
  FreeBorderRule free_border = FreeBorderRule::kUnknownInMap;
  /// Artificial endpoints (Pagad et al., 2020): a pixel with no return clears its beam up to
  /// this range, m (a virtual sphere around the sensor). 0 = off — the study found them wrong
  /// indoors, where glass, shallow angles and multipath also give no return.
  float artificial_endpoint_range = 0.0f;

  /// Throws `InvalidArgument` naming the first parameter out of its range.
  void validate() const {
    require_in_range("OccupancyMapParams.resolution", resolution, 0.005f, 10.0f);
    if (!(prob_hit > 0.5f && prob_hit < 1.0f)) raise_invalid("OccupancyMapParams.prob_hit = ", prob_hit, " must be in (0.5, 1)");
    if (!(prob_miss > 0.0f && prob_miss < 0.5f)) raise_invalid("OccupancyMapParams.prob_miss = ", prob_miss, " must be in (0, 0.5)");
    if (!(clamp_min > 0.0f && clamp_min < 0.5f)) raise_invalid("OccupancyMapParams.clamp_min = ", clamp_min, " must be in (0, 0.5)");
    if (!(clamp_max > 0.5f && clamp_max < 1.0f)) raise_invalid("OccupancyMapParams.clamp_max = ", clamp_max, " must be in (0.5, 1)");
    if (!(occupied_threshold > 0.0f && occupied_threshold < 1.0f)) {
      raise_invalid("OccupancyMapParams.occupied_threshold = ", occupied_threshold, " must be in (0, 1)");
    }
    require_finite("OccupancyMapParams.max_range", max_range);
    require_in_range("OccupancyMapParams.artificial_endpoint_range", artificial_endpoint_range, 0.0f, 1000.0f);
  }
};

/// Where a range beam ends after `OccupancyMapParams::max_range` is applied (see `cut_beam`).
struct BeamEnd {
  Eigen::Vector3f end;  ///< Map frame, m: the measured point, or the point at max_range.
  bool hit;             ///< True when `end` is the measured point (its voxel becomes occupied).
};

/// The `max_range` rule of every `OccupancyMap` backend, in one place so that they agree: the
/// beam from `origin` to `point` (map frame, m) ends at the point with a hit, or, when the point
/// is farther than `max_range` (m; ≤ 0: no limit), at `max_range` along the beam without a hit:
/// such a beam clears free space but marks no voxel occupied.
[[nodiscard]] inline BeamEnd cut_beam(const Eigen::Vector3f& origin, const Eigen::Vector3f& point,
                                      float max_range) {
  if (max_range > 0.0f) {
    const float len = (point - origin).norm();
    if (len > max_range) return {origin + (point - origin) * (max_range / len), false};
  }
  return {point, true};
}

/// log(p / (1 − p)).
[[nodiscard]] inline float logit(float p) { return std::log(p / (1.0f - p)); }

/// An occupancy map (see the file comment). If a type fails this concept, the first missing
/// member is named in the compiler's note; the members are:
/// - `observe(points_world, origin)` and `observe(points_world, origin, no_return_directions)`:
///   compute the frame's observation (points and origin in the map frame, metres; directions
///   unit vectors, used by artificial endpoints), map unchanged;
/// - `commit()`: apply the last observation; `commit(keep)`: apply only the voxels for which
///   `keep(key, Occupancy)` is true (the rest leave the map as it was: a detector holds moving
///   objects out of the map this way); `integrate(points, origin)`: observe + commit;
/// - `state(key)`: the map's occupancy; `observed(key)`: the last observation's (kUnknown = not
///   seen this frame); `for_each_observed(f(key, Occupancy))`: the observation, each voxel once;
/// - `for_each_voxel(f(key, Occupancy))`: every known voxel of the map;
/// - `resolution()`, m.
template <class M>
concept OccupancyMap = requires(M& m, const M& cm, const Cloud3f& cloud, const Eigen::Vector3f& origin,
                                std::span<const Eigen::Vector3f> directions, const VoxelKey& key) {
  m.observe(cloud, origin);
  m.observe(cloud, origin, directions);
  m.commit();
  m.commit([](const VoxelKey&, Occupancy) { return true; });
  m.integrate(cloud, origin);
  { cm.state(key) } -> std::same_as<Occupancy>;
  { cm.observed(key) } -> std::same_as<Occupancy>;
  cm.for_each_observed([](const VoxelKey&, Occupancy) {});
  cm.for_each_voxel([](const VoxelKey&, Occupancy) {});
  { cm.resolution() } -> std::convertible_to<float>;
};

}  // namespace moth
