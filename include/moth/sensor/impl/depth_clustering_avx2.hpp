#pragma once
/// \file
/// Member definitions of `DepthClusterer`, AVX2 kernel (`MOTH_TARGET_AVX2`, chosen by
/// `label_runs<SimdIsa::kAvx2>` / `label(..., SimdIsa::kAvx2)`; see
/// moth/sensor/depth_clustering.hpp): steps 1 and 2 of a row on bit words, with the comparisons
/// of the portable code, so the same runs. Included at the end of depth_clustering.hpp; not a
/// header of its own.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "moth/core/simd.hpp"
#include "moth/sensor/depth_clustering.hpp"

#ifdef MOTH_SIMD_AVX2

namespace moth {

MOTH_TARGET_AVX2 inline void DepthClusterer::runs_of_row_avx2(float* d, int v, std::size_t w,
                                                              const DepthClusterParams& params,
                                                              bool sanitise) {
  const __m256 nan = _mm256_set1_ps(std::numeric_limits<float>::quiet_NaN());
  if (sanitise) {  // own pass: the join loop reads d[u − 1], which an in-place pass just wrote
    const __m256 zero = _mm256_setzero_ps(),
                 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
    for (std::size_t u = 0; u < w; u += 8) {  // the padding past w is NaN and stays NaN
      const __m256 x = _mm256_loadu_ps(d + u);
      const __m256 ok =
          _mm256_and_ps(_mm256_cmp_ps(x, zero, _CMP_GT_OQ), _mm256_cmp_ps(x, inf, _CMP_LT_OQ));
      _mm256_storeu_ps(d + u, _mm256_blendv_ps(nan, x, ok));
    }
  }
  const __m256 max_jump = _mm256_set1_ps(params.max_jump),
               rel = _mm256_set1_ps(params.relative_jump);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const std::size_t words = (w + 63) / 64;
  std::uint64_t* valid = valid_words_.data();
  std::uint64_t* join = join_words_.data();
  std::uint64_t any = 0;
  for (std::size_t i = 0; i < words; ++i) {
    std::uint64_t vw = 0, jw = 0;
    const std::size_t u_end = std::min(w, 64 * i + 64);
    for (std::size_t u = 64 * i; u < u_end; u += 8) {
      const __m256 a = _mm256_loadu_ps(d + u);
      const auto ok = static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(a, a, _CMP_ORD_Q)));
      if (ok == 0) continue;  // no valid pixel, so no join either (invalid stretches are long)
      const __m256 b = _mm256_loadu_ps(d + u - 1);
      const __m256 jump = _mm256_max_ps(_mm256_mul_ps(rel, _mm256_min_ps(a, b)), max_jump);
      const __m256 joined =
          _mm256_cmp_ps(_mm256_and_ps(_mm256_sub_ps(a, b), abs_mask), jump, _CMP_LE_OQ);
      const unsigned shift = static_cast<unsigned>(u - 64 * i);
      vw |= static_cast<std::uint64_t>(ok) << shift;
      jw |= static_cast<std::uint64_t>(_mm256_movemask_ps(joined)) << shift;
    }
    valid[i] = vw, join[i] = jw;
    any |= vw;
  }
  if (any == 0) return;  // no valid pixel (lanes past w read the NaN padding: no bits)
  join[words] = 0;
  const std::size_t first = runs_.size();
  std::size_t ended = first;
  for (std::size_t i = 0; i < words; ++i) {
    const std::uint64_t vw = valid[i], jw = join[i];
    std::uint64_t starts = vw & ~jw;
    std::uint64_t ends = vw & ~((jw >> 1) | (join[i + 1] << 63));  // not joined to u + 1
    const auto base = static_cast<std::int32_t>(64 * i);
    for (; starts != 0; starts &= starts - 1) {
      parent_.push_back(static_cast<std::int32_t>(runs_.size()));
      runs_.push_back(DepthRun{v, base + std::countr_zero(starts), 0, 0});
    }
    for (; ends != 0; ends &= ends - 1) runs_[ended++].end = base + std::countr_zero(ends) + 1;
  }
}

}  // namespace moth

#endif  // MOTH_SIMD_AVX2
