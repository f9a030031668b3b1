#pragma once
/// \file
/// Clustering of a depth image in image space (paper 000, Algorithm 1 line 2): neighbouring
/// pixels whose depths are close belong to one surface patch; small patches (flying pixels at
/// depth edges, specks of multi-path noise) are dropped. This replaces the median filter and
/// radius outlier removal that practitioners run on the 3D cloud, at a fraction of the cost:
/// O(pixels), no spatial search.
///
/// Two valid pixels that are 4-neighbours (or 8-neighbours) are joined when
///   |d1 − d2| ≤ max(max_jump, relative_jump · min(d1, d2)),
/// with depths in metres (range or z, whatever the image holds). A pixel is valid when its
/// depth is finite and > 0.
///
/// Algorithm (run-based union–find, one pass over the image, rows consumed as they arrive, so
/// that a caller can decode each row just before it is clustered):
/// 1. per row, invalid depths become NaN (every comparison with NaN is false, so the join test
///    alone rejects them), then branch-free loops the compiler vectorises mark each pixel that
///    starts a run (valid, not joined to its left neighbour) or ends one (valid, not joined to
///    its right neighbour);
/// 2. the row's runs — maximal sequences of horizontally joined valid pixels — are extracted
///    from those marks, eight pixels without a mark skipped at a time;
/// 3. each run is united with the runs of the previous row that it overlaps (widened by one
///    pixel when 8-connected) if a vertical (or diagonal) join exists in the overlap. The
///    union–find works on runs, not pixels; the overlap is scanned only for pairs that are not
///    yet in one set, and the scan stops at the first join (usually the first pixel);
/// 4. sets are numbered in raster order of their first run (= of their first pixel) and sized
///    by summing run lengths; small sets are dropped and each run gets its final label.
/// With AVX2 (`label_runs<SimdIsa::kAvx2>`, `label(..., SimdIsa)`) steps 1 and 2 work on bit
/// words instead: eight pixels at a time give their valid and joined-to-the-left bits, run
/// starts and ends are word operations on them, and eight invalid pixels skip the join test.
/// The labels, numbering and sizes are exactly those of a per-pixel flood fill (the test oracle),
/// with either kernel.
/// The per-pixel label image is written from the runs only when it is asked for (`label`,
/// `labels`); `DepthToCloud` reads the runs. Measured on the simulated HoloLens 2 frames of
/// `bm_depth_to_cloud` (Release, one shared core, best of 7 × 200 calls), `label` including the
/// label image: AHAT 512×512 0.87 → 0.32 ms, long throw 320×288 0.45 → 0.16 ms, compared with
/// the per-pixel union–find (path halving, raster-order roots) it replaces.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"
#include "moth/core/inline.hpp"
#include "moth/core/simd.hpp"

namespace moth {

/// Parameters of `DepthClusterer`.
struct DepthClusterParams {
  float max_jump = 0.05f;  ///< Absolute depth step that still joins neighbours, m, finite, ≥ 0.
  float relative_jump = 0.03f;   ///< Depth step as a fraction of the nearer depth, in [0, 1].
  int min_cluster_pixels = 30;   ///< Clusters with fewer pixels are dropped, ≥ 1.
  bool eight_connected = false;  ///< Join diagonal neighbours too.

  /// Throws `InvalidArgument` naming the first field out of its range.
  void validate() const {
    require_in_range("DepthClusterParams.max_jump", max_jump, 0.0f,
                     std::numeric_limits<float>::max());
    require_in_range("DepthClusterParams.relative_jump", relative_jump, 0.0f, 1.0f);
    require_in_range("DepthClusterParams.min_cluster_pixels", min_cluster_pixels, 1,
                     std::numeric_limits<int>::max());
  }
};

/// How a row source of `DepthClusterer::label_runs` writes invalid pixels.
enum class InvalidDepths : std::uint8_t {
  kAny,  ///< Any invalid value (0, NaN, ±inf, negative); the clusterer tests every pixel.
  kNaN,  ///< NaN for every invalid pixel, only finite depths > 0 otherwise.
};

/// A run of a labelled depth image: pixels [`begin`, `end`) of row `row`, all valid,
/// horizontally joined and of one cluster.
struct DepthRun {
  std::int32_t row;    ///< Image row v.
  std::int32_t begin;  ///< First column u of the run.
  std::int32_t end;    ///< One past the last column.
  std::int32_t label;  ///< 1..cluster_count() for kept clusters, 0 for a dropped cluster.
};

/// Labels the connected surface patches of depth images (see the file comment). Holds scratch
/// buffers that are reused from image to image (no allocation once the image size is steady);
/// use one instance from one thread at a time.
class DepthClusterer {
 public:
  /// Labels `depth_m` (metres; invalid = 0, NaN, ±inf or negative): 1..`cluster_count()` for
  /// the pixels of kept clusters, numbered in raster order of their first pixel, 0 for invalid
  /// pixels and for pixels of clusters smaller than `min_cluster_pixels`. The returned image is
  /// owned by this clusterer and valid until the next call. Throws `InvalidArgument` for invalid
  /// `params`.
  /// `isa` selects the row kernels (`SimdIsa::kAvx2` where available, else the portable code;
  /// the same labels either way).
  const Image<std::int32_t>& label(ImageView<const float> depth_m, const DepthClusterParams& params,
                                   SimdIsa isa = best_simd_isa()) {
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

  /// Labels a `width × height` depth image that `row_source(v, dst)` produces row by row
  /// (v = 0, 1, ... in order; it writes the `width` depths of row v, metres, to `dst`), so a
  /// caller can decode and filter pixels in the same pass. With `InvalidDepths::kNaN` the source
  /// promises NaN for every invalid pixel, which saves a pass per row. A source that returns
  /// `bool` may return false for a row without a valid pixel, which is then skipped. Fills `runs()`
  /// and the counts; the label image is written only when `labels()` is called. Throws
  /// `InvalidArgument` for invalid `params` or a negative size. `Isa == SimdIsa::kAvx2` runs the
  /// per-row marking and run extraction as AVX2 code (the caller checks `simd_isa_available`).
  template <SimdIsa Isa = SimdIsa::kScalar, class RowSource>
  MOTH_ALWAYS_INLINE void label_runs(int width, int height, const DepthClusterParams& params,
                                     RowSource&& row_source,
                                     InvalidDepths invalid = InvalidDepths::kAny) {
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

  /// Labels of the last call (see `label`), written from the runs on the first call after a
  /// `label_runs`.
  [[nodiscard]] const Image<std::int32_t>& labels() const noexcept {
    if (labels_stale_) write_labels();
    return labels_;
  }
  /// Runs of valid pixels of the last call, in raster order, with their final labels.
  [[nodiscard]] std::span<const DepthRun> runs() const noexcept { return runs_; }
  /// Number of kept clusters in the last call.
  [[nodiscard]] int cluster_count() const noexcept { return static_cast<int>(sizes_.size()); }
  /// Pixel count of each kept cluster; element k belongs to label k + 1.
  [[nodiscard]] std::span<const std::int32_t> cluster_sizes() const noexcept { return sizes_; }
  /// Valid pixels in the last call.
  [[nodiscard]] std::size_t valid_pixels() const noexcept { return valid_; }
  /// Pixels labelled ≥ 1 in the last call.
  [[nodiscard]] std::size_t kept_pixels() const noexcept { return kept_; }
  /// Valid pixels dropped with their too-small clusters in the last call.
  [[nodiscard]] std::size_t dropped_pixels() const noexcept { return valid_ - kept_; }

 private:
  // Row flag bits (flags_[u]).
  static constexpr std::int32_t kStart = 1;  // first pixel of a run
  static constexpr std::int32_t kEnd = 2;    // last pixel of a run

  // Bitwise & (not &&) on the comparisons: no control flow, so the row loops vectorise.
  [[nodiscard]] static int valid(float d) noexcept {
    return int(d > 0.0f) & int(d < std::numeric_limits<float>::infinity());  // 0 for NaN too
  }
  // The join test of the file comment, with the same float operations as the reference.
  [[nodiscard]] static int joins(float a, float b, float max_jump, float rel) noexcept {
    const float lo = a < b ? a : b;
    const float scaled = rel * lo;
    const float jump = scaled > max_jump ? scaled : max_jump;
    return int(std::abs(a - b) <= jump);
  }
  // valid(a) & valid(b) & joins(a, b) as a byte.
  [[nodiscard]] static std::uint8_t joined(float a, float b, float max_jump, float rel) noexcept {
    return static_cast<std::uint8_t>(valid(a) & valid(b) & joins(a, b, max_jump, rel));
  }

  void prepare(int width, int height) {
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

  // Step 1: invalid depths of the row become NaN (unless the source promised so), so that
  // `joins` alone rejects them (every comparison with NaN is false; the row buffers hold a NaN
  // before and after the row); join[u] = u joined to u − 1 (join[w] = 0), then flags_[u] = the
  // kStart / kEnd bits of the row's runs: u starts a run when it is valid and not joined to
  // u − 1, ends one when it is valid and not joined to u + 1. Branch-free loops the compiler
  // vectorises; join[] is 32-bit so that no loop mixes lane widths until the final byte.
  MOTH_ALWAYS_INLINE void flag_row(float* d, std::size_t w, const DepthClusterParams& params,
                                   bool sanitise) {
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

  // Step 2: appends the row's runs (a new singleton set each) from flags_, skipping eight
  // pixels without a run boundary at a time.
  void extract_runs(int v, std::size_t w) {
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

#ifdef MOTH_SIMD_AVX2
  // Steps 1 and 2 for one row with AVX2: eight pixels at a time, the valid pixels and the joins
  // to the left neighbour become bit words (bit u of the row), from which run starts
  // (valid, not joined left) and ends (valid, not joined right) follow with word operations;
  // the k-th start and the k-th end of a row belong to its k-th run. The same comparisons as
  // `flag_row` and `joins` (min/max as `a < b ? a : b`), so the same runs.
  MOTH_TARGET_AVX2 void runs_of_row_avx2(float* d, int v, std::size_t w,
                                         const DepthClusterParams& params, bool sanitise) {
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
#endif

  // Whether pixel u of the current row `d` joins pixel u + shift of the previous row `p` for
  // some u in [lo, hi). Scalar with an early exit: the first pixel usually joins.
  [[nodiscard]] static bool any_join(const float* d, const float* p, std::int32_t shift,
                                     std::int32_t lo, std::int32_t hi, float max_jump,
                                     float rel) noexcept {
    for (std::int32_t u = lo; u < hi; ++u)
      if (joins(d[u], p[u + shift], max_jump, rel) != 0) return true;
    return false;
  }

  // Step 3: unites each run of this row [first, last) with the overlapping runs of the previous
  // row [pfirst, plast) that it touches through a vertical (or diagonal) join. Rows are
  // sanitised (invalid = NaN, see `flag_row`).
  void unite_rows(const float* d, const float* p, std::size_t first, std::size_t last,
                  std::size_t pfirst, std::size_t plast, const DepthClusterParams& params) {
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

  // Path halving.
  [[nodiscard]] std::int32_t find(std::int32_t i) noexcept {
    std::int32_t* parent = parent_.data();
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }

  // Step 4: flatten (parent[k] <= k, so parents are final when visited), number the sets in
  // raster order of their roots, size them, drop the small ones and label the runs.
  void number_sets(std::int32_t min_size) {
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
    for (std::size_t k = 0; k < n; ++k)
      runs_[k].label = remap_[static_cast<std::size_t>(set_id_[k])];
  }

  // The label image from the runs (const: a cache of the runs, see `labels`).
  void write_labels() const noexcept {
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

  mutable Image<std::int32_t> labels_;
  mutable bool labels_stale_ = false;
  std::vector<DepthRun> runs_;
  std::vector<std::int32_t> parent_;  // per run; roots are the smallest run of their set
  std::vector<std::int32_t> set_id_;  // per run: provisional set number
  std::vector<std::int32_t> sizes_;
  std::vector<std::int32_t> provisional_sizes_;  // per set, before dropping small ones
  std::vector<std::int32_t> remap_;              // provisional set -> label (0 = dropped)
  std::vector<float> row_a_, row_b_;  // NaN, the current / previous row (m, invalid = NaN), NaN
  std::vector<std::int32_t> flags_;   // per pixel of the row: kStart | kEnd
  std::vector<std::int32_t> join_;    // per pixel of the row: joined to u − 1
  std::vector<std::uint64_t> valid_words_;  // AVX2 kernel, per 64 pixels of the row: bit = valid
  std::vector<std::uint64_t> join_words_;   // ... bit = joined to u − 1
  std::size_t valid_ = 0;
  std::size_t kept_ = 0;
};

}  // namespace moth
