#pragma once
/// \file
/// Member definitions of `DepthToCloud`, portable code (the per-frame passes, the row decoding,
/// the back-projection and the unit-mismatch check; see moth/sensor/depth_to_cloud.hpp). Included
/// at the end of that header; not a header of its own.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "moth/sensor/depth_to_cloud.hpp"

namespace moth {

template <CameraModel Camera>
inline DepthToCloud<Camera>::DepthToCloud(Camera camera, DepthToCloudParams params)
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
      const std::size_t i =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(u);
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

template <CameraModel Camera>
template <SimdIsa Isa, class T>
MOTH_ALWAYS_INLINE void DepthToCloud<Camera>::convert_impl(ImageView<const T> depth,
                                                           const Rigid3d& T_world_sensor,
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
      const float* m = metres_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(w_);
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
          out.no_return_directions.push_back(R *
                                             Eigen::Vector3f(dx_[i], dy_[i], dz_[i]).normalized());
      }
    }
  }
}

template <CameraModel Camera>
template <bool kAllRays, class T>
MOTH_ALWAYS_INLINE bool DepthToCloud<Camera>::decode_span(const T* src, const std::uint8_t* has,
                                                          float* dst, int n, float scale,
                                                          Counts& c) const {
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
  c.invalid += n - n_valid, c.out_of_range += n_valid - n_in_range, c.no_ray += n_in_range - n_keep;
  return n_keep > 0;
}

template <CameraModel Camera>
template <SimdIsa Isa, class T>
MOTH_ALWAYS_INLINE bool DepthToCloud<Camera>::decode_row(int v, const T* src, float* dst,
                                                         float scale, Counts& c) const {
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

template <CameraModel Camera>
template <SimdIsa Isa, class T>
MOTH_ALWAYS_INLINE typename DepthToCloud<Camera>::Counts DepthToCloud<Camera>::decode(
    ImageView<const T> depth, float scale) {
  Counts c;
  for (int v = 0; v < h_; ++v) {
    decode_row<Isa>(v, depth.row(v),
                    metres_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(w_),
                    scale, c);
  }
  return c;
}

template <CameraModel Camera>
template <SimdIsa Isa, class T>
MOTH_ALWAYS_INLINE typename DepthToCloud<Camera>::Counts DepthToCloud<Camera>::decode_and_cluster(
    ImageView<const T> depth, float scale) {
  Counts c;
  clusterer_.template label_runs<Isa>(
      w_, h_, p_.clustering,
      [&](int v, float* dst)
          MOTH_LAMBDA_ALWAYS_INLINE { return decode_row<Isa>(v, depth.row(v), dst, scale, c); },
      InvalidDepths::kNaN);
  return c;
}

template <CameraModel Camera>
template <SimdIsa Isa, class V>
MOTH_ALWAYS_INLINE void DepthToCloud<Camera>::world_points(const V* values, float scale,
                                                           std::size_t i0, std::size_t count,
                                                           const Transform& x, float* ox, float* oy,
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

template <CameraModel Camera>
template <SimdIsa Isa, class T>
inline long long DepthToCloud<Camera>::count_huge(ImageView<const T> depth, float scale) const {
#ifdef MOTH_SIMD_AVX2
  if constexpr (Isa == SimdIsa::kAvx2) return count_huge_avx2(depth, scale);
#endif
  return count_huge_rows(depth, scale);
}

template <CameraModel Camera>
template <class T>
MOTH_ALWAYS_INLINE long long DepthToCloud<Camera>::count_huge_rows(ImageView<const T> depth,
                                                                   float scale) const {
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

template <CameraModel Camera>
template <class T>
[[noreturn, gnu::cold]] inline void DepthToCloud<Camera>::unit_mismatch(ImageView<const T> depth,
                                                                        float scale, bool is_float,
                                                                        long long huge,
                                                                        long long valid) const {
  std::vector<float> values;
  values.reserve(static_cast<std::size_t>(valid));
  for (int v = 0; v < h_; ++v) {
    for (int u = 0; u < w_; ++u) {
      const float d = static_cast<float>(depth(u, v)) * scale;
      if (is_valid(d)) values.push_back(d);
    }
  }
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2),
                   values.end());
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
                " m); the image is likely in ", unit, ": set ", scale_name, " = ", current * factor,
                " (", is_float ? "float" : "uint16", " images use ", scale_name, ")");
}

}  // namespace moth
