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
#include <type_traits>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/ground_estimator.hpp"
#include "moth/segment/impl/plane_fit.hpp"
#include "moth/segment/impl/range_image_simd.hpp"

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

/// Row lookup of a range image: the beam whose elevation is nearest a point's, from t = z/ρ
/// (the tangent of its elevation). Equal to `upper_bound` over the halfway boundaries (in tan),
/// but through a table of 2048 bins over the boundaries' span (finer than any beam spacing of
/// a real sensor) corrected by a step or two, instead of ~6 mispredicted branches per point.
class BeamRows {
 public:
  BeamRows() = default;
  /// `elevations`: rad, any order, each in (−π/2, π/2) (checked by the callers).
  explicit BeamRows(std::span<const float> elevations) {
    std::vector<float> sorted(elevations.begin(), elevations.end());
    std::sort(sorted.begin(), sorted.end());
    rows_ = static_cast<int>(sorted.size());
    for (std::size_t k = 0; k + 1 < sorted.size(); ++k)
      bounds_.push_back(std::tan(0.5f * (sorted[k] + sorted[k + 1])));
    if (bounds_.empty()) return;
    lo_ = bounds_.front();
    const float span = bounds_.back() - lo_;
    inv_bin_ = span > 0.0f ? static_cast<float>(kBins) / span : 0.0f;
    table_.resize(kBins + 1);
    for (int b = 0; b <= kBins; ++b) {
      const float start = inv_bin_ > 0.0f ? lo_ + static_cast<float>(b) / inv_bin_ : lo_;
      table_[static_cast<std::size_t>(b)] = static_cast<std::int32_t>(
          std::upper_bound(bounds_.begin(), bounds_.end(), start) - bounds_.begin());
    }
  }
  [[nodiscard]] int rows() const noexcept { return rows_; }

  /// The look-up's data as plain values and pointers (valid while the `BeamRows` lives), for a
  /// per-point loop: held in registers, they are not reloaded through `this` after every store
  /// of the loop.
  struct Lookup {
    const float* bounds = nullptr;
    const std::int32_t* table = nullptr;
    int n_bounds = 0;
    float lo = 0.0f, inv_bin = 0.0f;
    /// The row of a point with z/ρ = t: the number of boundaries ≤ t.
    [[nodiscard]] int row(float t) const {
      if (n_bounds == 0) return 0;
      if (!(t >= lo)) return 0;
      const float f = (t - lo) * inv_bin;
      int r = f >= static_cast<float>(kBins) ? table[kBins] : table[static_cast<int>(f)];
      while (r > 0 && bounds[r - 1] > t) --r;
      while (r < n_bounds && bounds[r] <= t) ++r;
      return r;
    }
  };
  [[nodiscard]] Lookup lookup() const noexcept {
    return {bounds_.data(), table_.data(), static_cast<int>(bounds_.size()), lo_, inv_bin_};
  }
  /// The row of a point with z/ρ = t: the number of boundaries ≤ t.
  [[nodiscard]] int row(float t) const { return lookup().row(t); }

 private:
  static constexpr int kBins = 2048;
  int rows_ = 0;
  float lo_ = 0.0f, inv_bin_ = 0.0f;
  std::vector<float> bounds_;
  std::vector<std::int32_t> table_;
};

/// One pixel of the working image of `RangeImageGround`: the kept point's
/// coordinates and horizontal range (ρ = +∞: empty).
struct RangePixel {
  float x, y, z, rho;
};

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
  for (float e : elevations) require_in_range("make_range_image: elevations[]", e, -1.5707f, 1.5707f);
  const detail::BeamRows beam_rows(elevations);
  RangeImage img;
  img.rows = beam_rows.rows();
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
    const int row = beam_rows.row(t);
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
    beam_rows_ = detail::BeamRows(params_.elevations);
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
    return estimate_unorganised(cloud, nullptr);
  }

  /// Labels `cloud` through `image` (its pixels index `cloud`; `image.point_pixel` may be empty
  /// or one per point). Throws `InvalidArgument` when the sizes disagree.
  template <PointCloud C>
  [[nodiscard]] GroundSegmentation estimate(const C& cloud, const RangeImage& image) const;

  /// `estimate(cloud)` and the range image it projected `cloud` into (equal to
  /// `make_range_image(cloud, params().elevations, params().columns)`), for a later stage on
  /// the same image (`RangeImageClusterer`) without projecting twice.
  template <PointCloud C>
  [[nodiscard]] GroundSegmentation estimate_projected(const C& cloud, RangeImage& image) const {
    if (params_.elevations.empty()) {
      raise_invalid("RangeImageGround::estimate_projected: RangeImageGroundParams.elevations is ",
                    "empty; an unorganised cloud needs the sensor's beam elevations");
    }
    return estimate_unorganised(cloud, &image);
  }

 private:
  /// `estimate(cloud)`: the projection of `make_range_image` fused with the labelling (same
  /// pixels, same kept points, hence the same labels), straight into the working image, so
  /// that the column pass reads contiguous pixels instead of points scattered over the cloud.
  /// The projection goes to `image` when not null.
  template <PointCloud C>
  [[nodiscard]] GroundSegmentation estimate_unorganised(const C& cloud, RangeImage* image) const;
  /// The column pass and plane gate on the working image (`pix`: rows·cols, row-major like
  /// `RangeImage`); sets `ground_z` (rows·cols + 1: a ground pixel's height z, m, NaN for the
  /// others and for the last entry, a sentinel for points outside the image) and `out.plane`.
  void label_pixels(int rows, int cols, const std::vector<detail::RangePixel>& pix,
                    std::vector<float>& ground_z, GroundSegmentation& out) const;

  RangeImageGroundParams params_{};
  detail::BeamRows beam_rows_{};
};

template <PointCloud C>
GroundSegmentation RangeImageGround::estimate_unorganised(const C& cloud,
                                                          RangeImage* image) const {
  const std::size_t n = traits::size(cloud);
  const int rows = beam_rows_.rows(), cols = params_.columns;
  const std::size_t n_pix = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  GroundSegmentation out;
  out.is_ground.assign(n, 0);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<detail::RangePixel> pix(n_pix, detail::RangePixel{0.0f, 0.0f, 0.0f, kInf});
  std::vector<std::int32_t> owner(n_pix, -1);
  std::vector<std::int32_t> point_q(n, -1);
  const float col_scale = static_cast<float>(cols) / 6.28318531f;
  // Eight points at a time: ρ, z/ρ and the azimuth column in SIMD lanes (the same floats as
  // one at a time), then the row, the pixel and the nearest-point test one by one.
  [[maybe_unused]] const bool avx2 = simd_isa_available(SimdIsa::kAvx2);
  detail::ProjectionBlock b;
  const detail::BeamRows::Lookup beam_rows = beam_rows_.lookup();
  for (std::size_t i0 = 0; i0 < n; i0 += 8) {
    const int m = static_cast<int>(std::min<std::size_t>(8, n - i0));
    bool done = false;
#ifdef MOTH_SIMD_AVX2
    if constexpr (std::is_same_v<C, Cloud3f>) {
      // Eigen::Vector3f is three packed floats: gathered straight from the cloud.
      if (avx2 && m == 8) {
        detail::project_packed_avx2(cloud[i0].data(), b, col_scale, cols);
        done = true;
      }
    }
#endif
    if (!done) {
      for (int k = 0; k < m; ++k) {
        const Eigen::Vector3f p = traits::point(cloud, i0 + static_cast<std::size_t>(k));
        b.x[k] = p.x(), b.y[k] = p.y(), b.z[k] = p.z();
      }
#ifdef MOTH_SIMD_AVX2
      if (avx2 && m == 8) {
        detail::project_block_avx2(b, col_scale, cols);
      } else {
        detail::project_block_scalar(b, m, col_scale, cols);
      }
#else
      detail::project_block_scalar(b, m, col_scale, cols);
#endif
    }
    for (int k = 0; k < m; ++k) {
      if (((b.finite >> k) & 1u) == 0) {
        ++out.invalid_points;
        continue;
      }
      const float rho = b.rho[k];
      if (!(rho > 0.0f)) continue;
      const int row = beam_rows.row(b.t[k]);
      const std::size_t q = static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                            static_cast<std::size_t>(b.col[k]);
      const std::size_t i = i0 + static_cast<std::size_t>(k);
      point_q[i] = static_cast<std::int32_t>(q);
      if (rho < pix[q].rho) pix[q] = {b.x[k], b.y[k], b.z[k], rho}, owner[q] = static_cast<std::int32_t>(i);
    }
  }
  std::vector<float> ground_z;
  label_pixels(rows, cols, pix, ground_z, out);
  // A point is ground when its pixel is and it is within max_step of the pixel's point in
  // height (the pixel's own point trivially: max_step ≥ 0). Branch-free: points outside the
  // image (−1) read the NaN sentinel past the last pixel.
  const auto sentinel = static_cast<std::uint32_t>(n_pix);
  const float max_step = params_.max_step;
  std::size_t ground_points = 0;
  std::size_t i_first = 0;
#ifdef MOTH_SIMD_AVX2
  if constexpr (std::is_same_v<C, Cloud3f>) {
    if (avx2 && n >= 8) {
      i_first = n - n % 8;
      ground_points = detail::ground_writeback_avx2(cloud.front().data(), point_q.data(),
                                                    ground_z.data(), sentinel, max_step,
                                                    out.is_ground.data(), i_first);
    }
  }
#endif
  for (std::size_t i = i_first; i < n; ++i) {
    const std::uint32_t q = std::min(static_cast<std::uint32_t>(point_q[i]), sentinel);
    const std::uint8_t g = std::abs(traits::point(cloud, i).z() - ground_z[q]) <= max_step ? 1 : 0;
    out.is_ground[i] = g;
    ground_points += g;
  }
  out.ground_points = ground_points;
  if (out.ground_points < 3) out.plane.reset();
  if (image != nullptr) {
    image->rows = rows;
    image->cols = cols;
    image->pixel_point = std::move(owner);
    image->point_pixel = std::move(point_q);
  }
  return out;
}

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
  for (std::size_t i = 0; i < n; ++i) out.invalid_points += traits::point(cloud, i).allFinite() ? 0 : 1;
  const int rows = image.rows, cols = image.cols;
  const std::size_t n_pix = image.pixel_point.size();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<detail::RangePixel> pix(n_pix, detail::RangePixel{0.0f, 0.0f, 0.0f, kInf});
  std::vector<std::int32_t> owner(n_pix, -1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::int32_t i = image.at(r, c);
      if (i < 0) continue;
      if (static_cast<std::size_t>(i) >= n) {
        raise_invalid("RangeImageGround::estimate: pixel (", r, ", ", c, ") holds point ", i,
                      " of a cloud of ", n);
      }
      const Eigen::Vector3f p = traits::point(cloud, static_cast<std::size_t>(i));
      if (!p.allFinite()) continue;
      const std::size_t q = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) +
                            static_cast<std::size_t>(c);
      pix[q] = {p.x(), p.y(), p.z(), std::sqrt(p.x() * p.x() + p.y() * p.y())};
      owner[q] = i;
    }
  }
  std::vector<float> ground_z;
  label_pixels(rows, cols, pix, ground_z, out);
  for (std::size_t q = 0; q < n_pix; ++q) {
    if (ground_z[q] == ground_z[q]) out.is_ground[static_cast<std::size_t>(owner[q])] = 1;
  }
  if (!image.point_pixel.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t px = image.point_pixel[i];
      if (px < 0 || static_cast<std::size_t>(px) >= n_pix) continue;
      const std::int32_t o = image.pixel_point[static_cast<std::size_t>(px)];
      if (o < 0 || static_cast<std::size_t>(o) == i) continue;
      const Eigen::Vector3f p = traits::point(cloud, i);
      if (!p.allFinite()) continue;
      const auto q = static_cast<std::size_t>(px);
      out.is_ground[i] = std::abs(p.z() - ground_z[q]) <= params_.max_step ? 1 : 0;
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.ground_points += out.is_ground[i];
  if (out.ground_points < 3) out.plane.reset();
  return out;
}

inline void RangeImageGround::label_pixels(int rows, int cols,
                                           const std::vector<detail::RangePixel>& pix,
                                           std::vector<float>& ground_z,
                                           GroundSegmentation& out) const {
  ground_z.assign(pix.size() + 1, std::numeric_limits<float>::quiet_NaN());
  const float tan_slope = std::tan(params_.max_slope);
  const float baseline2 = params_.min_baseline * params_.min_baseline;
  std::vector<std::uint32_t> column_ground;  // ground pixels after the column pass, ascending
  detail::PlaneAccumulator all_ground;  // the first plane: every column-pass ground pixel
  [[maybe_unused]] const bool avx2 = simd_isa_available(SimdIsa::kAvx2);
  // One column's occupied pixels, bottom up, copied out of the image: their pixel index, their
  // point (x, y, z; 8 unused floats before index 0 for `baseline_partners`) and ρ. Per column,
  // `partner` (the lower pixel each angle is measured against), the angles and the column's
  // ground pixels (indices into the column).
  const auto n_rows = static_cast<std::size_t>(rows);
  std::vector<float> column_xyz(3 * (n_rows + 8), 0.0f);
  float* const cx = column_xyz.data() + 8;
  float* const cy = cx + n_rows + 8;
  float* const cz = cy + n_rows + 8;
  std::vector<float> crho(n_rows), alpha(n_rows), smooth(n_rows), dz(n_rows), drho(n_rows);
  std::vector<std::uint32_t> col_q(n_rows), partner(n_rows), ground_k(n_rows);
  for (int c = 0; c < cols; ++c) {
    // Row-major: a column's pixels are `cols` apart, but the next column reads the same cache
    // lines, so the rows·64 bytes in use stay in L1. Branch-free: whether a pixel is empty is
    // close to random (dropouts, sky), and a mispredicted branch per pixel cost more.
    std::size_t m = 0;
    for (std::size_t r = 0; r < n_rows; ++r) {
      const std::size_t q = r * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c);
      const detail::RangePixel& p = pix[q];
      col_q[m] = static_cast<std::uint32_t>(q);
      cx[m] = p.x, cy[m] = p.y, cz[m] = p.z, crho[m] = p.rho;
      m += p.rho < std::numeric_limits<float>::infinity() ? 1 : 0;
    }
    if (m < 2) continue;
    // α against the nearest lower pixel at least `min_baseline` away: next to the sensor the
    // beams land a few centimetres apart and range noise would dominate the angle.
    // Pixels with no lower pixel that far (the lowest few) take the first full-baseline angle.
    // The partners, then the height and range differences, then their angles eight at a time.
    detail::baseline_partners(cx, cy, cz, m, baseline2, partner.data(), avx2);
    std::size_t first = m;
    for (std::size_t k = 1; k < m; ++k) {
      const std::size_t j = partner[k];
      dz[k] = std::abs(cz[k] - cz[j]);
      drho[k] = std::abs(crho[k] - crho[j]);
      if (first == m && detail::column_d2(cx, cy, cz, k, j) >= baseline2) first = k;
    }
    detail::atan2_positive_batch(dz.data() + 1, drho.data() + 1, alpha.data() + 1, m - 1, avx2);
    if (first == m) first = m - 1;
    for (std::size_t k = 0; k < first; ++k) alpha[k] = alpha[first];
    smooth[0] = alpha[0], smooth[1] = alpha[1];
    for (std::size_t k = 2; k + 2 < m; ++k) {
      smooth[k] = (-3.0f * (alpha[k - 2] + alpha[k + 2]) + 12.0f * (alpha[k - 1] + alpha[k + 1]) +
                   17.0f * alpha[k]) /
                  35.0f;
    }
    for (std::size_t k = std::max<std::size_t>(2, m - 2); k < m; ++k) smooth[k] = alpha[k];
    bool have = false;
    float last_z = 0.0f, last_rho = 0.0f;
    std::size_t n_ground = 0;
    for (std::size_t k = 0; k < m; ++k) {
      if (!(smooth[k] <= params_.max_slope)) continue;
      if (have && !(std::abs(cz[k] - last_z) <=
                    params_.max_step + tan_slope * std::abs(crho[k] - last_rho))) {
        continue;
      }
      ground_k[n_ground++] = static_cast<std::uint32_t>(k);
      have = true;
      last_z = cz[k];
      last_rho = crho[k];
    }
    // The column's ground into the first plane's sums, in the same order as one at a time.
    for (std::size_t g = 0; g < n_ground; ++g) {
      const std::uint32_t q = col_q[ground_k[g]];
      ground_z[q] = cz[ground_k[g]];
      column_ground.push_back(q);
    }
    all_ground.add_each(n_ground, [&](std::size_t g) {
      const std::uint32_t k = ground_k[g];
      return Eigen::Vector3f(cx[k], cy[k], cz[k]);
    });
  }
  // Flat tops pass the slope test; a plane through the column-pass ground, refitted once on
  // its points within the gate, removes them. The plane reported is fitted to the final ground.
  const auto point_of = [&](std::uint32_t q) {
    return Eigen::Vector3f(pix[q].x, pix[q].y, pix[q].z);
  };
  const auto fit_gated = [&](const std::optional<GroundPlane>& gate) {
    detail::PlaneAccumulator acc;
    for (const std::uint32_t q : column_ground) {
      const Eigen::Vector3f p = point_of(q);
      if (!gate || std::abs(gate->signed_distance(p)) <= params_.plane_gate) acc.add(p);
    }
    return acc.fit();
  };
  std::optional<GroundPlane> plane = all_ground.fit();
  if (plane && std::isfinite(params_.plane_gate)) {
    if (const auto refit = fit_gated(plane)) plane = refit;
    // The gate and the final fit in one pass: the kept points are summed in the same order
    // as a fit over the gated list would sum them.
    detail::PlaneAccumulator final_ground;
    for (const std::uint32_t q : column_ground) {
      const Eigen::Vector3f p = point_of(q);
      if (!(std::abs(plane->signed_distance(p)) <= params_.plane_gate)) {
        ground_z[q] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      final_ground.add(p);
    }
    plane = final_ground.fit();
  }
  out.plane = plane;
}

static_assert(GroundEstimator<RangeImageGround>);

}  // namespace moth
