// Property tests of the range-image fast paths: `RangeImageGround` (fused projection, working
// buffers kept between scans) and `RangeImageClusterer` (buffers kept, clusters filled by size)
// against plain reference implementations of the same rules (written for clarity, allocating
// per call), on random scans, the simulated scan and the six real KITTI scans. Labels, planes
// and partitions must be equal, also when one object labels scans of different sizes in turn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <moth/segment/impl/cell_grid.hpp>
#include <moth/segment/impl/plane_fit.hpp>
#include <moth/segment/impl/range_image_simd.hpp>
#include <moth/segment/range_image_clusterer.hpp>
#include <moth/segment/range_image_ground.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "segment/segment_cases.hpp"
#include "support/data_dir.hpp"

namespace {

using moth::Cloud3f;
using moth::GroundSegmentation;
using moth::PointClusters;
using moth::RangeImage;

// ---- Reference ground: labels the image make_range_image builds, rule by rule. -------------
GroundSegmentation reference_ground(const Cloud3f& cloud, const moth::RangeImageGroundParams& p) {
  const RangeImage image = moth::make_range_image(cloud, p.elevations, p.columns);
  const std::size_t n = cloud.size();
  GroundSegmentation out;
  out.is_ground.assign(n, 0);
  for (const auto& q : cloud) out.invalid_points += q.allFinite() ? 0 : 1;
  const int rows = image.rows, cols = image.cols;
  const std::size_t n_pix = image.pixel_point.size();
  struct Pixel {
    bool used = false;
    Eigen::Vector3f p;
    float rho = 0.0f;
  };
  std::vector<Pixel> pix(n_pix);
  for (std::size_t q = 0; q < n_pix; ++q) {
    const std::int32_t i = image.pixel_point[q];
    if (i < 0) continue;
    const Eigen::Vector3f& pt = cloud[static_cast<std::size_t>(i)];
    const float rho = std::sqrt(pt.x() * pt.x() + pt.y() * pt.y());
    if (!(rho < std::numeric_limits<float>::infinity())) continue;
    pix[q] = {true, pt, rho};
  }
  std::vector<std::uint8_t> ground(n_pix, 0);
  std::vector<std::size_t> column_ground;
  moth::detail::PlaneAccumulator all;
  const float tan_slope = std::tan(p.max_slope);
  for (int c = 0; c < cols; ++c) {
    std::vector<std::size_t> col;
    for (int r = 0; r < rows; ++r) {
      const std::size_t q = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c);
      if (pix[q].used) col.push_back(q);
    }
    const std::size_t m = col.size();
    if (m < 2) continue;
    std::vector<float> alpha(m), smooth(m);
    std::size_t first = m;
    for (std::size_t k = 1; k < m; ++k) {
      std::size_t j = k - 1;
      while (j > 0 && (pix[col[k]].p - pix[col[j]].p).squaredNorm() < p.min_baseline * p.min_baseline) --j;
      const bool full = (pix[col[k]].p - pix[col[j]].p).squaredNorm() >= p.min_baseline * p.min_baseline;
      alpha[k] = moth::detail::fast_atan2_positive(std::abs(pix[col[k]].p.z() - pix[col[j]].p.z()),
                                                   std::abs(pix[col[k]].rho - pix[col[j]].rho));
      if (first == m && full) first = k;
    }
    if (first == m) first = m - 1;
    for (std::size_t k = 0; k < first; ++k) alpha[k] = alpha[first];
    for (std::size_t k = 0; k < m; ++k) {
      smooth[k] = (k >= 2 && k + 2 < m) ? (-3.0f * (alpha[k - 2] + alpha[k + 2]) +
                                           12.0f * (alpha[k - 1] + alpha[k + 1]) + 17.0f * alpha[k]) /
                                              35.0f
                                        : alpha[k];
    }
    bool have = false;
    float last_z = 0.0f, last_rho = 0.0f;
    for (std::size_t k = 0; k < m; ++k) {
      if (!(smooth[k] <= p.max_slope)) continue;
      const Pixel& pk = pix[col[k]];
      if (have && !(std::abs(pk.p.z() - last_z) <= p.max_step + tan_slope * std::abs(pk.rho - last_rho))) continue;
      ground[col[k]] = 1;
      column_ground.push_back(col[k]);
      all.add(pk.p);
      have = true, last_z = pk.p.z(), last_rho = pk.rho;
    }
  }
  const auto fit = [&](const std::optional<moth::GroundPlane>& gate) {
    moth::detail::PlaneAccumulator acc;
    for (const std::size_t q : column_ground)
      if (ground[q] && (!gate || std::abs(gate->signed_distance(pix[q].p)) <= p.plane_gate)) acc.add(pix[q].p);
    return acc.fit();
  };
  std::optional<moth::GroundPlane> plane = all.fit();
  if (plane && std::isfinite(p.plane_gate)) {
    if (const auto refit = fit(plane)) plane = refit;
    for (const std::size_t q : column_ground)
      if (!(std::abs(plane->signed_distance(pix[q].p)) <= p.plane_gate)) ground[q] = 0;
    plane = fit(std::nullopt);
  }
  out.plane = plane;
  for (std::size_t q = 0; q < n_pix; ++q)
    if (ground[q]) out.is_ground[static_cast<std::size_t>(image.pixel_point[q])] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t px = image.point_pixel[i];
    if (px < 0) continue;
    const std::int32_t o = image.pixel_point[static_cast<std::size_t>(px)];
    if (o < 0 || static_cast<std::size_t>(o) == i) continue;
    const auto q = static_cast<std::size_t>(px);
    out.is_ground[i] = (ground[q] && std::abs(cloud[i].z() - pix[q].p.z()) <= p.max_step) ? 1 : 0;
  }
  for (const std::uint8_t g : out.is_ground) out.ground_points += g;
  if (out.ground_points < 3) out.plane.reset();
  return out;
}

// ---- Reference clusterer: the angle criterion on a union-find of pixels, clusters built by ---
// push_back in ascending point order.
PointClusters reference_clusters(const Cloud3f& cloud, const RangeImage& image, std::span<const std::uint8_t> skip,
                                 const moth::RangeImageClusterParams& p) {
  std::vector<float> e = p.elevations;
  std::sort(e.begin(), e.end());
  const int rows = static_cast<int>(e.size()), cols = p.columns, steps = p.max_gap + 1;
  const double tan_t = std::tan(static_cast<double>(p.min_angle));
  const auto factor = [&](double psi) {
    if (psi >= 1.5707963) return std::numeric_limits<float>::infinity();
    const double k = std::cos(psi) + std::sin(psi) / tan_t;
    return static_cast<float>(k * k);
  };
  const auto horizontal = [&](int g) { return factor(6.283185307179586 * (g + 1) / cols); };
  const auto vertical = [&](int r, int g) {
    return factor(std::abs(static_cast<double>(e[static_cast<std::size_t>(r + g + 1)]) -
                           static_cast<double>(e[static_cast<std::size_t>(r)])));
  };
  const std::size_t n = cloud.size(), n_pix = image.pixel_point.size();
  PointClusters out;
  std::vector<float> range2(n_pix, 0.0f), point_range2(n, 0.0f);
  std::vector<std::int32_t> rep(n_pix, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud[i].allFinite()) {
      ++out.invalid_points;
      continue;
    }
    if (!skip.empty() && skip[i]) {
      ++out.masked_points;
      continue;
    }
    const float d2 = cloud[i].squaredNorm();
    if (d2 == 0.0f) {
      ++out.dropped_points;
      continue;
    }
    point_range2[i] = d2;
    const std::int32_t px = image.point_pixel[i];
    if (px < 0) continue;
    const auto q = static_cast<std::size_t>(px);
    if (d2 < std::numeric_limits<float>::infinity() && (rep[q] < 0 || d2 < range2[q])) range2[q] = d2, rep[q] = static_cast<std::int32_t>(i);
  }
  const auto linked = [](float a, float b, float k) { return std::max(a, b) < std::min(a, b) * k; };
  const float join2 = p.join_distance * p.join_distance;
  const auto near = [&](std::size_t q, std::size_t q2) {
    return join2 > 0.0f && (cloud[static_cast<std::size_t>(rep[q])] - cloud[static_cast<std::size_t>(rep[q2])]).squaredNorm() <= join2;
  };
  moth::detail::UnionFind uf;
  uf.reset(n_pix);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t q = static_cast<std::size_t>(r * cols + c);
      if (rep[q] < 0) continue;
      for (int g = 0; g < steps; ++g) {
        const std::size_t q2 = static_cast<std::size_t>(r * cols + (c + g + 1) % cols);
        if (q2 == q) break;
        if (rep[q2] < 0) continue;
        if (linked(range2[q], range2[q2], horizontal(g)) || near(q, q2)) uf.unite(static_cast<std::uint32_t>(q), static_cast<std::uint32_t>(q2));
        break;
      }
      for (int g = 0; g < steps && r + g + 1 < rows; ++g) {
        const std::size_t q2 = q + static_cast<std::size_t>((g + 1) * cols);
        if (rep[q2] < 0) continue;
        if (linked(range2[q], range2[q2], vertical(r, g)) || near(q, q2)) uf.unite(static_cast<std::uint32_t>(q), static_cast<std::uint32_t>(q2));
        break;
      }
    }
  }
  std::vector<std::int32_t> id_of_root(n_pix, -1);
  std::vector<moth::PointIndices> all;
  for (std::size_t i = 0; i < n; ++i) {
    if (point_range2[i] == 0.0f) continue;
    const std::int32_t px = image.point_pixel[i];
    if (px >= 0) {
      const auto q = static_cast<std::size_t>(px);
      if (rep[q] >= 0 && (rep[q] == static_cast<std::int32_t>(i) || linked(point_range2[i], range2[q], horizontal(0)))) {
        std::int32_t& id = id_of_root[uf.find(static_cast<std::uint32_t>(q))];
        if (id < 0) id = static_cast<std::int32_t>(all.size()), all.emplace_back();
        all[static_cast<std::size_t>(id)].push_back(static_cast<std::uint32_t>(i));
        continue;
      }
    }
    ++out.dropped_points;
  }
  for (auto& c : all) {
    if (c.size() < p.min_points || c.size() > p.max_points) out.dropped_points += c.size();
    else out.clusters.push_back(std::move(c));
  }
  return out;
}

void expect_same_ground(const GroundSegmentation& a, const GroundSegmentation& b, const char* what) {
  EXPECT_EQ(a.is_ground, b.is_ground) << what;
  EXPECT_EQ(a.ground_points, b.ground_points) << what;
  EXPECT_EQ(a.invalid_points, b.invalid_points) << what;
  ASSERT_EQ(a.plane.has_value(), b.plane.has_value()) << what;
  if (a.plane) {
    EXPECT_EQ(a.plane->offset, b.plane->offset) << what;
    EXPECT_EQ(a.plane->normal, b.plane->normal) << what;
  }
}

void expect_same_clusters(const PointClusters& a, const PointClusters& b, const char* what) {
  EXPECT_EQ(a.clusters, b.clusters) << what;
  EXPECT_EQ(a.invalid_points, b.invalid_points) << what;
  EXPECT_EQ(a.masked_points, b.masked_points) << what;
  EXPECT_EQ(a.dropped_points, b.dropped_points) << what;
}

// A random "scan": points on rays of random beams and azimuths (so several share a pixel) at
// random ranges over a floor 1.7 m down, with walls, NaN/inf points, points on the z axis and
// at the origin.
Cloud3f random_scan(std::mt19937& rng, const std::vector<float>& elevations, std::size_t n) {
  std::uniform_int_distribution<std::size_t> beam(0, elevations.size() - 1);
  std::uniform_real_distribution<float> az(-3.14159f, 3.14159f), u(0.0f, 1.0f);
  Cloud3f c;
  for (std::size_t i = 0; i < n; ++i) {
    const float e = elevations[beam(rng)] + 0.002f * (u(rng) - 0.5f), a = az(rng);
    float r = 2.0f + 60.0f * u(rng);
    if (e < 0.0f && u(rng) < 0.7f) r = std::min(r, 1.7f / std::sin(-e) * (1.0f + 0.01f * (u(rng) - 0.5f)));
    c.emplace_back(r * std::cos(e) * std::cos(a), r * std::cos(e) * std::sin(a), r * std::sin(e));
    const float x = u(rng);
    if (x < 0.01f) c.back().y() = std::numeric_limits<float>::quiet_NaN();
    else if (x < 0.012f) c.back().x() = std::numeric_limits<float>::infinity();
    else if (x < 0.014f) c.back() = Eigen::Vector3f(0.0f, 0.0f, 1.0f);
    else if (x < 0.015f) c.back().setZero();
  }
  return c;
}

moth::RangeImageGroundParams ground_params(const std::vector<float>& e, int cols) {
  moth::RangeImageGroundParams p;
  p.elevations = e;
  p.columns = cols;
  return p;
}
moth::RangeImageClusterParams cluster_params(const std::vector<float>& e, int cols) {
  moth::RangeImageClusterParams p;
  p.elevations = e;
  p.columns = cols;
  return p;
}

// One object, scans of different sizes in turn: results equal the references every time.
void check_scans(const std::vector<Cloud3f>& scans, const std::vector<float>& e, int cols, const char* what) {
  const auto gp = ground_params(e, cols);
  const auto cp = cluster_params(e, cols);
  const moth::RangeImageGround ground(gp);
  const moth::RangeImageClusterer clusterer(cp);
  RangeImage image;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Cloud3f& cloud : scans) {
      const GroundSegmentation ref = reference_ground(cloud, gp);
      const GroundSegmentation g = ground.estimate_projected(cloud, image);
      expect_same_ground(g, ref, what);
      expect_same_ground(ground.estimate(cloud), ref, what);
      const RangeImage made = moth::make_range_image(cloud, e, cols);
      EXPECT_EQ(image.pixel_point, made.pixel_point) << what;
      EXPECT_EQ(image.point_pixel, made.point_pixel) << what;
      const PointClusters ref_c = reference_clusters(cloud, made, ref.is_ground, cp);
      expect_same_clusters(clusterer.cluster(cloud, image, g.is_ground), ref_c, what);
      expect_same_clusters(clusterer.cluster(cloud, g.is_ground), ref_c, what);
      expect_same_clusters(clusterer.cluster(cloud), reference_clusters(cloud, made, {}, cp), what);
    }
  }
}

TEST(RangeImageFastPath, RandomScansEqualTheReferences) {
  std::mt19937 rng(12);
  const std::vector<float> e = moth::hdl64e_elevations();
  std::vector<Cloud3f> scans;
  for (const std::size_t n : {40000u, 3u, 0u, 90000u, 1u, 20000u}) scans.push_back(random_scan(rng, e, n));
  check_scans(scans, e, 2000, "random HDL-64E");
  std::vector<Cloud3f> small;
  const std::vector<float> e8{-0.3f, -0.2f, -0.12f, -0.07f, -0.03f, 0.0f, 0.02f, 0.05f};
  for (const std::size_t n : {5000u, 200u, 8000u}) small.push_back(random_scan(rng, e8, n));
  check_scans(small, e8, 300, "random 8 beams");
}

// The clusterer's run-wise union–find (links walked left and down, the azimuth seam after each
// row) and its counting sort against the reference where they differ most from it: few columns
// (a pixel its own neighbour across the seam), gaps of 0 to 8 pixels, no join distance, clusters
// of one point kept, dense pixels with several points at one range.
TEST(RangeImageFastPath, ClustererEqualsTheReferenceOverGapsAndColumnCounts) {
  std::mt19937 rng(39);
  const std::vector<float> e8{-0.3f, -0.2f, -0.12f, -0.07f, -0.03f, 0.0f, 0.02f, 0.05f};
  std::bernoulli_distribution masked(0.3);
  for (const int cols : {1, 2, 3, 5, 9, 64}) {
    for (const int gap : {0, 1, 2, 8}) {
      auto cp = cluster_params(e8, cols);
      cp.max_gap = gap;
      cp.min_points = gap % 2 == 0 ? 1u : 3u;
      cp.join_distance = gap == 2 ? 0.0f : 0.1f;
      const moth::RangeImageClusterer clusterer(cp);
      Cloud3f cloud = random_scan(rng, e8, 400);
      for (std::size_t i = 0; i < 40; ++i) cloud.push_back(cloud[i]);  // equal ranges in a pixel
      std::vector<std::uint8_t> skip(cloud.size());
      for (auto& m : skip) m = masked(rng) ? 1 : 0;
      const RangeImage made = moth::make_range_image(cloud, e8, cols);
      const std::string what = "cols " + std::to_string(cols) + ", gap " + std::to_string(gap);
      expect_same_clusters(clusterer.cluster(cloud, made, skip), reference_clusters(cloud, made, skip, cp),
                           what.c_str());
      expect_same_clusters(clusterer.cluster(cloud), reference_clusters(cloud, made, {}, cp), what.c_str());
    }
  }
}

TEST(RangeImageFastPath, SimulatedAndKittiScansEqualTheReferences) {
  const auto s = moth::test::simulated_scan();
  check_scans({s.cloud}, s.elevations, s.columns, "simulated");
  const std::filesystem::path kitti = moth::test::data_dir() / "lidar-kitti";
  if (!std::filesystem::exists(kitti)) GTEST_SKIP() << "KITTI part skipped: no " << kitti;
  std::vector<Cloud3f> scans;
  for (const auto& f : moth::test::kitti_scans(kitti)) scans.push_back(moth::test::read_kitti_bin(f));
  ASSERT_FALSE(scans.empty());
  check_scans(scans, moth::hdl64e_elevations(), 2000, "KITTI");
}

// The AVX2 kernels give the floats of the one-at-a-time code, lane by lane: projection (ρ, z/ρ,
// column, finiteness), squared ranges and slope angles, on random points and the edge cases
// (axes, origin, ±0, equal |x| = |y|, NaN and ±inf); the baseline partners of a column and the
// ground write-back give what the scalar loops give.
TEST(RangeImageFastPath, SimdKernelsEqualTheScalarCode) {
  if (!moth::simd_isa_available(moth::SimdIsa::kAvx2)) GTEST_SKIP() << "no AVX2 on this processor";
#ifdef MOTH_SIMD_AVX2
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-80.0f, 80.0f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> special{0.0f, -0.0f, 1.0f, -1.0f, 3.5f, -3.5f, 1e-30f, inf, -inf, nan};
  const auto pick = [&](int k) {
    return k % 3 == 0 ? special[static_cast<std::size_t>(rng() % special.size())] : u(rng);
  };
  const auto same = [](float a, float b) { return (a != a && b != b) || std::memcmp(&a, &b, sizeof a) == 0; };
  for (int round = 0; round < 2000; ++round) {
    moth::detail::ProjectionBlock a, b;
    std::vector<float> xyz(24);
    for (int k = 0; k < 8; ++k) {
      a.x[k] = pick(k + round), a.y[k] = pick(k + round + 1), a.z[k] = pick(k);
      if (round % 5 == 0) a.y[k] = (k & 1) ? a.x[k] : -a.x[k];  // |x| = |y|
      b.x[k] = a.x[k], b.y[k] = a.y[k], b.z[k] = a.z[k];
      xyz[3 * k] = a.x[k], xyz[3 * k + 1] = a.y[k], xyz[3 * k + 2] = a.z[k];
    }
    moth::detail::project_block_scalar(a, 8, 2000.0f / 6.28318531f, 2000);
    moth::detail::project_block_avx2(b, 2000.0f / 6.28318531f, 2000);
    ASSERT_EQ(a.finite, b.finite);
    // The packed path: the coordinates copied out of the 24 floats, then the same results.
    moth::detail::ProjectionBlock packed;
    moth::detail::project_packed_avx2(xyz.data(), packed, 2000.0f / 6.28318531f, 2000);
    ASSERT_EQ(packed.finite, a.finite);
    for (int k = 0; k < 8; ++k) {
      EXPECT_TRUE(same(packed.x[k], a.x[k]) && same(packed.y[k], a.y[k]) &&
                  same(packed.z[k], a.z[k]))
          << k;
      EXPECT_TRUE(same(packed.rho[k], b.rho[k]) && same(packed.t[k], b.t[k])) << k;
      EXPECT_EQ(packed.col[k], b.col[k]) << k;
    }
    float d2[8];
    ASSERT_EQ(moth::detail::range2_packed_avx2(xyz.data(), d2), a.finite);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3f p(a.x[k], a.y[k], a.z[k]);
      if (((a.finite >> k) & 1u) == 0) continue;
      EXPECT_TRUE(same(d2[k], p.squaredNorm())) << p.transpose();
      EXPECT_TRUE(same(a.rho[k], b.rho[k])) << p.transpose();
      if (!(a.rho[k] > 0.0f)) continue;  // on the z axis: not projected
      EXPECT_TRUE(same(a.t[k], b.t[k])) << p.transpose();
      EXPECT_EQ(a.col[k], b.col[k]) << p.transpose();
    }
    std::vector<float> y(37), x(37), s(37), v(37);
    for (std::size_t k = 0; k < y.size(); ++k) {
      y[k] = std::abs(pick(static_cast<int>(k))), x[k] = std::abs(pick(static_cast<int>(k) + 1));
      if (!(y[k] < inf)) y[k] = 0.0f;
      if (!(x[k] < inf)) x[k] = 2.0f;
      if (k % 7 == 0) x[k] = y[k];
    }
    moth::detail::atan2_positive_batch(y.data(), x.data(), s.data(), y.size(), false);
    moth::detail::atan2_positive_batch(y.data(), x.data(), v.data(), y.size(), true);
    for (std::size_t k = 0; k < y.size(); ++k) EXPECT_TRUE(same(s[k], v[k])) << y[k] << " " << x[k];
    // Baseline partners of a column: the walk and the lanes agree, on columns of 1 to 64
    // points (windows of eight, more than one window), duplicated points, spacings around b2.
    {
      const std::size_t m = 1 + static_cast<std::size_t>(round) % 64;
      std::vector<float> cx(m + 8), cy(m + 8), cz(m + 8);
      std::uniform_real_distribution<float> step(0.0f, 0.12f);
      float h = 0.0f;
      for (std::size_t k = 0; k < m; ++k) {
        if (k == 0 || rng() % 5 != 0) h += step(rng);  // else a duplicate of the point below
        cx[8 + k] = h, cy[8 + k] = 0.5f * h, cz[8 + k] = (round % 3 == 0) ? 0.0f : -h;
      }
      std::vector<std::uint32_t> ps(m, 7u), pv(m, 7u);
      const float b2 = round % 4 == 0 ? 0.0f : round % 4 == 1 ? 1.0f : 0.0625f;  // 1: walks past 8
      moth::detail::baseline_partners(cx.data() + 8, cy.data() + 8, cz.data() + 8, m, b2, ps.data(), false);
      moth::detail::baseline_partners(cx.data() + 8, cy.data() + 8, cz.data() + 8, m, b2, pv.data(), true);
      EXPECT_EQ(ps, pv) << "column of " << m;
    }
    // The ground write-back: heights against the pixels' ground heights (NaN: not ground),
    // pixels −1 and past the image reading the sentinel.
    {
      std::vector<float> gz(65, std::numeric_limits<float>::quiet_NaN());
      for (std::size_t q = 0; q + 1 < gz.size(); ++q)
        if (rng() % 3 != 0) gz[q] = u(rng) * 0.01f;
      Cloud3f pts(24);
      std::vector<std::int32_t> pq(pts.size());
      for (std::size_t i = 0; i < pts.size(); ++i) {
        pts[i] = Eigen::Vector3f(u(rng), u(rng), u(rng) * 0.01f);
        pq[i] = static_cast<std::int32_t>(rng() % 70) - 3;  // some −1…−3 and ≥ 64
        if (pq[i] >= 0 && pq[i] < 64 && rng() % 4 == 0) pts[i].z() = gz[static_cast<std::size_t>(pq[i])];
      }
      std::vector<std::uint8_t> lanes(pts.size(), 9);
      const std::size_t count = moth::detail::ground_writeback_avx2(
          pts.front().data(), pq.data(), gz.data(), 64u, 0.2f, lanes.data(), pts.size());
      std::size_t expected = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::uint32_t q = std::min(static_cast<std::uint32_t>(pq[i]), 64u);
        const std::uint8_t g = std::abs(pts[i].z() - gz[q]) <= 0.2f ? 1 : 0;
        EXPECT_EQ(lanes[i], g) << i;
        expected += g;
      }
      EXPECT_EQ(count, expected);
    }
  }
#endif
}

}  // namespace
