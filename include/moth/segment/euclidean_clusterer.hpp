#pragma once
/// \file
/// `EuclideanClusterer`: connected components of the graph "two points are neighbours when at
/// most `tolerance` apart", clusters outside [min_points, max_points] discarded — the partition
/// PCL's `pcl::EuclideanClusterExtraction` computes (Rusu's thesis, 2009), with moth's own grid
/// hash instead of a kd-tree and no PCL dependency. The fixed-threshold baseline of Yan, Duckett
/// & Bellotto, Autonomous Robots 2020, and of the HMD study (Bösing, Puljiz & Hein, VAM-HRI 2023).
///
/// Frames and units: any frame, metres.
///
/// Method: points are hashed into cells of edge tolerance/√3, so the points of one cell are
/// always neighbours and a cell is one node; neighbouring cells (within two cells on each axis)
/// are joined by union–find when any pair of their points is within the tolerance, stopping at
/// the first such pair. Cost: O(n) hashing plus, per pair of occupied neighbour cells not yet
/// joined, at most the product of their sizes.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/impl/cell_grid.hpp"
#include "moth/segment/point_clusterer.hpp"

namespace moth {

/// Parameters of `EuclideanClusterer`.
struct EuclideanClusterParams {
  /// Largest distance, m, between neighbouring points of one cluster (≤ counts), in
  /// [10⁻⁴, 100]. 0.5 m is the usual choice for people and cars in LiDAR scans (and the value
  /// moth's benchmark gives PCL); it merges people closer than that.
  float tolerance = 0.5f;
  /// Smallest cluster kept, points, ≥ 1. 3: the reference code of Yan et al.
  /// (yzrobot/adaptive_clustering, `cluster_size_min`).
  std::uint32_t min_points = 3;
  /// Largest cluster kept, points, ≥ min_points. 2 200 000: the same reference
  /// (`cluster_size_max`), i.e. no upper limit for one scan.
  std::uint32_t max_points = 2200000;

  /// Throws `InvalidArgument` naming the first bad field.
  void validate() const {
    require_in_range("EuclideanClusterParams.tolerance", tolerance, 1e-4f, 100.0f);
    require_in_range("EuclideanClusterParams.min_points", min_points, std::uint32_t{1},
                     std::numeric_limits<std::uint32_t>::max());
    require_in_range("EuclideanClusterParams.max_points", max_points, min_points,
                     std::numeric_limits<std::uint32_t>::max());
  }
};

/// Euclidean clustering (a `PointClusterer` for every `PointCloud`; see the file comment).
/// Non-finite points are skipped and counted; an empty cloud gives no clusters; a single point
/// is a cluster of one (kept only when `min_points == 1`). Coordinates beyond 2²⁰ cells of
/// tolerance/√3 from the origin (600 km at 1 m) throw `InvalidArgument`.
class EuclideanClusterer {
 public:
  EuclideanClusterer() = default;
  /// Validates `params` (throws `InvalidArgument`).
  explicit EuclideanClusterer(const EuclideanClusterParams& params) : params_(params) {
    params_.validate();
  }
  [[nodiscard]] const EuclideanClusterParams& params() const noexcept { return params_; }

  /// The clusters of the finite points not marked in `skip` (empty: none skipped).
  template <PointCloud C>
  [[nodiscard]] PointClusters cluster(const C& cloud,
                                      std::span<const std::uint8_t> skip = {}) const {
    detail::require_mask_size("EuclideanClusterer::cluster", skip.size(), traits::size(cloud));
    PointClusters out;
    std::vector<Eigen::Vector3f> pts;
    std::vector<std::uint32_t> index;
    detail::gather_points(cloud, skip, pts, index, out);
    std::vector<std::uint32_t> all(pts.size());
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<std::uint32_t>(k);
    detail::CellGrid grid;
    grid.build(pts, all, params_.tolerance, 0);
    detail::UnionFind uf;
    uf.reset(grid.cells());
    grid.connect(uf);
    std::vector<std::uint32_t> cell(pts.size());
    for (std::size_t k = 0; k < cell.size(); ++k) cell[k] = grid.member_cell(k);
    detail::emit_clusters(cell, index, uf, grid.cells(), params_.min_points, params_.max_points,
                          out);
    return out;
  }

 private:
  EuclideanClusterParams params_{};
};

static_assert(PointClusterer<EuclideanClusterer>);

}  // namespace moth
