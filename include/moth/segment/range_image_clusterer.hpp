#pragma once
/// \file
/// `RangeImageClusterer`: clustering of a spinning LiDAR's scan on its range image by the angle
/// criterion of Bogoslavskyi & Stachniss, "Fast range image-based segmentation of sparse 3D
/// laser scans for online operation", IROS 2016 (and "Efficient online segmentation for sparse
/// 3D laser scans", PFG 2017). Two neighbouring pixels, seen ψ apart from the sensor at ranges
/// d₁ ≥ d₂, belong to one object when the angle β = atan2(d₂·sin ψ, d₁ − d₂·cos ψ) between the
/// line through their points and the longer beam exceeds θ: a surface seen head-on gives β near
/// 90°, a jump from a person to the wall behind gives β near 0. Clusters are the connected
/// components of the 4-neighbourhood graph (rows = beams, columns = azimuth, wrapping around).
/// Neighbours closer than `join_distance` are also joined (see there). An alternative to the
/// adaptive clusterer of Yan, Duckett & Bellotto (Autonomous Robots 2020)
/// for organised scans: one pass over the pixels instead of a neighbour search per point.
///
/// Frames and units: the sensor frame of a spinning LiDAR (as `RangeImageGround`), metres,
/// radians; ranges are 3D distances from the sensor origin.
///
/// The test needs no trigonometry per pair: β > θ ⟺ d₁ < d₂·(cos ψ + sin ψ / tan θ) for
/// ψ < π/2, a factor fixed per row pair (vertical neighbours) or per column step.
///
/// Sharing the ground step's image: `RangeImageGround::estimate_projected` returns the image it
/// built, and `cluster(cloud, image, skip)` clusters on it; `ClusterPipeline` does so when both
/// stages are of these types.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/impl/cell_grid.hpp"
#include "moth/segment/impl/range_image_simd.hpp"
#include "moth/segment/point_clusterer.hpp"
#include "moth/segment/range_image_ground.hpp"

namespace moth {

/// Parameters of `RangeImageClusterer`.
struct RangeImageClusterParams {
  /// Beam elevations of the sensor, rad, any order (as `RangeImageGroundParams::elevations`);
  /// no default (a wrong list silently mislabels). They give the rows and the vertical ψ.
  std::vector<float> elevations;
  /// Azimuth bins per revolution, in [1, 10⁶] (as `RangeImageGroundParams::columns`).
  int columns = 2000;
  /// θ, rad, in (0, π/2): the smallest angle β that joins two neighbours. 10°: Bogoslavskyi &
  /// Stachniss's value for Velodyne scans (their Fig. 8: good results for 5°–20°).
  float min_angle = 0.17453293f;
  /// Empty or masked pixels skipped over to reach a neighbour, in [0, 8] (ψ grows by a step per
  /// skipped pixel). 1: a single dropout (a dark patch, a ground pixel between a person's feet)
  /// does not cut an object; B&S use direct neighbours only (0).
  int max_gap = 1;
  /// Neighbours whose points are at most this far apart (m, ≥ 0; 0: off, B&S's rule alone)
  /// are joined even when the angle test fails. The angle test cuts a surface seen at a grazing
  /// angle — a person's flank, an arm beside the torso — where neighbouring beams land far apart
  /// in range but close in space. 0.1 m: the adaptive clusterer's smallest tolerance (Δd of
  /// Yan et al.'s reference code). On simulated HDL-64 scans (`ClusterScan` test) it raises
  /// person point recall from 0.77 to 0.92.
  float join_distance = 0.1f;
  std::uint32_t min_points = 3;        ///< Smallest cluster kept, ≥ 1 (as `AdaptiveClusterer`).
  std::uint32_t max_points = 2200000;  ///< Largest cluster kept, ≥ min_points.

  /// Throws `InvalidArgument` naming the first bad field.
  void validate() const {
    if (elevations.empty()) {
      raise_invalid("RangeImageClusterParams.elevations is empty: give the sensor's beam ",
                    "elevations (e.g. hdl64e_elevations())");
    }
    for (float e : elevations)
      require_in_range("RangeImageClusterParams.elevations[]", e, -1.5707f, 1.5707f);
    require_in_range("RangeImageClusterParams.columns", columns, 1, 1000000);
    require_in_range("RangeImageClusterParams.min_angle", min_angle, 1e-6f, 1.5707f);
    require_in_range("RangeImageClusterParams.max_gap", max_gap, 0, 8);
    require_in_range("RangeImageClusterParams.join_distance", join_distance, 0.0f, 10.0f);
    require_in_range("RangeImageClusterParams.min_points", min_points, std::uint32_t{1},
                     std::numeric_limits<std::uint32_t>::max());
    require_in_range("RangeImageClusterParams.max_points", max_points, min_points,
                     std::numeric_limits<std::uint32_t>::max());
  }
};

/// Range-image clustering (a `PointClusterer` for every `PointCloud`, given the beam
/// elevations; see the file comment). Each pixel's nearest finite, unmasked point is a node; it
/// is joined to the next occupied pixel to its left (azimuth, wrapping) and above (next beam)
/// within `max_gap` + 1 steps when the angle criterion holds. Another point of the pixel joins
/// the node's cluster when the criterion holds between them at one column step; otherwise it
/// is dropped. Non-finite
/// points are counted in `invalid_points`, masked ones in `masked_points`; points on the z axis,
/// dropped duplicates and clusters outside [min_points, max_points] in `dropped_points`.
class RangeImageClusterer {
 public:
  /// Validates `params` (throws `InvalidArgument`).
  explicit RangeImageClusterer(RangeImageClusterParams params) : params_(std::move(params)) {
    params_.validate();
    std::vector<float> e = params_.elevations;
    std::sort(e.begin(), e.end());
    const int rows = static_cast<int>(e.size());
    const int steps = params_.max_gap + 1;
    const double tan_t = std::tan(static_cast<double>(params_.min_angle));
    // A factor for ψ ≥ π/2 is +∞: β > 90° > θ whatever the ranges.
    const auto factor = [&](double psi) {
      if (psi >= 1.5707963) return std::numeric_limits<float>::infinity();
      const double k = std::cos(psi) + std::sin(psi) / tan_t;
      return static_cast<float>(k * k);
    };
    horizontal2_.resize(static_cast<std::size_t>(steps));
    for (int g = 0; g < steps; ++g)
      horizontal2_[static_cast<std::size_t>(g)] = factor(6.283185307179586 * (g + 1) / params_.columns);
    vertical2_.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(steps), 0.0f);
    for (int r = 0; r < rows; ++r) {
      for (int g = 0; g < steps && r + g + 1 < rows; ++g) {
        vertical2_[static_cast<std::size_t>(r * steps + g)] =
            factor(std::abs(static_cast<double>(e[static_cast<std::size_t>(r + g + 1)]) -
                            static_cast<double>(e[static_cast<std::size_t>(r)])));
      }
    }
  }
  [[nodiscard]] const RangeImageClusterParams& params() const noexcept { return params_; }

  /// Projects `cloud` with `params().elevations` and `columns` (`make_range_image`), then
  /// clusters it.
  template <PointCloud C>
  [[nodiscard]] PointClusters cluster(const C& cloud,
                                      std::span<const std::uint8_t> skip = {}) const {
    detail::require_mask_size("RangeImageClusterer::cluster", skip.size(), traits::size(cloud));
    return cluster(cloud, make_range_image(cloud, params_.elevations, params_.columns), skip);
  }

  /// Clusters `cloud` through `image` (rows = `elevations.size()`, cols = `columns`; its pixels
  /// index `cloud`; `point_pixel` empty or one per point). Throws `InvalidArgument` when the
  /// sizes disagree.
  template <PointCloud C>
  [[nodiscard]] PointClusters cluster(const C& cloud, const RangeImage& image,
                                      std::span<const std::uint8_t> skip = {}) const;

 private:
  RangeImageClusterParams params_;
  std::vector<float> horizontal2_;  ///< Squared factor per column step 1 … max_gap + 1.
  std::vector<float> vertical2_;    ///< Squared factor per (row, step), row-major; 0: no row.
};

template <PointCloud C>
PointClusters RangeImageClusterer::cluster(const C& cloud, const RangeImage& image,
                                           std::span<const std::uint8_t> skip) const {
  const std::size_t n = traits::size(cloud);
  detail::require_mask_size("RangeImageClusterer::cluster", skip.size(), n);
  const int rows = static_cast<int>(params_.elevations.size()), cols = params_.columns;
  if (image.rows != rows || image.cols != cols ||
      image.pixel_point.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    raise_invalid("RangeImageClusterer::cluster: image is ", image.rows, "×", image.cols, " with ",
                  image.pixel_point.size(), " pixels; the parameters need ", rows, "×", cols);
  }
  if (!image.point_pixel.empty() && image.point_pixel.size() != n) {
    raise_invalid("RangeImageClusterer::cluster: image.point_pixel.size() = ",
                  image.point_pixel.size(), " must be 0 or the cloud's size ", n);
  }
  PointClusters out;
  const std::size_t n_pix = image.pixel_point.size();
  // Each pixel's node is its nearest finite, unmasked point (`rep`, at squared range `range2`;
  // 0 = none): the ground step's image keeps the nearest point of all, which may be a ground
  // point in front of a person's foot. Squared ranges: the criterion d₁ < d₂·k is d₁² < d₂²·k².
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> range2(n_pix, kInf);
  std::vector<std::int32_t> rep(n_pix, -1);
  std::vector<float> point_range2(n, 0.0f);
  const bool have_point_pixel = !image.point_pixel.empty();
  const auto take = [&](std::size_t i, bool finite, float d2) {
    if (!finite) {
      ++out.invalid_points;
      return;
    }
    if (!skip.empty() && skip[i]) {
      ++out.masked_points;
      return;
    }
    if (d2 == 0.0f) {
      ++out.dropped_points;  // at the sensor origin: no direction
      return;
    }
    point_range2[i] = d2;
    if (!have_point_pixel) return;
    const std::int32_t px = image.point_pixel[i];
    if (px < 0 || static_cast<std::size_t>(px) >= n_pix) return;
    const auto q = static_cast<std::size_t>(px);
    if (d2 < range2[q]) range2[q] = d2, rep[q] = static_cast<std::int32_t>(i);
  };
  std::size_t i0 = 0;
#ifdef MOTH_SIMD_AVX2
  if constexpr (std::is_same_v<C, Cloud3f>) {
    // Eight squared ranges at a time, gathered straight from the packed floats.
    if (simd_isa_available(SimdIsa::kAvx2)) {
      alignas(32) float d2[8];
      for (; i0 + 8 <= n; i0 += 8) {
        const std::uint32_t finite = detail::range2_packed_avx2(cloud[i0].data(), d2);
        for (std::size_t k = 0; k < 8; ++k) take(i0 + k, ((finite >> k) & 1u) != 0, d2[k]);
      }
    }
  }
#endif
  for (std::size_t i = i0; i < n; ++i) {
    const Eigen::Vector3f p = traits::point(cloud, i);
    take(i, p.allFinite(), p.squaredNorm());
  }
  if (!have_point_pixel) {
    for (std::size_t q = 0; q < n_pix; ++q) {
      const std::int32_t i = image.pixel_point[q];
      if (i < 0) continue;
      if (static_cast<std::size_t>(i) >= n) {
        raise_invalid("RangeImageClusterer::cluster: pixel ", q, " holds point ", i,
                      " of a cloud of ", n);
      }
      if (point_range2[static_cast<std::size_t>(i)] > 0.0f)
        range2[q] = point_range2[static_cast<std::size_t>(i)], rep[q] = i;
    }
  }
  for (float& d : range2) d = d < kInf ? d : 0.0f;
  const auto linked = [](float a2, float b2, float k2) {
    return std::max(a2, b2) < std::min(a2, b2) * k2;
  };
  const int steps = params_.max_gap + 1;
  const float join2 = params_.join_distance * params_.join_distance;
  // Neighbours that fail the angle test are still joined when their points are within
  // `join_distance` (a steep surface seen at a grazing angle: a person's flank).
  const auto near = [&](std::size_t q, std::size_t q2) {
    if (join2 == 0.0f) return false;
    return (traits::point(cloud, static_cast<std::size_t>(rep[q])) -
            traits::point(cloud, static_cast<std::size_t>(rep[q2])))
               .squaredNorm() <= join2;
  };
  detail::UnionFind uf;
  uf.reset(n_pix);
  for (int r = 0; r < rows; ++r) {
    const std::size_t row0 = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols);
    for (int c = 0; c < cols; ++c) {
      const std::size_t q = row0 + static_cast<std::size_t>(c);
      const float d = range2[q];
      if (d == 0.0f) continue;
      // Along the row (azimuth wraps: column cols − 1 neighbours column 0).
      for (int g = 0; g < steps; ++g) {
        int c2 = c + g + 1;
        if (c2 >= cols) c2 -= cols;
        const std::size_t q2 = row0 + static_cast<std::size_t>(c2);
        if (q2 == q) break;
        const float d2 = range2[q2];
        if (d2 == 0.0f) continue;
        if (linked(d, d2, horizontal2_[static_cast<std::size_t>(g)]) || near(q, q2))
          uf.unite(static_cast<std::uint32_t>(q), static_cast<std::uint32_t>(q2));
        break;
      }
      // Up the column (the next beam).
      for (int g = 0; g < steps && r + g + 1 < rows; ++g) {
        const std::size_t q2 = q + static_cast<std::size_t>(g + 1) * static_cast<std::size_t>(cols);
        const float d2 = range2[q2];
        if (d2 == 0.0f) continue;
        if (linked(d, d2, vertical2_[static_cast<std::size_t>(r * steps + g)]) || near(q, q2))
          uf.unite(static_cast<std::uint32_t>(q), static_cast<std::uint32_t>(q2));
        break;
      }
    }
  }
  // Components → clusters in ascending point order. A point joins its pixel's node when it is
  // the node or passes the criterion against it at one column step.
  std::vector<std::int32_t> cluster_of_root(n_pix, -1);
  std::vector<PointIndices> clusters;
  const auto add = [&](std::size_t i, std::size_t q) {
    std::int32_t& id = cluster_of_root[uf.find(static_cast<std::uint32_t>(q))];
    if (id < 0) id = static_cast<std::int32_t>(clusters.size()), clusters.emplace_back();
    clusters[static_cast<std::size_t>(id)].push_back(static_cast<std::uint32_t>(i));
  };
  if (have_point_pixel) {
    for (std::size_t i = 0; i < n; ++i) {
      const float d2 = point_range2[i];
      if (d2 == 0.0f) continue;  // not finite, masked or at the origin (counted above)
      const std::int32_t px = image.point_pixel[i];
      if (px >= 0 && static_cast<std::size_t>(px) < n_pix) {
        const auto q = static_cast<std::size_t>(px);
        if (rep[q] == static_cast<std::int32_t>(i) || linked(d2, range2[q], horizontal2_[0])) {
          add(i, q);
          continue;
        }
      }
      ++out.dropped_points;
    }
  } else {
    std::vector<std::int32_t> pixel_of(n, -1);
    for (std::size_t q = 0; q < n_pix; ++q)
      if (rep[q] >= 0) pixel_of[static_cast<std::size_t>(rep[q])] = static_cast<std::int32_t>(q);
    for (std::size_t i = 0; i < n; ++i) {
      if (point_range2[i] == 0.0f) continue;
      if (pixel_of[i] >= 0) {
        add(i, static_cast<std::size_t>(pixel_of[i]));
      } else {
        ++out.dropped_points;  // not in the image
      }
    }
  }
  out.clusters.reserve(clusters.size());
  for (PointIndices& c : clusters) {
    if (c.size() < params_.min_points || c.size() > params_.max_points) {
      out.dropped_points += c.size();
      continue;
    }
    out.clusters.push_back(std::move(c));
  }
  return out;
}

static_assert(PointClusterer<RangeImageClusterer>);

}  // namespace moth
