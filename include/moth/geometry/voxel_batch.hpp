#pragma once
/// \file
/// Voxel arithmetic over whole clouds of packed `x, y, z` floats (the layout of
/// `std::vector<Eigen::Vector3f>` and `Eigen::Matrix3Xf`), for the per-point passes of the
/// occupancy maps: the bounding box of the points `voxel_in_range` accepts, and the index of
/// every point's voxel in a dense box-shaped grid.
///
/// Both give exactly the results of the scalar definitions (`voxel_in_range`, `voxel_of`), which
/// they use for the last few points. On x86 they go eight points at a time with AVX2 when the
/// processor has it (chosen at run time, so the library needs no -m flags) and four at a time
/// with SSE2 otherwise: the three interleaved coordinates are deinterleaved with blends and
/// permutes (AVX2) or six shuffles (SSE2). Elsewhere the scalar loop runs. A `SimdIsa`
/// (core/simd.hpp) argument selects a path explicitly (the tests run every available one against
/// the scalar definitions). Cost per point of each path: benchmarks/README.md.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "moth/core/inline.hpp"
#include "moth/core/simd.hpp"
#include "moth/geometry/voxel_key.hpp"

namespace moth {

#ifdef MOTH_SIMD_SSE2
namespace detail {
// Points i … i+3 of packed x, y, z floats as one vector a coordinate.
MOTH_ALWAYS_INLINE void load_xyz4(const float* p, __m128& x, __m128& y, __m128& z) {
  const __m128 a = _mm_loadu_ps(p);      // x0 y0 z0 x1
  const __m128 b = _mm_loadu_ps(p + 4);  // y1 z1 x2 y2
  const __m128 c = _mm_loadu_ps(p + 8);  // z2 x3 y3 z3
  const __m128 bc = _mm_shuffle_ps(b, c, _MM_SHUFFLE(0, 1, 0, 2));   // x2 y1 x3 z2
  x = _mm_shuffle_ps(a, bc, _MM_SHUFFLE(2, 0, 3, 0));                // x0 x1 x2 x3
  const __m128 ab = _mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 2, 1));   // y0 z0 y1 y1
  const __m128 bc2 = _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 0, 3, 0));  // y1 y2 z2 y3
  y = _mm_shuffle_ps(ab, bc2, _MM_SHUFFLE(3, 1, 2, 0));              // y0 y1 y2 y3
  const __m128 ab2 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2));  // z0 z0 z1 z1
  z = _mm_shuffle_ps(ab2, c, _MM_SHUFFLE(3, 0, 2, 0));               // z0 z1 z2 z3
}
// All-ones lanes where |x|, |y| and |z| are below `limit` (false for NaN, as voxel_in_range).
MOTH_ALWAYS_INLINE __m128 in_limit4(__m128 x, __m128 y, __m128 z, __m128 sign, __m128 limit) {
  return _mm_and_ps(_mm_and_ps(_mm_cmplt_ps(_mm_andnot_ps(sign, x), limit), _mm_cmplt_ps(_mm_andnot_ps(sign, y), limit)),
                    _mm_cmplt_ps(_mm_andnot_ps(sign, z), limit));
}
MOTH_ALWAYS_INLINE __m128 select4(__m128 mask, __m128 a, __m128 b) {
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}
// floor_to_int four at a time: truncate, then one down where that rounded up.
MOTH_ALWAYS_INLINE __m128i floor4(__m128 v) {
  const __m128i i = _mm_cvttps_epi32(v);
  return _mm_add_epi32(i, _mm_castps_si128(_mm_cmplt_ps(v, _mm_cvtepi32_ps(i))));
}
inline float hmin4(__m128 v) {
  alignas(16) float f[4];
  _mm_store_ps(f, v);
  return std::min(std::min(f[0], f[1]), std::min(f[2], f[3]));
}
inline float hmax4(__m128 v) {
  alignas(16) float f[4];
  _mm_store_ps(f, v);
  return std::max(std::max(f[0], f[1]), std::max(f[2], f[3]));
}
}  // namespace detail
#endif

#ifdef MOTH_SIMD_AVX2
namespace detail {
// Points i … i+7 of packed x, y, z floats as one vector a coordinate: each coordinate sits in
// distinct lanes of the three loads, so two blends gather it and one permute orders it.
MOTH_TARGET_AVX2 inline void load_xyz8(const float* p, __m256& x, __m256& y, __m256& z) {
  const __m256 a = _mm256_loadu_ps(p);       // x0 y0 z0 x1 y1 z1 x2 y2
  const __m256 b = _mm256_loadu_ps(p + 8);   // z2 x3 y3 z3 x4 y4 z4 x5
  const __m256 c = _mm256_loadu_ps(p + 16);  // y5 z5 x6 y6 z6 x7 y7 z7
  x = _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(a, b, 0x92), c, 0x24),
                               _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
  y = _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(a, b, 0x24), c, 0x49),
                               _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
  z = _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(a, b, 0x49), c, 0x92),
                               _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
}
MOTH_TARGET_AVX2 inline __m256 in_limit8(__m256 x, __m256 y, __m256 z, __m256 sign, __m256 limit) {
  return _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(_mm256_andnot_ps(sign, x), limit, _CMP_LT_OQ),
                                     _mm256_cmp_ps(_mm256_andnot_ps(sign, y), limit, _CMP_LT_OQ)),
                       _mm256_cmp_ps(_mm256_andnot_ps(sign, z), limit, _CMP_LT_OQ));
}
// Eight-wide partial box: processes points [0, 8·⌊n/8⌋), returns how many.
MOTH_TARGET_AVX2 inline std::size_t box_avx2(const float* xyz, std::size_t n, float limit, const float o[3], float lo[3],
                                             float hi[3]) {
  const __m256 sign = _mm256_set1_ps(-0.0f), lim = _mm256_set1_ps(limit);
  const __m256 ox = _mm256_set1_ps(o[0]), oy = _mm256_set1_ps(o[1]), oz = _mm256_set1_ps(o[2]);
  __m256 mnx = ox, mny = oy, mnz = oz, mxx = ox, mxy = oy, mxz = oz;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    __m256 x, y, z;
    load_xyz8(xyz + 3 * i, x, y, z);
    const __m256 ok = in_limit8(x, y, z, sign, lim);
    x = _mm256_blendv_ps(ox, x, ok), y = _mm256_blendv_ps(oy, y, ok), z = _mm256_blendv_ps(oz, z, ok);
    mnx = _mm256_min_ps(mnx, x), mny = _mm256_min_ps(mny, y), mnz = _mm256_min_ps(mnz, z);
    mxx = _mm256_max_ps(mxx, x), mxy = _mm256_max_ps(mxy, y), mxz = _mm256_max_ps(mxz, z);
  }
  alignas(32) float f[6][8];
  _mm256_store_ps(f[0], mnx), _mm256_store_ps(f[1], mny), _mm256_store_ps(f[2], mnz);
  _mm256_store_ps(f[3], mxx), _mm256_store_ps(f[4], mxy), _mm256_store_ps(f[5], mxz);
  for (int a = 0; a < 3; ++a) {
    for (int l = 0; l < 8; ++l) {
      lo[a] = std::min(lo[a], f[a][l]);
      hi[a] = std::max(hi[a], f[3 + a][l]);
    }
  }
  return i;
}
// Eight-wide grid indices of points [0, 8·⌊n/8⌋); returns how many, adds the accepted to `accepted`.
MOTH_TARGET_AVX2 inline std::size_t indices_avx2(const float* xyz, std::size_t n, float inv, float limit,
                                                 const VoxelKey& lo, std::int32_t sy, std::int32_t sz,
                                                 std::int32_t* out, std::size_t& accepted) {
  const __m256 sign = _mm256_set1_ps(-0.0f), lim = _mm256_set1_ps(limit), vinv = _mm256_set1_ps(inv);
  const __m256i lo_x = _mm256_set1_epi32(lo.x), lo_y = _mm256_set1_epi32(lo.y), lo_z = _mm256_set1_epi32(lo.z);
  const __m256i vsy = _mm256_set1_epi32(sy), vsz = _mm256_set1_epi32(sz), minus1 = _mm256_set1_epi32(-1);
  __m256i count = _mm256_setzero_si256();
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    __m256 x, y, z;
    load_xyz8(xyz + 3 * i, x, y, z);
    const __m256i ok = _mm256_castps_si256(in_limit8(x, y, z, sign, lim));
    // floor then truncate: floor_to_int for every accepted lane (the others are masked out).
    const __m256i dx = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_floor_ps(_mm256_mul_ps(x, vinv))), lo_x);
    const __m256i dy = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_floor_ps(_mm256_mul_ps(y, vinv))), lo_y);
    const __m256i dz = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_floor_ps(_mm256_mul_ps(z, vinv))), lo_z);
    const __m256i e = _mm256_add_epi32(_mm256_add_epi32(dx, _mm256_mullo_epi32(vsy, dy)), _mm256_mullo_epi32(vsz, dz));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), _mm256_blendv_epi8(minus1, e, ok));
    count = _mm256_sub_epi32(count, ok);  // −1 per accepted lane
  }
  alignas(32) std::int32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), count);
  for (const std::int32_t c : lanes) accepted += static_cast<std::size_t>(c);
  return i;
}
}  // namespace detail
#endif

/// Axis-aligned box, m.
struct PointBox {
  Eigen::Vector3f lo, hi;
};

/// A dense grid of voxels: keys `lo` … `lo + (nx, ny, nz) − 1`, voxel `k` at index
/// `(k.x − lo.x) + nx · ((k.y − lo.y) + ny · (k.z − lo.z))`.
struct VoxelGridShape {
  VoxelKey lo{};
  std::int32_t nx = 0, ny = 0, nz = 0;

  /// Voxels in the grid.
  [[nodiscard]] std::int64_t cells() const noexcept {
    return static_cast<std::int64_t>(nx) * static_cast<std::int64_t>(ny) * static_cast<std::int64_t>(nz);
  }
};

/// Largest grid for which `voxel_grid_indices` goes four points at a time with SSE2 (which has no
/// 32-bit multiply, so it computes indices in float, exact below 2^24); larger grids take the
/// scalar loop there.
inline constexpr std::int64_t kMaxBatchGridCells = std::int64_t{1} << 24;

/// The box of `origin` and of the points among `xyz[0 .. 3n)` that `voxel_in_range(p, resolution)`
/// accepts (the others, NaN and ±inf among them, are left out).
/// `isa` must be available (`simd_isa_available`).
[[nodiscard]] inline PointBox accepted_points_box(const float* xyz, std::size_t n, const Eigen::Vector3f& origin,
                                                   float resolution, SimdIsa isa = best_simd_isa()) {
  const float limit = static_cast<float>(kMaxVoxelCoordinate) * resolution;  // as voxel_in_range
  float lx = origin.x(), ly = origin.y(), lz = origin.z(), hx = lx, hy = ly, hz = lz;
  std::size_t i = 0;
#ifdef MOTH_SIMD_AVX2
  if (isa == SimdIsa::kAvx2) {
    float o[3] = {lx, ly, lz}, lo[3] = {lx, ly, lz}, hi[3] = {lx, ly, lz};
    i = detail::box_avx2(xyz, n, limit, o, lo, hi);
    lx = lo[0], ly = lo[1], lz = lo[2], hx = hi[0], hy = hi[1], hz = hi[2];
  }
#endif
#ifdef MOTH_SIMD_SSE2
  if (isa == SimdIsa::kSse2 && n >= 4) {
    const __m128 sign = _mm_set1_ps(-0.0f), lim = _mm_set1_ps(limit);
    const __m128 ox = _mm_set1_ps(origin.x()), oy = _mm_set1_ps(origin.y()), oz = _mm_set1_ps(origin.z());
    __m128 mnx = ox, mny = oy, mnz = oz, mxx = ox, mxy = oy, mxz = oz;
    for (; i + 4 <= n; i += 4) {
      __m128 x, y, z;
      detail::load_xyz4(xyz + 3 * i, x, y, z);
      const __m128 ok = detail::in_limit4(x, y, z, sign, lim);
      x = detail::select4(ok, x, ox), y = detail::select4(ok, y, oy), z = detail::select4(ok, z, oz);
      mnx = _mm_min_ps(mnx, x), mny = _mm_min_ps(mny, y), mnz = _mm_min_ps(mnz, z);
      mxx = _mm_max_ps(mxx, x), mxy = _mm_max_ps(mxy, y), mxz = _mm_max_ps(mxz, z);
    }
    lx = detail::hmin4(mnx), ly = detail::hmin4(mny), lz = detail::hmin4(mnz);
    hx = detail::hmax4(mxx), hy = detail::hmax4(mxy), hz = detail::hmax4(mxz);
  }
#endif
  for (; i < n; ++i) {
    const Eigen::Vector3f p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    if (!voxel_in_range(p, resolution)) continue;
    lx = std::min(lx, p.x()), ly = std::min(ly, p.y()), lz = std::min(lz, p.z());
    hx = std::max(hx, p.x()), hy = std::max(hy, p.y()), hz = std::max(hz, p.z());
  }
  return {{lx, ly, lz}, {hx, hy, hz}};
}

/// `out[i]` = index in `grid` of `voxel_of(point i, resolution)`, or −1 when `voxel_in_range`
/// rejects point i; returns the number of rejected points. Every accepted point must lie in the
/// grid (build it from `accepted_points_box`), and `grid.cells()` must fit an `int32_t`.
/// `isa` must be available (`simd_isa_available`).
inline std::size_t voxel_grid_indices(const float* xyz, std::size_t n, float resolution, const VoxelGridShape& grid,
                                      std::int32_t* out, SimdIsa isa = best_simd_isa()) {
  const float inv = 1.0f / resolution;  // as voxel_of
  const float limit = static_cast<float>(kMaxVoxelCoordinate) * resolution;
  const std::int32_t sy = grid.nx, sz = grid.nx * grid.ny;
  std::size_t accepted = 0, i = 0;
#ifdef MOTH_SIMD_AVX2
  if (isa == SimdIsa::kAvx2) i = detail::indices_avx2(xyz, n, inv, limit, grid.lo, sy, sz, out, accepted);
#endif
#ifdef MOTH_SIMD_SSE2
  if (isa == SimdIsa::kSse2 && n >= 4 && grid.cells() <= kMaxBatchGridCells) {
    const __m128 sign = _mm_set1_ps(-0.0f), lim = _mm_set1_ps(limit), vinv = _mm_set1_ps(inv);
    const __m128i lo_x = _mm_set1_epi32(grid.lo.x), lo_y = _mm_set1_epi32(grid.lo.y), lo_z = _mm_set1_epi32(grid.lo.z);
    const __m128 fsy = _mm_set1_ps(static_cast<float>(sy)), fsz = _mm_set1_ps(static_cast<float>(sz));
    __m128i count = _mm_setzero_si128();
    for (; i + 4 <= n; i += 4) {
      __m128 x, y, z;
      detail::load_xyz4(xyz + 3 * i, x, y, z);
      const __m128 ok = detail::in_limit4(x, y, z, sign, lim);
      // Offsets from the grid's corner: small integers, so the index below is exact in float.
      const __m128 dx = _mm_cvtepi32_ps(_mm_sub_epi32(detail::floor4(_mm_mul_ps(x, vinv)), lo_x));
      const __m128 dy = _mm_cvtepi32_ps(_mm_sub_epi32(detail::floor4(_mm_mul_ps(y, vinv)), lo_y));
      const __m128 dz = _mm_cvtepi32_ps(_mm_sub_epi32(detail::floor4(_mm_mul_ps(z, vinv)), lo_z));
      const __m128i e = _mm_cvttps_epi32(_mm_add_ps(_mm_add_ps(dx, _mm_mul_ps(fsy, dy)), _mm_mul_ps(fsz, dz)));
      const __m128i okm = _mm_castps_si128(ok);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), _mm_or_si128(_mm_and_si128(okm, e), _mm_andnot_si128(okm, _mm_set1_epi32(-1))));
      count = _mm_sub_epi32(count, okm);  // −1 per accepted lane
    }
    alignas(16) std::int32_t lanes[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(lanes), count);
    accepted = static_cast<std::size_t>(lanes[0]) + static_cast<std::size_t>(lanes[1]) +
               static_cast<std::size_t>(lanes[2]) + static_cast<std::size_t>(lanes[3]);
  }
#endif
  for (; i < n; ++i) {
    const Eigen::Vector3f p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    if (!voxel_in_range(p, resolution)) {
      out[i] = -1;
      continue;
    }
    const VoxelKey k = voxel_of_scaled(p, inv);
    out[i] = (k.x - grid.lo.x) + sy * (k.y - grid.lo.y) + sz * (k.z - grid.lo.z);
    ++accepted;
  }
  return n - accepted;
}

}  // namespace moth
