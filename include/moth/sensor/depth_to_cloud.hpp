#pragma once
/// \file
/// Depth image → world-frame point cloud, paper 000's Algorithm 1 as a composable stage
/// (HoloLens 2 long throw / AHAT, and z-depth cameras such as Kinect, RealSense, Asus Xtion).
///
/// Per frame, `DepthToCloud::convert`:
/// 1. decodes each pixel to metres (`depth_scale` for `uint16_t` images, `float_scale` for
///    `float` images) and drops invalid pixels (0, NaN, ±inf, negative), values outside
///    [min_depth, max_depth] (on the decoded value: range or z per `encoding`) and pixels
///    without a ray;
/// 2. clusters the remaining pixels in image space (`DepthClusterer`) and drops small clusters
///    — flying pixels and noise specks — replacing the median filter and radius outlier removal
///    of the usual PCL pipeline (Algorithm 1 lines 2–4);
/// 3. back-projects the kept pixels along their precomputed rays and transforms them to the
///    world frame with `T_world_sensor` (lines 6–12, 15);
/// 4. optionally downsamples with voxel centroids on a world-aligned grid (line 13; one grid for
///    the whole frame rather than per cluster, so consecutive frames share voxels);
/// 5. optionally gives world-frame unit directions of every k-th pixel without a return, for
///    artificial endpoints (paper 000 section 5).
///
/// Every pixel is counted once: pixels = invalid + out_of_range + no_ray + clustered_out + kept.
///
/// Implementation: with clustering, steps 1 and 2 are one pass — each row is decoded (branch-free,
/// vectorised) into the clusterer's row buffer just before the clusterer consumes it, and no
/// decoded image is stored; steps 3 and 4 then walk the kept runs of the clusterer (not every
/// pixel), re-decode their values from the input image (the same expression, so the same
/// metres), back-project them with a structure-of-arrays direction table in blocks that
/// vectorise and stream them into `VoxelDownsampler::add_points`. Without clustering, a decoded
/// image is kept and its spans of kept pixels are streamed the same way.
///
/// On processors with AVX2 (`DepthToCloudParams::simd`, core/simd.hpp) the row decoding, the
/// clusterer's run marking, the back-projection and the downsampler's block kernel run as AVX2
/// code, with identical results (tested on random images against the portable code): runs of
/// eight zero pixels skip the decoding comparisons, rows without a valid pixel skip the
/// clusterer, and where the frame's points are provably inside the downsampling grid
/// (|p − t| ≤ max_depth · max |direction|) the world points go from registers straight into the
/// downsampler. Measured with `bm_depth_to_cloud` (Release, one core of a shared, loaded
/// machine, simulated HoloLens 2 frames, clustering and 5 cm / 10 cm downsampling on, minimum
/// of 5 repetitions, PCL pipeline in the same runs): AHAT 512×512 0.285–0.293 ms against PCL's
/// 5.86–5.96 ms (20.4–20.6×; the per-pixel first version 2.2–2.8 ms, 2.9×), long throw
/// 320×288 0.56 ms against 45 ms (80×). The portable code alone: AHAT 0.61 ms.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"
#include "moth/core/inline.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/core/simd.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/depth_clustering.hpp"
#include "moth/sensor/voxel_downsample.hpp"

namespace moth {

/// What a depth pixel's value measures.
enum class DepthEncoding : std::uint8_t {
  kRadial,  ///< Range along the pixel's ray (HoloLens 2 research mode).
  kZ,       ///< Distance along the optical axis (Kinect, RealSense, Asus Xtion).
};

/// Parameters of `DepthToCloud`.
struct DepthToCloudParams {
  DepthEncoding encoding = DepthEncoding::kRadial;  ///< What pixel values measure.
  double depth_scale =
      0.001;  ///< Metres per unit of `uint16_t` images (0.001 = millimetres), finite, > 0.
  double float_scale = 1.0;       ///< Metres per unit of `float` images, finite, > 0.
  float min_depth = 0.2f;         ///< Smallest kept decoded value, m, in [0, max_depth).
  float max_depth = 6.0f;         ///< Largest kept decoded value, m, finite.
  bool cluster = true;            ///< Drop small image-space clusters (flying pixels, specks).
  DepthClusterParams clustering;  ///< Used when `cluster`.
  float downsample_voxel =
      0.0f;                  ///< Voxel edge for centroid downsampling, m, in [0, 1000]; 0 = off.
  int no_return_stride = 0;  ///< ≥ 0; k > 0: pixels (u, v) with u, v multiples of k and no return
                             ///< give world-frame unit directions; 0 = off.
  /// Run the per-pixel loops as AVX2 code on processors that have it (core/simd.hpp; the
  /// results are identical, tested); false keeps the baseline (SSE2) code.
  bool simd = true;

  /// Throws `InvalidArgument` naming the first field out of its range.
  void validate() const {
    require_positive("DepthToCloudParams.depth_scale", depth_scale);
    require_positive("DepthToCloudParams.float_scale", float_scale);
    require_finite("DepthToCloudParams.max_depth", max_depth);
    require_in_range("DepthToCloudParams.min_depth", min_depth, 0.0f, std::max(0.0f, max_depth));
    if (!(max_depth > min_depth)) {
      raise_invalid("DepthToCloudParams.max_depth = ", max_depth,
                    " must be > min_depth = ", min_depth);
    }
    clustering.validate();
    require_in_range("DepthToCloudParams.downsample_voxel", downsample_voxel, 0.0f, 1000.0f);
    require_in_range("DepthToCloudParams.no_return_stride", no_return_stride, 0, 1 << 20);
  }
};

/// One converted frame.
struct DepthCloud {
  Cloud3f points;                ///< World frame, m.
  Cloud3f no_return_directions;  ///< World-frame unit vectors of sampled pixels without a return.
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();  ///< Sensor origin in the world frame, m.
  int pixels = 0;                                    ///< Pixels in the image.
  int invalid = 0;                                   ///< 0, NaN, ±inf or negative.
  int out_of_range = 0;                              ///< Valid but outside [min_depth, max_depth].
  int clustered_out = 0;  ///< In range, in a cluster smaller than `min_cluster_pixels`.
  int no_ray = 0;         ///< In range, but the camera has no ray for the pixel.
  int kept = 0;           ///< Pixels that became points (before downsampling).
};

/// Pixel types `DepthToCloud` reads: `uint16_t` (scaled by `depth_scale`) and `float` (scaled by
/// `float_scale`).
template <class T>
concept DepthPixel = std::same_as<T, std::uint16_t> || std::same_as<T, float>;

/// The depth-to-cloud stage (see the file comment) for a `CameraModel`. It precomputes one
/// direction per pixel at construction (the encoding folded in) and keeps per-frame scratch
/// buffers, so converting a frame into a reused `DepthCloud` does not allocate once sizes are
/// steady. Not thread-safe: use one instance from one thread at a time (one per camera thread).
template <CameraModel Camera>
class DepthToCloud {
 public:
  /// Validates `params` (throws `InvalidArgument`) and builds the ray table from `camera`.
  DepthToCloud(Camera camera, DepthToCloudParams params)
      : camera_(std::move(camera)), p_(params), w_(camera_.width()), h_(camera_.height()) {
    p_.validate();
    if (w_ < 0 || h_ < 0) raise_invalid("DepthToCloud: camera size ", w_, "x", h_, " is negative");
    const std::size_t n = pixel_count();
    dx_.resize(n);
    dy_.resize(n);
    dz_.resize(n);
    has_dir_.resize(n);
    for (int v = 0; v < h_; ++v) {
      for (int u = 0; u < w_; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) +
                              static_cast<std::size_t>(u);
        const Eigen::Vector3f ray = camera_.ray(u, v);
        Eigen::Vector3f d = Eigen::Vector3f::Zero();
        if (ray.allFinite() && ray.squaredNorm() > 0.5f) {
          if (p_.encoding == DepthEncoding::kRadial) {
            d = ray.normalized();
          } else if (ray.z() > 1e-6f) {  // z-depth needs a ray in front of the image plane
            d = ray / ray.z();
          }
        }
        dx_[i] = d.x(), dy_[i] = d.y(), dz_[i] = d.z();
        has_dir_[i] = d.squaredNorm() > 0.0f ? 1 : 0;
        max_dir_norm_ = std::max(max_dir_norm_, d.norm());
      }
    }
    row_has_all_rays_.assign(static_cast<std::size_t>(h_), 1);
    for (std::size_t i = 0; i < n; ++i)
      if (has_dir_[i] == 0) row_has_all_rays_[i / static_cast<std::size_t>(w_)] = 0;
    if (!p_.cluster) metres_ = Image<float>(w_, h_, 0.0f);  // the clustered path decodes row by row
  }

  /// The camera model.
  [[nodiscard]] const Camera& camera() const noexcept { return camera_; }
  /// The parameters.
  [[nodiscard]] const DepthToCloudParams& params() const noexcept { return p_; }
  /// Cluster labels of the last frame (see `DepthClusterer::label`); empty before the first
  /// clustered frame.
  [[nodiscard]] const Image<std::int32_t>& labels() const noexcept { return clusterer_.labels(); }

  /// Converts `depth` (exactly `camera().width() × camera().height()`) seen from
  /// `T_world_sensor` into `out`, replacing its contents (capacity is reused). Throws
  /// `InvalidArgument` for a wrong image size (naming both sizes), a non-finite or non-rigid
  /// pose, or — when at least 100 valid pixels exist and more than half of them exceed
  /// 10 × max_depth — a likely unit mismatch (naming the likely unit and the scale to set);
  /// `out` is unchanged when it throws. An empty or all-invalid image gives an empty cloud.
  template <class T>
  requires DepthPixel<T>
  void convert(ImageView<const T> depth, const Rigid3d& T_world_sensor, DepthCloud& out) {
#ifdef MOTH_SIMD_AVX2
    if (p_.simd && simd_isa_available(SimdIsa::kAvx2)) {
      convert_avx2(depth, T_world_sensor, out);
      return;
    }
#endif
    convert_impl<SimdIsa::kScalar>(depth, T_world_sensor, out);
  }

  /// Converts one frame into a new `DepthCloud` (allocates; prefer `convert` with a reused
  /// output per frame).
  template <class T>
  requires DepthPixel<T>
  [[nodiscard]] DepthCloud operator()(ImageView<const T> depth, const Rigid3d& T_world_sensor) {
    DepthCloud out;
    convert(depth, T_world_sensor, out);
    return out;
  }

 private:
#ifdef MOTH_SIMD_AVX2
  // The same code compiled for AVX2: `convert_impl` and the loops it calls are forced inline, so
  // the compiler vectorises them eight floats wide here (and four wide in the baseline copy).
  template <class T>
  MOTH_TARGET_AVX2 void convert_avx2(ImageView<const T> depth, const Rigid3d& T_world_sensor,
                                     DepthCloud& out) {
    convert_impl<SimdIsa::kAvx2>(depth, T_world_sensor, out);
  }
#endif

  // Isa = kAvx2 only from convert_avx2: the downsampler's AVX2 block kernel.
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE void convert_impl(ImageView<const T> depth, const Rigid3d& T_world_sensor,
                                       DepthCloud& out) {
    if (depth.width() != w_ || depth.height() != h_) {
      raise_invalid("DepthToCloud: depth image is ", depth.width(), "x", depth.height(),
                    " but the camera is ", w_, "x", h_);
    }
    require_valid_rigid("DepthToCloud: T_world_sensor", T_world_sensor);
    constexpr bool kIsFloat = std::is_same_v<T, float>;
    const float scale = static_cast<float>(kIsFloat ? p_.float_scale : p_.depth_scale);
    // Pass 1: decode (+ clustering, fed row by row as the rows are decoded).
    const Counts c = p_.cluster ? decode_and_cluster<Isa>(depth, scale) : decode<Isa>(depth, scale);
    const long long valid = static_cast<long long>(pixel_count()) - c.invalid;
    // Values beyond 10 × max_depth are out of range: they are counted (a pass of its own) only
    // when more than half of the valid values are out of range.
    if (valid >= 100 && 2 * c.out_of_range > valid) {
      const long long huge = count_huge<Isa>(depth, scale);
      if (2 * huge > valid) unit_mismatch(depth, scale, kIsFloat, huge, valid);
    }

    out.points.clear();
    out.no_return_directions.clear();
    out.origin = T_world_sensor.translation().cast<float>();
    out.pixels = static_cast<int>(pixel_count());
    out.invalid = static_cast<int>(c.invalid);
    out.out_of_range = static_cast<int>(c.out_of_range);
    out.no_ray = static_cast<int>(c.no_ray);
    out.clustered_out = 0;
    out.kept = 0;
    if (pixel_count() == 0) return;

    const Eigen::Matrix3f R = T_world_sensor.linear().cast<float>();
    const Eigen::Vector3f t = T_world_sensor.translation().cast<float>();
    const Transform x(R, t);
    const bool downsample = p_.downsample_voxel > 0.0f;
    // Pass 2: world-frame points of the kept pixels, one span of a row at a time, straight
    // into the voxel accumulators (no intermediate cloud) or densely into out.points.
    if (downsample) {
      downsampler_.begin(p_.downsample_voxel, pixel_count());
    } else {
      out.points.resize(pixel_count());  // no allocation once the capacity is there; trimmed below
    }
    std::size_t n = 0;
    auto emit = [&](const auto* values, float value_scale, int v, std::int32_t begin,
                    std::int32_t end) MOTH_LAMBDA_ALWAYS_INLINE {
      const std::size_t i0 = static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) +
                             static_cast<std::size_t>(begin);
      const std::size_t count = static_cast<std::size_t>(end - begin);
      constexpr std::size_t kBlock = VoxelDownsampler::kBlock;
      for (std::size_t k0 = 0; k0 < count; k0 += kBlock) {
        const std::size_t m = count - k0 < kBlock ? count - k0 : kBlock;
        // Local blocks: the compiler sees they alias nothing, so the kernel vectorises.
        float wx[kBlock], wy[kBlock], wz[kBlock];
        world_points<Isa>(values + begin + k0, value_scale, i0 + k0, m, x, wx, wy, wz);
        if (downsample) {
          downsampler_.template add_points<Isa>(wx, wy, wz, m);
        } else {
          Eigen::Vector3f* dst = out.points.data() + n;
          for (std::size_t k = 0; k < m; ++k) dst[k] = Eigen::Vector3f(wx[k], wy[k], wz[k]);
        }
        n += m;
      }
    };
    // Points in registers straight into the downsampler's AVX2 kernel, without its grid check,
    // when every kept point is provably within the grid: |p − t| ≤ max_depth · max |direction|.
    [[maybe_unused]] bool fused = false;
    if constexpr (Isa == SimdIsa::kAvx2) {
      const double reach =
          static_cast<double>(T_world_sensor.translation().cwiseAbs().maxCoeff()) +
          1.01 * static_cast<double>(p_.max_depth) * static_cast<double>(max_dir_norm_);
      fused = downsample && reach / static_cast<double>(p_.downsample_voxel) <
                                0.99 * static_cast<double>(VoxelDownsampler::kMaxVoxelIndex) - 2.0;
    }
    if (p_.cluster) {
      out.clustered_out = static_cast<int>(clusterer_.dropped_pixels());
      // Kept runs, joined where they touch in a row; values are decoded again from `depth`
      // (the same expression as pass 1, so the same metres).
      const std::span<const DepthRun> runs = clusterer_.runs();
      for (std::size_t r = 0; r < runs.size();) {
        if (runs[r].label == 0) {
          ++r;
          continue;
        }
        const std::int32_t v = runs[r].row, begin = runs[r].begin;
        std::int32_t end = runs[r].end;
        for (++r; r < runs.size() && runs[r].row == v && runs[r].begin == end && runs[r].label != 0;
             ++r)
          end = runs[r].end;
#ifdef MOTH_SIMD_AVX2
        if constexpr (Isa == SimdIsa::kAvx2) {
          if (fused) {
            downsample_span_avx2(depth.row(v) + begin, scale,
                                 static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) +
                                     static_cast<std::size_t>(begin),
                                 static_cast<std::size_t>(end - begin), x);
            n += static_cast<std::size_t>(end - begin);
            continue;
          }
        }
#endif
        emit(depth.row(v), scale, v, begin, end);
      }
    } else {
      // Spans of kept decoded values (the others are NaN).
      for (int v = 0; v < h_; ++v) {
        const float* m =
            metres_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(w_);
        for (int u = 0; u < w_;) {
          if (!(m[u] > 0.0f)) {
            ++u;
            continue;
          }
          const int begin = u;
          while (u < w_ && m[u] > 0.0f) ++u;
          emit(m, 1.0f, v, begin, u);
        }
      }
    }
    if (downsample) {
      downsampler_.finish(out.points);
    } else {
      out.points.resize(n);
    }
    out.kept = static_cast<int>(n);

    if (p_.no_return_stride > 0) {
      const int k = p_.no_return_stride;
      for (int v = 0; v < h_; v += k) {
        const T* row = depth.row(v);
        for (int u = 0; u < w_; u += k) {
          const float d = static_cast<float>(row[u]) * scale;
          const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) +
                                static_cast<std::size_t>(u);
          if (!is_valid(d) && has_dir_[i])
            out.no_return_directions.push_back(
                R * Eigen::Vector3f(dx_[i], dy_[i], dz_[i]).normalized());
        }
      }
    }
  }

  struct Counts {
    long long invalid = 0, out_of_range = 0, no_ray = 0;
  };

  [[nodiscard]] std::size_t pixel_count() const noexcept {
    return static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
  }
  [[nodiscard]] static bool is_valid(float d) noexcept {
    return d > 0.0f && d <= std::numeric_limits<float>::max();  // false for NaN and +inf
  }

  // p_world = R · (dir · value) + t, the coefficients as scalars (see `world_points`).
  struct Transform {
    float r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz;
    Transform(const Eigen::Matrix3f& R, const Eigen::Vector3f& t)
        : r00(R(0, 0)),
          r01(R(0, 1)),
          r02(R(0, 2)),
          r10(R(1, 0)),
          r11(R(1, 1)),
          r12(R(1, 2)),
          r20(R(2, 0)),
          r21(R(2, 1)),
          r22(R(2, 2)),
          tx(t.x()),
          ty(t.y()),
          tz(t.z()) {}
  };

  // n pixels of a row in pass 1: dst = decoded value where the pixel is valid, in range and has a
  // ray, else NaN; adds to the counts. Branch-free per pixel; the scale (uint16 vs float) is
  // hoisted by the caller, and the ray test is dropped for rows where every pixel has a ray.
  template <bool kAllRays, class T>
  MOTH_ALWAYS_INLINE bool decode_span(const T* src, const std::uint8_t* has, float* dst, int n,
                                      float scale, Counts& c) const {
    const float lo = p_.min_depth, hi = p_.max_depth;
    constexpr float kMaxFloat = std::numeric_limits<float>::max();
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    // Nested counts (kept ⊂ in range ⊂ valid): the other classes are differences.
    int n_valid = 0, n_in_range = 0, n_keep = 0;
    for (int u = 0; u < n; ++u) {
      // Bitwise & on the comparisons (not &&) keeps the loop free of data-dependent branches,
      // which noisy depth images would mispredict.
      const float d = static_cast<float>(src[u]) * scale;
      const int valid = int(d > 0.0f) & int(d <= kMaxFloat);  // 0 for NaN and +inf
      const int in_range = valid & int(d >= lo) & int(d <= hi);
      int keep = in_range;
      if constexpr (!kAllRays) keep &= int(has[u]);
      n_valid += valid;
      n_in_range += in_range;
      n_keep += keep;
      dst[u] = keep ? d : kNaN;
    }
    c.invalid += n - n_valid, c.out_of_range += n_valid - n_in_range,
        c.no_ray += n_in_range - n_keep;
    return n_keep > 0;
  }
#ifdef MOTH_SIMD_AVX2
  MOTH_TARGET_AVX2 static long long total(__m256i x) {
    alignas(32) std::int32_t lanes[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), x);
    long long sum = 0;
    for (const std::int32_t l : lanes) sum += l;
    return sum;
  }
  // `decode_row` with AVX2 intrinsics for whole vectors of eight, then the portable loop for the
  // rest of the row: the same comparisons on the same values, so the same output and counts.
  template <bool kAllRays, class T>
  MOTH_TARGET_AVX2 bool decode_row_avx2(const T* src, const std::uint8_t* has, float* dst,
                                        float scale, Counts& c) const {
    const __m256 sc = _mm256_set1_ps(scale), lo = _mm256_set1_ps(p_.min_depth),
                 hi = _mm256_set1_ps(p_.max_depth);
    const __m256 zero = _mm256_setzero_ps();
    const __m256 max_float = _mm256_set1_ps(std::numeric_limits<float>::max());
    const __m256 nan = _mm256_set1_ps(std::numeric_limits<float>::quiet_NaN());
    // Per-lane counts, as 0 − (number of all-ones masks).
    __m256i n_valid = _mm256_setzero_si256(), n_in_range = n_valid, n_keep = n_valid;
    const std::size_t w = static_cast<std::size_t>(w_);
    std::size_t u = 0;
    __m256 kept_any = _mm256_setzero_ps();
    for (; u + 8 <= w; u += 8) {
      // Eight zeros (no return: the common invalid value, in long stretches) are eight invalid
      // pixels: no comparisons.
      __m256 raw;
      if constexpr (std::is_same_v<T, float>) {
        raw = _mm256_loadu_ps(src + u);
        if (_mm256_testz_si256(_mm256_castps_si256(raw), _mm256_castps_si256(raw))) {
          _mm256_storeu_ps(dst + u, nan);
          continue;
        }
      } else {
        const __m128i r = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + u));
        if (_mm_testz_si128(r, r)) {
          _mm256_storeu_ps(dst + u, nan);
          continue;
        }
        raw = _mm256_cvtepi32_ps(_mm256_cvtepu16_epi32(r));
      }
      const __m256 d = _mm256_mul_ps(raw, sc);
      const __m256 valid = _mm256_and_ps(_mm256_cmp_ps(d, zero, _CMP_GT_OQ),
                                         _mm256_cmp_ps(d, max_float, _CMP_LE_OQ));
      const __m256 in_range = _mm256_and_ps(
          valid, _mm256_and_ps(_mm256_cmp_ps(d, lo, _CMP_GE_OQ), _mm256_cmp_ps(d, hi, _CMP_LE_OQ)));
      __m256 keep = in_range;
      if constexpr (!kAllRays) {
        std::uint64_t bytes;
        std::memcpy(&bytes, has + u, sizeof(bytes));
        const __m256i h = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(bytes)));
        keep =
            _mm256_and_ps(keep, _mm256_castsi256_ps(_mm256_cmpgt_epi32(h, _mm256_setzero_si256())));
      }
      n_valid = _mm256_sub_epi32(n_valid, _mm256_castps_si256(valid));
      n_in_range = _mm256_sub_epi32(n_in_range, _mm256_castps_si256(in_range));
      if constexpr (!kAllRays) n_keep = _mm256_sub_epi32(n_keep, _mm256_castps_si256(keep));
      _mm256_storeu_ps(dst + u, _mm256_blendv_ps(nan, d, keep));
      kept_any = _mm256_or_ps(kept_any, keep);
    }
    const long long nv = total(n_valid), nr = total(n_in_range), nk = kAllRays ? nr : total(n_keep);
    c.invalid += static_cast<long long>(u) - nv, c.out_of_range += nv - nr, c.no_ray += nr - nk;
    bool kept = _mm256_movemask_ps(kept_any) != 0;
    if (u < w) {  // the rest: the portable loop on a sub-row
      kept |= decode_span<kAllRays>(src + u, kAllRays ? nullptr : has + u, dst + u,
                                    static_cast<int>(w - u), scale, c);
    }
    return kept;
  }
#endif

  // Returns whether the row has a kept pixel.
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE bool decode_row(int v, const T* src, float* dst, float scale,
                                     Counts& c) const {
    const std::size_t base = static_cast<std::size_t>(v) * static_cast<std::size_t>(w_);
#ifdef MOTH_SIMD_AVX2
    if constexpr (Isa == SimdIsa::kAvx2) {
      if (row_has_all_rays_[static_cast<std::size_t>(v)] != 0)
        return decode_row_avx2<true>(src, nullptr, dst, scale, c);
      return decode_row_avx2<false>(src, has_dir_.data() + base, dst, scale, c);
    }
#endif
    if (row_has_all_rays_[static_cast<std::size_t>(v)] != 0)
      return decode_span<true>(src, nullptr, dst, w_, scale, c);
    return decode_span<false>(src, has_dir_.data() + base, dst, w_, scale, c);
  }

  // Pass 1 without clustering: metres_ = the decoded, filtered image.
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE Counts decode(ImageView<const T> depth, float scale) {
    Counts c;
    for (int v = 0; v < h_; ++v) {
      decode_row<Isa>(v, depth.row(v),
                      metres_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(w_),
                      scale, c);
    }
    return c;
  }

  // Pass 1 with clustering: each row is decoded into the clusterer's row buffer as it consumes
  // it (one pass over the image; no decoded image is stored).
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE Counts decode_and_cluster(ImageView<const T> depth, float scale) {
    Counts c;
    clusterer_.template label_runs<Isa>(
        w_, h_, p_.clustering,
        [&](int v, float* dst)
            MOTH_LAMBDA_ALWAYS_INLINE { return decode_row<Isa>(v, depth.row(v), dst, scale, c); },
        InvalidDepths::kNaN);
    return c;
  }

  // Pass 2 kernel: (ox, oy, oz)[0, count) = world-frame points of pixels i0 .. i0 + count − 1
  // of one row with values `values[k] · scale` (structure of arrays, so the loop vectorises;
  // with AVX2 intrinsics for whole vectors of eight, the same operations in the same order).
  template <SimdIsa Isa, class V>
  MOTH_ALWAYS_INLINE void world_points(const V* values, float scale, std::size_t i0,
                                       std::size_t count, const Transform& x, float* ox, float* oy,
                                       float* oz) const {
    std::size_t k = 0;
#ifdef MOTH_SIMD_AVX2
    if constexpr (Isa == SimdIsa::kAvx2)
      k = world_points_avx2(values, scale, i0, count, x, ox, oy, oz);
#endif
    const float* dx = dx_.data() + i0;
    const float* dy = dy_.data() + i0;
    const float* dz = dz_.data() + i0;
    const float r00 = x.r00, r01 = x.r01, r02 = x.r02, r10 = x.r10, r11 = x.r11, r12 = x.r12;
    const float r20 = x.r20, r21 = x.r21, r22 = x.r22, tx = x.tx, ty = x.ty, tz = x.tz;
    for (; k < count; ++k) {
      const float d = static_cast<float>(values[k]) * scale;
      const float sx = dx[k] * d, sy = dy[k] * d, sz = dz[k] * d;
      ox[k] = r00 * sx + r01 * sy + r02 * sz + tx;
      oy[k] = r10 * sx + r11 * sy + r12 * sz + ty;
      oz[k] = r20 * sx + r21 * sy + r22 * sz + tz;
    }
  }
#ifdef MOTH_SIMD_AVX2
  // World points of pixels of a row, eight at a time, for
  // VoxelDownsampler::add_block_unchecked_avx2 (the operations of `world_points`, in its order).
  template <class V>
  struct WorldPointsAvx2 {
    const V* values;
    const float *dx, *dy, *dz;
    __m256 sc, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz;
    MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void full(std::size_t j, __m256& ox, __m256& oy,
                                                  __m256& oz) const {
      __m256 raw;
      if constexpr (std::is_same_v<V, float>) {
        raw = _mm256_loadu_ps(values + j);
      } else {
        raw = _mm256_cvtepi32_ps(
            _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(values + j))));
      }
      points(raw, _mm256_loadu_ps(dx + j), _mm256_loadu_ps(dy + j), _mm256_loadu_ps(dz + j), ox, oy,
             oz);
    }
    // The end of a span: reads only its pixels (it may end the image).
    MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void partial(std::size_t j, std::size_t live, __m256& ox,
                                                     __m256& oy, __m256& oz) const {
      const __m256i mask = avx2_first_lanes(live);
      __m256 raw;
      if constexpr (std::is_same_v<V, float>) {
        raw = _mm256_maskload_ps(values + j, mask);
      } else {
        alignas(16) V tail[8] = {};
        std::memcpy(tail, values + j, live * sizeof(V));
        raw = _mm256_cvtepi32_ps(
            _mm256_cvtepu16_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(tail))));
      }
      points(raw, _mm256_maskload_ps(dx + j, mask), _mm256_maskload_ps(dy + j, mask),
             _mm256_maskload_ps(dz + j, mask), ox, oy, oz);
    }
    MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void points(__m256 raw, __m256 ex, __m256 ey, __m256 ez,
                                                    __m256& ox, __m256& oy, __m256& oz) const {
      const __m256 d = _mm256_mul_ps(raw, sc);
      const __m256 sx = _mm256_mul_ps(ex, d), sy = _mm256_mul_ps(ey, d), sz = _mm256_mul_ps(ez, d);
      ox =
          _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(r00, sx), _mm256_mul_ps(r01, sy)),
                                      _mm256_mul_ps(r02, sz)),
                        tx);
      oy =
          _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(r10, sx), _mm256_mul_ps(r11, sy)),
                                      _mm256_mul_ps(r12, sz)),
                        ty);
      oz =
          _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(r20, sx), _mm256_mul_ps(r21, sy)),
                                      _mm256_mul_ps(r22, sz)),
                        tz);
    }
  };
  template <class V>
  MOTH_TARGET_AVX2 WorldPointsAvx2<V> world_points_source(const V* values, float scale,
                                                          std::size_t i0,
                                                          const Transform& x) const {
    return WorldPointsAvx2<V>{values,
                              dx_.data() + i0,
                              dy_.data() + i0,
                              dz_.data() + i0,
                              _mm256_set1_ps(scale),
                              _mm256_set1_ps(x.r00),
                              _mm256_set1_ps(x.r01),
                              _mm256_set1_ps(x.r02),
                              _mm256_set1_ps(x.r10),
                              _mm256_set1_ps(x.r11),
                              _mm256_set1_ps(x.r12),
                              _mm256_set1_ps(x.r20),
                              _mm256_set1_ps(x.r21),
                              _mm256_set1_ps(x.r22),
                              _mm256_set1_ps(x.tx),
                              _mm256_set1_ps(x.ty),
                              _mm256_set1_ps(x.tz)};
  }
  // Pixels i0 .. i0 + count − 1 (one span of a row, values from `values`) into the downsampler,
  // in blocks of VoxelDownsampler::kBlock, the points never leaving registers.
  template <class V>
  MOTH_TARGET_AVX2 void downsample_span_avx2(const V* values, float scale, std::size_t i0,
                                             std::size_t count, const Transform& x) {
    WorldPointsAvx2<V> src = world_points_source(values, scale, i0, x);
    constexpr std::size_t kBlock = VoxelDownsampler::kBlock;
    for (std::size_t k0 = 0; k0 < count; k0 += kBlock) {
      const std::size_t m = count - k0 < kBlock ? count - k0 : kBlock;
      downsampler_.add_block_unchecked_avx2(src, m);
      src.values += m, src.dx += m, src.dy += m, src.dz += m;
    }
  }
  // `world_points` for the first count − count % 8 pixels; returns how many it did.
  template <class V>
  MOTH_TARGET_AVX2 std::size_t world_points_avx2(const V* values, float scale, std::size_t i0,
                                                 std::size_t count, const Transform& x, float* ox,
                                                 float* oy, float* oz) const {
    const WorldPointsAvx2<V> src = world_points_source(values, scale, i0, x);
    std::size_t k = 0;
    for (; k + 8 <= count; k += 8) {
      __m256 wx, wy, wz;
      src.full(k, wx, wy, wz);
      _mm256_storeu_ps(ox + k, wx), _mm256_storeu_ps(oy + k, wy), _mm256_storeu_ps(oz + k, wz);
    }
    return k;
  }
#endif

  // Valid values beyond 10 × max_depth (a sign of a unit mismatch): a branch-free pass the
  // compiler vectorises (for AVX2 in `count_huge_avx2`).
  template <SimdIsa Isa, class T>
  [[nodiscard]] long long count_huge(ImageView<const T> depth, float scale) const {
#ifdef MOTH_SIMD_AVX2
    if constexpr (Isa == SimdIsa::kAvx2) return count_huge_avx2(depth, scale);
#endif
    return count_huge_rows(depth, scale);
  }
  template <class T>
  MOTH_ALWAYS_INLINE long long count_huge_rows(ImageView<const T> depth, float scale) const {
    const float huge = 10.0f * p_.max_depth;  // > 0, so d > huge means d > 0
    constexpr float kMaxFloat = std::numeric_limits<float>::max();
    long long n = 0;
    for (int v = 0; v < h_; ++v) {
      const T* row = depth.row(v);
      int in_row = 0;
      for (int u = 0; u < w_; ++u) {
        const float d = static_cast<float>(row[u]) * scale;
        in_row += int(d > huge) & int(d <= kMaxFloat);
      }
      n += in_row;
    }
    return n;
  }
#ifdef MOTH_SIMD_AVX2
  template <class T>
  MOTH_TARGET_AVX2 long long count_huge_avx2(ImageView<const T> depth, float scale) const {
    return count_huge_rows(depth, scale);
  }
#endif

  template <class T>
  [[noreturn, gnu::cold]] void unit_mismatch(ImageView<const T> depth, float scale, bool is_float,
                                             long long huge, long long valid) const {
    std::vector<float> values;
    values.reserve(static_cast<std::size_t>(valid));
    for (int v = 0; v < h_; ++v) {
      for (int u = 0; u < w_; ++u) {
        const float d = static_cast<float>(depth(u, v)) * scale;
        if (is_valid(d)) values.push_back(d);
      }
    }
    std::nth_element(values.begin(),
                     values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
    const double median = values[values.size() / 2];
    const char* scale_name = is_float ? "float_scale" : "depth_scale";
    const double current = is_float ? p_.float_scale : p_.depth_scale;
    const char* unit = "a unit smaller than the metre";
    double factor = 0.5 * (double(p_.min_depth) + double(p_.max_depth)) / median;
    auto plausible = [&](double f) {
      return median * f >= p_.min_depth && median * f <= p_.max_depth;
    };
    if (plausible(0.001)) {
      unit = "millimetres", factor = 0.001;
    } else if (plausible(0.01)) {
      unit = "centimetres", factor = 0.01;
    } else if (plausible(0.0001)) {
      unit = "tenths of a millimetre", factor = 0.0001;
    }
    raise_invalid("DepthToCloud: ", huge, " of ", valid,
                  " valid depth values exceed 10 × max_depth = ", 10.0 * p_.max_depth,
                  " m after scaling by ", scale_name, " = ", current, " (median ", median,
                  " m); the image is likely in ", unit, ": set ", scale_name, " = ",
                  current * factor, " (", is_float ? "float" : "uint16", " images use ", scale_name,
                  ")");
  }

  Camera camera_;
  DepthToCloudParams p_;
  int w_;
  int h_;
  // Per pixel, structure of arrays: p_sensor = (dx, dy, dz) · value (unit ray, or ray / ray.z
  // for kZ).
  std::vector<float> dx_, dy_, dz_;
  std::vector<std::uint8_t> has_dir_;  // 1 where the direction is non-zero
  float max_dir_norm_ = 0.0f;  // largest |direction|: bounds |p_sensor| by max_depth times it
  std::vector<std::uint8_t> row_has_all_rays_;  // per row: 1 when every has_dir_ is 1
  Image<float> metres_;  // unclustered only: decoded values, m, NaN where not kept
  DepthClusterer clusterer_;
  VoxelDownsampler downsampler_;
};

}  // namespace moth
