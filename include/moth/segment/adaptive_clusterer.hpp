#pragma once
/// \file
/// `AdaptiveClusterer`: Euclidean clustering with a tolerance that grows with the distance from
/// the sensor, after Yan, Duckett & Bellotto, "Online learning for 3D LiDAR-based human
/// detection", Autonomous Robots 2020, as used by the HMD study (Bösing, Puljiz & Hein, "MOTH:
/// Moving Object Tracking via Head-Mounted Displays", VAM-HRI 2023, section 6, Eq. 1). Points
/// farther away are sparser: two neighbours at range r seen θ apart are d* = 2·r·tan(θ/2) apart.
/// Instead of one d* per point, the space around the sensor is cut into `slices` concentric
/// cylindrical shells (distance in the ground plane, i.e. the xy plane of a z-up frame, from
/// `sensor_origin`); shell k = 1…N uses d*_k = k·Δd and ends at r_k = ⌊k·Δd / (2·tan(θ/2))⌋ m,
/// the floor of Eq. 1 solved for r (so shells are whole metres wide, as in the paper).
///
/// Frames and units: a z-up frame (the level sensor's own frame or the world), metres, radians.
///
/// Slice borders: the reference code (yzrobot/adaptive_clustering) clusters each shell on its
/// own, so an object straddling a border splits in two. moth by default also joins points of
/// different shells when they are within the *larger* of their two tolerances (the outer
/// shell's), so the rule is one symmetric graph: i ~ j iff ‖p_i − p_j‖ ≤ max(d*(i), d*(j)).
/// `merge_across_slices = false` reproduces the reference.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/impl/cell_grid.hpp"
#include "moth/segment/point_clusterer.hpp"

namespace moth {

/// The coarser angular resolution of a spinning LiDAR, rad: the larger of its mean vertical
/// beam spacing (`vertical_fov` / (beams − 1)) and its azimuth step (2π / `azimuth_steps`).
/// VLP-16: (30°, 16, 1800) → 2°; HDL-64E: (26.9°, 64, 2000) → 0.43°.
[[nodiscard]] inline float spinning_lidar_resolution(float vertical_fov, int beams,
                                                     int azimuth_steps) {
  require_in_range("spinning_lidar_resolution: vertical_fov", vertical_fov, 1e-6f, 3.1416f);
  require_in_range("spinning_lidar_resolution: beams", beams, 2, 100000);
  require_in_range("spinning_lidar_resolution: azimuth_steps", azimuth_steps, 1, 10000000);
  return std::max(vertical_fov / static_cast<float>(beams - 1),
                  6.28318531f / static_cast<float>(azimuth_steps));
}

/// The angle one pixel subtends at the principal point of a pinhole depth camera with focal
/// lengths `fx`, `fy` (pixels), rad: 2·atan(1 / (2·min(fx, fy))) (the coarser axis).
[[nodiscard]] inline float depth_camera_pixel_angle(float fx, float fy) {
  require_positive("depth_camera_pixel_angle: fx", fx);
  require_positive("depth_camera_pixel_angle: fy", fy);
  return 2.0f * std::atan(0.5f / std::min(fx, fy));
}

/// Parameters of `AdaptiveClusterer`. Defaults are those of the reference code
/// (yzrobot/adaptive_clustering, `adaptive_clustering.cpp`): its default sensor is a VLP-16, whose
/// 2° vertical resolution with Δd = 0.1 m gives exactly its hard-coded shell widths 2, 3, 3, 3,
/// 3, 3, 3, 2, 3, 3 m for the first 10 shells (`region_max_ = 10`), and its tolerance starts at
/// 0.1 m and grows by 0.1 m per shell.
struct AdaptiveClusterParams {
  /// θ, rad, in (0, π/2): the sensor's coarser angular resolution (`spinning_lidar_resolution`,
  /// `depth_camera_pixel_angle`). 2°: the VLP-16's vertical resolution.
  float angular_resolution = 0.034906585f;
  int slices = 10;       ///< N, number of shells, in [1, 1000].
  float delta_d = 0.1f;  ///< Δd, m, in [10⁻⁴, 10]: tolerance of shell 1 and its increment.
  std::uint32_t min_points = 3;        ///< Smallest cluster kept, ≥ 1 (reference: 3).
  std::uint32_t max_points = 2200000;  ///< Largest cluster kept, ≥ min_points (reference).
  /// Join shells across their borders (see the file comment); false = reference behaviour.
  bool merge_across_slices = true;
  /// The sensor's position in the cloud's frame, m: shells are centred on its vertical axis.
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();

  /// Throws `InvalidArgument` naming the first bad field.
  void validate() const {
    require_in_range("AdaptiveClusterParams.angular_resolution", angular_resolution, 1e-6f,
                     1.5707f);
    require_in_range("AdaptiveClusterParams.slices", slices, 1, 1000);
    require_in_range("AdaptiveClusterParams.delta_d", delta_d, 1e-4f, 10.0f);
    require_in_range("AdaptiveClusterParams.min_points", min_points, std::uint32_t{1},
                     std::numeric_limits<std::uint32_t>::max());
    require_in_range("AdaptiveClusterParams.max_points", max_points, min_points,
                     std::numeric_limits<std::uint32_t>::max());
    if (!sensor_origin.allFinite())
      raise_invalid("AdaptiveClusterParams.sensor_origin must be finite");
    if (!(slice_radii().back() > 0.0f)) {
      raise_invalid("AdaptiveClusterParams: the outermost shell radius floor(slices·delta_d / ",
                    "(2·tan(angular_resolution/2))) is 0 m; raise slices or delta_d");
    }
  }
  /// Outer radius of each shell, m: r_k = ⌊k·Δd / (2·tan(θ/2))⌋, k = 1…N (shells of zero width
  /// are empty).
  [[nodiscard]] std::vector<float> slice_radii() const {
    std::vector<float> r;
    const double denom = 2.0 * std::tan(0.5 * static_cast<double>(angular_resolution));
    for (int k = 1; k <= slices; ++k)
      r.push_back(static_cast<float>(std::floor(k * static_cast<double>(delta_d) / denom)));
    return r;
  }
  /// Tolerance of shell k (0-based), m: (k + 1)·Δd.
  [[nodiscard]] float slice_tolerance(int k) const { return static_cast<float>(k + 1) * delta_d; }
};

/// Adaptive clustering (a `PointClusterer` for every `PointCloud`; see the file comment). A
/// point belongs to the first shell whose outer radius is ≥ its ground-plane distance; points
/// beyond the outermost shell are not clustered (as in the reference) and are counted in
/// `dropped_points`, as are clusters outside [min_points, max_points] (applied after joining
/// across shells). Non-finite points are skipped and counted; an empty cloud gives no clusters.
class AdaptiveClusterer {
 public:
  AdaptiveClusterer() : AdaptiveClusterer(AdaptiveClusterParams{}) {}
  /// Validates `params` (throws `InvalidArgument`).
  explicit AdaptiveClusterer(const AdaptiveClusterParams& params)
      : params_(params), radii_((params.validate(), params.slice_radii())) {}
  [[nodiscard]] const AdaptiveClusterParams& params() const noexcept { return params_; }
  /// Outer radius of each shell, m.
  [[nodiscard]] const std::vector<float>& slice_radii() const noexcept { return radii_; }

  /// The clusters of the finite points not marked in `skip` (empty: none skipped).
  template <PointCloud C>
  [[nodiscard]] PointClusters cluster(const C& cloud,
                                      std::span<const std::uint8_t> skip = {}) const;

 private:
  AdaptiveClusterParams params_;
  std::vector<float> radii_;
};

template <PointCloud C>
PointClusters AdaptiveClusterer::cluster(const C& cloud, std::span<const std::uint8_t> skip) const {
  detail::require_mask_size("AdaptiveClusterer::cluster", skip.size(), traits::size(cloud));
  PointClusters out;
  std::vector<Eigen::Vector3f> pts;
  std::vector<std::uint32_t> index;
  detail::gather_points(cloud, skip, pts, index, out);
  const std::size_t n_slices = radii_.size();
  std::vector<std::vector<std::uint32_t>> members(n_slices);
  std::vector<std::int32_t> slice_of(pts.size(), -1);
  std::vector<float> rho(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const Eigen::Vector2f d = (pts[k] - params_.sensor_origin).template head<2>();
    rho[k] = d.norm();
    const auto it = std::lower_bound(radii_.begin(), radii_.end(), rho[k]);
    if (it == radii_.end()) {
      ++out.dropped_points;
      continue;
    }
    slice_of[k] = static_cast<std::int32_t>(it - radii_.begin());
    members[static_cast<std::size_t>(slice_of[k])].push_back(static_cast<std::uint32_t>(k));
  }
  std::vector<detail::CellGrid> grids(n_slices);
  std::uint32_t base = 0;
  for (std::size_t s = 0; s < n_slices; ++s) {
    grids[s].build(pts, members[s], params_.slice_tolerance(static_cast<int>(s)), base);
    base += static_cast<std::uint32_t>(grids[s].cells());
  }
  detail::UnionFind uf;
  uf.reset(base);
  for (const auto& g : grids) g.connect(uf);
  std::vector<std::uint32_t> cell(pts.size(), detail::kNoCell);
  for (std::size_t s = 0; s < n_slices; ++s) {
    for (std::size_t m = 0; m < members[s].size(); ++m)
      cell[members[s][m]] = grids[s].member_cell(m);
  }
  if (params_.merge_across_slices) {
    // A point of shell s can be within the tolerance of shell t > s (the larger of the two)
    // only if it lies within that tolerance of shell t's inner radius; every t is tried, as
    // the radii need not grow faster than the tolerances for very coarse resolutions.
    for (std::size_t s = 0; s + 1 < n_slices; ++s) {
      for (const std::uint32_t k : members[s]) {
        for (std::size_t t = s + 1; t < n_slices; ++t) {
          if (rho[k] < radii_[t - 1] - params_.slice_tolerance(static_cast<int>(t))) continue;
          grids[t].connect_point(pts[k], cell[k], uf);
        }
      }
    }
  }
  detail::emit_clusters(cell, index, uf, base, params_.min_points, params_.max_points, out);
  return out;
}

static_assert(PointClusterer<AdaptiveClusterer>);

}  // namespace moth
