// DepthClusterer (run-based union–find) against a brute-force breadth-first flood fill on random
// depth images: piecewise planes, noise and holes of every invalid kind; its run list and its
// row-source form against the label image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <random>
#include <vector>

#include "moth/sensor/depth_clustering.hpp"

namespace {

using moth::DepthClusterer;
using moth::DepthClusterParams;
using moth::DepthRun;
using moth::InvalidDepths;
using moth::Image;

bool valid(float d) { return d > 0.0f && std::isfinite(d); }

bool joins(float a, float b, const DepthClusterParams& p) {
  return std::abs(a - b) <= std::max(p.max_jump, p.relative_jump * std::min(a, b));
}

/// Reference: BFS from every unvisited valid pixel in raster order; kept components numbered
/// in that order.
Image<std::int32_t> flood_fill(const Image<float>& depth, const DepthClusterParams& p, int& clusters) {
  const int w = depth.width(), h = depth.height();
  Image<std::int32_t> comp(w, h, -1), labels(w, h, 0);
  clusters = 0;
  int next = 0;
  for (int v0 = 0; v0 < h; ++v0) {
    for (int u0 = 0; u0 < w; ++u0) {
      if (!valid(depth(u0, v0)) || comp(u0, v0) >= 0) continue;
      std::vector<std::pair<int, int>> members;
      std::queue<std::pair<int, int>> q;
      q.push({u0, v0});
      comp(u0, v0) = next;
      while (!q.empty()) {
        const auto [u, v] = q.front();
        q.pop();
        members.push_back({u, v});
        for (int dv = -1; dv <= 1; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            if (du == 0 && dv == 0) continue;
            if (!p.eight_connected && du != 0 && dv != 0) continue;
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
            if (comp(uu, vv) >= 0 || !valid(depth(uu, vv)) || !joins(depth(u, v), depth(uu, vv), p)) continue;
            comp(uu, vv) = next;
            q.push({uu, vv});
          }
        }
      }
      ++next;
      if (static_cast<int>(members.size()) >= p.min_cluster_pixels) {
        ++clusters;
        for (auto [u, v] : members) labels(u, v) = clusters;
      }
    }
  }
  return labels;
}

/// Random rectangles of planes with noise, then holes: 0, NaN, ±inf, negative.
Image<float> random_depth(std::mt19937& rng, int w, int h) {
  Image<float> d(w, h, 2.0f);
  std::uniform_real_distribution<float> U01(0.0f, 1.0f);
  const int patches = 1 + static_cast<int>(rng() % 12);
  for (int k = 0; k < patches; ++k) {
    const int u0 = static_cast<int>(rng() % static_cast<unsigned>(w)), v0 = static_cast<int>(rng() % static_cast<unsigned>(h));
    const int u1 = std::min(w, u0 + 1 + static_cast<int>(rng() % static_cast<unsigned>(w)));
    const int v1 = std::min(h, v0 + 1 + static_cast<int>(rng() % static_cast<unsigned>(h)));
    const float base = 0.3f + 5.0f * U01(rng), gu = 0.02f * (U01(rng) - 0.5f), gv = 0.02f * (U01(rng) - 0.5f);
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) d(u, v) = base + gu * float(u - u0) + gv * float(v - v0);
  }
  const float noise = 0.03f * U01(rng), holes = 0.15f * U01(rng);
  std::normal_distribution<float> N(0.0f, 1.0f);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const float bad[5] = {0.0f, std::numeric_limits<float>::quiet_NaN(), kInf, -kInf, -1.0f};
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      d(u, v) += noise * N(rng);
      if (U01(rng) < holes) d(u, v) = bad[rng() % 5];
    }
  }
  return d;
}

DepthClusterParams random_params(std::mt19937& rng) {
  DepthClusterParams p;
  p.max_jump = 0.01f + 0.05f * float(rng() % 100) / 100.0f;
  p.relative_jump = 0.02f * float(rng() % 3);
  p.min_cluster_pixels = 1 + static_cast<int>(rng() % 40);
  p.eight_connected = rng() % 2 == 0;
  return p;
}

// The row kernels this machine can run: the portable code, and AVX2 where the processor has it.
std::vector<moth::SimdIsa> isas() {
  std::vector<moth::SimdIsa> out{moth::SimdIsa::kScalar};
  if (moth::simd_isa_available(moth::SimdIsa::kAvx2)) out.push_back(moth::SimdIsa::kAvx2);
  return out;
}

TEST(DepthClusterer, MatchesBruteForceFloodFill) {
  for (const moth::SimdIsa isa : isas()) {
  SCOPED_TRACE("isa " + std::to_string(static_cast<int>(isa)));
  std::mt19937 rng(11);
  DepthClusterer clusterer;  // reused across sizes and parameters
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 60), h = 1 + static_cast<int>(rng() % 50);
    const Image<float> depth = random_depth(rng, w, h);
    const DepthClusterParams p = random_params(rng);
    int expected_clusters = 0;
    const Image<std::int32_t> expected = flood_fill(depth, p, expected_clusters);
    const Image<std::int32_t>& got = clusterer.label(depth.view(), p, isa);
    ASSERT_EQ(got.width(), w);
    ASSERT_EQ(got.height(), h);
    ASSERT_EQ(clusterer.cluster_count(), expected_clusters) << "trial " << trial;
    std::size_t valid_count = 0, kept = 0;
    std::vector<std::int32_t> sizes(static_cast<std::size_t>(expected_clusters), 0);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        ASSERT_EQ(got(u, v), expected(u, v)) << "trial " << trial << " pixel " << u << "," << v;
        valid_count += valid(depth(u, v));
        if (expected(u, v) > 0) ++kept, ++sizes[static_cast<std::size_t>(expected(u, v) - 1)];
      }
    }
    EXPECT_EQ(clusterer.valid_pixels(), valid_count);
    EXPECT_EQ(clusterer.kept_pixels(), kept);
    EXPECT_EQ(clusterer.dropped_pixels(), valid_count - kept);
    ASSERT_EQ(clusterer.cluster_sizes().size(), sizes.size());
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      EXPECT_EQ(clusterer.cluster_sizes()[k], sizes[k]);
      EXPECT_GE(sizes[k], p.min_cluster_pixels);
    }
  }
  }
}

// Runs: raster order, exactly the valid pixels, maximal horizontal joins, the labels of `labels`.
void expect_runs_describe(const DepthClusterer& c, const Image<float>& depth, const Image<std::int32_t>& labels,
                          const DepthClusterParams& p, int trial) {
  const int w = depth.width(), h = depth.height();
  Image<int> covered(w, h, 0);
  long long previous_end = -1;  // raster index one past the previous run
  for (const DepthRun& r : c.runs()) {
    ASSERT_TRUE(r.row >= 0 && r.row < h && r.begin >= 0 && r.begin < r.end && r.end <= w) << "trial " << trial;
    const long long begin = static_cast<long long>(r.row) * w + r.begin;
    ASSERT_GE(begin, previous_end) << "trial " << trial;
    previous_end = static_cast<long long>(r.row) * w + r.end;
    for (int u = r.begin; u < r.end; ++u) {
      ASSERT_TRUE(valid(depth(u, r.row))) << "trial " << trial;
      EXPECT_EQ(labels(u, r.row), r.label) << "trial " << trial;
      covered(u, r.row) = 1;
      if (u > r.begin) {
        EXPECT_TRUE(joins(depth(u - 1, r.row), depth(u, r.row), p)) << "trial " << trial;
      }
    }
    if (r.begin > 0 && valid(depth(r.begin - 1, r.row))) {
      EXPECT_FALSE(joins(depth(r.begin - 1, r.row), depth(r.begin, r.row), p)) << "trial " << trial;
    }
    if (r.end < w && valid(depth(r.end, r.row))) {
      EXPECT_FALSE(joins(depth(r.end - 1, r.row), depth(r.end, r.row), p)) << "trial " << trial;
    }
  }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) ASSERT_EQ(covered(u, v), valid(depth(u, v)) ? 1 : 0) << "trial " << trial;
}

// The row-source forms of `b` (any invalid values; the NaN promise) with the row kernels of
// `Isa` give the labels `expected` that `a` gave.
template <moth::SimdIsa Isa>
void expect_row_source_forms_agree(DepthClusterer& b, const DepthClusterer& a, const Image<float>& depth,
                                   const Image<std::int32_t>& expected, const DepthClusterParams& p, int trial) {
  SCOPED_TRACE("isa " + std::to_string(static_cast<int>(Isa)) + ", trial " + std::to_string(trial));
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const int w = depth.width(), h = depth.height();
  // Any invalid values: the same labels, written lazily by labels().
  b.label_runs<Isa>(w, h, p, [&](int v, float* dst) {
    for (int u = 0; u < w; ++u) dst[u] = depth(u, v);
  });
  ASSERT_EQ(b.cluster_count(), a.cluster_count());
  EXPECT_EQ(b.valid_pixels(), a.valid_pixels());
  EXPECT_EQ(b.kept_pixels(), a.kept_pixels());
  ASSERT_EQ(b.runs().size(), a.runs().size());
  for (std::size_t k = 0; k < a.runs().size(); ++k) {
    EXPECT_EQ(b.runs()[k].row, a.runs()[k].row);
    EXPECT_EQ(b.runs()[k].begin, a.runs()[k].begin);
    EXPECT_EQ(b.runs()[k].end, a.runs()[k].end);
    EXPECT_EQ(b.runs()[k].label, a.runs()[k].label);
  }
  const Image<std::int32_t>& lazy = b.labels();
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) ASSERT_EQ(lazy(u, v), expected(u, v));
  // The NaN promise: the same again.
  b.label_runs<Isa>(w, h, p, [&](int v, float* dst) {
    for (int u = 0; u < w; ++u) dst[u] = valid(depth(u, v)) ? depth(u, v) : kNaN;
  }, InvalidDepths::kNaN);
  ASSERT_EQ(b.cluster_count(), a.cluster_count());
  EXPECT_EQ(b.kept_pixels(), a.kept_pixels());
  for (std::size_t k = 0; k < a.cluster_sizes().size(); ++k) EXPECT_EQ(b.cluster_sizes()[k], a.cluster_sizes()[k]);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) ASSERT_EQ(b.labels()(u, v), expected(u, v));
}

TEST(DepthClusterer, RunsAndRowSourceFormsAgreeWithTheLabelImage) {
  std::mt19937 rng(23);
  DepthClusterer a, b;  // reused across sizes (widths shrink and grow), as a stage would
  for (int trial = 0; trial < 200; ++trial) {
    // Wider images than the flood-fill test: rows span many 8- and 64-pixel groups.
    const int w = 1 + static_cast<int>(rng() % 300), h = 1 + static_cast<int>(rng() % 40);
    const Image<float> depth = random_depth(rng, w, h);
    const DepthClusterParams p = random_params(rng);
    const Image<std::int32_t> expected = a.label(depth.view(), p, moth::SimdIsa::kScalar);
    expect_runs_describe(a, depth, expected, p, trial);
    expect_row_source_forms_agree<moth::SimdIsa::kScalar>(b, a, depth, expected, p, trial);
    if (moth::simd_isa_available(moth::SimdIsa::kAvx2))
      expect_row_source_forms_agree<moth::SimdIsa::kAvx2>(b, a, depth, expected, p, trial);
  }
}

TEST(DepthClusterer, DiagonalOnlyAndSnakeShapes) {
  // A diagonal line joins only when 8-connected; a comb joins through the row below only.
  Image<float> d(12, 12, 0.0f);
  for (int k = 0; k < 12; ++k) d(k, k) = 1.0f;
  DepthClusterParams p;
  p.min_cluster_pixels = 1;
  DepthClusterer c;
  c.label(d.view(), p);
  EXPECT_EQ(c.cluster_count(), 12);
  p.eight_connected = true;
  c.label(d.view(), p);
  EXPECT_EQ(c.cluster_count(), 1);
  EXPECT_EQ(c.cluster_sizes()[0], 12);
  Image<float> comb(9, 4, 0.0f);
  for (int u = 0; u < 9; u += 2)
    for (int v = 0; v < 3; ++v) comb(u, v) = 2.0f;  // teeth, first pixel of each in row 0
  for (int u = 0; u < 9; ++u) comb(u, 3) = 2.0f;    // joined by the spine in the last row
  p.eight_connected = false;
  const auto& labels = c.label(comb.view(), p);
  EXPECT_EQ(c.cluster_count(), 1);
  EXPECT_EQ(labels(8, 0), 1);
  EXPECT_EQ(c.kept_pixels(), 5u * 3u + 9u);
}

TEST(DepthClusterer, DropsSmallClustersAndSkipsInvalidPixels) {
  Image<float> d(20, 10, 1.0f);  // one plane...
  d(5, 5) = 3.0f;                // ...with a one-pixel speck in front of the wall behind,
  d(6, 5) = 3.01f;               // a two-pixel speck,
  d(10, 2) = std::numeric_limits<float>::quiet_NaN();  // and holes
  d(11, 2) = 0.0f;
  DepthClusterParams p;
  p.min_cluster_pixels = 3;
  DepthClusterer c;
  const auto& labels = c.label(d.view(), p);
  EXPECT_EQ(c.cluster_count(), 1);
  EXPECT_EQ(labels(5, 5), 0);
  EXPECT_EQ(labels(6, 5), 0);
  EXPECT_EQ(labels(10, 2), 0);
  EXPECT_EQ(labels(11, 2), 0);
  EXPECT_EQ(labels(0, 0), 1);
  EXPECT_EQ(c.valid_pixels(), 198u);
  EXPECT_EQ(c.kept_pixels(), 196u);
  EXPECT_EQ(c.dropped_pixels(), 2u);
  p.min_cluster_pixels = 2;  // the two-pixel speck now survives, numbered after the plane
  c.label(d.view(), p);
  EXPECT_EQ(c.cluster_count(), 2);
  EXPECT_EQ(c.labels()(5, 5), 2);
  EXPECT_EQ(c.labels()(6, 5), 2);
}

TEST(DepthClusterer, RelativeJumpScalesWithDepth) {
  Image<float> d(2, 1);
  d(0, 0) = 5.0f, d(1, 0) = 5.1f;  // 10 cm apart at 5 m: joined by 3 % relative, not by 5 cm
  DepthClusterParams p;
  p.min_cluster_pixels = 1;
  DepthClusterer c;
  c.label(d.view(), p);
  EXPECT_EQ(c.cluster_count(), 1);
  p.relative_jump = 0.0f;
  c.label(d.view(), p);
  EXPECT_EQ(c.cluster_count(), 2);
}

TEST(DepthClusterer, EmptyImageAndBadParams) {
  DepthClusterer c;
  const Image<float> empty(0, 0);
  EXPECT_EQ(c.label(empty.view(), {}).width(), 0);
  EXPECT_EQ(c.cluster_count(), 0);
  DepthClusterParams p;
  p.min_cluster_pixels = 0;
  EXPECT_THROW(c.label(empty.view(), p), moth::InvalidArgument);
  p = {};
  p.max_jump = -1.0f;
  EXPECT_THROW(c.label(empty.view(), p), moth::InvalidArgument);
  p = {};
  p.relative_jump = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(p.validate(), moth::InvalidArgument);
  EXPECT_THROW(c.label_runs(-1, 3, {}, [](int, float*) {}), moth::InvalidArgument);
  c.label_runs(7, 0, {}, [](int, float*) {});
  EXPECT_EQ(c.labels().width(), 7);
  EXPECT_EQ(c.labels().height(), 0);
  EXPECT_TRUE(c.runs().empty());
}

}  // namespace
