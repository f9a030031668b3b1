#pragma once
/// \file
/// `HeadSplitClusterer<Inner>`: a `PointClusterer` that runs `Inner` and then splits clusters
/// wider than one person at the dips of their height profile between heads — people standing
/// closer than the clustering tolerance (shoulder to shoulder, a group talking) otherwise become
/// one cluster that no person-size rule accepts. The same idea as the head-based subclustering
/// of Munaro & Menegatti, "Fast RGB-D people tracking for service robots", Autonomous Robots
/// 2014 (PCL's `HeadBasedSubclustering`), here on the cluster's own height profile.
///
/// Per cluster whose horizontal extent along its principal axis exceeds `min_width`: the
/// points are binned along that axis (`bin` wide) and each bin keeps its highest point
/// (the top profile); a *head* is a bin that is the highest within ±`head_separation`/2 and at
/// least `min_head_height` above the cluster's lowest point. Two successive heads are two people
/// when the profile between them drops at least `head_drop` below the lower head (a neck and
/// shoulders; empty bins are skipped, so the gap between an arm and the torso is no dip); the
/// cluster is cut in the widest gap (empty bins) between them, else halfway between the heads. Otherwise the higher head stands for both.
/// Clusters taller than `max_height` are left alone, and a split is kept only when every part
/// has at least `min_points` points and is at most `max_part_width` long: a split makes groups
/// of people, not person-sized pieces of cars, hedges or walls.
///
/// Frames and units: a z-up frame (heights along z), metres. Parameters come from adult body
/// proportions (head top to shoulder about 0.25–0.3 m, shoulder breadth about 0.4 m), not from
/// any one recording.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/segment/point_clusterer.hpp"
#include "moth/segment/range_image_ground.hpp"

namespace moth {

/// Parameters of `HeadSplitClusterer` (see the file comment).
struct HeadSplitParams {
  /// Clusters at most this long along their principal horizontal axis are left alone, m, > 0.
  /// 0.8 m: a person with arms at the sides is about 0.5 m wide, a walker's stride about 0.8 m.
  float min_width = 0.8f;
  float bin = 0.05f;  ///< Profile bin width, m, in (0, 1].
  /// Two heads are at least this far apart, m, ≥ bin: 0.3 m, less than the shoulder breadth
  /// (≈ 0.4 m) that keeps two heads apart when people stand shoulder to shoulder.
  float head_separation = 0.3f;
  /// The profile must drop this far below the lower of two heads between them, m, > 0: 0.2 m,
  /// less than the head-top-to-shoulder height (≈ 0.25–0.3 m).
  float head_drop = 0.2f;
  /// A head is at least this far above the cluster's lowest point, m, ≥ 0 (1 m: a child's head).
  float min_head_height = 1.0f;
  /// Clusters taller than this (highest minus lowest point, m, > 0) are left alone: 2.3 m, the
  /// tallest person `PersonSizeParams` accepts; trees, walls and buildings are taller.
  float max_height = 2.3f;
  /// A split is kept only when every part is at most this long along the axis, m, > 0: 1 m,
  /// the HMD study's largest person box (`ClusterSizeParams`). A car's roof and bonnet, or a
  /// hedge's bumps, would give longer parts.
  float max_part_width = 1.0f;
  std::uint32_t min_points = 3;  ///< Smallest part of a split, ≥ 1.

  /// Throws `InvalidArgument` naming the first bad field.
  void validate() const {
    require_positive("HeadSplitParams.min_width", min_width);
    require_in_range("HeadSplitParams.bin", bin, 1e-4f, 1.0f);
    require_in_range("HeadSplitParams.head_separation", head_separation, bin, 10.0f);
    require_positive("HeadSplitParams.head_drop", head_drop);
    require_in_range("HeadSplitParams.min_head_height", min_head_height, 0.0f, 10.0f);
    require_positive("HeadSplitParams.max_height", max_height);
    require_positive("HeadSplitParams.max_part_width", max_part_width);
    require_in_range("HeadSplitParams.min_points", min_points, std::uint32_t{1},
                     std::numeric_limits<std::uint32_t>::max());
  }
};

namespace detail {

/// The parts of one cluster after the head split (see `HeadSplitClusterer`); `{idx}` when it
/// is not split. `pts` are the cluster's points, `idx` their cloud indices (ascending).
inline std::vector<PointIndices> head_split(const std::vector<Eigen::Vector3f>& pts,
                                            const PointIndices& idx, const HeadSplitParams& p) {
  const std::size_t n = pts.size();
  if (n < 2 * static_cast<std::size_t>(p.min_points)) return {idx};
  // Principal horizontal axis.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : pts) mean += q.head<2>().cast<double>();
  mean /= static_cast<double>(n);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& q : pts) {
    const Eigen::Vector2d d = q.head<2>().cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;  // closed form (cheap to compile)
  eig.computeDirect(cov);
  const Eigen::Vector2d axis = eig.eigenvectors().col(1);  // largest eigenvalue
  std::vector<double> s(n);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  float zmin = std::numeric_limits<float>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    s[k] = axis.dot(pts[k].head<2>().cast<double>() - mean);
    lo = std::min(lo, s[k]), hi = std::max(hi, s[k]);
    zmin = std::min(zmin, pts[k].z());
  }
  if (!(hi - lo > static_cast<double>(p.min_width))) return {idx};
  float zmax = -std::numeric_limits<float>::infinity();
  for (const auto& q : pts) zmax = std::max(zmax, q.z());
  if (!(zmax - zmin <= p.max_height)) return {idx};
  const auto bins = static_cast<std::size_t>((hi - lo) / p.bin) + 1;
  const auto bin_of = [&](double v) {
    return std::min(bins - 1, static_cast<std::size_t>((v - lo) / p.bin));
  };
  constexpr float kEmpty = -std::numeric_limits<float>::infinity();
  std::vector<float> top(bins, kEmpty);
  for (std::size_t k = 0; k < n; ++k) {
    float& t = top[bin_of(s[k])];
    t = std::max(t, pts[k].z());
  }
  // Heads: the highest bin within ±head_separation/2 (the first of a plateau).
  const auto w = static_cast<std::size_t>(std::lround(0.5 * p.head_separation / p.bin));
  std::vector<std::size_t> heads;
  for (std::size_t b = 0; b < bins; ++b) {
    if (top[b] == kEmpty || top[b] - zmin < p.min_head_height) continue;
    bool peak = true;
    for (std::size_t j = b > w ? b - w : 0; j <= std::min(bins - 1, b + w) && peak; ++j)
      peak = top[j] < top[b] || (top[j] == top[b] && j >= b);
    if (peak) heads.push_back(b);
  }
  // Cuts between successive heads with a dip of head_drop below the lower one.
  std::vector<double> cuts;  // positions along the axis, ascending
  std::size_t last = heads.empty() ? 0 : heads.front();
  for (std::size_t h = 1; h < heads.size(); ++h) {
    const std::size_t b = heads[h];
    std::size_t low = last;
    for (std::size_t j = last + 1; j < b; ++j) {
      if (top[j] != kEmpty && top[j] < top[low]) low = j;
    }
    if (top[low] <= std::min(top[last], top[b]) - p.head_drop) {
      // Cut in the middle of the widest run of empty bins between the heads (the gap between
      // two bodies).
      std::size_t gap_start = 0, gap_len = 0;
      for (std::size_t j = last + 1; j < b;) {
        if (top[j] != kEmpty) {
          ++j;
          continue;
        }
        std::size_t e = j;
        while (e < b && top[e] == kEmpty) ++e;
        if (e - j > gap_len) gap_start = j, gap_len = e - j;
        j = e;
      }
      // Without a gap, halfway between the heads' centres (a head's centre: the middle of the
      // bins around its peak within half a bin of its top).
      const auto centre = [&](std::size_t peak) {
        std::size_t a = peak, z = peak;
        while (a > 0 && top[a - 1] != kEmpty && top[a - 1] >= top[peak] - 0.5f * p.bin) --a;
        while (z + 1 < bins && top[z + 1] != kEmpty && top[z + 1] >= top[peak] - 0.5f * p.bin) ++z;
        return 0.5 * static_cast<double>(a + z) + 0.5;
      };
      const double cut_bin =
          gap_len > 0 ? static_cast<double>(gap_start) + 0.5 * static_cast<double>(gap_len)
                      : 0.5 * (centre(last) + centre(b));
      cuts.push_back(lo + cut_bin * p.bin);
      last = b;
    } else if (top[b] > top[last]) {
      last = b;  // one person: the higher head stands for both
    }
  }
  if (cuts.empty()) return {idx};
  std::vector<PointIndices> parts(cuts.size() + 1);
  std::vector<double> part_lo(parts.size(), std::numeric_limits<double>::infinity());
  std::vector<double> part_hi(parts.size(), -std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < n; ++k) {
    const auto part = static_cast<std::size_t>(std::upper_bound(cuts.begin(), cuts.end(), s[k]) -
                                               cuts.begin());
    parts[part].push_back(idx[k]);
    part_lo[part] = std::min(part_lo[part], s[k]);
    part_hi[part] = std::max(part_hi[part], s[k]);
  }
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (parts[k].size() < p.min_points) return {idx};
    if (!(part_hi[k] - part_lo[k] <= static_cast<double>(p.max_part_width))) return {idx};
  }
  return parts;
}

}  // namespace detail

/// `Inner`'s clusters, person-wide ones split between heads (see the file comment). Models
/// `PointClusterer` when `Inner` does, and forwards `cluster(cloud, image, skip)` when `Inner`
/// has it (a `RangeImageClusterer` sharing the ground step's image). Clusters keep the concept's
/// order: each ascending, ordered by their smallest index.
template <class Inner>
class HeadSplitClusterer {
 public:
  /// `inner` as built; validates `split` (throws `InvalidArgument`).
  explicit HeadSplitClusterer(Inner inner, HeadSplitParams split = {})
      : inner_(std::move(inner)), split_((split.validate(), split)) {}
  /// `Inner` built from its parameters.
  template <class InnerParams>
    requires std::constructible_from<Inner, const InnerParams&>
  explicit HeadSplitClusterer(const InnerParams& inner, HeadSplitParams split = {})
      : HeadSplitClusterer(Inner(inner), split) {}

  [[nodiscard]] const Inner& inner() const noexcept { return inner_; }
  [[nodiscard]] const HeadSplitParams& split_params() const noexcept { return split_; }

  template <PointCloud C>
  [[nodiscard]] PointClusters cluster(const C& cloud,
                                      std::span<const std::uint8_t> skip = {}) const {
    return split(cloud, inner_.cluster(cloud, skip));
  }
  template <PointCloud C>
    requires requires(const Inner& i, const C& c, const RangeImage& im,
                      std::span<const std::uint8_t> s) { i.cluster(c, im, s); }
  [[nodiscard]] PointClusters cluster(const C& cloud, const RangeImage& image,
                                      std::span<const std::uint8_t> skip = {}) const {
    return split(cloud, inner_.cluster(cloud, image, skip));
  }

 private:
  template <PointCloud C>
  PointClusters split(const C& cloud, PointClusters r) const {
    std::vector<PointIndices> out;
    out.reserve(r.clusters.size());
    std::vector<Eigen::Vector3f> pts;
    bool changed = false;
    for (PointIndices& c : r.clusters) {
      pts.clear();
      for (const std::uint32_t i : c) pts.push_back(traits::point(cloud, i));
      std::vector<PointIndices> parts = detail::head_split(pts, c, split_);
      changed = changed || parts.size() > 1;
      for (PointIndices& part : parts) out.push_back(std::move(part));
    }
    if (changed) {
      std::sort(out.begin(), out.end(),
                [](const PointIndices& a, const PointIndices& b) { return a.front() < b.front(); });
    }
    r.clusters = std::move(out);
    return r;
  }

  Inner inner_;
  HeadSplitParams split_;
};

}  // namespace moth
