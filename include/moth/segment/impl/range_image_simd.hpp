#pragma once
/// \file
/// Batch kernels of the range-image models (`RangeImageGround`, `RangeImageClusterer`): the
/// per-point arithmetic of the projection and the slope angles of a column, eight at a time
/// with AVX2 where the processor has it (`MOTH_TARGET_AVX2`, chosen at run time; see
/// core/simd.hpp), else one at a time. Both paths do the same IEEE operations in the same order
/// (multiplications, additions, divisions and square roots, never fused), so they give the same
/// floats and the models the same labels on every processor. Not a public header.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "moth/core/simd.hpp"
#include "moth/geometry/voxel_batch.hpp"

namespace moth::detail {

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

/// `fast_atan2` for y, x ≥ 0 (the slope angle), rad in [0, π/2]: the same polynomial, without
/// the quadrant fix-ups.
[[nodiscard]] inline float fast_atan2_positive(float y, float x) {
  const float mx = std::max(x, y), mn = std::min(x, y);
  if (mx == 0.0f) return 0.0f;
  const float a = mn / mx, s = a * a;
  const float r =
      ((((-0.0117212f * s + 0.05265332f) * s - 0.11643287f) * s + 0.19354346f) * s - 0.33262347f) *
          s * a +
      0.99997726f * a;
  return y > x ? 1.57079637f - r : r;
}

/// Up to eight points of a cloud in structure-of-arrays form and what the projection computes
/// for each: horizontal range ρ = √(x² + y²) (m), t = z/ρ (the tangent of the elevation), the
/// azimuth column (clamped to [0, cols)) and a bit per finite point. Lanes past the block's
/// count hold unused values.
struct ProjectionBlock {
  alignas(32) float x[8];
  alignas(32) float y[8];
  alignas(32) float z[8];
  alignas(32) float rho[8];
  alignas(32) float t[8];
  alignas(32) std::int32_t col[8];
  std::uint32_t finite = 0;  ///< Bit k set: point k is finite.
};

/// The projection's arithmetic on the first `m` lanes of `b`, one point at a time.
/// `col_scale` = cols / 2π.
inline void project_block_scalar(ProjectionBlock& b, int m, float col_scale, int cols) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  b.finite = 0;
  for (int k = 0; k < m; ++k) {
    const float x = b.x[k], y = b.y[k], z = b.z[k];
    if (std::abs(x) < kInf && std::abs(y) < kInf && std::abs(z) < kInf) b.finite |= 1u << k;
    b.rho[k] = std::sqrt(x * x + y * y);
    b.t[k] = z / b.rho[k];
    const float a = fast_atan2(y, x);
    // Points at the origin or not finite: any column (the callers skip them).
    b.col[k] = a == a ? std::clamp(static_cast<int>((a + 3.14159265f) * col_scale), 0, cols - 1) : 0;
  }
}

#ifdef MOTH_SIMD_AVX2
/// `fast_atan2`'s first-quadrant part on eight lanes: atan(y / x) for y, x ≥ 0, in [0, π/2]
/// (the polynomial on min / max, then π/2 − r where y > x), in the scalar code's order of
/// operations so the results are bit-identical. Lanes with x = y = 0 give NaN; callers mask them.
/// std::max(x, y) is (x < y ? y : x), as maxps(y, x); std::min(x, y) is (y < x ? y : x).
MOTH_TARGET_AVX2 inline __m256 atan_positive_avx2(__m256 y, __m256 x) {
  const __m256 mx = _mm256_max_ps(y, x), mn = _mm256_min_ps(y, x);
  const __m256 a = _mm256_div_ps(mn, mx), s = _mm256_mul_ps(a, a);
  __m256 r = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(-0.0117212f), s), _mm256_set1_ps(0.05265332f));
  r = _mm256_sub_ps(_mm256_mul_ps(r, s), _mm256_set1_ps(0.11643287f));
  r = _mm256_add_ps(_mm256_mul_ps(r, s), _mm256_set1_ps(0.19354346f));
  r = _mm256_sub_ps(_mm256_mul_ps(r, s), _mm256_set1_ps(0.33262347f));
  r = _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(r, s), a), _mm256_mul_ps(_mm256_set1_ps(0.99997726f), a));
  return _mm256_blendv_ps(r, _mm256_sub_ps(_mm256_set1_ps(1.57079637f), r), _mm256_cmp_ps(y, x, _CMP_GT_OQ));
}

/// The same for all eight lanes at once, from the coordinates in registers.
MOTH_TARGET_AVX2 inline void project_xyz_avx2(__m256 x, __m256 y, __m256 z, ProjectionBlock& b,
                                              float col_scale, int cols) {
  const __m256 sign = _mm256_set1_ps(-0.0f), zero = _mm256_setzero_ps();
  const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256 ax = _mm256_andnot_ps(sign, x), ay = _mm256_andnot_ps(sign, y);
  const __m256 finite =
      _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(ax, inf, _CMP_LT_OQ), _mm256_cmp_ps(ay, inf, _CMP_LT_OQ)),
                    _mm256_cmp_ps(_mm256_andnot_ps(sign, z), inf, _CMP_LT_OQ));
  b.finite = static_cast<std::uint32_t>(_mm256_movemask_ps(finite));
  const __m256 rho = _mm256_sqrt_ps(_mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y)));
  _mm256_store_ps(b.rho, rho);
  _mm256_store_ps(b.t, _mm256_div_ps(z, rho));
  // fast_atan2: std::max(ax, ay) is (ax < ay ? ay : ax), as maxps(ay, ax); likewise min.
  const __m256 mx = _mm256_max_ps(ay, ax);
  __m256 r = atan_positive_avx2(ay, ax);
  r = _mm256_blendv_ps(r, _mm256_sub_ps(_mm256_set1_ps(3.14159274f), r), _mm256_cmp_ps(x, zero, _CMP_LT_OQ));
  r = _mm256_xor_ps(r, _mm256_and_ps(_mm256_cmp_ps(y, zero, _CMP_LT_OQ), sign));
  // mx = 0 (x = y = 0): 0, as the scalar code; NaN lanes (not finite) get column 0 below.
  r = _mm256_and_ps(r, _mm256_cmp_ps(mx, zero, _CMP_NEQ_UQ));
  const __m256 ok = _mm256_cmp_ps(r, r, _CMP_ORD_Q);
  __m256i col = _mm256_cvttps_epi32(_mm256_mul_ps(_mm256_add_ps(r, _mm256_set1_ps(3.14159265f)),
                                                  _mm256_set1_ps(col_scale)));
  col = _mm256_min_epi32(_mm256_max_epi32(col, _mm256_setzero_si256()), _mm256_set1_epi32(cols - 1));
  col = _mm256_and_si256(col, _mm256_castps_si256(ok));
  _mm256_store_si256(reinterpret_cast<__m256i*>(b.col), col);
}

/// `project_xyz_avx2` on the coordinates in `b`.
MOTH_TARGET_AVX2 inline void project_block_avx2(ProjectionBlock& b, float col_scale, int cols) {
  project_xyz_avx2(_mm256_load_ps(b.x), _mm256_load_ps(b.y), _mm256_load_ps(b.z), b, col_scale,
                   cols);
}

/// `project_block_avx2` on eight points stored as 24 consecutive floats x y z x y z … at
/// `xyz` (a `Cloud3f`), which are also copied to `b.x`, `b.y`, `b.z`. The coordinates come
/// from three contiguous loads, blends and permutes (`load_xyz8`), not gathers: the points are
/// contiguous, and on some processors (AMD Zen) a gather costs many times what it loads.
MOTH_TARGET_AVX2 inline void project_packed_avx2(const float* xyz, ProjectionBlock& b,
                                                 float col_scale, int cols) {
  __m256 x, y, z;
  load_xyz8(xyz, x, y, z);
  _mm256_store_ps(b.x, x);
  _mm256_store_ps(b.y, y);
  _mm256_store_ps(b.z, z);
  project_xyz_avx2(x, y, z, b, col_scale, cols);
}
#endif

#ifdef MOTH_SIMD_AVX2
/// `RangeImageGround`'s write-back, eight points at a time, for the first `n` (a multiple of 8)
/// points of a `Cloud3f` (`xyz`: x y z x y z …): `is_ground[i]` = 1 when
/// |z_i − ground_z[min(point_q[i], sentinel)]| ≤ max_step (NaN: not ground), else 0. Returns
/// the number of ground points. The same float operations as the scalar loop.
MOTH_TARGET_AVX2 inline std::size_t ground_writeback_avx2(const float* xyz,
                                                          const std::int32_t* point_q,
                                                          const float* ground_z,
                                                          std::uint32_t sentinel, float max_step,
                                                          std::uint8_t* is_ground, std::size_t n) {
  const __m256i vsent = _mm256_set1_epi32(static_cast<int>(sentinel));
  const __m256 sign = _mm256_set1_ps(-0.0f), step = _mm256_set1_ps(max_step);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i q = _mm256_min_epu32(
        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(point_q + i)), vsent);
    const __m256 gz = _mm256_i32gather_ps(ground_z, q, 4);
    __m256 x, y, z;  // x and y unused: the compiler drops their blends
    load_xyz8(xyz + 3 * i, x, y, z);
    const __m256 d = _mm256_andnot_ps(sign, _mm256_sub_ps(z, gz));
    const __m256 le = _mm256_cmp_ps(d, step, _CMP_LE_OQ);
    // 0/1 per lane, packed to bytes: each 128-bit half keeps its four in its low 32 bits.
    const __m256i one = _mm256_srli_epi32(_mm256_castps_si256(le), 31);
    const __m256i p8 = _mm256_packs_epi16(_mm256_packs_epi32(one, one), _mm256_setzero_si256());
    const auto lo = static_cast<std::uint32_t>(_mm256_cvtsi256_si32(p8));
    const auto hi = static_cast<std::uint32_t>(_mm256_extract_epi32(p8, 4));
    std::memcpy(is_ground + i, &lo, 4);
    std::memcpy(is_ground + i + 4, &hi, 4);
    count += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(le))));
  }
  return count;
}
#endif

#ifdef MOTH_SIMD_AVX2
/// Squared ranges of eight points stored as 24 consecutive floats x y z x y z … at `xyz` (a
/// `Cloud3f`), summed as Eigen's `squaredNorm` of a `Vector3f` sums them (its unrolled reduction
/// halves the range: x·x + (y·y + z·z)), into `d2`; returns a bit per finite point.
MOTH_TARGET_AVX2 inline std::uint32_t range2_packed_avx2(const float* xyz, float* d2) {
  __m256 x, y, z;
  load_xyz8(xyz, x, y, z);
  const __m256 sign = _mm256_set1_ps(-0.0f);
  const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256 finite = _mm256_and_ps(
      _mm256_and_ps(_mm256_cmp_ps(_mm256_andnot_ps(sign, x), inf, _CMP_LT_OQ),
                    _mm256_cmp_ps(_mm256_andnot_ps(sign, y), inf, _CMP_LT_OQ)),
      _mm256_cmp_ps(_mm256_andnot_ps(sign, z), inf, _CMP_LT_OQ));
  _mm256_storeu_ps(d2, _mm256_add_ps(_mm256_mul_ps(x, x),
                                     _mm256_add_ps(_mm256_mul_ps(y, y), _mm256_mul_ps(z, z))));
  return static_cast<std::uint32_t>(_mm256_movemask_ps(finite));
}
#endif

/// Squared distance between points k and j of a column in structure-of-arrays form, summed as
/// (dx² + dy²) + dz², dx = x[k] − x[j] (the order of `RangeImageGround`'s column pass).
[[nodiscard]] inline float column_d2(const float* x, const float* y, const float* z,
                                     std::size_t k, std::size_t j) {
  const float dx = x[k] - x[j], dy = y[k] - y[j], dz = z[k] - z[j];
  return dx * dx + dy * dy + dz * dz;
}

/// The baseline partners of a column's points (`RangeImageGround`'s slope angles): for
/// k = 1 … m − 1, `partner[k]` = the largest j in [1, k − 1] with !(d2(k, j) < b2), else 0 —
/// what the walk `j = k − 1; while (j > 0 && d2(k, j) < b2) --j;` stops at. `x`, `y`, `z`: the
/// column's points bottom up (d2 as `column_d2`); the arrays must have 8 readable floats
/// before index 0 (their values unused). The walk's length varies from pixel to pixel (one
/// step far from the sensor, several next to it), so in scalar code its exit branch is
/// mispredicted often; eight candidates at a time (AVX2) need no branch per step.
inline void baseline_partners(const float* x, const float* y, const float* z, std::size_t m,
                              float b2, std::uint32_t* partner, bool avx2);

#ifdef MOTH_SIMD_AVX2
MOTH_TARGET_AVX2 inline void baseline_partners_avx2(const float* x, const float* y,
                                                    const float* z, std::size_t m, float b2,
                                                    std::uint32_t* partner) {
  const __m256 vb2 = _mm256_set1_ps(b2);
  for (std::size_t k = 1; k < m; ++k) {
    const __m256 xk = _mm256_set1_ps(x[k]), yk = _mm256_set1_ps(y[k]), zk = _mm256_set1_ps(z[k]);
    // Lanes l = 0 … 7 hold the candidates j = base + l; the walk wants the highest j ≥ 1 that
    // is not nearer than the baseline.
    auto base = static_cast<std::ptrdiff_t>(k) - 8;
    std::uint32_t j = 0;
    for (;;) {
      const __m256 dx = _mm256_sub_ps(xk, _mm256_loadu_ps(x + base));
      const __m256 dy = _mm256_sub_ps(yk, _mm256_loadu_ps(y + base));
      const __m256 dz = _mm256_sub_ps(zk, _mm256_loadu_ps(z + base));
      const __m256 d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                      _mm256_mul_ps(dz, dz));
      auto hit = static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_cmp_ps(d2, vb2, _CMP_NLT_UQ)));
      if (base < 1) hit &= ~((1u << static_cast<unsigned>(1 - base)) - 1u);  // j ≥ 1 only
      if (hit != 0) {
        j = static_cast<std::uint32_t>(base + 31 - __builtin_clz(hit));
        break;
      }
      if (base <= 1) break;  // no j in [1, k − 1]: the walk ends at 0
      base -= 8;
    }
    partner[k] = j;
  }
}
#endif

inline void baseline_partners(const float* x, const float* y, const float* z, std::size_t m,
                              float b2, std::uint32_t* partner, [[maybe_unused]] bool avx2) {
#ifdef MOTH_SIMD_AVX2
  if (avx2) {
    baseline_partners_avx2(x, y, z, m, b2, partner);
    return;
  }
#endif
  for (std::size_t k = 1; k < m; ++k) {
    std::size_t j = k - 1;
    while (j > 0 && column_d2(x, y, z, k, j) < b2) --j;
    partner[k] = static_cast<std::uint32_t>(j);
  }
}

/// out[k] = fast_atan2_positive(y[k], x[k]) for k < m (y, x ≥ 0 and finite); eight at a time
/// when `avx2`.
inline void atan2_positive_batch(const float* y, const float* x, float* out, std::size_t m,
                                 bool avx2);

#ifdef MOTH_SIMD_AVX2
MOTH_TARGET_AVX2 inline std::size_t atan2_positive_avx2(const float* y, const float* x, float* out,
                                                        std::size_t m) {
  const __m256 zero = _mm256_setzero_ps();
  std::size_t k = 0;
  for (; k + 8 <= m; k += 8) {
    const __m256 vy = _mm256_loadu_ps(y + k), vx = _mm256_loadu_ps(x + k);
    // std::max(x, y) is (x < y ? y : x), as maxps(y, x).
    const __m256 mx = _mm256_max_ps(vy, vx);
    __m256 r = atan_positive_avx2(vy, vx);
    r = _mm256_and_ps(r, _mm256_cmp_ps(mx, zero, _CMP_NEQ_UQ));  // mx = 0: 0
    _mm256_storeu_ps(out + k, r);
  }
  return k;
}
#endif

inline void atan2_positive_batch(const float* y, const float* x, float* out, std::size_t m,
                                 [[maybe_unused]] bool avx2) {
  std::size_t k = 0;
#ifdef MOTH_SIMD_AVX2
  if (avx2) k = atan2_positive_avx2(y, x, out, m);
#endif
  for (; k < m; ++k) out[k] = fast_atan2_positive(y[k], x[k]);
}

}  // namespace moth::detail
