#pragma once
/// \file
/// The `Lifter` concept: a 2D detection box (pixels) and a depth or disparity image of the same
/// camera → the object's 3D position, its axis-aligned 3D box and the pixels it was made of.
/// The three lifting methods of the UAV study, "Vision Based Object Detection for UAV
/// Applications" (its text names no authors and no year; its latest cited access date is June
/// 2025), section 2.3, are models: `MadLifter` (YOLO-MAD, eqs. 1–2, moth/sensor/mad_lifter.hpp)
/// and `UDisparityLifter` (YOLO & U-disparity, and U-disparity alone through its
/// `obstacles`, moth/sensor/u_disparity.hpp).
///
/// Frames and units: results are in the camera's optical frame (x right, y down, z forward),
/// metres. Pixels follow `CameraModel`: integer coordinates are pixel centres; a box covers
/// the pixels whose centres (u, v) satisfy x1 ≤ u ≤ x2 and y1 ≤ v ≤ y2 (so (0, 0, w − 1,
/// h − 1) is the whole image), clipped to the image.
///
/// Inputs are `DepthOrDisparity`s, views that say what their pixels measure: z-depth (`float`, or
/// `uint16_t` with a scale such as 0.001 m per unit) or disparity (`float` pixels, with the
/// rig's baseline and focal length). Depth values that are 0, negative, NaN or infinite and
/// disparities ≤ 0 or NaN are invalid and skipped.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "moth/core/assert.hpp"
#include "moth/core/box.hpp"
#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"
#include "moth/core/simd.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/disparity.hpp"

namespace moth {

/// What a `DepthOrDisparity`'s pixels measure.
enum class DepthOrDisparityKind : std::uint8_t {
  kDepthFloat,      ///< `float` z-depth × `metres_per_unit`.
  kDepthU16,        ///< `uint16_t` z-depth × `metres_per_unit` (0 = none).
  kDisparityFloat,  ///< `float` disparity, pixels, with a `StereoRig`.
};

/// A non-owning view of a depth or disparity image and how to read it (see the file comment).
/// Cheap to copy; the pixels must outlive it.
class DepthOrDisparity {
 public:
  /// z-depth in `float`, `metres_per_unit` metres per unit (1 for metres). Throws
  /// `InvalidArgument` for a scale that is not finite and > 0.
  [[nodiscard]] static DepthOrDisparity depth(ImageView<const float> z,
                                              double metres_per_unit = 1.0) {
    require_positive("DepthOrDisparity::depth: metres_per_unit", metres_per_unit);
    DepthOrDisparity r(DepthOrDisparityKind::kDepthFloat, z.width(), z.height());
    r.f32_ = z;
    r.scale_ = static_cast<float>(metres_per_unit);
    return r;
  }
  /// z-depth in `uint16_t`, `metres_per_unit` metres per unit (no default: 0.001 for
  /// millimetres, 0.0002 for some sensors). Throws `InvalidArgument` for a bad scale.
  [[nodiscard]] static DepthOrDisparity depth(ImageView<const std::uint16_t> z,
                                              double metres_per_unit) {
    require_positive("DepthOrDisparity::depth: metres_per_unit", metres_per_unit);
    DepthOrDisparity r(DepthOrDisparityKind::kDepthU16, z.width(), z.height());
    r.u16_ = z;
    r.scale_ = static_cast<float>(metres_per_unit);
    return r;
  }
  /// Disparity in pixels of the rectified rig `rig`. Throws `InvalidArgument` for a bad rig.
  [[nodiscard]] static DepthOrDisparity disparity(ImageView<const float> d, const StereoRig& rig) {
    rig.validate();
    DepthOrDisparity r(DepthOrDisparityKind::kDisparityFloat, d.width(), d.height());
    r.f32_ = d;
    r.rig_ = rig;
    r.scale_ = static_cast<float>(rig.fb());
    return r;
  }

  [[nodiscard]] DepthOrDisparityKind kind() const noexcept { return kind_; }
  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  /// The rig of a disparity image (unset for depth images).
  [[nodiscard]] std::optional<StereoRig> rig() const noexcept {
    return kind_ == DepthOrDisparityKind::kDisparityFloat ? std::optional<StereoRig>(rig_)
                                                          : std::nullopt;
  }

  /// Calls `f(view, decode)` with the typed view and a decoder `float decode(pixel)` giving the
  /// z-depth in metres, or 0 for an invalid pixel; the kind is dispatched once, so `f`'s loops
  /// run on one pixel type.
  template <class F>
  decltype(auto) visit(F&& f) const {
    constexpr float kMax = std::numeric_limits<float>::max();
    const float s = scale_;
    switch (kind_) {
      case DepthOrDisparityKind::kDepthU16:
        return f(u16_, [s](std::uint16_t raw) { return static_cast<float>(raw) * s; });
      case DepthOrDisparityKind::kDisparityFloat:
        return f(f32_, [s](float d) {
          const float z = s / d;  // d ≤ 0 gives ≤ 0 or -inf, NaN stays NaN: all rejected
          return d > 0.0f && z <= kMax ? z : 0.0f;
        });
      case DepthOrDisparityKind::kDepthFloat:
      default:
        return f(f32_, [s](float raw) {
          const float z = raw * s;
          return z > 0.0f && z <= kMax ? z : 0.0f;
        });
    }
  }

  /// As `visit`, with a decoder giving disparity in pixels of a rig with `f·B` = `fb`
  /// (pixel·metres), or 0 for an invalid pixel: a disparity image's own values when its rig has
  /// the same `f·B` (no round trip through depth), `fb / z` otherwise.
  template <class F>
  decltype(auto) visit_disparity(double fb, F&& f) const {
    constexpr float kMax = std::numeric_limits<float>::max();
    if (kind_ == DepthOrDisparityKind::kDisparityFloat && fb == rig_.fb()) {
      return f(f32_, [](float d) { return d > 0.0f && d <= kMax ? d : 0.0f; });
    }
    const float target = static_cast<float>(fb);
    return visit([&](const auto& view, const auto& decode) {
      return f(view, [decode, target](auto raw) {
        const float z = decode(raw);
        return z > 0.0f ? target / z : 0.0f;
      });
    });
  }

  /// z-depth (metres) at pixel (u, v), 0 when invalid (a convenience; loops use `visit`).
  [[nodiscard]] float depth_at(int u, int v) const {
    return visit([u, v](const auto& view, const auto& decode) { return decode(view(u, v)); });
  }

 private:
  DepthOrDisparity(DepthOrDisparityKind kind, int width, int height)
      : kind_(kind), width_(width), height_(height) {}

  DepthOrDisparityKind kind_ = DepthOrDisparityKind::kDepthFloat;
  int width_ = 0;
  int height_ = 0;
  ImageView<const float> f32_;
  ImageView<const std::uint16_t> u16_;
  StereoRig rig_{};
  float scale_ = 1.0f;  // metres per unit, or f·B for disparity
};

/// One lifted object, camera frame (x right, y down, z forward), metres.
struct LiftResult {
  /// Per-axis median of the kept points (robust to the box's background and stragglers).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Axis-aligned extent of the kept points in the camera frame (`yaw` = 0).
  Box3 box;
  /// Sample covariance of the kept points about their mean, metres² (their spread; a front end
  /// turns it into a measurement covariance).
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  int pixels_valid = 0;  ///< Pixels of the (clipped) box with a valid depth.
  int pixels_used = 0;   ///< Pixels kept as the object's (= `points.size()` when stored).
  /// Row-major indices `v · width + u` of the kept pixels (empty unless the lifter stores them).
  std::vector<std::int32_t> pixels;
  /// The kept pixels' points, camera frame, in the order of `pixels` (stored with them).
  std::vector<Eigen::Vector3f> points;
};

/// A lifter for camera model `Camera`. Required, for `L& l`:
/// `l.lift(const Box2& box, const DepthOrDisparity& range, const Camera& camera)` →
/// `std::optional<LiftResult>`: nullopt is the documented empty result (the box is outside the
/// image or empty after clipping, holds no valid depth, or the method finds no object in it);
/// throws `InvalidArgument` when the range image's size differs from the camera's or the box has
/// non-finite coordinates. `lift` may reuse scratch buffers (hence non-const).
template <class L, class Camera>
concept Lifter = CameraModel<Camera> &&
    requires(L& l, const Box2& box, const DepthOrDisparity& range, const Camera& camera) {
  { l.lift(box, range, camera) } -> std::convertible_to<std::optional<LiftResult>>;
};

/// A box clipped to an image: the inclusive pixel ranges [u0, u1] × [v0, v1].
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
  [[nodiscard]] bool empty() const noexcept { return u1 < u0 || v1 < v0; }
  [[nodiscard]] int width() const noexcept { return empty() ? 0 : u1 - u0 + 1; }
  [[nodiscard]] int height() const noexcept { return empty() ? 0 : v1 - v0 + 1; }
};

/// The pixels of `box` (centres inside it, see the file comment) inside a `width × height`
/// image; empty when none. Throws `InvalidArgument` for non-finite coordinates.
[[nodiscard]] inline PixelRect clip_box(const Box2& box, int width, int height) {
  if (!box.all_finite()) {
    raise_invalid("clip_box: box (", box.min.x(), ", ", box.min.y(), ", ", box.max.x(), ", ",
                  box.max.y(), ") has a non-finite coordinate");
  }
  PixelRect r;
  // Clamp before converting, so far-away boxes cannot overflow int.
  const auto lo = [](double x, int n) {
    return static_cast<int>(std::clamp(std::ceil(x), -1.0, double(n)));
  };
  const auto hi = [](double x, int n) {
    return static_cast<int>(std::clamp(std::floor(x), -1.0, double(n)));
  };
  r.u0 = std::max(0, lo(box.min.x(), width));
  r.v0 = std::max(0, lo(box.min.y(), height));
  r.u1 = std::min(width - 1, hi(box.max.x(), width));
  r.v1 = std::min(height - 1, hi(box.max.y(), height));
  return r;
}

namespace detail {

/// Throws unless the range image and the camera have the same size.
template <class Camera>
void require_same_size(const char* who, const DepthOrDisparity& range, const Camera& camera) {
  if (range.width() != static_cast<int>(camera.width()) ||
      range.height() != static_cast<int>(camera.height())) {
    raise_invalid(who, ": the range image is ", range.width(), "x", range.height(),
                  " pixels but the camera is ", camera.width(), "x", camera.height());
  }
}

/// An order-preserving map of finite floats to unsigned keys (negative floats reversed, the
/// sign bit set for the rest), so an integer histogram of keys ranks the floats; `key_float` is
/// its inverse. −0 sorts just below +0, which compare equal as floats: the selected value is
/// then one of the two zeros, either of which `nth_element` could also return.
[[nodiscard]] inline std::uint32_t float_key(float f) noexcept {
  const std::uint32_t b = std::bit_cast<std::uint32_t>(f);
  return (b & 0x80000000u) != 0 ? ~b : (b | 0x80000000u);
}
[[nodiscard]] inline float key_float(std::uint32_t k) noexcept {
  return std::bit_cast<float>((k & 0x80000000u) != 0 ? (k & 0x7FFFFFFFu) : ~k);
}

/// The bracket pass of `OrderStatistics`' sampled selection: of the `n` values x_i = `v[i]`
/// (or fl(|v[i] − `centre`|) when `deviation`), counts those below `lo` and copies those in
/// [`lo`, `hi`] to `out` (in order), which must hold `n` + 8 floats. Returns {below, copied}.
inline std::pair<std::size_t, std::size_t> bracket_scalar(const float* v, std::size_t n,
                                                          bool deviation, float centre, float lo,
                                                          float hi, float* out) noexcept {
  std::size_t below = 0, c = 0;
  for (std::size_t i = 0; i < n; ++i) {  // compacted without a branch
    const float x = deviation ? std::abs(v[i] - centre) : v[i];
    out[c] = x;
    below += static_cast<std::size_t>(x < lo);
    c += static_cast<std::size_t>(x >= lo) & static_cast<std::size_t>(x <= hi);
  }
  return {below, c};
}

#ifdef MOTH_SIMD_AVX2
/// For AVX2 packing: row m lists the set lanes of the 8-bit mask m in order (the rest 0), the
/// permutation that moves them to the front.
inline const std::array<std::array<std::int32_t, 8>, 256>& pack_lanes() noexcept {
  static constexpr auto kTable = [] {
    std::array<std::array<std::int32_t, 8>, 256> t{};
    for (int m = 0; m < 256; ++m) {
      int k = 0;
      for (int j = 0; j < 8; ++j) {
        if ((m >> j) & 1) t[m][k++] = j;
      }
      for (; k < 8; ++k) t[m][k] = 0;
    }
    return t;
  }();
  return kTable;
}

/// `bracket_scalar` eight values at a time: the lanes in the bracket are packed to the front
/// by a permutation looked up from their mask (the same values, in the same order).
MOTH_TARGET_AVX2 inline std::pair<std::size_t, std::size_t> bracket_avx2(
    const float* v, std::size_t n, bool deviation, float centre, float lo, float hi,
    float* out) noexcept {
  const auto& kPack = pack_lanes();
  const __m256 vlo = _mm256_set1_ps(lo), vhi = _mm256_set1_ps(hi), vc = _mm256_set1_ps(centre);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  __m256i below = _mm256_setzero_si256();
  std::size_t c = 0, i = 0;
  for (; i + 8 <= n; i += 8) {
    __m256 x = _mm256_loadu_ps(v + i);
    if (deviation) x = _mm256_and_ps(_mm256_sub_ps(x, vc), abs_mask);
    const __m256 under = _mm256_cmp_ps(x, vlo, _CMP_LT_OQ);
    below = _mm256_sub_epi32(below, _mm256_castps_si256(under));  // −(−1) per lane below
    const __m256 in = _mm256_and_ps(_mm256_cmp_ps(x, vlo, _CMP_GE_OQ),
                                    _mm256_cmp_ps(x, vhi, _CMP_LE_OQ));
    const int mask = _mm256_movemask_ps(in);
    const __m256i perm =
        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kPack[static_cast<std::size_t>(mask)].data()));
    _mm256_storeu_ps(out + c, _mm256_permutevar8x32_ps(x, perm));
    c += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
  }
  alignas(32) std::int32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), below);
  std::size_t b = 0;
  for (const std::int32_t l : lanes) b += static_cast<std::size_t>(l);
  const auto [tb, tc] = bracket_scalar(v + i, n - i, deviation, centre, lo, hi, out + c);
  return {b + tb, c + tc};
}
#endif

/// `bracket_scalar` with the fastest kernel available.
inline std::pair<std::size_t, std::size_t> bracket(const float* v, std::size_t n, bool deviation,
                                                   float centre, float lo, float hi,
                                                   float* out) noexcept {
#ifdef MOTH_SIMD_AVX2
  // Lane counts are 32-bit: at most 2^31 − 1 values below per lane.
  if (n < (std::size_t{1} << 31) && simd_isa_available(SimdIsa::kAvx2)) {
    return bracket_avx2(v, n, deviation, centre, lo, hi, out);
  }
#endif
  return bracket_scalar(v, n, deviation, centre, lo, hi, out);
}

/// Exact order statistics of float arrays by radix selection, with reused scratch (one object
/// per thread). Each level keys the candidates, histograms them into at most `kBins` bins over
/// their key range, and keeps only the bin that holds the wanted ranks (or, when the two ranks
/// fall in adjacent bins, reads them off in one more pass); the key range shrinks by a factor
/// of at least kBins / 2 a level, so a 32-bit range needs at most 4 levels, each a pass whose
/// only branch (the bin filter) is well predicted, where `std::nth_element`'s partitioning
/// mispredicts on most elements. Small inputs go to `nth_element` directly. Values must be
/// finite (the lifters' are). Timings: benchmarks/README.md (bm_lifters).
class OrderStatistics {
 public:
  /// The median of `v[0, n)` (the mean of the two middle values for even `n`, in float: the
  /// same value as the sort-based definition), `n` > 0; `v` is not modified.
  [[nodiscard]] float median(const float* v, std::size_t n) {
    if (n % 2 == 1) return rank_pair(v, n, n / 2, n / 2).second;
    const auto [lower, upper] = rank_pair(v, n, n / 2 - 1, n / 2);
    return 0.5f * (lower + upper);
  }

  /// The values of ranks `k0` ≤ `k1` (0-based, `k1` ≤ `k0` + 1, `k1` < `n`) of `v[0, n)`.
  [[nodiscard]] std::pair<float, float> rank_pair(const float* v, std::size_t n, std::size_t k0,
                                                  std::size_t k1) {
    if (n <= kSmall) {
      small_.assign(v, v + n);
      std::nth_element(small_.begin(), small_.begin() + static_cast<std::ptrdiff_t>(k1),
                       small_.end());
      const float upper = small_[k1];
      if (k0 == k1) return {upper, upper};
      return {*std::max_element(small_.begin(), small_.begin() + static_cast<std::ptrdiff_t>(k1)),
              upper};
    }
    keys_.resize(n);
    std::uint32_t lo = 0xFFFFFFFFu, hi = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t k = float_key(v[i]);
      keys_[i] = k;
      lo = std::min(lo, k);
      hi = std::max(hi, k);
    }
    return levels(n, lo, hi, k0, k1);
  }

  /// The median of the `n` > 0 values `value(i)`, i in [0, n), all in [`lo`, `hi`] (finite; a
  /// range the caller already knows, e.g. from a pass it made anyway): as `median`, without
  /// storing the values first, so the first histogram level reads them directly.
  template <class ValueAt>
  [[nodiscard]] float median_by(std::size_t n, ValueAt&& value, float lo, float hi) {
    const auto key = [&value](std::size_t i) { return float_key(value(i)); };
    const std::uint32_t klo = float_key(lo), khi = float_key(hi);
    if (n % 2 == 1) return rank_pair_keys(n, key, klo, khi, n / 2, n / 2).second;
    const auto [lower, upper] = rank_pair_keys(n, key, klo, khi, n / 2 - 1, n / 2);
    return 0.5f * (lower + upper);
  }

  /// The median of `v[0, n)` (values in [`lo`, `hi`], finite), or with `deviation` the median
  /// of fl(|v[i] − `centre`|) (the MAD's; then in [`lo`, `hi`] too): the value `median_by`
  /// gives, faster on large inputs (`n` ≥ `kSampled`). Ranks of a stratified sample of
  /// `kSample` values (`kLargeSample` from `kLargeSampled` on; `sample_index`) bracket the
  /// median's ranks (the selection of Floyd and Rivest, "Expected time bounds for selection",
  /// 1975); one vectorised pass counts the values below the bracket and packs those inside it
  /// (no histogram), and only those are ranked. The bracket is checked: one that misses the
  /// ranks (rare; a matter of speed only) falls back to `median_by`, so the result is always
  /// exact.
  [[nodiscard]] float median_sampled(const float* v, std::size_t n, float lo, float hi,
                                     bool deviation = false, float centre = 0.0f) {
    const auto value = [v, deviation, centre](std::size_t i) {
      return deviation ? std::abs(v[i] - centre) : v[i];
    };
    if (n < kSampled) return median_by(n, value, lo, hi);
    const std::size_t k0 = n % 2 == 1 ? n / 2 : n / 2 - 1, k1 = n / 2;
    const auto [blo, bhi] = sample_bracket(n, value, k0, k1);
    if (kept_.size() < n + 8) kept_.resize(n + 8);
    const auto [below, c] = bracket(v, n, deviation, centre, blo, bhi, kept_.data());
    if (const auto m = median_in_bracket(kept_.data(), c, below, k0, k1)) return *m;
    return median_by(n, value, lo, hi);
  }

  /// Inputs from this size on are bracketed by a sample (`median_sampled`).
  static constexpr std::size_t kSampled = 2048;

  /// The index of `median_sampled`'s sample value i when it takes one value from each stratum
  /// of `step` values (the input's size over the sample's): i · step plus an offset in [0,
  /// step) that a Weyl sequence (the golden ratio's multiples) spreads over the stratum. A
  /// fixed offset resonates with periodic orders (a U-disparity segment's points come row by
  /// row; a row width near a multiple of the step samples one column) and the bracket misses.
  [[nodiscard]] static constexpr std::size_t sample_index(std::size_t i,
                                                          std::size_t step) noexcept {
    const std::uint64_t u = static_cast<std::uint32_t>((i + 1) * 0x9E3779B9u);
    return i * step + static_cast<std::size_t>((u * step) >> 32);
  }

 private:
  // Values [lo, hi] likely to bracket ranks k0 ≤ k1 of the n ≥ kSampled values value(i): ranks
  // of a stratified sample of s of them (`sample_index`) (kSample, or kLargeSample for n ≥
  // kLargeSampled), widened by 3.5 standard deviations of a sample quantile's rank (√s / 2).
  template <class ValueAt>
  [[nodiscard]] std::pair<float, float> sample_bracket(std::size_t n, const ValueAt& value,
                                                       std::size_t k0, std::size_t k1) {
    // The sample grows with n, as in Floyd and Rivest's selection: from kLargeSampled values on
    // (a whole-image U-disparity segment, not a lifter's box) the narrower bracket of 2048
    // samples saves more than their two selections cost (benchmarks/README.md, bm_lifters).
    const bool large = n >= kLargeSampled;
    const std::size_t s = large ? kLargeSample : kSample;
    const std::size_t delta = large ? 80 : 28;  // ≥ 3.5 · √s / 2
    const std::size_t step = n / s;
    sample_.resize(s);
    for (std::size_t i = 0; i < s; ++i) sample_[i] = value(sample_index(i, step));
    const std::size_t r0 = k0 * s / n, r1 = k1 * s / n;
    const std::size_t lo = r0 > delta ? r0 - delta : 0, hi = std::min(s - 1, r1 + delta);
    const auto first = sample_.begin();
    std::nth_element(first, first + static_cast<std::ptrdiff_t>(hi), sample_.end());
    const float top = sample_[hi];
    std::nth_element(first, first + static_cast<std::ptrdiff_t>(lo),
                     first + static_cast<std::ptrdiff_t>(hi));
    return {lo == hi ? top : sample_[lo], top};
  }
  // The median (ranks k0, k1 of n) from the `count` values `kept` inside a bracket with `below`
  // values under it; nullopt when the bracket does not hold both ranks.
  [[nodiscard]] std::optional<float> median_in_bracket(const float* kept, std::size_t count,
                                                       std::size_t below, std::size_t k0,
                                                       std::size_t k1) {
    if (below > k0 || below + count <= k1) return std::nullopt;
    const auto [a, b] = rank_pair(kept, count, k0 - below, k1 - below);
    return k0 == k1 ? b : 0.5f * (a + b);
  }
  // 256 rather than 512: the sample's two selections cost more than the wider bracket saves
  // (benchmarks/README.md, bm_lifters).
  static constexpr std::size_t kSample = 256;
  static constexpr std::size_t kLargeSample = 2048;
  static constexpr std::size_t kLargeSampled = 65536;

  // rank_pair over keys `key(i)` in [lo, hi]: the first level histograms them straight from
  // `key`, the keys of the bin holding the ranks are compacted into keys_ for the next levels.
  template <class KeyAt>
  [[nodiscard]] std::pair<float, float> rank_pair_keys(std::size_t n, const KeyAt& key,
                                                       std::uint32_t lo, std::uint32_t hi,
                                                       std::size_t k0, std::size_t k1) {
    MOTH_ASSERT(lo <= hi, "OrderStatistics: empty key range");
    if (lo == hi) return {key_float(lo), key_float(lo)};
    if (n <= kSmall) {
      keys_.resize(n);
      for (std::size_t i = 0; i < n; ++i) keys_[i] = key(i);
      std::sort(keys_.begin(), keys_.end());
      return {key_float(keys_[k0]), key_float(keys_[k1])};
    }
    if (const auto answer = level(n, key, lo, hi, k0, k1)) return *answer;
    return levels(n, lo, hi, k0, k1);
  }

  // One radix level over the `n` keys `key(i)` in [`lo`, `hi`], lo < hi, holding the ranks k0 ≤
  // k1 (equal or adjacent). It histograms them and answers when the ranks fall in different bins
  // or the ranks' bin is one key wide; otherwise it compacts that bin's keys into keys_[0, n)
  // and narrows n, lo, hi, k0 and k1 to them. `key` may read keys_ itself (compaction writes at
  // m ≤ j), so the first level (keys read from the values) and the later ones share this.
  template <class KeyAt>
  [[nodiscard]] std::optional<std::pair<float, float>> level(std::size_t& n, const KeyAt& key,
                                                             std::uint32_t& lo, std::uint32_t& hi,
                                                             std::size_t& k0, std::size_t& k1) {
    const std::uint32_t range = hi - lo;
    const int width = std::bit_width(range);
    const int shift = width > kBinBits ? width - kBinBits : 0;
    // Four interleaved histograms: runs of equal bins (depths cluster) would otherwise chain
    // each increment on the previous store.
    std::fill(hist_.begin(), hist_.end(), 0u);
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      ++hist_[(key(i) - lo) >> shift];
      ++hist_[kBins + ((key(i + 1) - lo) >> shift)];
      ++hist_[2 * kBins + ((key(i + 2) - lo) >> shift)];
      ++hist_[3 * kBins + ((key(i + 3) - lo) >> shift)];
    }
    for (; i < n; ++i) ++hist_[(key(i) - lo) >> shift];
    std::size_t b0 = 0, b = 0, before = 0;
    find_bins(k0, k1, b0, b, before);
    const std::uint32_t f1 = bin_first(lo, shift, b), l1 = bin_last(lo, hi, shift, b);
    if (b0 != b) {
      // The ranks are adjacent, so k0 is the largest key of its bin and k1 the smallest of
      // the next non-empty one: one pass finds both.
      const std::uint32_t f0 = bin_first(lo, shift, b0), l0 = bin_last(lo, hi, shift, b0);
      std::uint32_t lower = 0, upper = 0xFFFFFFFFu;
      for (std::size_t j = 0; j < n; ++j) {
        const std::uint32_t k = key(j);
        if (k - f0 <= l0 - f0) lower = std::max(lower, k);
        if (k - f1 <= l1 - f1) upper = std::min(upper, k);
      }
      return std::pair{key_float(lower), key_float(upper)};
    }
    if (shift == 0) return std::pair{key_float(f1), key_float(f1)};
    // Keep the keys of bin b; the range shrinks by 2^(kBinBits - 1) or more.
    const std::size_t count = hist_[b] + hist_[kBins + b] + hist_[2 * kBins + b] +
                              hist_[3 * kBins + b];
    if (keys_.size() < count) keys_.resize(count);
    std::size_t m = 0;
    std::uint32_t nlo = 0xFFFFFFFFu, nhi = 0;
    // A branch, not a select: the kept bin holds a small share, so it is well predicted.
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint32_t k = key(j);
      if (k - f1 <= l1 - f1) {  // f1 ≤ k ≤ l1 in one unsigned compare
        keys_[m++] = k;
        nlo = std::min(nlo, k);
        nhi = std::max(nhi, k);
      }
    }
    MOTH_ASSERT(m == count, "OrderStatistics: bin count mismatch");
    n = m;
    k0 -= before;
    k1 -= before;
    lo = nlo;
    hi = nhi;
    return std::nullopt;
  }

  // The bins holding ranks k0 (b0) and k1 (b1) of hist_ and the count before b0.
  void find_bins(std::size_t k0, std::size_t k1, std::size_t& b0, std::size_t& b1,
                 std::size_t& before) const {
    std::size_t cum = 0;
    bool found0 = false;
    for (std::size_t b = 0;; ++b) {
      MOTH_ASSERT(b < kBins, "OrderStatistics: rank beyond the histogram");
      const std::size_t c =
          hist_[b] + hist_[kBins + b] + hist_[2 * kBins + b] + hist_[3 * kBins + b];
      if (!found0 && k0 < cum + c) b0 = b, before = cum, found0 = true;
      if (k1 < cum + c) {
        b1 = b;
        return;
      }
      cum += c;
    }
  }
  [[nodiscard]] static std::uint32_t bin_first(std::uint32_t lo, int shift, std::size_t bin) {
    return lo + static_cast<std::uint32_t>(bin << shift);
  }
  [[nodiscard]] static std::uint32_t bin_last(std::uint32_t lo, std::uint32_t hi, int shift,
                                              std::size_t bin) {  // at most hi
    const std::uint64_t last =
        static_cast<std::uint64_t>(lo) + ((static_cast<std::uint64_t>(bin) + 1) << shift) - 1;
    return static_cast<std::uint32_t>(std::min<std::uint64_t>(last, hi));
  }

  // The radix levels over keys_[0, n) in [lo, hi] (see the class comment).
  [[nodiscard]] std::pair<float, float> levels(std::size_t n, std::uint32_t lo, std::uint32_t hi,
                                               std::size_t k0, std::size_t k1) {
    for (;;) {
      if (lo == hi) return {key_float(lo), key_float(lo)};
      if (n <= kSmallKeys) {
        // Cheaper than another level (clearing and scanning the histogram) at this size.
        const auto first = keys_.begin(), kth = first + static_cast<std::ptrdiff_t>(k1);
        std::nth_element(first, kth, first + static_cast<std::ptrdiff_t>(n));
        const std::uint32_t upper = *kth;
        return {k0 == k1 ? key_float(upper) : key_float_max(first, kth), key_float(upper)};
      }
      const auto key = [this](std::size_t i) { return keys_[i]; };
      if (const auto answer = level(n, key, lo, hi, k0, k1)) return *answer;
    }
  }

  static constexpr int kBinBits = 10;
  static constexpr std::size_t kBins = std::size_t{1} << kBinBits;
  static constexpr std::size_t kSmall = 192;  // below this nth_element is as fast
  static constexpr std::size_t kSmallKeys = 512;
  // The float of the largest key in [first, last), non-empty.
  template <class It>
  [[nodiscard]] static float key_float_max(It first, It last) {
    return key_float(*std::max_element(first, last));
  }
  std::vector<float> small_;
  std::vector<std::uint32_t> keys_;
  std::array<std::uint32_t, 4 * kBins> hist_{};
  std::vector<float> sample_;                  // sample_bracket's sample
  std::vector<float> kept_;                    // the values inside a bracket
};

/// Extent, covariance and per-axis medians of the `n` > 0 points (x[i], y[i], z[i]) into
/// `out`. The covariance is accumulated about the first point (float within blocks of 1024
/// points, double across them: relative error about 1e-5, a spread estimate's needs); the
/// medians and the extent are exact.
inline void summarise_soa(const float* x, const float* y, const float* z, std::size_t n,
                          OrderStatistics& select, LiftResult& out) {
  constexpr int kL = 8;  // lanes: the inner loops vectorise
  const float x0 = x[0], y0 = y[0], z0 = z[0];
  float lo[3][kL], hi[3][kL];
  for (int j = 0; j < kL; ++j) {
    lo[0][j] = hi[0][j] = x0, lo[1][j] = hi[1][j] = y0, lo[2][j] = hi[2][j] = z0;
  }
  double sum[9] = {};
  for (std::size_t b = 0; b < n; b += 1024) {
    const std::size_t e = std::min(n, b + 1024);
    float acc[9][kL] = {};
    std::size_t i = b;
    for (; i + kL <= e; i += kL) {
      for (int j = 0; j < kL; ++j) {
        const float px = x[i + j], py = y[i + j], pz = z[i + j];
        lo[0][j] = std::min(lo[0][j], px), hi[0][j] = std::max(hi[0][j], px);
        lo[1][j] = std::min(lo[1][j], py), hi[1][j] = std::max(hi[1][j], py);
        lo[2][j] = std::min(lo[2][j], pz), hi[2][j] = std::max(hi[2][j], pz);
        const float dx = px - x0, dy = py - y0, dz = pz - z0;
        acc[0][j] += dx, acc[1][j] += dy, acc[2][j] += dz;
        acc[3][j] += dx * dx, acc[4][j] += dx * dy, acc[5][j] += dx * dz;
        acc[6][j] += dy * dy, acc[7][j] += dy * dz, acc[8][j] += dz * dz;
      }
    }
    for (; i < e; ++i) {
      const float px = x[i], py = y[i], pz = z[i];
      lo[0][0] = std::min(lo[0][0], px), hi[0][0] = std::max(hi[0][0], px);
      lo[1][0] = std::min(lo[1][0], py), hi[1][0] = std::max(hi[1][0], py);
      lo[2][0] = std::min(lo[2][0], pz), hi[2][0] = std::max(hi[2][0], pz);
      const float dx = px - x0, dy = py - y0, dz = pz - z0;
      acc[0][0] += dx, acc[1][0] += dy, acc[2][0] += dz;
      acc[3][0] += dx * dx, acc[4][0] += dx * dy, acc[5][0] += dx * dz;
      acc[6][0] += dy * dy, acc[7][0] += dy * dz, acc[8][0] += dz * dz;
    }
    for (int k = 0; k < 9; ++k) {
      for (int j = 0; j < kL; ++j) sum[k] += static_cast<double>(acc[k][j]);
    }
  }
  Eigen::Vector3f l, h;
  for (int a = 0; a < 3; ++a) {
    l[a] = *std::min_element(lo[a], lo[a] + kL);
    h[a] = *std::max_element(hi[a], hi[a] + kL);
  }
  const double inv = 1.0 / static_cast<double>(n);
  const Eigen::Vector3d m(sum[0] * inv, sum[1] * inv, sum[2] * inv);
  Eigen::Matrix3d c;
  c << sum[3], sum[4], sum[5], sum[4], sum[6], sum[7], sum[5], sum[7], sum[8];
  out.spread = c * inv - m * m.transpose();
  for (int a = 0; a < 3; ++a) out.spread(a, a) = std::max(0.0, out.spread(a, a));
  const float* axis[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) out.position[a] = select.median_sampled(axis[a], n, l[a], h[a]);
  const Eigen::Vector3d ld = l.cast<double>(), hd = h.cast<double>();
  out.box = Box3{0.5 * (ld + hd), hd - ld, 0.0};
}

/// Per-axis median, extent and covariance of `points` (at least one) into `out` (as
/// `summarise_soa`, from an array of points).
inline void summarise_points(std::span<const Eigen::Vector3f> points, OrderStatistics& select,
                             LiftResult& out) {
  const std::size_t n = points.size();
  Eigen::Vector3f lo = points.front(), hi = points.front();
  const Eigen::Vector3f p0 = points.front();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    const Eigen::Vector3d q = (p - p0).cast<double>();
    sum += q;
    sq.noalias() += q * q.transpose();
  }
  const Eigen::Vector3d mean = sum / double(n);
  out.spread = sq / double(n) - mean * mean.transpose();
  out.spread = 0.5 * (out.spread + out.spread.transpose());
  for (int a = 0; a < 3; ++a) out.spread(a, a) = std::max(0.0, out.spread(a, a));
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3f* pts = points.data();
    out.position[a] =
        select.median_by(n, [pts, a](std::size_t i) { return pts[i][a]; }, lo[a], hi[a]);
  }
  const Eigen::Vector3d l = lo.cast<double>(), h = hi.cast<double>();
  out.box = Box3{0.5 * (l + h), h - l, 0.0};
}

}  // namespace detail
}  // namespace moth
