#pragma once
/// \file
/// Member definitions of `DepthToCloud`, AVX2 kernels (`MOTH_TARGET_AVX2`, chosen at run time;
/// see moth/sensor/depth_to_cloud.hpp and core/simd.hpp): row decoding, back-projection eight
/// pixels at a time and the source that feeds points from registers into
/// `VoxelDownsampler::add_block_unchecked_avx2`. The same operations in the same order as the
/// portable code of depth_to_cloud_impl.hpp, so the same results. Included at the end of
/// depth_to_cloud.hpp; not a header of its own.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "moth/core/simd.hpp"
#include "moth/sensor/depth_to_cloud.hpp"

#ifdef MOTH_SIMD_AVX2

namespace moth {

template <CameraModel Camera>
template <class T>
MOTH_TARGET_AVX2 inline void DepthToCloud<Camera>::convert_avx2(ImageView<const T> depth,
                                                                const Rigid3d& T_world_sensor,
                                                                DepthCloud& out) {
  convert_impl<SimdIsa::kAvx2>(depth, T_world_sensor, out);
}

template <CameraModel Camera>
MOTH_TARGET_AVX2 inline long long DepthToCloud<Camera>::total(__m256i x) {
  alignas(32) std::int32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), x);
  long long sum = 0;
  for (const std::int32_t l : lanes) sum += l;
  return sum;
}

template <CameraModel Camera>
template <bool kAllRays, class T>
MOTH_TARGET_AVX2 inline bool DepthToCloud<Camera>::decode_row_avx2(const T* src,
                                                                   const std::uint8_t* has,
                                                                   float* dst, float scale,
                                                                   Counts& c) const {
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
    const __m256 valid =
        _mm256_and_ps(_mm256_cmp_ps(d, zero, _CMP_GT_OQ), _mm256_cmp_ps(d, max_float, _CMP_LE_OQ));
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

template <CameraModel Camera>
template <class V>
struct DepthToCloud<Camera>::WorldPointsAvx2 {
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
    ox = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(r00, sx), _mm256_mul_ps(r01, sy)),
                                     _mm256_mul_ps(r02, sz)),
                       tx);
    oy = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(r10, sx), _mm256_mul_ps(r11, sy)),
                                     _mm256_mul_ps(r12, sz)),
                       ty);
    oz = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(r20, sx), _mm256_mul_ps(r21, sy)),
                                     _mm256_mul_ps(r22, sz)),
                       tz);
  }
};

template <CameraModel Camera>
template <class V>
MOTH_TARGET_AVX2 inline typename DepthToCloud<Camera>::template WorldPointsAvx2<V>
DepthToCloud<Camera>::world_points_source(const V* values, float scale, std::size_t i0,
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

template <CameraModel Camera>
template <class V>
MOTH_TARGET_AVX2 inline void DepthToCloud<Camera>::downsample_span_avx2(const V* values,
                                                                        float scale, std::size_t i0,
                                                                        std::size_t count,
                                                                        const Transform& x) {
  WorldPointsAvx2<V> src = world_points_source(values, scale, i0, x);
  constexpr std::size_t kBlock = VoxelDownsampler::kBlock;
  for (std::size_t k0 = 0; k0 < count; k0 += kBlock) {
    const std::size_t m = count - k0 < kBlock ? count - k0 : kBlock;
    downsampler_.add_block_unchecked_avx2(src, m);
    src.values += m, src.dx += m, src.dy += m, src.dz += m;
  }
}

template <CameraModel Camera>
template <class V>
MOTH_TARGET_AVX2 inline std::size_t DepthToCloud<Camera>::world_points_avx2(
    const V* values, float scale, std::size_t i0, std::size_t count, const Transform& x, float* ox,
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

template <CameraModel Camera>
template <class T>
MOTH_TARGET_AVX2 inline long long DepthToCloud<Camera>::count_huge_avx2(ImageView<const T> depth,
                                                                        float scale) const {
  return count_huge_rows(depth, scale);
}

}  // namespace moth

#endif  // MOTH_SIMD_AVX2
