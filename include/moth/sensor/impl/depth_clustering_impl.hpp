#pragma once
/// \file
/// Member definitions of `DepthClusterer`, portable code (the row loop of `label_runs`, the row
/// marking the compiler vectorises, run extraction, union–find and numbering; see
/// moth/sensor/depth_clustering.hpp). Included at the end of that header; not a header of its
/// own.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>

#include "moth/core/error.hpp"
#include "moth/core/simd.hpp"
#include "moth/sensor/depth_clustering.hpp"

namespace moth {

inline const Image<std::int32_t>& DepthClusterer::label(ImageView<const float> depth_m,
                                                        const DepthClusterParams& params,
                                                        SimdIsa isa) {
  const auto copy_row = [&depth_m](int v, float* dst) {
    const int w = depth_m.width();
    if (w > 0) std::memcpy(dst, depth_m.row(v), static_cast<std::size_t>(w) * sizeof(float));
  };
#ifdef MOTH_SIMD_AVX2
  if (isa == SimdIsa::kAvx2 && simd_isa_available(SimdIsa::kAvx2)) {
    label_runs<SimdIsa::kAvx2>(depth_m.width(), depth_m.height(), params, copy_row);
    return labels();
  }
#endif
  static_cast<void>(isa);
  label_runs(depth_m.width(), depth_m.height(), params, copy_row);
  return labels();
}

template <SimdIsa Isa, class RowSource>
MOTH_ALWAYS_INLINE void DepthClusterer::label_runs(int width, int height,
                                                   const DepthClusterParams& params,
                                                   RowSource&& row_source, InvalidDepths invalid) {
  params.validate();
  if (width < 0 || height < 0)
    raise_invalid("DepthClusterer: image size ", width, "x", height, " is negative");
  prepare(width, height);
  if (width == 0 || height == 0) return;
  const std::size_t w = static_cast<std::size_t>(width);
  float* cur = row_a_.data() + 1;  // [-1] and [w] are NaN
  float* prev = row_b_.data() + 1;
  std::size_t prev_first = 0;  // runs of the previous row: [prev_first, prev_last)
  std::size_t prev_last = 0;
  for (int v = 0; v < height; ++v) {
    const std::size_t first = runs_.size();
    if constexpr (std::is_same_v<decltype(row_source(v, cur)), bool>) {
      // The source said the row has no valid pixel: no runs, nothing to unite.
      if (!row_source(v, cur)) {
        prev_first = prev_last = first;
        std::swap(cur, prev);
        continue;
      }
    } else {
      row_source(v, cur);
    }
#ifdef MOTH_SIMD_AVX2
    if constexpr (Isa == SimdIsa::kAvx2) {
      runs_of_row_avx2(cur, v, w, params, invalid != InvalidDepths::kNaN);
    } else {
      flag_row(cur, w, params, invalid != InvalidDepths::kNaN);
      extract_runs(v, w);
    }
#else
    flag_row(cur, w, params, invalid != InvalidDepths::kNaN);
    extract_runs(v, w);
#endif
    if (v > 0) unite_rows(cur, prev, first, runs_.size(), prev_first, prev_last, params);
    prev_first = first;
    prev_last = runs_.size();
    std::swap(cur, prev);
  }
  number_sets(params.min_cluster_pixels);
}

inline void DepthClusterer::prepare(int width, int height) {
  const std::size_t w = static_cast<std::size_t>(width);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  // NaN, the row, then NaN up to 16 past it: the AVX2 kernel reads eight at a time.
  if (row_a_.size() < w + 17) {
    row_a_.assign(w + 17, kNaN);
    row_b_.assign(w + 17, kNaN);
  }
  // The NaN after the row (at [0] it is never overwritten); a wider earlier image left values.
  std::fill(row_a_.begin() + static_cast<std::ptrdiff_t>(w + 1), row_a_.end(), kNaN);
  std::fill(row_b_.begin() + static_cast<std::ptrdiff_t>(w + 1), row_b_.end(), kNaN);
  if (valid_words_.size() < w / 64 + 2) {
    valid_words_.assign(w / 64 + 2, 0);
    join_words_.assign(w / 64 + 2, 0);
  }
  // + 8: flags are read eight at a time; the padding stays zero.
  if (flags_.size() < w + 8) {
    flags_.assign(w + 8, 0);
    join_.assign(w + 1, 0);
  }
  // Only [0, w) is written per row: the padding after it must be zero for this size.
  std::fill(flags_.begin() + static_cast<std::ptrdiff_t>(w), flags_.end(), 0);
  if (labels_.width() != width || labels_.height() != height)
    labels_ = Image<std::int32_t>(width, height, 0);
  runs_.clear();
  parent_.clear();
  sizes_.clear();
  valid_ = kept_ = 0;
  labels_stale_ = true;
}

MOTH_ALWAYS_INLINE void DepthClusterer::flag_row(float* d, std::size_t w,
                                                 const DepthClusterParams& params, bool sanitise) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  if (sanitise) {
    for (std::size_t u = 0; u < w; ++u) d[u] = valid(d[u]) ? d[u] : kNaN;
  }
  const float max_jump = params.max_jump, rel = params.relative_jump;
  std::int32_t* join = join_.data();
  for (std::size_t u = 0; u < w; ++u) join[u] = joins(d[u], d[u - 1], max_jump, rel);
  join[w] = 0;
  std::int32_t* f = flags_.data();
  for (std::size_t u = 0; u < w; ++u) {
    const std::int32_t ok = int(d[u] == d[u]);                      // not NaN
    f[u] = (ok & (join[u] ^ 1)) | ((ok & (join[u + 1] ^ 1)) << 1);  // kStart | kEnd
  }
}

inline void DepthClusterer::extract_runs(int v, std::size_t w) {
  const std::int32_t* f = flags_.data();
  std::int32_t begin = 0;
  for (std::size_t u0 = 0; u0 < w; u0 += 8) {
    std::uint64_t word[4];
    std::memcpy(word, f + u0, sizeof(word));  // the padding past w is zero
    if ((word[0] | word[1] | word[2] | word[3]) == 0) continue;
    for (std::size_t u = u0; u < u0 + 8; ++u) {
      const std::int32_t bits = f[u];
      if (bits & kStart) begin = static_cast<std::int32_t>(u);
      if (bits & kEnd) {
        parent_.push_back(static_cast<std::int32_t>(runs_.size()));
        runs_.push_back(DepthRun{v, begin, static_cast<std::int32_t>(u) + 1, 0});
      }
    }
  }
}

inline void DepthClusterer::unite_rows(const float* d, const float* p, std::size_t first,
                                       std::size_t last, std::size_t pfirst, std::size_t plast,
                                       const DepthClusterParams& params) {
  const bool eight = params.eight_connected;
  const float max_jump = params.max_jump, rel = params.relative_jump;
  const std::int32_t reach = eight ? 1 : 0;  // a pixel touches the row above within ±reach
  std::size_t j0 = pfirst;
  for (std::size_t i = first; i < last; ++i) {
    const DepthRun a = runs_[i];
    // Previous-row runs ending (+ reach) before a begins touch neither a nor later runs.
    while (j0 < plast && runs_[j0].end + reach <= a.begin) ++j0;
    for (std::size_t j = j0; j < plast && runs_[j].begin - reach < a.end; ++j) {
      const DepthRun& b = runs_[j];
      const std::int32_t ra = find(static_cast<std::int32_t>(i));
      const std::int32_t rb = find(static_cast<std::int32_t>(j));
      if (ra == rb) continue;  // already one set: no need to look at the pixels
      const std::int32_t lo = a.begin > b.begin ? a.begin : b.begin;
      const std::int32_t hi = a.end < b.end ? a.end : b.end;
      bool joined = any_join(d, p, 0, lo, hi, max_jump, rel);
      if (!joined && eight) {
        // above-left: pixel u of a, u − 1 of b; above-right: u of a, u + 1 of b.
        const std::int32_t llo = a.begin > b.begin + 1 ? a.begin : b.begin + 1;
        const std::int32_t lhi = a.end < b.end + 1 ? a.end : b.end + 1;
        const std::int32_t rlo = a.begin > b.begin - 1 ? a.begin : b.begin - 1;
        const std::int32_t rhi = a.end < b.end - 1 ? a.end : b.end - 1;
        joined = any_join(d, p, -1, llo, lhi, max_jump, rel) ||
                 any_join(d, p, 1, rlo, rhi, max_jump, rel);
      }
      if (!joined) continue;
      // Roots are the smallest run index of their set.
      if (ra < rb) {
        parent_[static_cast<std::size_t>(rb)] = ra;
      } else {
        parent_[static_cast<std::size_t>(ra)] = rb;
      }
    }
  }
}

inline void DepthClusterer::number_sets(std::int32_t min_size) {
  const std::size_t n = runs_.size();
  std::int32_t* parent = parent_.data();
  set_id_.resize(n);
  provisional_sizes_.clear();
  std::size_t valid_count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t root = parent[parent[k]];
    parent[k] = root;
    const std::int32_t len = runs_[k].end - runs_[k].begin;
    valid_count += static_cast<std::size_t>(len);
    if (static_cast<std::size_t>(root) == k) {
      provisional_sizes_.push_back(0);
      set_id_[k] = static_cast<std::int32_t>(provisional_sizes_.size() - 1);
    } else {
      set_id_[k] = set_id_[static_cast<std::size_t>(root)];  // root < k: already numbered
    }
    provisional_sizes_[static_cast<std::size_t>(set_id_[k])] += len;
  }
  valid_ = valid_count;
  remap_.assign(provisional_sizes_.size(), 0);
  std::size_t kept = 0;
  for (std::size_t s = 0; s < provisional_sizes_.size(); ++s) {
    const std::int32_t size = provisional_sizes_[s];
    if (size < min_size) continue;
    sizes_.push_back(size);
    kept += static_cast<std::size_t>(size);
    remap_[s] = static_cast<std::int32_t>(sizes_.size());
  }
  kept_ = kept;
  for (std::size_t k = 0; k < n; ++k) runs_[k].label = remap_[static_cast<std::size_t>(set_id_[k])];
}

inline void DepthClusterer::write_labels() const noexcept {
  labels_stale_ = false;
  const std::size_t w = static_cast<std::size_t>(labels_.width());
  std::int32_t* lab = labels_.data();
  const std::size_t n = w * static_cast<std::size_t>(labels_.height());
  std::size_t at = 0;  // first pixel not yet written
  for (const DepthRun& r : runs_) {
    const std::size_t b = static_cast<std::size_t>(r.row) * w + static_cast<std::size_t>(r.begin);
    const std::size_t e = static_cast<std::size_t>(r.row) * w + static_cast<std::size_t>(r.end);
    for (; at < b; ++at) lab[at] = 0;
    for (; at < e; ++at) lab[at] = r.label;
  }
  for (; at < n; ++at) lab[at] = 0;
}

}  // namespace moth
