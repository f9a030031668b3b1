#pragma once
/// \file
/// `RangeImageGround`: ground removal on a spinning LiDAR's range image (rows = beams, columns =
/// azimuth) by the column-wise slope criterion of Bogoslavskyi & Stachniss, "Fast range
/// image-based segmentation of sparse 3D laser scans for online operation", IROS 2016: in each
/// column, the angle α between the points of consecutive beams is smoothed (Savitzky–Golay,
/// window 5, as in that paper) and the column is labelled ground from the bottom up while α stays
/// small. Feeds the clustering of Yan, Duckett & Bellotto, Autonomous Robots 2020, and the HMD
/// study (Bösing, Puljiz & Hein, VAM-HRI 2023, section 6).
///
/// Frames and units: the cloud is in the sensor frame of a level spinning LiDAR (Velodyne
/// convention: x forward, y left, z up), metres; angles in radians, elevation up from the xy
/// plane, azimuth counter-clockwise from +x.
///
/// Input: an unorganised cloud is projected into a range image with `make_range_image` from the
/// sensor's beam elevations (`RangeImageGroundParams::elevations`, e.g. `hdl64e_elevations()`)
/// — an empty list is rejected with `InvalidArgument`. A caller that knows each point's beam and
/// firing (an organised driver cloud, `moth::sim::Lidar`) builds the `RangeImage` itself and
/// calls `estimate(cloud, image)`.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/ground_estimator.hpp"
#include "moth/segment/impl/plane_fit.hpp"

namespace moth {

/// Nominal beam elevations of a Velodyne HDL-64E (KITTI's LiDAR), rad, ascending: a lower block
/// of 32 beams every 1/2° from −24.33° to −8.83° and an upper block of 32 every 1/3° from −8.33°
/// to +2° (the data sheet's +2° … −24.9° field of view). Individual sensors deviate by a few
/// tenths of a degree; the slope criterion only needs the beams' order.
[[nodiscard]] inline std::vector<float> hdl64e_elevations() {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  std::vector<float> e;
  e.reserve(64);
  for (int i = 31; i >= 0; --i) e.push_back(static_cast<float>((-8.83 - 0.5 * i) * kDeg));
  for (int i = 31; i >= 0; --i) e.push_back(static_cast<float>((2.0 - i / 3.0) * kDeg));
  return e;
}

/// A range image: `rows × cols` pixels, row 0 the lowest beam, column 0 at azimuth −π (behind
/// the sensor), columns counter-clockwise. Each pixel holds the index of the nearest (smallest
/// horizontal range) point that fell into it, or −1.
struct RangeImage {
  int rows = 0;
  int cols = 0;
  std::vector<std::int32_t> pixel_point;  ///< rows·cols, row-major; point index or −1.
  std::vector<std::int32_t> point_pixel;  ///< One per cloud point: its pixel or −1 (not finite).

  [[nodiscard]] std::int32_t at(int row, int col) const {
    return pixel_point[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                       static_cast<std::size_t>(col)];
  }
};

namespace detail {

/// atan2 with |error| < 2·10⁻⁵ rad (a minimax polynomial on [0, 1]): a fifth of the cost of
/// std::atan2, far below a LiDAR's angular resolution.
[[nodiscard]] inline float fast_atan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (mx == 0.0f) return 0.0f;
  const float a = mn / mx, s = a * a;
  float r =
      ((((-0.0117212f * s + 0.05265332f) * s - 0.11643287f) * s + 0.19354346f) * s - 0.33262347f) *
          s * a +
      0.99997726f * a;
  if (ay > ax) r = 1.57079637f - r;
  if (x < 0.0f) r = 3.14159274f - r;
  return y < 0.0f ? -r : r;
}

}  // namespace detail

/// Projects `cloud` into a range image: row = the beam whose elevation is nearest the point's
/// (boundaries halfway between sorted `elevations`, rad), column = azimuth bin of width 2π/cols.
/// When several points fall into one pixel the one with the smallest horizontal range is kept
/// (the others keep `point_pixel` so they can share its label). Non-finite points and points on
/// the sensor's z axis get −1. Throws `InvalidArgument` for empty `elevations` or `cols < 1`.
template <PointCloud C>
[[nodiscard]] RangeImage make_range_image(const C& cloud, std::span<const float> elevations,
                                          int cols) {
  if (elevations.empty()) {
    raise_invalid("make_range_image: elevations is empty; an unorganised cloud needs the sensor's ",
                  "beam elevation angles (e.g. hdl64e_elevations())");
  }
  require_in_range("make_range_image: cols", cols, 1, 1000000);
  std::vector<float> sorted(elevations.begin(), elevations.end());
  for (float e : sorted) require_in_range("make_range_image: elevations[]", e, -1.5707f, 1.5707f);
  std::sort(sorted.begin(), sorted.end());
  // Row boundaries in tan(elevation), so that a point's row needs a division, not an atan.
  std::vector<float> bounds;
  for (std::size_t k = 0; k + 1 < sorted.size(); ++k) {
    bounds.push_back(std::tan(0.5f * (sorted[k] + sorted[k + 1])));
  }
  RangeImage img;
  img.rows = static_cast<int>(sorted.size());
  img.cols = cols;
  img.pixel_point.assign(static_cast<std::size_t>(img.rows) * static_cast<std::size_t>(cols), -1);
  const std::size_t n = traits::size(cloud);
  img.point_pixel.assign(n, -1);
  std::vector<float> best(img.pixel_point.size(), std::numeric_limits<float>::infinity());
  const float col_scale = static_cast<float>(cols) / 6.28318531f;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p = traits::point(cloud, i);
    if (!p.allFinite()) continue;
    const float rho = std::sqrt(p.x() * p.x() + p.y() * p.y());
    if (!(rho > 0.0f)) continue;
    const float t = p.z() / rho;
    const int row =
        static_cast<int>(std::upper_bound(bounds.begin(), bounds.end(), t) - bounds.begin());
    int col = static_cast<int>((detail::fast_atan2(p.y(), p.x()) + 3.14159265f) * col_scale);
    col = std::clamp(col, 0, cols - 1);
    const std::size_t px = static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                           static_cast<std::size_t>(col);
    img.point_pixel[i] = static_cast<std::int32_t>(px);
    if (rho < best[px]) best[px] = rho, img.pixel_point[px] = static_cast<std::int32_t>(i);
  }
  return img;
}

/// Parameters of `RangeImageGround`.
struct RangeImageGroundParams {
  /// Beam elevations of the sensor, rad, any order (e.g. `hdl64e_elevations()`); needed only to
  /// project unorganised clouds (`estimate(cloud)`). No default: a wrong list silently mislabels.
  std::vector<float> elevations;
  /// Azimuth bins per revolution for the projection, in [1, 10⁶]; about the sensor's firings per
  /// revolution (HDL-64E at 10 Hz: ≈ 2000, as in the KITTI scans).
  int columns = 2000;
  /// Largest smoothed slope α between consecutive beams' points that counts as ground, rad, in
  /// (0, π/2). 8°: on a flat floor α is 0 up to noise, which for an HDL-64E's 2 cm range noise
  /// reaches ≈ 4° at 5 m (beams 0.14 m apart on the ground); roads steeper than 14 % are rare.
  float max_slope = 0.13962634f;
  /// Largest height change, m, in [0, 10], between a point and the last ground point below it in
  /// its column, beyond what `max_slope` allows over their horizontal distance. 0.2 m lets ground
  /// continue past a kerb (its face is steep and not ground; the pavement is) but not onto a car
  /// bonnet.
  float max_step = 0.2f;
  /// The angle of a pixel is measured against the nearest lower pixel of its column at least
  /// this far away, m, in [0, 10]. Next to the sensor an HDL-64E's beams land 7 cm apart on the
  /// floor and 2 cm of range noise alone tilts such a pair by 9°; over 0.25 m it is 3°. A wall
  /// still shows 90°: its points are 0.25 m apart vertically.
  float min_baseline = 0.25f;
  /// After the column pass, a least-squares plane is fitted to the ground points and ground
  /// farther than this from it (m, > 0; +∞ disables) is dropped: flat tops of cars and tables
  /// pass the slope test but float above the floor. 0.4 m keeps moderate slopes and cambers
  /// within ≈ 40 m of the sensor.
  float plane_gate = 0.4f;

  /// Throws `InvalidArgument` naming the first bad field (an empty `elevations` only when an
  /// unorganised cloud is projected).
  void validate() const {
    for (float e : elevations)
      require_in_range("RangeImageGroundParams.elevations[]", e, -1.5707f, 1.5707f);
    require_in_range("RangeImageGroundParams.columns", columns, 1, 1000000);
    require_in_range("RangeImageGroundParams.max_slope", max_slope, 1e-6f, 1.5707f);
    require_in_range("RangeImageGroundParams.max_step", max_step, 0.0f, 10.0f);
    require_in_range("RangeImageGroundParams.min_baseline", min_baseline, 0.0f, 10.0f);
    if (!(plane_gate > 0.0f))
      raise_invalid("RangeImageGroundParams.plane_gate = ", plane_gate, " must be > 0");
  }
};

/// Range-image ground removal (a `GroundEstimator` for every `PointCloud`, given the beam
/// elevations). Per column, bottom row up, over its non-empty pixels:
/// 1. α_k = atan2(|Δz|, |Δρ|) between pixel k and the nearest lower pixel at least
///    `min_baseline` away (ρ: horizontal range); the lowest pixels take the first such angle; α is
///    smoothed with the Savitzky–Golay window (−3, 12, 17, 12, −3)/35 where five values exist;
/// 2. a pixel is ground when its smoothed α ≤ `max_slope` and, once the column has a ground
///    pixel, its height is within `max_step` + tan(`max_slope`)·Δρ of the last one;
/// then a plane is fitted to the ground, refitted on the ground within `plane_gate` of it, and
/// ground beyond `plane_gate` of the refit is dropped; the plane reported is fitted to what
/// remains. Points that lost their pixel to a nearer point share its label when within
/// `max_step` of its height. Non-finite points are counted in `invalid_points`; points on the
/// sensor's z axis cannot be projected and are not ground. An empty cloud gives an empty mask.
class RangeImageGround {
 public:
  RangeImageGround() = default;
  /// Validates `params` (throws `InvalidArgument`).
  explicit RangeImageGround(RangeImageGroundParams params) : params_(std::move(params)) {
    params_.validate();
  }
  [[nodiscard]] const RangeImageGroundParams& params() const noexcept { return params_; }

  /// Projects `cloud` with `params().elevations` (throws `InvalidArgument` when empty), then
  /// labels it.
  template <PointCloud C>
  [[nodiscard]] GroundSegmentation estimate(const C& cloud) const {
    if (params_.elevations.empty()) {
      raise_invalid(
          "RangeImageGround::estimate: RangeImageGroundParams.elevations is empty; an ",
          "unorganised cloud needs the sensor's beam elevations (e.g. hdl64e_elevations())",
          " or pass a RangeImage built from the scan's beam and firing indices");
    }
    return estimate(cloud, make_range_image(cloud, params_.elevations, params_.columns));
  }

  /// Labels `cloud` through `image` (its pixels index `cloud`; `image.point_pixel` may be empty
  /// or one per point). Throws `InvalidArgument` when the sizes disagree.
  template <PointCloud C>
  [[nodiscard]] GroundSegmentation estimate(const C& cloud, const RangeImage& image) const;

 private:
  RangeImageGroundParams params_{};
};

template <PointCloud C>
GroundSegmentation RangeImageGround::estimate(const C& cloud, const RangeImage& image) const {
  const std::size_t n = traits::size(cloud);
  if (image.rows < 0 || image.cols < 0 ||
      image.pixel_point.size() !=
          static_cast<std::size_t>(image.rows) * static_cast<std::size_t>(image.cols)) {
    raise_invalid(
        "RangeImageGround::estimate: image.pixel_point.size() = ", image.pixel_point.size(),
        " must equal rows·cols = ", image.rows, "·", image.cols);
  }
  if (!image.point_pixel.empty() && image.point_pixel.size() != n) {
    raise_invalid("RangeImageGround::estimate: image.point_pixel.size() = ",
                  image.point_pixel.size(), " must be 0 or the cloud's size ", n);
  }
  GroundSegmentation out;
  out.is_ground.assign(n, 0);
  std::vector<Eigen::Vector3f> pts(n);
  std::vector<std::uint8_t> finite(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = traits::point(cloud, i);
    finite[i] = pts[i].allFinite() ? 1 : 0;
    out.invalid_points += finite[i] ? 0 : 1;
  }
  const float tan_slope = std::tan(params_.max_slope);
  const float baseline2 = params_.min_baseline * params_.min_baseline;
  std::vector<std::int32_t> col_pts;
  std::vector<std::uint32_t> column_ground;  // ground after the column pass
  std::vector<float> rho, alpha, smooth;
  col_pts.reserve(static_cast<std::size_t>(image.rows));
  for (int c = 0; c < image.cols; ++c) {
    col_pts.clear();
    for (int r = 0; r < image.rows; ++r) {
      const std::int32_t i = image.at(r, c);
      if (i < 0) continue;
      if (static_cast<std::size_t>(i) >= n) {
        raise_invalid("RangeImageGround::estimate: pixel (", r, ", ", c, ") holds point ", i,
                      " of a cloud of ", n);
      }
      if (finite[static_cast<std::size_t>(i)]) col_pts.push_back(i);
    }
    const std::size_t m = col_pts.size();
    if (m < 2) continue;
    rho.resize(m);
    alpha.resize(m);
    smooth.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const Eigen::Vector3f& p = pts[static_cast<std::size_t>(col_pts[k])];
      rho[k] = std::sqrt(p.x() * p.x() + p.y() * p.y());
    }
    // α against the nearest lower pixel at least `min_baseline` away: next to the sensor the
    // beams land a few centimetres apart and range noise would dominate the angle.
    // Pixels with no lower pixel that far (the lowest few) take the first full-baseline angle.
    std::size_t first = m;
    for (std::size_t k = 1; k < m; ++k) {
      const Eigen::Vector3f& pk = pts[static_cast<std::size_t>(col_pts[k])];
      std::size_t j = k - 1;
      float d2 = (pk - pts[static_cast<std::size_t>(col_pts[j])]).squaredNorm();
      while (j > 0 && d2 < baseline2) {
        --j;
        d2 = (pk - pts[static_cast<std::size_t>(col_pts[j])]).squaredNorm();
      }
      const float dz = pk.z() - pts[static_cast<std::size_t>(col_pts[j])].z();
      alpha[k] = detail::fast_atan2(std::abs(dz), std::abs(rho[k] - rho[j]));
      if (first == m && d2 >= baseline2) first = k;
    }
    if (first == m) first = m - 1;
    for (std::size_t k = 0; k < first; ++k) alpha[k] = alpha[first];
    for (std::size_t k = 0; k < m; ++k) {
      smooth[k] = (k >= 2 && k + 2 < m)
                      ? (-3.0f * (alpha[k - 2] + alpha[k + 2]) +
                         12.0f * (alpha[k - 1] + alpha[k + 1]) + 17.0f * alpha[k]) /
                            35.0f
                      : alpha[k];
    }
    bool have = false;
    float last_z = 0.0f, last_rho = 0.0f;
    for (std::size_t k = 0; k < m; ++k) {
      if (!(smooth[k] <= params_.max_slope)) continue;
      const float z = pts[static_cast<std::size_t>(col_pts[k])].z();
      if (have &&
          !(std::abs(z - last_z) <= params_.max_step + tan_slope * std::abs(rho[k] - last_rho))) {
        continue;
      }
      out.is_ground[static_cast<std::size_t>(col_pts[k])] = 1;
      column_ground.push_back(static_cast<std::uint32_t>(col_pts[k]));
      have = true;
      last_z = z;
      last_rho = rho[k];
    }
  }
  // Flat tops pass the slope test; a plane through the column-pass ground, refitted once on
  // its points within the gate, removes them. The plane reported is fitted to the final ground.
  const auto fit_gated = [&](const std::optional<GroundPlane>& gate) {
    detail::PlaneAccumulator acc;
    for (const std::uint32_t i : column_ground) {
      if (!gate || std::abs(gate->signed_distance(pts[i])) <= params_.plane_gate) acc.add(pts[i]);
    }
    return acc.fit();
  };
  std::optional<GroundPlane> plane = fit_gated(std::nullopt);
  if (plane && std::isfinite(params_.plane_gate)) {
    if (const auto refit = fit_gated(plane)) plane = refit;
    for (const std::uint32_t i : column_ground) {
      if (!(std::abs(plane->signed_distance(pts[i])) <= params_.plane_gate)) out.is_ground[i] = 0;
    }
    std::erase_if(column_ground, [&](std::uint32_t i) { return out.is_ground[i] == 0; });
    plane = fit_gated(std::nullopt);
  }
  out.plane = plane;
  if (!image.point_pixel.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t px = image.point_pixel[i];
      if (px < 0 || !finite[i] || static_cast<std::size_t>(px) >= image.pixel_point.size())
        continue;
      const std::int32_t owner = image.pixel_point[static_cast<std::size_t>(px)];
      if (owner < 0 || static_cast<std::size_t>(owner) == i) continue;
      const auto o = static_cast<std::size_t>(owner);
      out.is_ground[i] =
          (out.is_ground[o] && std::abs(pts[i].z() - pts[o].z()) <= params_.max_step) ? 1 : 0;
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.ground_points += out.is_ground[i];
  if (out.ground_points < 3) out.plane.reset();
  return out;
}

static_assert(GroundEstimator<RangeImageGround>);

}  // namespace moth
