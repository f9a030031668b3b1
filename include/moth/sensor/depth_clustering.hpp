#pragma once
/// \file
/// Clustering of a depth image in image space (Bösing, Puljiz & Hein, "MOTH: Moving Object
/// Tracking via Head-Mounted Displays", VAM-HRI 2023, Algorithm 1 line 2): neighbouring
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
/// `labels`); `DepthToCloud` reads the runs. Timings against the per-pixel union–find (path
/// halving, raster-order roots) it replaces: benchmarks/README.md.
///
/// The member definitions are in impl/depth_clustering_impl.hpp (portable code) and
/// impl/depth_clustering_avx2.hpp (the AVX2 row kernel), included at the end of this header.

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
                                   SimdIsa isa = best_simd_isa());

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
                                     InvalidDepths invalid = InvalidDepths::kAny);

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

  void prepare(int width, int height);

  // Step 1: invalid depths of the row become NaN (unless the source promised so), so that
  // `joins` alone rejects them (every comparison with NaN is false; the row buffers hold a NaN
  // before and after the row); join[u] = u joined to u − 1 (join[w] = 0), then flags_[u] = the
  // kStart / kEnd bits of the row's runs: u starts a run when it is valid and not joined to
  // u − 1, ends one when it is valid and not joined to u + 1. Branch-free loops the compiler
  // vectorises; join[] is 32-bit so that no loop mixes lane widths until the final byte.
  MOTH_ALWAYS_INLINE void flag_row(float* d, std::size_t w, const DepthClusterParams& params,
                                   bool sanitise);

  // Step 2: appends the row's runs (a new singleton set each) from flags_, skipping eight
  // pixels without a run boundary at a time.
  void extract_runs(int v, std::size_t w);

#ifdef MOTH_SIMD_AVX2
  // Steps 1 and 2 for one row with AVX2: eight pixels at a time, the valid pixels and the joins
  // to the left neighbour become bit words (bit u of the row), from which run starts
  // (valid, not joined left) and ends (valid, not joined right) follow with word operations;
  // the k-th start and the k-th end of a row belong to its k-th run. The same comparisons as
  // `flag_row` and `joins` (min/max as `a < b ? a : b`), so the same runs.
  MOTH_TARGET_AVX2 void runs_of_row_avx2(float* d, int v, std::size_t w,
                                         const DepthClusterParams& params, bool sanitise);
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
                  std::size_t pfirst, std::size_t plast, const DepthClusterParams& params);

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
  void number_sets(std::int32_t min_size);

  // The label image from the runs (const: a cache of the runs, see `labels`).
  void write_labels() const noexcept;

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

// Member definitions: the AVX2 kernels (compiled only where MOTH_SIMD_AVX2) and the portable code.
#include "moth/sensor/impl/depth_clustering_avx2.hpp"
#include "moth/sensor/impl/depth_clustering_impl.hpp"
