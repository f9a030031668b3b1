#pragma once
/// \file
/// Clustering of a depth image in image space (paper 000, Algorithm 1 line 2): neighbouring
/// pixels whose depths are close belong to one surface patch; small patches (flying pixels at
/// depth edges, specks of multi-path noise) are dropped. This replaces the median filter and
/// radius outlier removal that practitioners run on the 3D cloud, at a fraction of the cost:
/// union–find over the pixel grid, O(pixels), no spatial search.
///
/// Two valid pixels that are 4-neighbours (or 8-neighbours) are joined when
///   |d1 − d2| ≤ max(max_jump, relative_jump · min(d1, d2)),
/// with depths in metres (range or z, whatever the image holds). A pixel is valid when its
/// depth is finite and > 0.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"

namespace moth {

/// Parameters of `DepthClusterer`.
struct DepthClusterParams {
  float max_jump = 0.05f;        ///< Absolute depth step that still joins neighbours, m, finite, ≥ 0.
  float relative_jump = 0.03f;   ///< Depth step as a fraction of the nearer depth, in [0, 1].
  int min_cluster_pixels = 30;   ///< Clusters with fewer pixels are dropped, ≥ 1.
  bool eight_connected = false;  ///< Join diagonal neighbours too.

  /// Throws `InvalidArgument` naming the first field out of its range.
  void validate() const {
    require_in_range("DepthClusterParams.max_jump", max_jump, 0.0f, std::numeric_limits<float>::max());
    require_in_range("DepthClusterParams.relative_jump", relative_jump, 0.0f, 1.0f);
    require_in_range("DepthClusterParams.min_cluster_pixels", min_cluster_pixels, 1,
                     std::numeric_limits<int>::max());
  }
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
  const Image<std::int32_t>& label(ImageView<const float> depth_m, const DepthClusterParams& params) {
    params.validate();
    const int w = depth_m.width(), h = depth_m.height();
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    if (labels_.width() != w || labels_.height() != h) {
      labels_ = Image<std::int32_t>(w, h, 0);
      parent_.assign(n, -1);
    }
    sizes_.clear();
    valid_ = kept_ = 0;
    if (n == 0) return labels_;
    std::int32_t* parent = parent_.data();
    const float max_jump = params.max_jump, rel = params.relative_jump;
    auto joins = [max_jump, rel](float a, float b) {
      const float lo = a < b ? a : b;
      const float jump = rel * lo > max_jump ? rel * lo : max_jump;
      return std::abs(a - b) <= jump;
    };
    constexpr float kInf = std::numeric_limits<float>::infinity();
    auto valid = [](float d) { return d > 0.0f && d < kInf; };  // false for NaN too

    // Pass 1: union–find in raster order. Roots are always the smallest index of their set, so
    // parent[i] <= i and pass 2 can flatten in one sweep.
    const float* prev = nullptr;
    for (int v = 0; v < h; ++v) {
      const float* row = depth_m.row(v);
      const std::int32_t base = static_cast<std::int32_t>(static_cast<std::size_t>(v) * static_cast<std::size_t>(w));
      for (int u = 0; u < w; ++u) {
        const std::int32_t i = base + u;
        const float d = row[u];
        if (!valid(d)) {
          parent[i] = -1;
          continue;
        }
        parent[i] = i;
        if (u > 0 && valid(row[u - 1]) && joins(d, row[u - 1])) parent[i] = find(parent, i - 1);
        if (prev != nullptr) {
          if (valid(prev[u]) && joins(d, prev[u])) unite(parent, i, i - w);
          if (params.eight_connected) {
            if (u > 0 && valid(prev[u - 1]) && joins(d, prev[u - 1])) unite(parent, i, i - w - 1);
            if (u + 1 < w && valid(prev[u + 1]) && joins(d, prev[u + 1])) unite(parent, i, i - w + 1);
          }
        }
      }
      prev = row;
    }
    // Pass 2: flatten (parent[i] <= i, so parents are final when visited), number the sets in
    // raster order of their roots (provisional ids 1, 2, ...) and count their pixels. Runs of
    // pixels share a set: a run is counted in a register and added on a change, instead of a
    // memory increment per pixel (a store-to-load dependency chain).
    std::int32_t* lab = labels_.data();
    provisional_sizes_.clear();
    std::size_t valid_count = 0;
    std::int32_t run_id = 0, run = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t p = parent[i];
      if (p < 0) {
        lab[i] = 0;
        continue;
      }
      const std::int32_t root = parent[p];
      parent[i] = root;
      if (static_cast<std::size_t>(root) == i) {
        provisional_sizes_.push_back(0);
        lab[i] = static_cast<std::int32_t>(provisional_sizes_.size());
      } else {
        lab[i] = lab[root];  // root < i: already numbered
      }
      if (lab[i] != run_id) {
        if (run_id > 0) provisional_sizes_[static_cast<std::size_t>(run_id - 1)] += run;
        run_id = lab[i], run = 0;
      }
      ++run;
      ++valid_count;
    }
    if (run_id > 0) provisional_sizes_[static_cast<std::size_t>(run_id - 1)] += run;
    valid_ = valid_count;
    // Kept sets keep their order; pass 3 renumbers only when some set was dropped.
    const std::int32_t min_size = params.min_cluster_pixels;
    remap_.assign(provisional_sizes_.size() + 1, 0);
    std::size_t kept = 0;
    for (std::size_t k = 0; k < provisional_sizes_.size(); ++k) {
      const std::int32_t size = provisional_sizes_[k];
      if (size < min_size) continue;
      sizes_.push_back(size);
      kept += static_cast<std::size_t>(size);
      remap_[k + 1] = static_cast<std::int32_t>(sizes_.size());
    }
    if (sizes_.size() != provisional_sizes_.size()) {
      const std::int32_t* map = remap_.data();
      for (std::size_t i = 0; i < n; ++i) lab[i] = map[lab[i]];
    }
    kept_ = kept;
    return labels_;
  }

  /// Labels of the last `label` call.
  [[nodiscard]] const Image<std::int32_t>& labels() const noexcept { return labels_; }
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
  // Path halving.
  static std::int32_t find(std::int32_t* parent, std::int32_t i) noexcept {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }
  // Links the larger root under the smaller, keeping parent[i] <= i.
  static void unite(std::int32_t* parent, std::int32_t a, std::int32_t b) noexcept {
    a = find(parent, a);
    b = find(parent, b);
    if (a == b) return;
    if (a < b) {
      parent[b] = a;
    } else {
      parent[a] = b;
    }
  }

  Image<std::int32_t> labels_;
  std::vector<std::int32_t> parent_;
  std::vector<std::int32_t> sizes_;
  std::vector<std::int32_t> provisional_sizes_;  // per set, before dropping small ones
  std::vector<std::int32_t> remap_;              // provisional id -> label (0 = dropped)
  std::size_t valid_ = 0;
  std::size_t kept_ = 0;
};

}  // namespace moth
