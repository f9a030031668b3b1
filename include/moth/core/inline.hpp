#pragma once
/// \file
/// `MOTH_ALWAYS_INLINE`: forces inlining of a few hot per-voxel and per-pixel helpers whose
/// callers are too large for the compiler's own inlining budget (the occupancy map's key
/// computations were emitted out of line, a visible share of `bm_occupancy_map`'s frame time). Use sparingly, only
/// where a benchmark shows the call.

#if defined(__GNUC__) || defined(__clang__)
#define MOTH_ALWAYS_INLINE [[gnu::always_inline]] inline
/// The same for a lambda, written after its parameter list: `[&](int i) MOTH_LAMBDA_ALWAYS_INLINE { ... }`.
#define MOTH_LAMBDA_ALWAYS_INLINE __attribute__((always_inline))
#else
#define MOTH_ALWAYS_INLINE inline
#define MOTH_LAMBDA_ALWAYS_INLINE
#endif
