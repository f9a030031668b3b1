#pragma once
/// \file
/// `detail::gather_finite_points`: the finite, unmasked points of a cloud with their original
/// indices, the first pass of every segment-area model (ground estimators, clusterers).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "moth/core/point_cloud.hpp"

namespace moth::detail {

/// What `gather_finite_points` left out.
struct GatherCounts {
  std::size_t invalid = 0;  ///< Points with a NaN or infinite coordinate.
  std::size_t masked = 0;   ///< Points `skip` marked.
};

/// Gathers the finite points `i` of `cloud` with `skip.empty() || !skip[i]` into `pts` and their
/// indices into `index` (ascending), replacing their contents; `skip` is empty or has one entry
/// per point (the caller checks).
template <class C>
GatherCounts gather_finite_points(const C& cloud, std::span<const std::uint8_t> skip,
                                  std::vector<Eigen::Vector3f>& pts,
                                  std::vector<std::uint32_t>& index) {
  const std::size_t n = traits::size(cloud);
  GatherCounts counts;
  pts.clear();
  index.clear();
  pts.reserve(n);
  index.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!skip.empty() && skip[i]) {
      ++counts.masked;
      continue;
    }
    const Eigen::Vector3f p = traits::point(cloud, i);
    if (!p.allFinite()) {
      ++counts.invalid;
      continue;
    }
    pts.push_back(p);
    index.push_back(static_cast<std::uint32_t>(i));
  }
  return counts;
}

}  // namespace moth::detail
