#pragma once
/// \file
/// Which SIMD instruction sets moth's hot loops may use, detected at run time: the library is
/// built for the x86-64 baseline (SSE2) and needs no -m flags, yet runs its batch kernels with
/// AVX2 on processors that have it. A kernel meant for AVX2 is a function marked
/// `MOTH_TARGET_AVX2` (its own intrinsics, or plain loops inlined into it, which the compiler then
/// vectorises eight floats wide), chosen when `simd_isa_available(SimdIsa::kAvx2)`.
///
/// `MOTH_SIMD_SSE2` and `MOTH_SIMD_AVX2` are defined where those paths are compiled: SSE2 on
/// x86-64, AVX2 dispatch with GCC and Clang on x86-64. Elsewhere (ARM) the scalar code runs.

#include <cstddef>
#include <cstdint>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define MOTH_SIMD_SSE2 1
#endif
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#define MOTH_SIMD_AVX2 1
#define MOTH_TARGET_AVX2 __attribute__((target("avx2")))
#endif

namespace moth {

/// Instruction sets of moth's batch kernels.
enum class SimdIsa : std::uint8_t {
  kScalar,  ///< Plain C++, one element at a time (any target).
  kSse2,    ///< Four floats at a time (the x86-64 baseline).
  kAvx2,    ///< Eight floats at a time (x86-64 processors since about 2013).
};

/// Whether this build and this processor can run `isa`.
[[nodiscard]] inline bool simd_isa_available(SimdIsa isa) noexcept {
  switch (isa) {
    case SimdIsa::kScalar:
      return true;
    case SimdIsa::kSse2:
#ifdef MOTH_SIMD_SSE2
      return true;
#else
      return false;
#endif
    case SimdIsa::kAvx2:
#ifdef MOTH_SIMD_AVX2
    {
      static const bool has = __builtin_cpu_supports("avx2") != 0;
      return has;
    }
#else
      return false;
#endif
  }
  return false;
}

#ifdef MOTH_SIMD_AVX2
/// For AVX2 kernels: all ones in the 32-bit lanes [0, n) of a vector of eight, zero in the
/// others (a mask for `_mm256_maskload_ps` or for clearing lanes past the end of the data).
MOTH_TARGET_AVX2 inline __m256i avx2_first_lanes(std::size_t n) noexcept {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(n < 8 ? n : 8)),
                            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}
#endif

/// The fastest available `SimdIsa`.
[[nodiscard]] inline SimdIsa best_simd_isa() noexcept {
  if (simd_isa_available(SimdIsa::kAvx2)) return SimdIsa::kAvx2;
  if (simd_isa_available(SimdIsa::kSse2)) return SimdIsa::kSse2;
  return SimdIsa::kScalar;
}

}  // namespace moth
