#pragma once
/// \file
/// Depth image → world-frame point cloud: Algorithm 1 of Bösing, Puljiz & Hein, "MOTH: Moving
/// Object Tracking via Head-Mounted Displays", VAM-HRI 2023 (the HMD study), as a composable
/// stage (HoloLens 2 long throw / AHAT, and z-depth cameras such as Kinect, RealSense, Asus
/// Xtion).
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
///    artificial endpoints (the HMD study, section 5).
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
/// downsampler. Timings against the PCL pipeline: benchmarks/README.md (`bm_depth_to_cloud`).
///
/// The member definitions are in impl/depth_to_cloud_impl.hpp (portable code) and
/// impl/depth_to_cloud_avx2.hpp (AVX2 kernels), included at the end of this header.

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
  /// Not chosen: `DepthToCloudParams::validate` refuses it. There is no default because the
  /// wrong encoding bends every cloud without an error (z-depth read as range pulls the image's
  /// edges towards the camera).
  kUnspecified,
};

/// Parameters of `DepthToCloud`.
struct DepthToCloudParams {
  /// What pixel values measure; must be chosen (the presets of
  /// moth/pipeline/voxel_motion_presets.hpp choose it for their sensors).
  DepthEncoding encoding = DepthEncoding::kUnspecified;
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
    if (encoding != DepthEncoding::kRadial && encoding != DepthEncoding::kZ) {
      raise_invalid("DepthToCloudParams.encoding is not set: choose DepthEncoding::kRadial (range "
                    "along the pixel's ray: HoloLens 2) or DepthEncoding::kZ (z-depth: Kinect, "
                    "RealSense, Asus Xtion), or start from a preset");
    }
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
  DepthToCloud(Camera camera, DepthToCloudParams params);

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
                                     DepthCloud& out);
#endif

  // Isa = kAvx2 only from convert_avx2: the downsampler's AVX2 block kernel.
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE void convert_impl(ImageView<const T> depth, const Rigid3d& T_world_sensor,
                                       DepthCloud& out);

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
                                      float scale, Counts& c) const;
#ifdef MOTH_SIMD_AVX2
  MOTH_TARGET_AVX2 static long long total(__m256i x);
  // `decode_row` with AVX2 intrinsics for whole vectors of eight, then the portable loop for the
  // rest of the row: the same comparisons on the same values, so the same output and counts.
  template <bool kAllRays, class T>
  MOTH_TARGET_AVX2 bool decode_row_avx2(const T* src, const std::uint8_t* has, float* dst,
                                        float scale, Counts& c) const;
#endif

  // Returns whether the row has a kept pixel.
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE bool decode_row(int v, const T* src, float* dst, float scale, Counts& c) const;

  // Pass 1 without clustering: metres_ = the decoded, filtered image.
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE Counts decode(ImageView<const T> depth, float scale);

  // Pass 1 with clustering: each row is decoded into the clusterer's row buffer as it consumes
  // it (one pass over the image; no decoded image is stored).
  template <SimdIsa Isa, class T>
  MOTH_ALWAYS_INLINE Counts decode_and_cluster(ImageView<const T> depth, float scale);

  // Pass 2 kernel: (ox, oy, oz)[0, count) = world-frame points of pixels i0 .. i0 + count − 1
  // of one row with values `values[k] · scale` (structure of arrays, so the loop vectorises;
  // with AVX2 intrinsics for whole vectors of eight, the same operations in the same order).
  template <SimdIsa Isa, class V>
  MOTH_ALWAYS_INLINE void world_points(const V* values, float scale, std::size_t i0,
                                       std::size_t count, const Transform& x, float* ox, float* oy,
                                       float* oz) const;
#ifdef MOTH_SIMD_AVX2
  // World points of pixels of a row, eight at a time, for
  // VoxelDownsampler::add_block_unchecked_avx2 (the operations of `world_points`, in its order).
  template <class V>
  struct WorldPointsAvx2;
  template <class V>
  MOTH_TARGET_AVX2 WorldPointsAvx2<V> world_points_source(const V* values, float scale,
                                                          std::size_t i0, const Transform& x) const;
  // Pixels i0 .. i0 + count − 1 (one span of a row, values from `values`) into the downsampler,
  // in blocks of VoxelDownsampler::kBlock, the points never leaving registers.
  template <class V>
  MOTH_TARGET_AVX2 void downsample_span_avx2(const V* values, float scale, std::size_t i0,
                                             std::size_t count, const Transform& x);
  // `world_points` for the first count − count % 8 pixels; returns how many it did.
  template <class V>
  MOTH_TARGET_AVX2 std::size_t world_points_avx2(const V* values, float scale, std::size_t i0,
                                                 std::size_t count, const Transform& x, float* ox,
                                                 float* oy, float* oz) const;
#endif

  // Valid values beyond 10 × max_depth (a sign of a unit mismatch): a branch-free pass the
  // compiler vectorises (for AVX2 in `count_huge_avx2`).
  template <SimdIsa Isa, class T>
  [[nodiscard]] long long count_huge(ImageView<const T> depth, float scale) const;
  template <class T>
  MOTH_ALWAYS_INLINE long long count_huge_rows(ImageView<const T> depth, float scale) const;
#ifdef MOTH_SIMD_AVX2
  template <class T>
  MOTH_TARGET_AVX2 long long count_huge_avx2(ImageView<const T> depth, float scale) const;
#endif

  template <class T>
  [[noreturn, gnu::cold]] void unit_mismatch(ImageView<const T> depth, float scale, bool is_float,
                                             long long huge, long long valid) const;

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

// Member definitions: the AVX2 kernels (compiled only where MOTH_SIMD_AVX2) and the portable code.
#include "moth/sensor/impl/depth_to_cloud_avx2.hpp"
#include "moth/sensor/impl/depth_to_cloud_impl.hpp"
