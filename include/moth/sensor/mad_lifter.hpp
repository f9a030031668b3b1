#pragma once
/// \file
/// `MadLifter`: YOLO-MAD, the 3D lift of the UAV study, "Vision Based Object Detection for UAV
/// Applications" (its text names no authors and no year; its latest cited access date is June
/// 2025), section 2.3.2, eqs. 1–2, a `Lifter`. For the valid depths d_i of a 2D box's pixels
/// (z-depth, metres; from a disparity image z = f·B/d):
///
///   d̃   = median(d_i)
///   MAD = median(|d_i − d̃|)                              (eq. 1)
///   S   = {d_i : d̃ − n·MAD ≤ d_i ≤ d̃ + n·MAD}           (eq. 2; n = 15 in the study)
///
/// The pixels in S are the object's (the study's hypothesis: more than half of the box's pixels
/// are the object, so the median is the object's depth). They are back-projected along the
/// camera's rays; the position is the per-axis median of those points and the 3D box their
/// axis-aligned extent, in the camera frame (x right, y down, z forward), metres.
///
/// Medians of an even count are the mean of the two middle values. With MAD = 0 (more than half
/// of the depths equal) S holds only the depths equal to the median, as the equations say;
/// `MadLifterParams::min_band` widens the band for quantised depth if wanted (0 by default:
/// exactly the study's rule). `MadLifterParams::near_surface` (off by default) first drops the
/// depths beyond the box's near surface (moth/sensor/near_surface.hpp), for objects that fill
/// only about half of their box.
///
/// A kept pixel's point is (ray_x · s, ray_y · s, z) with s = z / ray_z for the camera's ray
/// through it, so its z is the depth itself. For a camera that reports a distortion-free
/// pinhole (`ReportsLinearPinhole`, e.g. `PinholeCamera` with zero distortion) it is computed in
/// closed form instead, (z · a_u, z · b_v, z) with a_u = (u − cx)/fx and b_v = (v − cy)/fy
/// evaluated in double and rounded to float: the same point up to float rounding (a few ulps;
/// tested against the ray-table path), without reading the camera's ray table.
///
/// Implementation, exact: the box's depths are decoded once in row order, the valid ones packed
/// (an AVX2 kernel where the processor has it); every median (depth, MAD, the kept points' x,
/// y, z) is `detail::OrderStatistics::median_sampled`, a sample-bracketed selection that ranks
/// only the values near the median and always returns the exact value; eq. 2's test runs on
/// the decoded row, vectorised, and only the kept pixels' rays are read. Checked against a
/// sort-based reference on random images
/// (tests/sensor/test_mad_lifter.cpp). Timings: benchmarks/README.md (bm_lifters).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "moth/core/box.hpp"
#include "moth/core/error.hpp"
#include "moth/core/simd.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/lifter.hpp"
#include "moth/sensor/near_surface.hpp"

namespace moth {

namespace detail {

/// Eq. 2's test over `n` decoded depths `z` (0 = invalid) of one box row: packs the columns
/// `u0 + i` of the depths with z > 0 and |z − `median`| ≤ `band` to `us` and the depths to `zs`
/// (in order; each holds `n` + 8). Returns how many.
inline std::size_t pack_band_scalar(const float* z, std::size_t n, float median, float band,
                                    std::int32_t u0, std::int32_t* us, float* zs) noexcept {
  std::size_t c = 0;
  for (std::size_t i = 0; i < n; ++i) {  // compacted without a branch
    const float d = z[i];
    us[c] = u0 + static_cast<std::int32_t>(i), zs[c] = d;
    c += static_cast<std::size_t>(d > 0.0f) & static_cast<std::size_t>(std::abs(d - median) <= band);
  }
  return c;
}

#ifdef MOTH_SIMD_AVX2
/// Eq. 2's test on eight depths `d`: the lanes with d > 0 and |d − `median`| ≤ `band` as a
/// movemask (bit k = lane k).
MOTH_TARGET_AVX2 inline int band_mask_avx2(__m256 d, __m256 median, __m256 band) noexcept {
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  const __m256 dev = _mm256_and_ps(_mm256_sub_ps(d, median), abs_mask);
  const __m256 in = _mm256_and_ps(_mm256_cmp_ps(d, _mm256_setzero_ps(), _CMP_GT_OQ),
                                  _mm256_cmp_ps(dev, band, _CMP_LE_OQ));
  return _mm256_movemask_ps(in);
}

/// The left-pack permutation of `mask`'s lanes (`pack_lanes()` row `mask`).
MOTH_TARGET_AVX2 inline __m256i pack_permutation_avx2(
    const std::array<std::array<std::int32_t, 8>, 256>& lanes, int mask) noexcept {
  const std::int32_t* row = lanes[static_cast<std::size_t>(mask)].data();
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row));
}

/// `pack_band_scalar` eight depths at a time (the same columns and depths).
MOTH_TARGET_AVX2 inline std::size_t pack_band_avx2(const float* z, std::size_t n, float median,
                                                   float band, std::int32_t u0,
                                                   std::int32_t* us, float* zs) noexcept {
  const auto& lanes = pack_lanes();
  const __m256 vm = _mm256_set1_ps(median), vb = _mm256_set1_ps(band);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t c = 0, i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 d = _mm256_loadu_ps(z + i);
    const int mask = band_mask_avx2(d, vm, vb);
    const __m256i perm = pack_permutation_avx2(lanes, mask);
    const __m256i u = _mm256_add_epi32(_mm256_set1_epi32(u0 + static_cast<std::int32_t>(i)), iota);
    _mm256_storeu_ps(zs + c, _mm256_permutevar8x32_ps(d, perm));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(us + c), _mm256_permutevar8x32_epi32(u, perm));
    c += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
  }
  return c + pack_band_scalar(z + i, n - i, median, band, u0 + static_cast<std::int32_t>(i),
                              us + c, zs + c);
}
#endif

/// Eq. 2's test over one box row with the points in closed form (a distortion-free pinhole):
/// of the `n` decoded depths `z` (0 = invalid), those with z > 0 and |z − `median`| ≤ `band`
/// are packed in order as xs = fl(z · `a`[i]), ys = fl(z · `b`), zs = z and, with `kCols`, their
/// indices i to `cols`. Each output holds `n` + 8. Returns how many.
template <bool kCols>
inline std::size_t pack_band_linear_scalar(const float* z, const float* a, float b, std::size_t n,
                                           float median, float band, std::int32_t* cols,
                                           float* xs, float* ys, float* zs) noexcept {
  std::size_t c = 0;
  for (std::size_t i = 0; i < n; ++i) {  // compacted without a branch
    const float d = z[i];
    xs[c] = d * a[i], ys[c] = d * b, zs[c] = d;
    if constexpr (kCols) cols[c] = static_cast<std::int32_t>(i);
    c += static_cast<std::size_t>(d > 0.0f) & static_cast<std::size_t>(std::abs(d - median) <= band);
  }
  return c;
}

#ifdef MOTH_SIMD_AVX2
/// `pack_band_linear_scalar` eight depths at a time (the same values: one multiply each).
template <bool kCols>
MOTH_TARGET_AVX2 inline std::size_t pack_band_linear_avx2(const float* z, const float* a, float b,
                                                          std::size_t n, float median, float band,
                                                          std::int32_t* cols, float* xs,
                                                          float* ys, float* zs) noexcept {
  const auto& lanes = pack_lanes();
  const __m256 vm = _mm256_set1_ps(median), vb = _mm256_set1_ps(band);
  const __m256 vy = _mm256_set1_ps(b);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t c = 0, i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 d = _mm256_loadu_ps(z + i);
    const int mask = band_mask_avx2(d, vm, vb);
    const __m256i perm = pack_permutation_avx2(lanes, mask);
    const __m256 x = _mm256_mul_ps(d, _mm256_loadu_ps(a + i)), y = _mm256_mul_ps(d, vy);
    _mm256_storeu_ps(xs + c, _mm256_permutevar8x32_ps(x, perm));
    _mm256_storeu_ps(ys + c, _mm256_permutevar8x32_ps(y, perm));
    _mm256_storeu_ps(zs + c, _mm256_permutevar8x32_ps(d, perm));
    if constexpr (kCols) {
      const __m256i u = _mm256_add_epi32(_mm256_set1_epi32(static_cast<std::int32_t>(i)), iota);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(cols + c), _mm256_permutevar8x32_epi32(u, perm));
    }
    c += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
  }
  const std::size_t t = pack_band_linear_scalar<kCols>(z + i, a + i, b, n - i, median, band,
                                                       kCols ? cols + c : cols, xs + c, ys + c,
                                                       zs + c);
  if constexpr (kCols) {
    for (std::size_t j = c; j < c + t; ++j) cols[j] += static_cast<std::int32_t>(i);
  }
  return c + t;
}
#endif

/// `pack_band_linear_scalar` with the fastest kernel available.
template <bool kCols>
inline std::size_t pack_band_linear(const float* z, const float* a, float b, std::size_t n,
                                    float median, float band, std::int32_t* cols, float* xs,
                                    float* ys, float* zs) noexcept {
#ifdef MOTH_SIMD_AVX2
  if (simd_isa_available(SimdIsa::kAvx2)) {
    return pack_band_linear_avx2<kCols>(z, a, b, n, median, band, cols, xs, ys, zs);
  }
#endif
  return pack_band_linear_scalar<kCols>(z, a, b, n, median, band, cols, xs, ys, zs);
}

/// `pack_band_scalar` with the fastest kernel available.
inline std::size_t pack_band(const float* z, std::size_t n, float median, float band,
                             std::int32_t u0, std::int32_t* us, float* zs) noexcept {
#ifdef MOTH_SIMD_AVX2
  if (simd_isa_available(SimdIsa::kAvx2)) return pack_band_avx2(z, n, median, band, u0, us, zs);
#endif
  return pack_band_scalar(z, n, median, band, u0, us, zs);
}

}  // namespace detail

/// Parameters of `MadLifter`.
struct MadLifterParams {
  double n = 15.0;        ///< Band half-width in MADs (the study's n = 15), in (0, 1e6].
  double min_band = 0.0;  ///< Smallest band half-width, metres, in [0, 100]; 0 = eq. 2 exactly.
  int min_pixels = 1;     ///< Fewer kept pixels give the empty result; in [1, 1e8].
  /// Every k-th column and row of the box is read, in [1, 64]; 1 = every pixel (the study).
  int pixel_stride = 1;
  bool keep_pixels = true;  ///< Fill `LiftResult::pixels` and `points`.
  /// Before eqs. 1–2, drop the box's depths beyond its near surface (`near_surface_limit`,
  /// moth/sensor/near_surface.hpp, with this `n`): the floor or wall behind an object that
  /// fills only about half of its box (a walking person), which eq. 2's band keeps otherwise.
  /// Off by default: the study's lift.
  bool near_surface = false;

  /// Throws `InvalidArgument` naming the first field out of range.
  void validate() const {
    if (!(n > 0.0 && n <= 1e6)) raise_invalid("MadLifterParams.n = ", n, " must be in (0, 1e6]");
    require_in_range("MadLifterParams.min_band", min_band, 0.0, 100.0);
    require_in_range("MadLifterParams.min_pixels", min_pixels, 1, 100000000);
    require_in_range("MadLifterParams.pixel_stride", pixel_stride, 1, 64);
  }
};

/// YOLO-MAD (see the file comment). Holds scratch buffers: one lifter per thread.
class MadLifter {
 public:
  /// Validates `params` (throws `InvalidArgument`).
  explicit MadLifter(MadLifterParams params = {}) : p_(params) { p_.validate(); }

  [[nodiscard]] const MadLifterParams& params() const noexcept { return p_; }

  /// Lifts `box` (see `Lifter` for the empty result and the errors).
  template <CameraModel Camera>
  [[nodiscard]] std::optional<LiftResult> lift(const Box2& box, const DepthOrDisparity& range,
                                               const Camera& camera) {
    LiftResult out;
    if (!lift_into(box, range, camera, out)) return std::nullopt;
    return out;
  }

  /// As `lift`, into `out` (its vectors' capacity is reused); false for the empty result, with
  /// `out` then unspecified.
  template <CameraModel Camera>
  bool lift_into(const Box2& box, const DepthOrDisparity& range, const Camera& camera,
                 LiftResult& out) {
    detail::require_same_size("MadLifter::lift", range, camera);
    const PixelRect r = clip_box(box, range.width(), range.height());
    out.pixels_valid = out.pixels_used = 0;
    const auto empty = [&out] {
      out.pixels.clear();
      out.points.clear();
      return false;
    };
    if (r.empty()) return empty();
    const int step = p_.pixel_stride, w = range.width();
    const std::size_t cols = static_cast<std::size_t>((r.width() + step - 1) / step);
    const std::size_t rows = static_cast<std::size_t>((r.height() + step - 1) / step);
    const std::size_t area = cols * rows;
    if (depth_.size() < area + 8) {  // grown only: no per-call initialisation (8: SIMD slack)
      depth_.resize(area + 8), dense_.resize(area);
      x_.resize(area + 8), y_.resize(area + 8), z_.resize(area + 8);
    }
    if (row_u_.size() < cols + 8) row_u_.resize(cols + 8), row_z_.resize(cols + 8);
    const bool keep = p_.keep_pixels;
    if (keep && out.points.size() < area) {  // written in place, trimmed to the kept count
      out.points.resize(area), out.pixels.resize(area);
    }
    // Pass 1: the box's depths decoded in row order (0 = invalid; a loop that vectorises),
    // then the valid ones packed by the bracket kernel ([smallest float > 0, largest finite]).
    range.visit([&](const auto& view, const auto& decode) {
      float* e = dense_.data();
      for (int v = r.v0; v <= r.v1; v += step) {
        const auto* row = view.row(v);
        if (step == 1) {
          for (int u = r.u0; u <= r.u1; ++u) *e++ = decode(row[u]);
        } else {
          for (int u = r.u0; u <= r.u1; u += step) *e++ = decode(row[u]);
        }
      }
    });
    std::size_t n = detail::bracket(dense_.data(), area, false, 0.0f,
                                    std::numeric_limits<float>::denorm_min(),
                                    std::numeric_limits<float>::max(), depth_.data())
                        .second;
    const std::size_t valid = n;  // before the near-surface cut: `pixels_valid`
    if (p_.near_surface && n > 1) {
      // The surface behind: its pixels become invalid (in the decoded rows pass 2 reads, and
      // in the packed depths).
      if (const std::optional<double> limit =
              near_surface_limit(std::span<const float>(depth_.data(), n), p_.n)) {
        for (std::size_t i = 0; i < area; ++i) {
          if (static_cast<double>(dense_[i]) > *limit) dense_[i] = 0.0f;
        }
        n = detail::bracket(dense_.data(), area, false, 0.0f, std::numeric_limits<float>::denorm_min(),
                            std::numeric_limits<float>::max(), depth_.data())
                .second;
      }
    }
    // Their range, in lanes (a single min/max chain would bound the loop by its latency).
    float lo = std::numeric_limits<float>::infinity(), hi = 0.0f;
    {
      constexpr int kL = 8;
      float l[kL], h[kL];
      std::fill(l, l + kL, lo), std::fill(h, h + kL, hi);
      const float* d = depth_.data();
      std::size_t i = 0;
      for (; i + kL <= n; i += kL) {
        for (int j = 0; j < kL; ++j) l[j] = std::min(l[j], d[i + j]), h[j] = std::max(h[j], d[i + j]);
      }
      for (; i < n; ++i) l[0] = std::min(l[0], d[i]), h[0] = std::max(h[0], d[i]);
      lo = *std::min_element(l, l + kL), hi = *std::max_element(h, h + kL);
    }
    out.pixels_valid = static_cast<int>(valid);
    if (n == 0) return empty();

    // Eq. 1: the median, then the median of the absolute deviations, whose range follows from
    // the depths' (fl(d − m) is monotonic in d); both exact (`median_sampled`), neither copies
    // its values first.
    const float* d = depth_.data();
    const float median = select_.median_sampled(d, n, lo, hi);
    const float max_dev = std::max(hi - median, median - lo);
    const float mad = select_.median_sampled(d, n, 0.0f, max_dev, /*deviation=*/true, median);
    const float band = std::max(static_cast<float>(p_.n) * mad, static_cast<float>(p_.min_band));

    // Pass 2, eq. 2: the kept pixels, back-projected into x_, y_, z_ (z is the depth itself)
    // and, when kept, straight into `out`.
    std::size_t k = 0;
    if (const float* a_all = linear_rays(camera)) {
      // Closed form: the test, the packing and x = z·a_u, y = z·b_v in one vector pass.
      const float* a = a_all + r.u0;
      if (step != 1) {
        if (a_box_.size() < cols + 8) a_box_.resize(cols + 8);
        for (std::size_t i = 0; i < cols; ++i) a_box_[i] = a[i * static_cast<std::size_t>(step)];
        a = a_box_.data();
      }
      const float* e = dense_.data();
      for (int v = r.v0; v <= r.v1; v += step, e += cols) {
        const float b = b_[static_cast<std::size_t>(v)];
        if (!keep) {
          k += detail::pack_band_linear<false>(e, a, b, cols, median, band, nullptr, &x_[k],
                                               &y_[k], &z_[k]);
          continue;
        }
        const std::size_t m = detail::pack_band_linear<true>(e, a, b, cols, median, band,
                                                             row_u_.data(), &x_[k], &y_[k], &z_[k]);
        for (std::size_t i = 0; i < m; ++i) {
          out.points[k + i] = Eigen::Vector3f(x_[k + i], y_[k + i], z_[k + i]);
          out.pixels[k + i] = v * w + r.u0 + row_u_[i] * step;
        }
        k += m;
      }
    } else {
      float *xs = x_.data(), *ys = y_.data(), *zs = z_.data();
      Eigen::Vector3f* pts = out.points.data();
      std::int32_t* idx = out.pixels.data();
      const float* e = dense_.data();
      for (int v = r.v0; v <= r.v1; v += step, e += cols) {
        // The row's kept columns and depths, packed (a vector test, no branch per pixel) ...
        std::size_t m = 0;
        if (step == 1) {
          m = detail::pack_band(e, cols, median, band, r.u0, row_u_.data(), row_z_.data());
        } else {
          for (std::size_t i = 0; i < cols; ++i) {
            const float z = e[i];
            row_u_[m] = r.u0 + static_cast<int>(i) * step, row_z_[m] = z;
            m += z > 0.0f && std::abs(z - median) <= band ? 1 : 0;
          }
        }
        // ... then back-projected along their rays (only kept pixels' rays are read).
        for (std::size_t i = 0; i < m; ++i) {
          const int u = row_u_[i];
          const float z = row_z_[i];
          const Eigen::Vector3f ray = camera.ray(u, v);
          const bool kept = ray.z() > 0.0f;
          const float sc = z / ray.z();
          const float px = ray.x() * sc, py = ray.y() * sc;
          xs[k] = px, ys[k] = py, zs[k] = z;
          if (keep) pts[k] = Eigen::Vector3f(px, py, z), idx[k] = v * w + u;
          k += kept ? 1 : 0;
        }
      }
    }
    out.pixels_used = static_cast<int>(k);
    if (out.pixels_used < p_.min_pixels) return empty();
    detail::summarise_soa(x_.data(), y_.data(), z_.data(), k, select_, out);
    if (keep) out.points.resize(k), out.pixels.resize(k);
    return true;
  }

 private:
  // The unit-plane abscissae a_u of every column (b_v of every row in b_) when `camera`
  // reports a distortion-free pinhole, recomputed only when its map or size changes; nullptr
  // (the ray-table path) otherwise, or when a coordinate is so large (beyond 1e6, ≈ 89.99°
  // off axis) that the table's float ray could differ in more than rounding.
  template <class Camera>
  const float* linear_rays(const Camera& camera) {
    const std::optional<LinearPinhole> lin = linear_pinhole_of(camera);
    if (!lin) return nullptr;
    const int w = static_cast<int>(camera.width()), h = static_cast<int>(camera.height());
    if (!(lin_ == lin && lin_w_ == w && lin_h_ == h)) {
      lin_ = lin, lin_w_ = w, lin_h_ = h;
      a_.assign(static_cast<std::size_t>(w) + 8, 0.0f), b_.assign(static_cast<std::size_t>(h), 0.0f);
      bool ok = true;
      for (int u = 0; u < w; ++u) {
        const double a = (u - lin->cx) / lin->fx;
        ok = ok && std::abs(a) <= 1e6;
        a_[static_cast<std::size_t>(u)] = static_cast<float>(a);
      }
      for (int v = 0; v < h; ++v) {
        const double b = (v - lin->cy) / lin->fy;
        ok = ok && std::abs(b) <= 1e6;
        b_[static_cast<std::size_t>(v)] = static_cast<float>(b);
      }
      lin_ok_ = ok;
    }
    return lin_ok_ ? a_.data() : nullptr;
  }

  MadLifterParams p_;
  // Scratch, grown to the largest box seen: the box's decoded depths in row order, the valid
  // ones packed, the kept points (x, y, z).
  std::vector<float> dense_, depth_, x_, y_, z_;
  std::vector<std::int32_t> row_u_;  // one row's kept columns and their depths (row_z_)
  std::vector<float> row_z_;
  // The closed-form rays (see `linear_rays`): a_u per column (+ 8 slack), b_v per row, a box's
  // strided columns' a_u, and the map they were made for.
  std::vector<float> a_, b_, a_box_;
  std::optional<LinearPinhole> lin_;
  int lin_w_ = 0, lin_h_ = 0;
  bool lin_ok_ = false;
  detail::OrderStatistics select_;
};

}  // namespace moth
