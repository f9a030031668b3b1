#pragma once
/// \file
/// `near_surface_limit`: the depth beyond which a detector box's pixels belong to a surface
/// behind the object, or none when the box holds one surface.
///
/// Why: YOLO-MAD (eqs. 1–2 of the UAV study, "Vision Based Object Detection for UAV
/// Applications") keeps the box's depths within n · MAD of their median. That assumes the
/// object fills most of the box. A walking person's box is half background between the legs
/// and beside the arms; when the background reaches about half of the box's valid pixels, the
/// MAD grows to the gap between person and background and the band (n = 15 in the study) keeps
/// both, so the 3D box reaches the wall behind. The split below finds that case and says where
/// the near surface ends, so the caller can drop the far pixels before eqs. 1–2.
///
/// How: the depths are split in two classes by Otsu's threshold (N. Otsu, "A Threshold
/// Selection Method from Gray-Level Histograms", IEEE Trans. Systems, Man, and Cybernetics
/// 9(1), 1979) on a `bins`-bin histogram between their minimum and maximum. The split counts
/// only if it separates two surfaces in eq. 2's own terms: the far class's mean lies beyond
/// median + n · MAD of the near class. Then the limit is that median + n · MAD; else there is
/// one surface (a person alone, whose front and back halves Otsu would also split) and no
/// limit. No parameter beyond eq. 2's n (and the histogram's resolution) is added.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "moth/core/error.hpp"

namespace moth {

namespace detail {
// `near_surface_limit` for depths of either precision (computed in double).
template <class T>
[[nodiscard]] std::optional<double> near_surface_limit_of(std::span<const T> depths, double n,
                                                          int bins) {
  require_positive("near_surface_limit n", n);
  require_in_range("near_surface_limit bins", bins, 2, 65536);
  std::vector<double> z;
  z.reserve(depths.size());
  for (const T v : depths) {
    const auto d = static_cast<double>(v);
    if (std::isfinite(d) && d > 0.0) z.push_back(d);
  }
  if (z.size() < 2) return std::nullopt;
  const auto [mn, mx] = std::minmax_element(z.begin(), z.end());
  const double lo = *mn, hi = *mx;
  if (!(hi > lo)) return std::nullopt;
  const auto nb = static_cast<std::size_t>(bins);
  std::vector<double> hist(nb, 0.0);
  const double scale = static_cast<double>(nb - 1) / (hi - lo);
  const auto bin_of = [&](double d) {
    return std::min(nb - 1, static_cast<std::size_t>((d - lo) * scale));
  };
  for (const double d : z) hist[bin_of(d)] += 1.0;
  double total = 0.0, total_moment = 0.0;
  for (std::size_t i = 0; i < nb; ++i) {
    total += hist[i];
    total_moment += static_cast<double>(i) * hist[i];
  }
  // Otsu: the split (bins [0, k] near, (k, nb) far) of maximal between-class variance.
  double w0 = 0.0, m0_sum = 0.0, best = -1.0;
  std::size_t split = nb;
  for (std::size_t k = 0; k + 1 < nb; ++k) {
    w0 += hist[k];
    m0_sum += static_cast<double>(k) * hist[k];
    const double w1 = total - w0;
    if (w0 == 0.0 || w1 == 0.0) continue;
    const double diff = m0_sum / w0 - (total_moment - m0_sum) / w1;
    const double between = w0 * w1 * diff * diff;
    if (between > best) {
      best = between;
      split = k;
    }
  }
  if (split == nb) return std::nullopt;
  std::vector<double> near;
  double far_sum = 0.0;
  std::size_t far_count = 0;
  for (const double d : z) {
    if (bin_of(d) <= split) {
      near.push_back(d);
    } else {
      far_sum += d;
      ++far_count;
    }
  }
  // Upper median of the near class and of its absolute deviations (eq. 1 on the near class).
  const auto upper_median = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  const double median = upper_median(near);
  for (double& d : near) d = std::abs(d - median);
  const double mad = upper_median(near);
  const double limit = median + n * mad;
  if (!(far_sum / static_cast<double>(far_count) > limit)) return std::nullopt;
  return limit;
}
}  // namespace detail

/// The near surface's far limit (same unit as `depths`, e.g. m), or none (one surface, or
/// fewer than two usable depths). Depths that are not finite and > 0 are skipped (no
/// measurement). Throws `InvalidArgument` unless `n` is finite and > 0 and `bins` is in
/// [2, 65536].
[[nodiscard]] inline std::optional<double> near_surface_limit(std::span<const double> depths,
                                                              double n, int bins = 256) {
  return detail::near_surface_limit_of(depths, n, bins);
}

/// `near_surface_limit` of float depths (each converted to double: the same limit as for
/// their double copies), so a caller holding float depths need not copy them.
[[nodiscard]] inline std::optional<double> near_surface_limit(std::span<const float> depths,
                                                              double n, int bins = 256) {
  return detail::near_surface_limit_of(depths, n, bins);
}

}  // namespace moth
