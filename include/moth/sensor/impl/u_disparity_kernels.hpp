#pragma once
/// \file
/// Row kernels of `UDisparityLifter` (moth/sensor/u_disparity.hpp): plain loops that the
/// compiler vectorises, compiled a second time for AVX2 and chosen at run time as in
/// moth/core/simd.hpp. Every kernel gives the same bits on every path: they only multiply,
/// divide and compare (no sums whose order could change, no fused multiply–add).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "moth/core/simd.hpp"
#include "moth/sensor/lifter.hpp"  // detail::pack_lanes

namespace moth::detail {

/// The disparity bin of each of the `n` disparities `d[i]` of one row, or `skip` for a pixel
/// that is invalid (not in (0, `max_d`): NaN, ≤ 0, too large) or on the floor (|d − `floor_d`|
/// ≤ `tol`): bin = int(d · `inv_bin`) (at most `skip` − 1, should d · inv_bin round up to the
/// bin count).
inline void bin_row_plain(const float* d, std::size_t n, float inv_bin, float max_d, float floor_d,
                          float tol, std::uint16_t skip, std::uint16_t* bins) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    const float di = d[i];
    const bool keep = di > 0.0f && di < max_d && !(std::abs(di - floor_d) <= tol);
    const int b = std::min(static_cast<int>(di * inv_bin), skip - 1);
    bins[i] = keep ? static_cast<std::uint16_t>(b) : skip;
  }
}

/// Where `segment_scatter` writes the segment pixels of a row, each segment's in raster order:
/// segment s's next point goes to `x`, `y`, `z` at index `fill[s]`, which then advances; with
/// `points` (else null), also as packed x y z floats to `points[s]` and its pixel index
/// `pixel_base` + column to `pixels[s]`, both at `fill[s]` − `offsets[s]`. Every region (each
/// segment's part of `x`, `y`, `z`, and each `points[s]`, `pixels[s]`) has room for 8 more
/// values than it receives: a group of 8 lanes is stored whole. `in_box[s]` counts the pixels
/// at columns [`box_u0`, `box_u1`] (none when `box_u0` > `box_u1`).
struct SegmentSink {
  float *x = nullptr, *y = nullptr, *z = nullptr;
  std::size_t* fill = nullptr;
  const std::size_t* offsets = nullptr;
  float* const* points = nullptr;
  std::int32_t* const* pixels = nullptr;
  std::int32_t pixel_base = 0;
  std::int32_t* in_box = nullptr;
  std::int32_t box_u0 = 1, box_u1 = 0;
};

/// One segment pixel (segment `s`, row column `col`, point (`x`, `y`, `z`)) into `sink`.
inline void sink_pixel(const SegmentSink& sink, std::int32_t s, std::int32_t col, float x, float y,
                       float z) noexcept {
  const std::size_t seg = static_cast<std::size_t>(s), at = sink.fill[seg];
  sink.x[at] = x, sink.y[at] = y, sink.z[at] = z;
  if (sink.points != nullptr) {
    const std::size_t r = at - sink.offsets[seg];
    float* p = sink.points[seg] + 3 * r;
    p[0] = x, p[1] = y, p[2] = z;
    sink.pixels[seg][r] = sink.pixel_base + col;
  }
  sink.in_box[seg] += col >= sink.box_u0 && col <= sink.box_u1 ? 1 : 0;
  sink.fill[seg] = at + 1;
}

/// The segment pixels of one row and their points in one pass, written straight to their
/// segments (`SegmentSink`), from column `first` on: for i in [first, `n`), s =
/// `labels[bins[i] · n + i]` (the (column, bin) cell's segment, < 0 for none) and, for s ≥ 0,
/// z = `fb` / `d[i]` and (x, y) = (`xyz[3i]`, `xyz[3i + 1]`) · (z / `xyz[3i + 2]`); pixels
/// without a ray (ray z ≤ 0 or NaN) are left out.
inline void segment_scatter_plain(const std::uint16_t* bins, std::size_t n,
                                  const std::int32_t* labels, const float* d, const float* xyz,
                                  float fb, const SegmentSink& sink,
                                  std::size_t first = 0) noexcept {
  for (std::size_t i = first; i < n; ++i) {
    const std::int32_t s = labels[static_cast<std::size_t>(bins[i]) * n + i];
    if (s < 0) continue;
    const float zi = fb / d[i];
    const float r = xyz[3 * i + 2];
    if (!(r > 0.0f)) continue;
    const float sc = zi / r;
    sink_pixel(sink, s, static_cast<std::int32_t>(i), xyz[3 * i] * sc, xyz[3 * i + 1] * sc, zi);
  }
}

#ifdef MOTH_SIMD_AVX2
// x, y and z of the eight packed rays at `p` (24 floats, x y z x y z ...): the 128-bit
// quarters of pixels 0–3 and 4–7 side by side, then five shuffles.
MOTH_TARGET_AVX2 inline void deinterleave_rays_avx2(const float* p, __m256& x, __m256& y,
                                                    __m256& z) noexcept {
  const __m256 m03 =
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(p + 12), 1);
  const __m256 m14 =
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 4)), _mm_loadu_ps(p + 16), 1);
  const __m256 m25 =
      _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 8)), _mm_loadu_ps(p + 20), 1);
  const __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));
  const __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));
  x = _mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0));
  y = _mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
  z = _mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1));
}

// Eight points (`vx`, `vy`, `vz` lanes) as packed x y z triples to `o` (24 floats):
// `deinterleave_rays_avx2` backwards.
MOTH_TARGET_AVX2 inline void interleave_eight_avx2(__m256 vx, __m256 vy, __m256 vz,
                                                   float* o) noexcept {
  const __m256 rxy = _mm256_shuffle_ps(vx, vy, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 ryz = _mm256_shuffle_ps(vy, vz, _MM_SHUFFLE(3, 1, 3, 1));
  const __m256 rzx = _mm256_shuffle_ps(vz, vx, _MM_SHUFFLE(3, 1, 2, 0));
  const __m256 r03 = _mm256_shuffle_ps(rxy, rzx, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 r14 = _mm256_shuffle_ps(ryz, rxy, _MM_SHUFFLE(3, 1, 2, 0));
  const __m256 r25 = _mm256_shuffle_ps(rzx, ryz, _MM_SHUFFLE(3, 1, 3, 1));
  _mm_storeu_ps(o, _mm256_castps256_ps128(r03));
  _mm_storeu_ps(o + 4, _mm256_castps256_ps128(r14));
  _mm_storeu_ps(o + 8, _mm256_castps256_ps128(r25));
  _mm_storeu_ps(o + 12, _mm256_extractf128_ps(r03, 1));
  _mm_storeu_ps(o + 16, _mm256_extractf128_ps(r14, 1));
  _mm_storeu_ps(o + 20, _mm256_extractf128_ps(r25, 1));
}

// `segment_scatter_plain`, eight pixels at a time: the cells' labels gathered, every pixel
// back-projected from contiguous loads (rays deinterleaved), the segment pixels with a ray
// packed to the front by a permutation; a group whose packed pixels all belong to one segment
// (most: a row crosses few segments) is stored to it whole, with its points interleaved from
// the registers, a mixed group a pixel at a time. Groups of eight invalid or floor pixels skip
// the gather.
MOTH_TARGET_AVX2 inline void segment_scatter_avx2(const std::uint16_t* bins, std::size_t n,
                                                  std::uint16_t skip, const std::int32_t* labels,
                                                  const float* d, const float* xyz, float fb,
                                                  const SegmentSink& sink) noexcept {
  const auto& kPack = pack_lanes();
  const __m128i vskip = _mm_set1_epi16(static_cast<short>(skip));
  const __m256i vn = _mm256_set1_epi32(static_cast<int>(n));
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i none = _mm256_set1_epi32(-1);
  const __m256 vfb = _mm256_set1_ps(fb);
  const __m256i vbase = _mm256_set1_epi32(sink.pixel_base);
  const __m256i box_lo = _mm256_set1_epi32(sink.box_u0 - 1),
                box_hi = _mm256_set1_epi32(sink.box_u1 + 1);
  const bool boxed = sink.box_u0 <= sink.box_u1;
  // The segment of the last whole group and its fill, kept in registers while the groups
  // stay in it (written back before any other write to `sink.fill`).
  constexpr std::size_t kNone = ~std::size_t{0};
  std::size_t cur = kNone, at = 0, first = 0;
  float* pts = nullptr;
  std::int32_t* pix = nullptr;
  const auto write_back = [&] {
    if (cur != kNone) sink.fill[cur] = at;
    cur = kNone;
  };
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m128i b16 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(bins + i));
    // Eight invalid or floor pixels (the skip bin, whose labels are all −1): no gather.
    if (_mm_movemask_epi8(_mm_cmpeq_epi16(b16, vskip)) == 0xFFFF) continue;
    const __m256i b = _mm256_cvtepu16_epi32(b16);
    const __m256i c = _mm256_add_epi32(iota, _mm256_set1_epi32(static_cast<int>(i)));
    const __m256i cell = _mm256_add_epi32(_mm256_mullo_epi32(b, vn), c);
    const __m256i s = _mm256_i32gather_epi32(labels, cell, 4);
    const __m256 is_seg = _mm256_castsi256_ps(_mm256_cmpgt_epi32(s, none));
    if (_mm256_movemask_ps(is_seg) == 0) continue;
    __m256 rx, ry, rz;
    deinterleave_rays_avx2(xyz + 3 * i, rx, ry, rz);
    const int mask = _mm256_movemask_ps(
        _mm256_and_ps(is_seg, _mm256_cmp_ps(rz, _mm256_setzero_ps(), _CMP_GT_OQ)));
    if (mask == 0) continue;
    const __m256 zi = _mm256_div_ps(vfb, _mm256_loadu_ps(d + i));
    const __m256 sc = _mm256_div_ps(zi, rz);
    const __m256i perm = _mm256_loadu_si256(
        reinterpret_cast<const __m256i*>(kPack[static_cast<std::size_t>(mask)].data()));
    const __m256 px = _mm256_permutevar8x32_ps(_mm256_mul_ps(rx, sc), perm);
    const __m256 py = _mm256_permutevar8x32_ps(_mm256_mul_ps(ry, sc), perm);
    const __m256 pz = _mm256_permutevar8x32_ps(zi, perm);
    const __m256i pc = _mm256_permutevar8x32_epi32(c, perm);
    const __m256i ps = _mm256_permutevar8x32_epi32(s, perm);
    const std::int32_t s0 = _mm256_cvtsi256_si32(ps);  // the first segment pixel's
    const int same =
        _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(s, _mm256_set1_epi32(s0))));
    const int k = __builtin_popcount(static_cast<unsigned>(mask));
    if ((same & mask) == mask) {
      const std::size_t seg = static_cast<std::size_t>(s0);
      if (seg != cur) {
        write_back();
        cur = seg, at = sink.fill[seg], first = sink.offsets[seg];
        if (sink.points != nullptr) pts = sink.points[seg], pix = sink.pixels[seg];
      }
      _mm256_storeu_ps(sink.x + at, px);
      _mm256_storeu_ps(sink.y + at, py);
      _mm256_storeu_ps(sink.z + at, pz);
      if (sink.points != nullptr) {
        const std::size_t r = at - first;
        interleave_eight_avx2(px, py, pz, pts + 3 * r);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(pix + r), _mm256_add_epi32(pc, vbase));
      }
      if (boxed) {
        const __m256i in =
            _mm256_and_si256(_mm256_cmpgt_epi32(c, box_lo), _mm256_cmpgt_epi32(box_hi, c));
        sink.in_box[seg] += __builtin_popcount(
            static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(in)) & mask));
      }
      at += static_cast<std::size_t>(k);
      continue;
    }
    write_back();
    alignas(32) float lx[8], ly[8], lz[8];
    alignas(32) std::int32_t lc[8], ls[8];
    _mm256_store_ps(lx, px), _mm256_store_ps(ly, py), _mm256_store_ps(lz, pz);
    _mm256_store_si256(reinterpret_cast<__m256i*>(lc), pc);
    _mm256_store_si256(reinterpret_cast<__m256i*>(ls), ps);
    for (int t = 0; t < k; ++t) sink_pixel(sink, ls[t], lc[t], lx[t], ly[t], lz[t]);
  }
  write_back();
  segment_scatter_plain(bins, n, labels, d, xyz, fb, sink, i);
}

// Eight pixels of `bin_row_avx2` as 32-bit bins.
MOTH_TARGET_AVX2 inline __m256i bin_eight_avx2(const float* p, __m256 vinv, __m256 vmax,
                                               __m256 vfloor, __m256 vtol, __m256i vlast,
                                               __m256i vskip) noexcept {
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
  const __m256 di = _mm256_loadu_ps(p);
  const __m256 off = _mm256_and_ps(_mm256_sub_ps(di, vfloor), abs_mask);
  const __m256 valid = _mm256_and_ps(_mm256_cmp_ps(di, _mm256_setzero_ps(), _CMP_GT_OQ),
                                     _mm256_cmp_ps(di, vmax, _CMP_LT_OQ));
  const __m256 keep = _mm256_and_ps(valid, _mm256_cmp_ps(off, vtol, _CMP_NLE_UQ));
  const __m256i b = _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_mul_ps(di, vinv)), vlast);
  return _mm256_blendv_epi8(vskip, b, _mm256_castps_si256(keep));
}

MOTH_TARGET_AVX2 inline void bin_row_avx2(const float* d, std::size_t n, float inv_bin, float max_d,
                                          float floor_d, float tol, std::uint16_t skip,
                                          std::uint16_t* bins) noexcept {
  const __m256 vinv = _mm256_set1_ps(inv_bin), vfloor = _mm256_set1_ps(floor_d);
  const __m256 vmax = _mm256_set1_ps(max_d);
  const __m256 vtol = _mm256_set1_ps(tol);
  const __m256i vlast = _mm256_set1_epi32(skip - 1), vskip = _mm256_set1_epi32(skip);
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    // packus interleaves the 128-bit halves; the permutation restores pixel order.
    const __m256i packed =
        _mm256_packus_epi32(bin_eight_avx2(d + i, vinv, vmax, vfloor, vtol, vlast, vskip),
                            bin_eight_avx2(d + i + 8, vinv, vmax, vfloor, vtol, vlast, vskip));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(bins + i),
                        _mm256_permute4x64_epi64(packed, 0xD8));
  }
  bin_row_plain(d + i, n - i, inv_bin, max_d, floor_d, tol, skip, bins + i);
}

#endif

/// `segment_scatter_plain` with the fastest kernel available; `skip` is the bin of invalid and
/// floor pixels, whose labels are all −1. The gather's 32-bit cell indices need (bins + 1) · n
/// < 2^31, which `UDisparityParams` (at most 65535 bins) and image widths under 32768 give;
/// wider rows take the plain loop.
inline void segment_scatter(const std::uint16_t* bins, std::size_t n, std::uint16_t skip,
                            const std::int32_t* labels, const float* d, const float* xyz, float fb,
                            const SegmentSink& sink) noexcept {
#ifdef MOTH_SIMD_AVX2
  if (n < 32768 && simd_isa_available(SimdIsa::kAvx2)) {
    return segment_scatter_avx2(bins, n, skip, labels, d, xyz, fb, sink);
  }
#endif
  segment_scatter_plain(bins, n, labels, d, xyz, fb, sink);
}

/// `bin_row_plain` with the fastest kernel available.
inline void bin_row(const float* d, std::size_t n, float inv_bin, float max_d, float floor_d,
                    float tol, std::uint16_t skip, std::uint16_t* bins) noexcept {
#ifdef MOTH_SIMD_AVX2
  if (simd_isa_available(SimdIsa::kAvx2)) {
    return bin_row_avx2(d, n, inv_bin, max_d, floor_d, tol, skip, bins);
  }
#endif
  bin_row_plain(d, n, inv_bin, max_d, floor_d, tol, skip, bins);
}

}  // namespace moth::detail
