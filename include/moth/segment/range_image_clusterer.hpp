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
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/impl/range_image_simd.hpp"
#include "moth/segment/point_clusterer.hpp"
#include "moth/segment/range_image_ground.hpp"

namespace moth {

namespace detail {

/// Union–find over the pixels of a range image. The root of a set is its smallest pixel
/// (`unite` hangs the larger root under the smaller, path halving only shortens paths), so
/// every parent is ≤ its child: an ascending pass labels components without `find`.
/// A pixel of `RangeImageClusterer`'s image: the squared range of its node (0: none) and the
/// node's point index (before labelling) or its component label.
struct PixelNode {
  float range2;
  std::uint32_t ref;
};

class PixelForest {
 public:
  void reset(std::size_t n) {
    parent_.resize(n);
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<std::uint32_t>(i);
  }
  std::uint32_t find(std::uint32_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;
  }
  /// The parent array (for the labelling pass, which overwrites it).
  [[nodiscard]] std::vector<std::uint32_t>& parents() noexcept { return parent_; }

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace detail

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
  // Each pixel's node is its nearest finite, unmasked point (`ref`, at squared range `range2`;
  // 0 = none): the ground step's image keeps the nearest point of all, which may be a ground
  // point in front of a person's foot. Squared ranges: the criterion d₁ < d₂·k is d₁² < d₂²·k².
  // Range and point side by side: the per-point passes read one cache line per pixel.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr std::uint32_t kNoPoint = std::numeric_limits<std::uint32_t>::max();
  std::vector<detail::PixelNode> node(n_pix, detail::PixelNode{kInf, kNoPoint});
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
    if (d2 < node[q].range2) node[q] = {d2, static_cast<std::uint32_t>(i)};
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
        node[q] = {point_range2[static_cast<std::size_t>(i)], static_cast<std::uint32_t>(i)};
    }
  }
  for (detail::PixelNode& nd : node) nd.range2 = nd.range2 < kInf ? nd.range2 : 0.0f;
  const auto linked = [](float a2, float b2, float k2) {
    return std::max(a2, b2) < std::min(a2, b2) * k2;
  };
  const int steps = params_.max_gap + 1;
  const float join2 = params_.join_distance * params_.join_distance;
  // Neighbours that fail the angle test are still joined when their points are within
  // `join_distance` (a steep surface seen at a grazing angle: a person's flank).
  const auto near = [&](std::size_t q, std::size_t q2) {
    if (join2 == 0.0f) return false;
    return (traits::point(cloud, static_cast<std::size_t>(node[q].ref)) -
            traits::point(cloud, static_cast<std::size_t>(node[q2].ref)))
               .squaredNorm() <= join2;
  };
  // The same edges as "each pixel to the next occupied pixel to its right and above", walked
  // from their other end: rows bottom up, each row left to right, every occupied pixel linked
  // to the nearest occupied pixel to its left and below (within `max_gap` + 1 steps). A pixel
  // is then fresh when reached, so it joins its left neighbour's run by one store (`run_root`:
  // the root of the run's set, kept current) instead of two `find`s; only the links down and
  // those wrapping around the azimuth seam (after the row) go through `find`.
  detail::PixelForest uf;
  uf.reset(n_pix);
  std::vector<std::uint32_t>& parent = uf.parents();
  for (int r = 0; r < rows; ++r) {
    const std::size_t row0 = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols);
    int prev_c = -steps - 1;  // the last occupied column of this row so far
    std::uint32_t run_root = 0;
    for (int c = 0; c < cols; ++c) {
      const std::size_t q = row0 + static_cast<std::size_t>(c);
      const float d = node[q].range2;
      if (d == 0.0f) continue;
      auto root = static_cast<std::uint32_t>(q);
      // Left along the row (no wrap here); the gap's factor is that of the step count.
      if (c - prev_c <= steps) {
        const std::size_t q2 = row0 + static_cast<std::size_t>(prev_c);
        if (linked(node[q2].range2, d, horizontal2_[static_cast<std::size_t>(c - prev_c - 1)]) ||
            near(q2, q)) {
          parent[q] = run_root;
          root = run_root;
        }
      }
      // Down the column (the previous beam); the factor is the lower row's.
      for (int g = 0; g < steps && r - g - 1 >= 0; ++g) {
        const std::size_t q2 = q - static_cast<std::size_t>(g + 1) * static_cast<std::size_t>(cols);
        const float d2 = node[q2].range2;
        if (d2 == 0.0f) continue;
        if (linked(d2, d, vertical2_[static_cast<std::size_t>((r - g - 1) * steps + g)]) ||
            near(q2, q)) {
          const std::uint32_t rd = uf.find(static_cast<std::uint32_t>(q2));
          if (rd < root) {
            parent[root] = rd;
            root = rd;
          } else if (rd > root) {
            parent[rd] = root;
          }
        }
        break;
      }
      run_root = root;
      prev_c = c;
    }
    // Links across the seam: from the last columns forward to the first occupied pixel when
    // it is reached only after wrapping to column 0.
    for (int c = std::max(0, cols - steps); c < cols; ++c) {
      const std::size_t q = row0 + static_cast<std::size_t>(c);
      const float d = node[q].range2;
      if (d == 0.0f) continue;
      for (int g = 0; g < steps; ++g) {
        int c2 = c + g + 1;
        const bool wrapped = c2 >= cols;
        if (wrapped) c2 -= cols;
        const std::size_t q2 = row0 + static_cast<std::size_t>(c2);
        if (q2 == q) break;
        const float d2 = node[q2].range2;
        if (d2 == 0.0f) continue;
        if (wrapped && (linked(d, d2, horizontal2_[static_cast<std::size_t>(g)]) || near(q, q2)))
          uf.unite(static_cast<std::uint32_t>(q), static_cast<std::uint32_t>(q2));
        break;
      }
    }
  }
  // Components → clusters in ascending point order, by a counting sort: each point's cluster
  // id first (ids in order of the clusters' smallest points), then exact-size clusters filled
  // in a second pass; no per-point `find`, no growing vectors, nothing allocated for the many
  // clusters below `min_points`. Roots are the smallest pixel of their set (`unite` keeps the
  // smaller root, path halving only shortens paths), so parent(q) ≤ q and one ascending pass
  // turns each occupied pixel's parent into its component number.
  // The labels go to the nodes' `ref`, with `kPending` set: the pixel's own point is still to
  // come (see below).
  constexpr std::uint32_t kPending = std::uint32_t{1} << 31;
  std::vector<std::int32_t> pixel_of;  // without point_pixel: each point's pixel, or −1
  if (!have_point_pixel) {
    pixel_of.assign(n, -1);
    for (std::size_t q = 0; q < n_pix; ++q)
      if (node[q].ref != kNoPoint) pixel_of[node[q].ref] = static_cast<std::int32_t>(q);
  }
  std::vector<std::uint32_t>& comp = uf.parents();
  std::uint32_t n_comp = 0;
  for (std::size_t q = 0; q < n_pix; ++q) {
    if (node[q].range2 == 0.0f) continue;
    const std::uint32_t p = comp[q];
    comp[q] = p == q ? n_comp++ : comp[p];
    node[q].ref = comp[q] | kPending;
  }
  std::vector<std::int32_t> id_of_comp(n_comp, -1);
  std::vector<std::uint32_t> count;  // points per cluster id
  // The point's cluster id replaces its squared range (no longer needed) in place; −1: none.
  const auto assign = [&](std::size_t i, std::uint32_t label) {
    std::int32_t& id = id_of_comp[label];
    if (id < 0) id = static_cast<std::int32_t>(count.size()), count.push_back(0);
    ++count[static_cast<std::size_t>(id)];
    point_range2[i] = std::bit_cast<float>(id);
  };
  constexpr float kNone = std::bit_cast<float>(std::int32_t{-1});
  if (have_point_pixel) {
    for (std::size_t i = 0; i < n; ++i) {
      const float d2 = point_range2[i];
      if (d2 == 0.0f) {  // not finite, masked or at the origin (counted above)
        point_range2[i] = kNone;
        continue;
      }
      const std::int32_t px = image.point_pixel[i];
      if (px >= 0 && static_cast<std::size_t>(px) < n_pix) {
        // A point joins when it is its pixel's node or passes the criterion against it. The
        // node is the first point in index order at the pixel's smallest range (`take` keeps
        // the first minimum), so the first point seen here at that range is the node.
        detail::PixelNode& nd = node[static_cast<std::size_t>(px)];
        bool join;
        if (d2 == nd.range2 && (nd.ref & kPending) != 0) {
          nd.ref &= ~kPending;
          join = true;
        } else {
          join = linked(d2, nd.range2, horizontal2_[0]);
        }
        if (join) {
          assign(i, nd.ref & ~kPending);
          continue;
        }
      }
      point_range2[i] = kNone;
      ++out.dropped_points;
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const bool clustered = point_range2[i] != 0.0f;
      if (clustered && pixel_of[i] >= 0) {
        assign(i, node[static_cast<std::size_t>(pixel_of[i])].ref & ~kPending);
        continue;
      }
      if (clustered) ++out.dropped_points;  // not in the image
      point_range2[i] = kNone;
    }
  }
  // Kept clusters get their exact size; a write cursor per id (null: dropped).
  std::vector<std::uint32_t*> cursor(count.size(), nullptr);
  std::size_t kept = 0;
  for (const std::uint32_t c : count) kept += c >= params_.min_points && c <= params_.max_points;
  out.clusters.resize(kept);
  for (std::size_t id = 0, k = 0; id < count.size(); ++id) {
    const std::uint32_t c = count[id];
    if (c < params_.min_points || c > params_.max_points) {
      out.dropped_points += c;
      continue;
    }
    out.clusters[k].resize(c);
    cursor[id] = out.clusters[k++].data();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto id = std::bit_cast<std::int32_t>(point_range2[i]);
    if (id < 0) continue;
    std::uint32_t*& w = cursor[static_cast<std::size_t>(id)];
    if (w != nullptr) *w++ = static_cast<std::uint32_t>(i);
  }
  return out;
}

static_assert(PointClusterer<RangeImageClusterer>);

}  // namespace moth
