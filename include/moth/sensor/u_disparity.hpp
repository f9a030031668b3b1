#pragma once
/// \file
/// `UDisparityLifter`: obstacles from U-disparity maps, the UAV study's "U-disparity" and
/// "YOLO & U-disparity" methods ("Vision Based Object Detection for UAV Applications"; its text
/// names no authors and no year; its latest cited access date is June 2025; sections 2.2 and
/// 2.3.1, after Labayrade et al.'s V-disparity and Oleynikova et al.'s U-disparity for UAVs), a
/// `Lifter`.
///
/// Per call, on a disparity image (pixels; depth images are converted with
/// `UDisparityParams::depth_rig`, d = f·B/z, moth/sensor/disparity.hpp):
/// 1. Ground (optional): the V-disparity image (one disparity histogram per row) of the analysed
///    rows; in each row, the bins holding at least `min_row_fraction` of the row's width are
///    floor candidates; a line d = a·v + b through them is found by RANSAC (deterministic seed),
///    scored by the pixels of the candidates within one bin of it. A floor h metres
///    below a camera with square pixels has a = B/h (d = f·B/z, z = f·h/(v − v_horizon)), so
///    the slope is bounded by the camera heights allowed, B/max_camera_height ≤ a ≤
///    B/min_camera_height: walls and people are vertical lines in the V-disparity (a = 0) and
///    a nearly vertical line through a tall wall is not taken either. The line is refined by
///    least squares on its inliers and accepted when it passes through candidates of at least
///    `min_rows` rows. Pixels within `tolerance` of it are floor and dropped.
/// 2. U-disparity: the disparity histogram of each column (bins of `bin_width` pixels up to
///    `max_disparity`) over the remaining pixels.
/// 3. Obstacle segments: cells whose count reaches what an object of `min_height` metres spans
///    at that disparity (`min_height · d / B` pixels, square pixels assumed; at least
///    `min_count`), grouped into 8-connected regions of the (column, bin) grid.
/// 4. Each segment's pixels (those whose (column, bin) cell is in it) are back-projected (z the
///    depth f·B/d itself, x and y along the pixel's ray, as `MadLifter` does): the
///    position is their per-axis median, the box their axis-aligned extent, camera frame (x
///    right, y down, z forward), metres, as `MadLifter` reports them. Segments of fewer than
///    `min_pixels` pixels are dropped.
///
/// The passes run a row at a time in lanes (moth/sensor/impl/u_disparity_kernels.hpp: bins,
/// the segment pixels packed by a gather of their cells' labels, the back-projection, each
/// segment's points and pixels stored straight to it), with the same float expressions as one
/// pixel at a time, so the results do not depend on the instruction set. A float disparity
/// image is read in place (not copied); a camera that exposes its ray table by rows
/// (`ExposesRayRows`, e.g. `PinholeCamera`) has a row's rays read in lanes, others one
/// `ray(u, v)` call a pixel: the same rays either way.
///
/// `obstacles(range, camera)` runs this on the whole image (the study's U-disparity alone).
/// `lift(box, range, camera)` gives one object for a 2D box: with `restrict_to_box` (default) the
/// U-disparity is built from the box's pixels only and the segment with the most pixels is the
/// object (YOLO & U-disparity); the ground line is fitted on the box's rows over the whole image
/// width, where the floor shows. Without it, the whole-image segments are computed and the one
/// with the most pixels inside the box is returned.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <type_traits>
#include <vector>

#include "moth/core/box.hpp"
#include "moth/core/error.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/disparity.hpp"
#include "moth/sensor/impl/u_disparity_kernels.hpp"
#include "moth/sensor/lifter.hpp"

namespace moth {

/// The V-disparity ground line's parameters (see the file comment, step 1).
struct GroundLineParams {
  bool enabled = true;  ///< Fit and drop the floor.
  /// A V-disparity cell is a floor candidate when it holds at least this fraction of the analysed
  /// row width, in (0, 1].
  double min_row_fraction = 0.15;
  double tolerance = 0.5;          ///< Floor band half-width, disparity pixels, in (0, 100].
  double min_camera_height = 0.1;  ///< Lowest camera height above the floor, m, > 0.
  double max_camera_height = 3.0;  ///< Highest camera height above the floor, m, ≥ the lowest.
  int min_rows = 10;               ///< Candidate rows on the line needed to accept it, in [2, 1e6].
  int iterations = 100;            ///< RANSAC hypotheses, in [1, 1e5].

  /// Throws `InvalidArgument` naming the first field out of range.
  void validate() const {
    if (!(min_row_fraction > 0.0 && min_row_fraction <= 1.0)) {
      raise_invalid("GroundLineParams.min_row_fraction = ", min_row_fraction, " must be in (0, 1]");
    }
    if (!(tolerance > 0.0 && tolerance <= 100.0)) {
      raise_invalid("GroundLineParams.tolerance = ", tolerance, " must be in (0, 100]");
    }
    require_positive("GroundLineParams.min_camera_height", min_camera_height);
    require_in_range("GroundLineParams.max_camera_height", max_camera_height, min_camera_height,
                     1e4);
    require_in_range("GroundLineParams.min_rows", min_rows, 2, 1000000);
    require_in_range("GroundLineParams.iterations", iterations, 1, 100000);
  }
};

/// A floor line in the V-disparity image: disparity(v) = slope · v + intercept, pixels.
struct GroundLine {
  double slope = 0.0;      ///< Disparity pixels per image row.
  double intercept = 0.0;  ///< Disparity at row 0, pixels (the horizon is at −intercept/slope).
  int rows = 0;            ///< Candidate rows supporting the line.
  [[nodiscard]] double disparity(double v) const noexcept { return slope * v + intercept; }
};

/// Parameters of `UDisparityLifter`.
struct UDisparityParams {
  /// The rig that converts depth images to disparity (d = f·B/z); required for depth inputs (an
  /// RGB-D camera has no baseline: any B > 0 works, and sets the bins' width in depth). Disparity
  /// images use their own rig.
  std::optional<StereoRig> depth_rig;
  double bin_width = 1.0;        ///< Disparity bin, pixels, in (0, 64].
  double max_disparity = 128.0;  ///< Larger disparities are ignored, pixels, in (0, 8192].
  double min_height = 0.3;       ///< Obstacle cell threshold, metres of object height, in [0, 100].
  int min_count = 8;             ///< Smallest obstacle cell count, pixels, in [1, 1e6].
  int min_pixels = 50;           ///< Smallest segment, pixels, in [1, 1e8].
  GroundLineParams ground;       ///< Floor removal.
  bool restrict_to_box = true;   ///< `lift`: U-disparity of the box only (YOLO & U-disparity).
  /// Fill `LiftResult::pixels` and `points`. The UAV study's tool and `BoxLiftPipeline` take
  /// each object's world-frame box from its points, so they keep them; a caller that needs only
  /// positions, camera-frame boxes and spreads can turn this off and save writing every
  /// segment pixel twice more. Positions, boxes and spreads are the same either way.
  bool keep_pixels = true;

  /// Throws `InvalidArgument` naming the first field out of range.
  void validate() const {
    if (depth_rig) depth_rig->validate();
    if (!(bin_width > 0.0 && bin_width <= 64.0)) {
      raise_invalid("UDisparityParams.bin_width = ", bin_width, " must be in (0, 64]");
    }
    if (!(max_disparity > 0.0 && max_disparity <= 8192.0)) {
      raise_invalid("UDisparityParams.max_disparity = ", max_disparity, " must be in (0, 8192]");
    }
    if (max_disparity / bin_width > 65535.0) {
      raise_invalid("UDisparityParams: max_disparity / bin_width = ", max_disparity / bin_width,
                    " bins; allowed at most 65535");
    }
    require_in_range("UDisparityParams.min_height", min_height, 0.0, 100.0);
    require_in_range("UDisparityParams.min_count", min_count, 1, 1000000);
    require_in_range("UDisparityParams.min_pixels", min_pixels, 1, 100000000);
    ground.validate();
  }
};

/// The U-disparity map of the last call: `counts[bin · columns + (u − u0)]` pixels of column u
/// whose disparity falls in [bin · bin_width, (bin + 1) · bin_width).
struct UDisparityMap {
  int bins = 0;
  int columns = 0;
  int u0 = 0;  ///< Image column of the first map column.
  double bin_width = 1.0;
  std::span<const std::int32_t> counts;
  [[nodiscard]] std::int32_t at(int bin, int u) const {
    return counts[static_cast<std::size_t>(bin) * static_cast<std::size_t>(columns) +
                  static_cast<std::size_t>(u - u0)];
  }
};

/// U-disparity obstacles and box lifting (see the file comment). Holds scratch buffers: one
/// lifter per thread.
class UDisparityLifter {
 public:
  /// Validates `params` (throws `InvalidArgument`).
  explicit UDisparityLifter(UDisparityParams params = {}) : p_(std::move(params)) {
    p_.validate();
    bins_ = static_cast<int>(std::ceil(p_.max_disparity / p_.bin_width));
  }

  [[nodiscard]] const UDisparityParams& params() const noexcept { return p_; }

  /// Every obstacle segment of the image, most pixels first (valid until the next call).
  /// Throws `InvalidArgument` for a size mismatch or a depth image without `depth_rig`.
  template <CameraModel Camera>
  const std::vector<LiftResult>& obstacles(const DepthOrDisparity& range, const Camera& camera) {
    detail::require_same_size("UDisparityLifter::obstacles", range, camera);
    const PixelRect all{0, 0, range.width() - 1, range.height() - 1};
    analyse(range, camera, all, all, nullptr);
    return segments_;
  }

  /// One object for `box` (see the file comment and `Lifter`).
  template <CameraModel Camera>
  [[nodiscard]] std::optional<LiftResult> lift(const Box2& box, const DepthOrDisparity& range,
                                               const Camera& camera) {
    detail::require_same_size("UDisparityLifter::lift", range, camera);
    const PixelRect r = clip_box(box, range.width(), range.height());
    if (r.empty()) return std::nullopt;
    if (p_.restrict_to_box) {
      const PixelRect rows{0, r.v0, range.width() - 1, r.v1};
      analyse(range, camera, rows, r, nullptr);
      if (segments_.empty()) return std::nullopt;
      return segments_.front();
    }
    const PixelRect all{0, 0, range.width() - 1, range.height() - 1};
    analyse(range, camera, all, all, &r);
    if (segments_.empty()) return std::nullopt;
    std::size_t best = 0;
    for (std::size_t s = 1; s < segments_.size(); ++s) {
      if (in_box_[s] > in_box_[best]) best = s;
    }
    if (in_box_[best] == 0) return std::nullopt;
    return segments_[best];
  }

  /// The ground line of the last call, if one was found.
  [[nodiscard]] const std::optional<GroundLine>& ground_line() const noexcept { return ground_; }
  /// The U-disparity map of the last call (valid until the next call).
  [[nodiscard]] UDisparityMap u_disparity() const noexcept {
    return {bins_, map_cols_, map_u0_, p_.bin_width,
            std::span<const std::int32_t>(uhist_.data(), static_cast<std::size_t>(bins_) *
                                                             static_cast<std::size_t>(map_cols_))};
  }

 private:
  // g: rows and columns read for the ground line; m: the U-disparity region (inside g).
  // box: when given, each segment's pixels inside it are counted into in_box_.
  template <class Camera>
  void analyse(const DepthOrDisparity& range, const Camera& camera, const PixelRect& g,
               const PixelRect& m, const PixelRect* box) {
    double fb = 0.0;
    if (const auto rig = range.rig()) {
      fb = rig->fb();
    } else if (p_.depth_rig) {
      fb = p_.depth_rig->fb();
    } else {
      raise_invalid(
          "UDisparityLifter: a depth image needs UDisparityParams.depth_rig (baseline "
          "and focal length) to convert depth to disparity");
    }
    const double baseline = range.rig() ? range.rig()->baseline : p_.depth_rig->baseline;
    const int gw = g.width(), gh = g.height();
    const float inv_bin = static_cast<float>(1.0 / p_.bin_width);
    const float max_d = static_cast<float>(p_.max_disparity);

    // Pass 1: disparity of the region (0 = invalid or beyond max_disparity; a float disparity
    // image is read where it is, its invalid values are binned as such) and the V-disparity.
    const bool in_place = range.kind() == DepthOrDisparityKind::kDisparityFloat;
    if (!in_place) disp_.resize(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh));
    rows_.resize(static_cast<std::size_t>(gh));
    const bool ground = p_.ground.enabled;
    const std::size_t nb = static_cast<std::size_t>(bins_);
    const auto skip = static_cast<std::uint16_t>(bins_);
    if (ground) {
      vhist_.assign(static_cast<std::size_t>(gh) * nb, 0);
      vrow_.assign(4 * (nb + 1), 0);
      bin_.resize(static_cast<std::size_t>(gw));
    }
    range.visit_disparity(fb, [&](const auto& view, const auto& decode) {
      for (int v = g.v0; v <= g.v1; ++v) {
        const auto* row = view.row(v) + g.u0;
        const float* out = nullptr;
        if constexpr (std::is_same_v<std::remove_cvref_t<decltype(*row)>, float>) {
          if (in_place) out = row;  // decode(d) is d for 0 < d < max_disparity, 0 otherwise
        }
        if (out == nullptr) {
          float* dst = disp_.data() + static_cast<std::size_t>(v - g.v0) * gw;
          for (int i = 0; i < gw; ++i) {
            const float d = decode(row[i]);
            dst[i] = d < max_d ? d : 0.0f;
          }
          out = dst;
        }
        rows_[static_cast<std::size_t>(v - g.v0)] = out;
        if (!ground) continue;
        // The row's bins (bins_ for an invalid pixel) into four interleaved row histograms of
        // bins_ + 1 counters: a row's pixels mostly share a few bins, and one table would
        // chain every increment on the previous store to the same counter.
        std::uint16_t* rb = bin_.data();
        detail::bin_row(out, gw, inv_bin, max_d, -1e30f, 1.0f, skip, rb);
        std::int32_t* h = vrow_.data();
        const std::size_t hs = nb + 1;
        int i = 0;
        for (; i + 4 <= gw; i += 4) {
          ++h[rb[i]], ++h[hs + rb[i + 1]], ++h[2 * hs + rb[i + 2]], ++h[3 * hs + rb[i + 3]];
        }
        for (; i < gw; ++i) ++h[rb[i]];
        std::int32_t* vh = vhist_.data() + static_cast<std::size_t>(v - g.v0) * nb;
        for (std::size_t b = 0; b < nb; ++b) {
          vh[b] = h[b] + h[hs + b] + h[2 * hs + b] + h[3 * hs + b];
        }
        std::fill(vrow_.begin(), vrow_.end(), 0);
      }
    });
    ground_.reset();
    if (ground) fit_ground(g, baseline);

    // Pass 2: the U-disparity of region m, floor pixels dropped. bins_ (one past the last bin)
    // marks a pixel that is invalid or on the floor in bin_.
    map_u0_ = m.u0;
    map_cols_ = m.width();
    const std::size_t cols = static_cast<std::size_t>(map_cols_);
    uhist_.assign((nb + 1) * cols, 0);  // + a row for the skip bin, not part of the map
    bin_.resize(static_cast<std::size_t>(m.height()) * cols);
    const float tol = static_cast<float>(p_.ground.tolerance);
    for (int v = m.v0; v <= m.v1; ++v) {
      const float* row = rows_[static_cast<std::size_t>(v - g.v0)] + (m.u0 - g.u0);
      std::uint16_t* bins = bin_.data() + static_cast<std::size_t>(v - m.v0) * cols;
      const float floor_d = ground_ ? static_cast<float>(ground_->disparity(v)) : -1e30f;
      detail::bin_row(row, cols, inv_bin, max_d, floor_d, tol, skip, bins);
      std::int32_t* uh = uhist_.data();
      for (std::size_t i = 0; i < cols; ++i) ++uh[static_cast<std::size_t>(bins[i]) * cols + i];
    }

    // Step 3: cells over the height threshold, 8-connected components (labels_ has one more
    // row of −1 for the skip bin).
    label_segments(baseline);

    // Pass 3: each segment's pixels, grouped by segment in raster order, back-projected. Each
    // segment's region has 8 spare values at its end (`detail::SegmentSink`).
    const std::size_t nseg = seg_count_.size();
    offsets_.assign(nseg + 1, 0);
    for (std::size_t s = 0; s < nseg; ++s) offsets_[s + 1] = offsets_[s] + seg_count_[s] + 8;
    fill_.assign(offsets_.begin(), offsets_.end() - 1);
    all_x_.resize(offsets_[nseg]);
    all_y_.resize(offsets_[nseg]);
    all_z_.resize(offsets_[nseg]);
    // With keep_pixels, each segment's points and pixels go straight into its own buffers,
    // which step 4 swaps into the results (no copy).
    const bool keep = p_.keep_pixels;
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed points and rays");
    if (keep) {
      if (pool_points_.size() < nseg) pool_points_.resize(nseg), pool_pixels_.resize(nseg);
      pts_base_.resize(nseg);
      pix_base_.resize(nseg);
      for (std::size_t s = 0; s < nseg; ++s) {
        pool_points_[s].resize(seg_count_[s] + 8);
        pool_pixels_[s].resize(seg_count_[s] + 8);
        pts_base_[s] = pool_points_[s].data()->data();
        pix_base_[s] = pool_pixels_[s].data();
      }
    }
    in_box_.assign(nseg, 0);
    const int w = range.width();
    // z = f·B / d in float, as `DepthOrDisparity` decodes disparity.
    const float fbf = static_cast<float>(fb);
    float* const* pts_base = pts_base_.data();
    // A camera without `ray_row`: each row's rays, from one `ray(u, v)` call a column, as
    // packed x y z floats (the layout `ray_row` gives).
    if constexpr (!ExposesRayRows<Camera>) ray_row_.resize(3 * cols + 24);
    for (int v = m.v0; v <= m.v1; ++v) {
      const float* row = rows_[static_cast<std::size_t>(v - g.v0)] + (m.u0 - g.u0);
      const std::uint16_t* bins = bin_.data() + static_cast<std::size_t>(v - m.v0) * cols;
      const bool row_in_box = box && v >= box->v0 && v <= box->v1;
      const float* r = nullptr;  // x, y, z of each column's ray
      if constexpr (ExposesRayRows<Camera>) {
        r = camera.ray_row(v)[m.u0].data();
      } else {
        float* o = ray_row_.data();
        for (std::size_t i = 0; i < cols; ++i) {
          const Eigen::Vector3f ray = camera.ray(m.u0 + static_cast<int>(i), v);
          o[3 * i] = ray.x(), o[3 * i + 1] = ray.y(), o[3 * i + 2] = ray.z();
        }
        r = o;
      }
      // The row's segment pixels and their points in one pass, stored straight to their
      // segments.
      const detail::SegmentSink sink{all_x_.data(),
                                     all_y_.data(),
                                     all_z_.data(),
                                     fill_.data(),
                                     offsets_.data(),
                                     keep ? pts_base : nullptr,
                                     pix_base_.data(),
                                     v * w + m.u0,
                                     in_box_.data(),
                                     row_in_box ? box->u0 - m.u0 : 1,
                                     row_in_box ? box->u1 - m.u0 : 0};
      detail::segment_scatter(bins, cols, skip, labels_.data(), row, r, fbf, sink);
    }

    // Step 4: one result per segment large enough, most pixels first.
    kept_in_box_.clear();
    std::vector<std::int32_t>& kept_in_box = kept_in_box_;
    order_.clear();
    for (std::size_t s = 0; s < nseg; ++s) {
      const std::size_t n = fill_[s] - offsets_[s];
      if (n >= static_cast<std::size_t>(p_.min_pixels)) order_.push_back(static_cast<int>(s));
    }
    std::stable_sort(order_.begin(), order_.end(),
                     [&](int a, int b) { return fill_[a] - offsets_[a] > fill_[b] - offsets_[b]; });
    // The results are recycled through spare_, so their vectors keep their capacity from call
    // to call (no allocation per segment in steady state).
    while (!segments_.empty()) {
      spare_.push_back(std::move(segments_.back()));
      segments_.pop_back();
    }
    for (int s : order_) {
      if (spare_.empty()) spare_.emplace_back();
      LiftResult& r = segments_.emplace_back(std::move(spare_.back()));
      spare_.pop_back();
      const std::size_t off = offsets_[s], np = fill_[s] - offsets_[s];
      r.pixels_used = static_cast<int>(np);
      r.pixels_valid = r.pixels_used;
      detail::summarise_soa(all_x_.data() + off, all_y_.data() + off, all_z_.data() + off, np,
                            select_, r);
      r.points.clear();
      r.pixels.clear();
      if (keep) {
        r.points.swap(pool_points_[static_cast<std::size_t>(s)]);
        r.pixels.swap(pool_pixels_[static_cast<std::size_t>(s)]);
        r.points.resize(np);  // fewer than counted when pixels had no ray
        r.pixels.resize(np);
      }
      kept_in_box.push_back(in_box_[static_cast<std::size_t>(s)]);
    }
    in_box_.swap(kept_in_box_);
  }

  // RANSAC over the V-disparity floor candidates of region g (see the file comment).
  void fit_ground(const PixelRect& g, double baseline) {
    const GroundLineParams& gp = p_.ground;
    const double min_cells = gp.min_row_fraction * g.width();
    cand_.clear();
    for (int r = 0; r < g.height(); ++r) {
      const std::int32_t* vh = vhist_.data() + static_cast<std::size_t>(r) * bins_;
      for (int b = 0; b < bins_; ++b) {
        if (vh[b] >= min_cells) {
          cand_.push_back({double(g.v0 + r), (b + 0.5) * p_.bin_width, double(vh[b])});
        }
      }
    }
    if (cand_.size() < 2) return;
    // Candidates are bin centres: a line through a floor's cells passes within a bin of each.
    // A tighter test than the floor band keeps lines from hugging a wall's foot.
    const double tol = p_.bin_width;
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    const auto next = [&state](std::size_t n) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<std::size_t>((state >> 33) % n);
    };
    const double min_slope = baseline / gp.max_camera_height;
    const double max_slope = baseline / gp.min_camera_height;
    // Pixels of the candidates within tol of the line.
    const auto support = [&](double a, double b) {
      double w = 0.0;
      for (const Candidate& c : cand_) {
        if (std::abs(c.d - (a * c.v + b)) <= tol) w += c.w;
      }
      return w;
    };
    // Rows within tol of the line (candidates are in row order; a row counts once).
    const auto rows_on = [&](double a, double b) {
      int rows = 0;
      double last_v = -1.0;
      for (const Candidate& c : cand_) {
        if (c.v != last_v && std::abs(c.d - (a * c.v + b)) <= tol) ++rows, last_v = c.v;
      }
      return rows;
    };
    double best_score = 0.0, best_a = 0.0, best_b = 0.0;
    for (int it = 0; it < gp.iterations; ++it) {
      const Candidate& p = cand_[next(cand_.size())];
      const Candidate& q = cand_[next(cand_.size())];
      if (p.v == q.v) continue;
      const double a = (q.d - p.d) / (q.v - p.v);
      if (a < min_slope || a > max_slope) continue;
      const double b = p.d - a * p.v;
      const double score = support(a, b);
      if (score > best_score) best_score = score, best_a = a, best_b = b;
    }
    if (best_score <= 0.0) return;
    // Least squares over the inliers (weighted by their pixels), then the supporting rows.
    double sw = 0, sv = 0, sd = 0, svv = 0, svd = 0;
    for (const Candidate& c : cand_) {
      if (std::abs(c.d - (best_a * c.v + best_b)) > tol) continue;
      sw += c.w, sv += c.w * c.v, sd += c.w * c.d, svv += c.w * c.v * c.v, svd += c.w * c.v * c.d;
    }
    const double det = sw * svv - sv * sv;
    double a = best_a, b = best_b;
    if (det > 1e-9 * sw * sw) {
      a = (sw * svd - sv * sd) / det;
      b = (sd - a * sv) / sw;
    }
    if (a < min_slope || a > max_slope || support(a, b) < best_score) a = best_a, b = best_b;
    const int rows = rows_on(a, b);
    if (rows >= gp.min_rows) ground_ = GroundLine{a, b, rows};
  }

  // Labels the over-threshold cells of uhist_ into 8-connected segments (labels_, seg_count_).
  void label_segments(double baseline) {
    const std::size_t cells = uhist_.size();  // with the skip bin's row, never over threshold
    labels_.assign(cells, -1);
    seg_count_.clear();
    threshold_.resize(static_cast<std::size_t>(bins_));
    for (int b = 0; b < bins_; ++b) {
      const double d = (b + 0.5) * p_.bin_width;
      threshold_[b] = static_cast<std::int32_t>(
          std::ceil(std::max<double>(p_.min_count, p_.min_height * d / baseline)));
    }
    for (int b = 0; b < bins_; ++b) {
      for (int i = 0; i < map_cols_; ++i) {
        const std::size_t c = static_cast<std::size_t>(b) * map_cols_ + i;
        if (labels_[c] >= 0 || uhist_[c] < threshold_[b]) continue;
        const std::int32_t id = static_cast<std::int32_t>(seg_count_.size());
        std::size_t count = 0;
        stack_.clear();
        stack_.push_back(static_cast<std::int32_t>(c));
        labels_[c] = id;
        while (!stack_.empty()) {
          const std::int32_t cell = stack_.back();
          stack_.pop_back();
          count += static_cast<std::size_t>(uhist_[static_cast<std::size_t>(cell)]);
          const int cb = cell / map_cols_, ci = cell % map_cols_;
          for (int db = -1; db <= 1; ++db) {
            const int nb = cb + db;
            if (nb < 0 || nb >= bins_) continue;
            for (int di = -1; di <= 1; ++di) {
              const int ni = ci + di;
              if (ni < 0 || ni >= map_cols_) continue;
              const std::size_t n = static_cast<std::size_t>(nb) * map_cols_ + ni;
              if (labels_[n] >= 0 || uhist_[n] < threshold_[nb]) continue;
              labels_[n] = id;
              stack_.push_back(static_cast<std::int32_t>(n));
            }
          }
        }
        seg_count_.push_back(count);
      }
    }
  }

  struct Candidate {
    double v, d, w;
  };

  UDisparityParams p_;
  int bins_ = 0;
  int map_cols_ = 0, map_u0_ = 0;
  std::optional<GroundLine> ground_;
  std::vector<float> disp_;         // decoded disparity of region g (not for float disparity)
  std::vector<const float*> rows_;  // each row of region g: disp_'s or the input's
  std::vector<std::uint16_t> bin_;  // pass 2's bin of each pixel of region m (bins_: none)
  std::vector<float> ray_row_;      // pass 3's row of rays for a camera without `ray_row`
  std::vector<std::int32_t> vrow_;
  // Per segment (label order): the buffers its points and pixels are written to.
  std::vector<std::vector<Eigen::Vector3f>> pool_points_;
  std::vector<std::vector<std::int32_t>> pool_pixels_;
  std::vector<float*> pts_base_;  // pool_points_'s data as packed x y z floats
  std::vector<std::int32_t*> pix_base_;
  std::vector<std::int32_t> vhist_, uhist_, labels_, threshold_, stack_, in_box_;
  std::vector<int> order_;
  std::vector<std::size_t> seg_count_, offsets_, fill_;
  std::vector<Candidate> cand_;
  std::vector<float> all_x_, all_y_, all_z_;  // segment points grouped by segment
  detail::OrderStatistics select_;
  std::vector<LiftResult> segments_, spare_;
  std::vector<std::int32_t> kept_in_box_;
};

}  // namespace moth
