#pragma once
/// \file
/// `RansacGroundPlane`: the ground as the largest plane roughly perpendicular to gravity, found by
/// RANSAC with no known floor height and refined by least squares on its inliers — the HMD
/// study's replacement for a fixed height threshold (Bösing, Puljiz & Hein, "MOTH: Moving Object
/// Tracking via Head-Mounted Displays", VAM-HRI 2023, section 6: "search for the largest plane
/// roughly perpendicular to the z-axis using RANSAC"; the threshold filter it replaces is Yan,
/// Duckett & Bellotto, Autonomous Robots 2020).
///
/// Frames and units: the cloud is in a z-up frame (gravity along −z), metres; angles in radians.
/// Works on any cloud (organised or not, LiDAR or depth camera).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/ground_estimator.hpp"
#include "moth/segment/impl/finite_points.hpp"
#include "moth/segment/impl/plane_fit.hpp"

namespace moth {

/// Parameters of `RansacGroundPlane`. The defaults suit a level LiDAR or a head-mounted depth
/// camera indoors or on a road; the reasons are given per field.
struct RansacGroundParams {
  /// Inlier band, m, in (0, 10]: a point within this distance of the plane is ground. 0.1 m is
  /// 3–5 σ of LiDAR and ToF range noise (2–3 cm) plus a few centimetres of floor unevenness, and
  /// stays below a shoe's height, so feet remain with their person.
  float distance_threshold = 0.10f;
  /// Largest angle between the plane's normal and +z, rad, in [0, π/2). 10° tolerates a sensor
  /// mounted a few degrees off level, an HMD's gravity estimate and road cambers, and rejects
  /// walls and ramps.
  float max_tilt = 0.17453293f;
  /// Hypotheses drawn, in [1, 100000]. With ground making up a fraction w of the points, all
  /// hypotheses miss it with probability (1 − w³)^200: 0.4 % at w = 0.3, 10⁻¹¹ at w = 0.5.
  int iterations = 200;
  /// Hypotheses are scored on this many points drawn once per cloud (0 = all points), in
  /// [0, 10⁸]: 2048 points estimate an inlier fraction to about ±1 %, enough to rank planes,
  /// and keep scoring independent of the cloud's size; the final plane uses every point.
  int evaluation_samples = 2048;
  /// Least-squares refinements of the best hypothesis on all its inliers, in [0, 100]. Each
  /// re-selects the inliers of the refined plane; two settle to float precision in practice.
  int refine_iterations = 2;
  /// Only planes crossing the frame's z axis at or below this height (m) are ground. +∞ keeps
  /// the study's rule (largest plane); 0 in a sensor frame means "below the sensor", which
  /// excludes a ceiling that happens to be larger than the visible floor.
  float max_height = std::numeric_limits<float>::infinity();
  /// Fewer inliers than this (≥ 3) and no plane is reported.
  int min_inliers = 3;
  /// Seed of the hypothesis generator: equal seeds and clouds give equal results everywhere.
  std::uint64_t seed = 0x6d6f7468;  // "moth"

  /// Throws `InvalidArgument` naming the first bad field.
  void validate() const {
    require_in_range("RansacGroundParams.distance_threshold", distance_threshold, 1e-6f, 10.0f);
    require_in_range("RansacGroundParams.max_tilt", max_tilt, 0.0f, 1.5707f);
    require_in_range("RansacGroundParams.iterations", iterations, 1, 100000);
    require_in_range("RansacGroundParams.evaluation_samples", evaluation_samples, 0, 100000000);
    require_in_range("RansacGroundParams.refine_iterations", refine_iterations, 0, 100);
    if (std::isnan(max_height)) raise_invalid("RansacGroundParams.max_height must not be NaN");
    require_in_range("RansacGroundParams.min_inliers", min_inliers, 3, 100000000);
  }
};

/// RANSAC ground plane (a `GroundEstimator` for every `PointCloud`). Per cloud:
/// 1. finite points are gathered (NaN/inf ones are counted in `invalid_points`, never ground);
/// 2. `iterations` times, three distinct points define a plane; planes tilted more than
///    `max_tilt` or crossing the z axis above `max_height` are rejected, the rest are scored by
///    their inliers among `evaluation_samples` fixed random points (first best wins ties);
/// 3. the best plane is refined by least squares on all its inliers (`refine_iterations`);
///    a refinement that leaves the tilt limit is undone;
/// 4. ground = finite points within `distance_threshold` of the final plane.
/// Fewer than `min_inliers` inliers, fewer than three finite points or no admissible hypothesis:
/// no plane and an all-zero mask. Empty cloud: empty mask, no plane.
class RansacGroundPlane {
 public:
  RansacGroundPlane() = default;
  /// Validates `params` (throws `InvalidArgument`).
  explicit RansacGroundPlane(const RansacGroundParams& params) : params_(params) {
    params_.validate();
  }
  [[nodiscard]] const RansacGroundParams& params() const noexcept { return params_; }

  template <PointCloud C>
  [[nodiscard]] GroundSegmentation estimate(const C& cloud) const;

 private:
  RansacGroundParams params_{};
};

template <PointCloud C>
GroundSegmentation RansacGroundPlane::estimate(const C& cloud) const {
  const std::size_t n = traits::size(cloud);
  GroundSegmentation out;
  out.is_ground.assign(n, 0);
  std::vector<Eigen::Vector3f> pts;
  std::vector<std::uint32_t> index;
  out.invalid_points = detail::gather_finite_points(cloud, {}, pts, index).invalid;
  const auto m = static_cast<std::uint32_t>(pts.size());
  if (m < 3) return out;

  detail::SplitMix64 rng(params_.seed);
  // Scoring subset: drawn with replacement once, so every hypothesis sees the same points.
  std::vector<Eigen::Vector3f> eval;
  if (params_.evaluation_samples == 0 ||
      static_cast<std::uint32_t>(params_.evaluation_samples) >= m) {
    eval = pts;
  } else {
    eval.reserve(static_cast<std::size_t>(params_.evaluation_samples));
    for (int k = 0; k < params_.evaluation_samples; ++k) eval.push_back(pts[rng.below(m)]);
  }
  const float cos_tilt = std::cos(params_.max_tilt);
  const float thr = params_.distance_threshold;
  const auto admissible = [&](const GroundPlane& pl) {
    if (!(pl.normal.z() >= cos_tilt)) return false;
    return !(pl.height_at_origin() > params_.max_height);
  };

  std::optional<GroundPlane> best;
  std::size_t best_score = 0;
  for (int it = 0; it < params_.iterations; ++it) {
    const std::uint32_t a = rng.below(m), b = rng.below(m), c = rng.below(m);
    if (a == b || b == c || a == c) continue;
    Eigen::Vector3f normal = (pts[b] - pts[a]).cross(pts[c] - pts[a]);
    const float len = normal.norm();
    // Nearly collinear samples give a normal dominated by rounding.
    if (!(len > 1e-6f * (pts[b] - pts[a]).squaredNorm())) continue;
    normal /= len;
    if (normal.z() < 0.0f) normal = -normal;
    const GroundPlane hyp{normal, -normal.dot(pts[a])};
    if (!admissible(hyp)) continue;
    std::size_t score = 0;
    for (const Eigen::Vector3f& p : eval) score += std::abs(hyp.signed_distance(p)) <= thr ? 1 : 0;
    if (score > best_score) best_score = score, best = hyp;
  }
  if (!best) return out;

  GroundPlane plane = *best;
  for (int r = 0; r < params_.refine_iterations; ++r) {
    detail::PlaneAccumulator acc(-plane.offset * plane.normal);
    for (const Eigen::Vector3f& p : pts) {
      if (std::abs(plane.signed_distance(p)) <= thr) acc.add(p);
    }
    const auto refined = acc.fit();
    if (!refined || !admissible(*refined)) break;
    plane = *refined;
  }
  std::size_t count = 0;
  for (std::uint32_t k = 0; k < m; ++k) {
    if (std::abs(plane.signed_distance(pts[k])) <= thr) {
      out.is_ground[index[k]] = 1;
      ++count;
    }
  }
  if (count < static_cast<std::size_t>(params_.min_inliers)) {
    out.is_ground.assign(n, 0);
    return out;
  }
  out.ground_points = count;
  out.plane = plane;
  return out;
}

static_assert(GroundEstimator<RansacGroundPlane>);

}  // namespace moth
