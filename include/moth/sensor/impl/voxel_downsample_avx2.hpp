#pragma once
/// \file
/// Member definitions of `VoxelDownsampler`, AVX2 kernels (`MOTH_TARGET_AVX2`, chosen by the
/// caller of `add_points<SimdIsa::kAvx2>` / `add_block_unchecked_avx2`; see
/// moth/sensor/voxel_downsample.hpp): voxel indices, fractions and their prefix sums eight points
/// at a time. The same integer sums as the portable block kernel, so the same centroids, bit for
/// bit. Included at the end of voxel_downsample.hpp; not a header of its own.

#include <bit>
#include <cstddef>
#include <cstdint>

#include "moth/core/simd.hpp"
#include "moth/sensor/voxel_downsample.hpp"

#ifdef MOTH_SIMD_AVX2

namespace moth {

struct VoxelDownsampler::Avx2Coord {
  __m256i carry;   // the sum of the earlier vectors, broadcast
  __m256i last_q;  // lane 0: the q of the previous point
  __m256i absmax;
};

template <bool kCheck>
MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void VoxelDownsampler::coord_avx2(__m256 s, Avx2Coord& c,
                                                                      __m256i& same,
                                                                      std::int32_t* q_out,
                                                                      std::uint32_t* e_out) {
  const __m256i rotate = _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6);
  const __m256i last = _mm256_set1_epi32(7);
  if constexpr (kCheck) {
    c.absmax = _mm256_max_epi32(
        c.absmax, _mm256_and_si256(_mm256_castps_si256(s), _mm256_set1_epi32(0x7fffffff)));
  }
  const __m256 fl = _mm256_floor_ps(s);
  const __m256i q = _mm256_cvttps_epi32(fl);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(q_out), q);
  // The previous point's q: this vector rotated by one lane, lane 0 from the last vector
  // rotated (its lane 7).
  const __m256i rotated = _mm256_permutevar8x32_epi32(q, rotate);
  same = _mm256_and_si256(same, _mm256_cmpeq_epi32(q, _mm256_blend_epi32(rotated, c.last_q, 0x01)));
  c.last_q = rotated;
  // Inclusive prefix sum of the fractions: within each 128-bit half, then across.
  __m256i f =
      _mm256_cvttps_epi32(_mm256_mul_ps(_mm256_sub_ps(s, fl), _mm256_set1_ps(kFractionOne)));
  f = _mm256_add_epi32(f, _mm256_slli_si256(f, 4));
  f = _mm256_add_epi32(f, _mm256_slli_si256(f, 8));
  f = _mm256_add_epi32(f, _mm256_permute2x128_si256(_mm256_shuffle_epi32(f, 0xFF), f, 0x08));
  f = _mm256_add_epi32(f, c.carry);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(e_out), f);
  c.carry = _mm256_permutevar8x32_epi32(f, last);
}

template <bool kCheck, bool kTail, class Source>
MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void VoxelDownsampler::step_avx2(const Source& source,
                                                                     std::size_t j, std::size_t m,
                                                                     __m256 inv, Avx2Coord& cx,
                                                                     Avx2Coord& cy, Avx2Coord& cz,
                                                                     std::uint64_t& starts) {
  __m256 x, y, z;
  if constexpr (kTail) {
    source.partial(j, m - j, x, y, z);
  } else {
    source.full(j, x, y, z);
  }
  __m256 sx = _mm256_mul_ps(x, inv), sy = _mm256_mul_ps(y, inv), sz = _mm256_mul_ps(z, inv);
  if constexpr (kTail) {  // lanes past the block: 0
    const __m256 live = _mm256_castsi256_ps(avx2_first_lanes(m - j));
    sx = _mm256_and_ps(sx, live), sy = _mm256_and_ps(sy, live), sz = _mm256_and_ps(sz, live);
  }
  __m256i same = _mm256_set1_epi32(-1);
  coord_avx2<kCheck>(sx, cx, same, q_[0] + kPad + j, e_[0] + 1 + j);
  coord_avx2<kCheck>(sy, cy, same, q_[1] + kPad + j, e_[1] + 1 + j);
  coord_avx2<kCheck>(sz, cz, same, q_[2] + kPad + j, e_[2] + 1 + j);
  starts |= static_cast<std::uint64_t>(~_mm256_movemask_ps(_mm256_castsi256_ps(same)) & 0xFF) << j;
}

template <bool kCheck, class Source>
MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE bool VoxelDownsampler::block_avx2_impl(const Source& source,
                                                                           std::size_t m) {
  const __m256 inv = _mm256_set1_ps(inv_);
  const auto start = [this](int c) { return pending_n_ != 0 ? pending_q_[c] : kNoVoxel; };
  Avx2Coord cx{_mm256_setzero_si256(), _mm256_set1_epi32(start(0)), _mm256_setzero_si256()};
  Avx2Coord cy{_mm256_setzero_si256(), _mm256_set1_epi32(start(1)), _mm256_setzero_si256()};
  Avx2Coord cz{_mm256_setzero_si256(), _mm256_set1_epi32(start(2)), _mm256_setzero_si256()};
  std::uint64_t starts = 0;
  std::size_t j = 0;
  for (; j + 8 <= m; j += 8) step_avx2<kCheck, false>(source, j, m, inv, cx, cy, cz, starts);
  if (j < m) step_avx2<kCheck, true>(source, j, m, inv, cx, cy, cz, starts);
  e_[0][0] = e_[1][0] = e_[2][0] = 0;
  starts_ = m == kBlock ? starts : starts & ((std::uint64_t{1} << m) - 1);
  if constexpr (kCheck) {
    // Every |s| < kMaxVoxelIndex (as bits: NaN and ±inf are above).
    const __m256i absmax = _mm256_max_epi32(_mm256_max_epi32(cx.absmax, cy.absmax), cz.absmax);
    const __m256i limit =
        _mm256_set1_epi32(std::bit_cast<std::int32_t>(static_cast<float>(kMaxVoxelIndex)));
    return _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(limit, absmax))) == 0xFF;
  }
  return true;
}

struct VoxelDownsampler::ArraysAvx2 {
  const float *x, *y, *z;
  MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void full(std::size_t j, __m256& ox, __m256& oy,
                                                __m256& oz) const {
    ox = _mm256_loadu_ps(x + j), oy = _mm256_loadu_ps(y + j), oz = _mm256_loadu_ps(z + j);
  }
  MOTH_TARGET_AVX2 MOTH_ALWAYS_INLINE void partial(std::size_t j, std::size_t live, __m256& ox,
                                                   __m256& oy, __m256& oz) const {
    const __m256i mask = avx2_first_lanes(live);
    ox = _mm256_maskload_ps(x + j, mask), oy = _mm256_maskload_ps(y + j, mask),
    oz = _mm256_maskload_ps(z + j, mask);
  }
};

MOTH_TARGET_AVX2 inline void VoxelDownsampler::block_avx2(const float* x, const float* y,
                                                          const float* z, std::size_t m) {
  if (!block_avx2_impl<true>(ArraysAvx2{x, y, z}, m)) check_block(x, y, z, m);  // throws
}

}  // namespace moth

#endif  // MOTH_SIMD_AVX2
