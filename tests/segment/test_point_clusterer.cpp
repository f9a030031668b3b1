// The PointClusterer concept: one typed conformance suite over every model (bad input, masks,
// order, brute-force equality on random clouds), then the adaptive clusterer's shells and the
// person-size filter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <moth/segment/adaptive_clusterer.hpp>
#include <moth/segment/cluster_size_filter.hpp>
#include <moth/segment/euclidean_clusterer.hpp>
#include <moth/segment/point_clusterer.hpp>
#include <numeric>
#include <random>
#include <set>
#include <vector>

namespace {

using moth::AdaptiveClusterer;
using moth::Cloud3f;
using moth::EuclideanClusterer;
using moth::PointClusters;
using moth::PointIndices;
using Partition = std::set<std::set<std::uint32_t>>;

Partition as_sets(const std::vector<PointIndices>& clusters) {
  Partition p;
  for (const auto& c : clusters) p.insert(std::set<std::uint32_t>(c.begin(), c.end()));
  return p;
}

// O(n²) reference: union–find over every pair the model's rule links.
template <class Linked>
Partition brute_force(const Cloud3f& cloud, Linked linked, std::size_t min_points,
                      std::size_t max_points, const std::vector<std::uint8_t>& usable) {
  std::vector<std::size_t> parent(cloud.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (std::size_t j = i + 1; j < cloud.size(); ++j) {
      if (usable[i] && usable[j] && linked(cloud[i], cloud[j])) parent[find(i)] = find(j);
    }
  }
  std::vector<std::set<std::uint32_t>> groups(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (usable[i]) groups[find(i)].insert(static_cast<std::uint32_t>(i));
  }
  Partition p;
  for (auto& g : groups) {
    if (!g.empty() && g.size() >= min_points && g.size() <= max_points) p.insert(g);
  }
  return p;
}

// Gaussian blobs plus uniform clutter within 30 m of the origin, so that components are
// non-trivial and every shell of the adaptive clusterer is populated.
Cloud3f random_cloud(std::uint32_t seed, int n, float spread) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, spread);
  Cloud3f c;
  std::vector<Eigen::Vector3f> centres;
  for (int k = 0; k < 12; ++k) centres.emplace_back(25.0f * u(gen), 25.0f * u(gen), 1.0f + u(gen));
  for (int i = 0; i < n; ++i) {
    if (i % 4 == 0) {
      c.emplace_back(28.0f * u(gen), 28.0f * u(gen), 2.0f * u(gen));
    } else {
      const auto& m = centres[static_cast<std::size_t>(i) % centres.size()];
      c.emplace_back(m.x() + g(gen), m.y() + g(gen), m.z() + g(gen));
    }
  }
  return c;
}

// How each model is built, and the pair rule it implements.
template <class C>
struct Model;
template <>
struct Model<EuclideanClusterer> {
  static EuclideanClusterer make(std::uint32_t min_points, std::uint32_t max_points = 2200000) {
    return EuclideanClusterer(
        {.tolerance = 0.5f, .min_points = min_points, .max_points = max_points});
  }
  static bool clusterable(const EuclideanClusterer&, const Eigen::Vector3f&) { return true; }
  static auto rule(const EuclideanClusterer& c) {
    const float t2 = c.params().tolerance * c.params().tolerance;
    return [t2](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
      return (a - b).squaredNorm() <= t2;
    };
  }
};
int shell(const AdaptiveClusterer& c, const Eigen::Vector3f& p) {
  const float rho = p.head<2>().norm();
  const auto& r = c.slice_radii();
  return static_cast<int>(std::lower_bound(r.begin(), r.end(), rho) - r.begin());
}
template <>
struct Model<AdaptiveClusterer> {
  static AdaptiveClusterer make(std::uint32_t min_points, std::uint32_t max_points = 2200000) {
    moth::AdaptiveClusterParams p;
    p.min_points = min_points;
    p.max_points = max_points;
    return AdaptiveClusterer(p);
  }
  static bool clusterable(const AdaptiveClusterer& c, const Eigen::Vector3f& p) {
    return shell(c, p) < static_cast<int>(c.slice_radii().size());  // beyond the outermost: not
  }
  static auto rule(const AdaptiveClusterer& c) {
    return [&c](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
      const int sa = shell(c, a), sb = shell(c, b), n = static_cast<int>(c.slice_radii().size());
      if (sa >= n || sb >= n) return false;  // beyond the outermost shell: not clustered
      if (!c.params().merge_across_slices && sa != sb) return false;
      const float t = c.params().slice_tolerance(std::max(sa, sb));
      return (a - b).squaredNorm() <= t * t;
    };
  }
};

template <class C>
class ClustererConformance : public ::testing::Test {};
using ClustererModels = ::testing::Types<EuclideanClusterer, AdaptiveClusterer>;
TYPED_TEST_SUITE(ClustererConformance, ClustererModels);

TYPED_TEST(ClustererConformance, ModelsTheConcept) {
  static_assert(moth::PointClusterer<TypeParam>);
  static_assert(moth::PointClusterer<TypeParam, Eigen::Matrix3Xf>);
}

TYPED_TEST(ClustererConformance, EmptyCloudGivesNoClusters) {
  const PointClusters r = Model<TypeParam>::make(1).cluster(Cloud3f{});
  EXPECT_TRUE(r.clusters.empty());
  EXPECT_EQ(r.invalid_points + r.masked_points + r.dropped_points, 0u);
}

TYPED_TEST(ClustererConformance, OnePointIsAClusterOfOneWhenAllowed) {
  const Cloud3f one{{1.0f, 0.5f, 0.2f}};
  const PointClusters kept = Model<TypeParam>::make(1).cluster(one);
  ASSERT_EQ(kept.clusters.size(), 1u);
  EXPECT_EQ(kept.clusters[0], PointIndices{0});
  const PointClusters dropped = Model<TypeParam>::make(3).cluster(one);
  EXPECT_TRUE(dropped.clusters.empty());
  EXPECT_EQ(dropped.dropped_points, 1u);
}

TYPED_TEST(ClustererConformance, NonFinitePointsAreSkippedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const Cloud3f cloud{{1, 1, 0},    {nan, 1, 0},  {1.05f, 1, 0},
                      {1, -inf, 0}, {1.1f, 1, 0}, {inf, inf, inf}};
  const PointClusters r = Model<TypeParam>::make(1).cluster(cloud);
  EXPECT_EQ(r.invalid_points, 3u);
  ASSERT_EQ(r.clusters.size(), 1u);
  EXPECT_EQ(r.clusters[0], (PointIndices{0, 2, 4}));
}

TYPED_TEST(ClustererConformance, MaskSkipsPointsAndMustMatchTheCloud) {
  const Cloud3f cloud{{1, 1, 0}, {1.04f, 1, 0}, {1.08f, 1, 0}, {1.12f, 1, 0}};
  const std::vector<std::uint8_t> skip{0, 1, 0, 0};
  const auto model = Model<TypeParam>::make(1);
  const PointClusters r = model.cluster(cloud, skip);
  EXPECT_EQ(r.masked_points, 1u);
  ASSERT_EQ(r.clusters.size(), 1u);  // 0 and 2 are 0.08 m apart: within every tolerance
  EXPECT_EQ(r.clusters[0], (PointIndices{0, 2, 3}));
  const std::vector<std::uint8_t> wrong{0, 1};
  EXPECT_THROW((void)model.cluster(cloud, wrong), moth::InvalidArgument);
}

TYPED_TEST(ClustererConformance, EqualsBruteForceUnionFindOnRandomClouds) {
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    const Cloud3f cloud = random_cloud(seed, 1500, seed % 2 ? 0.3f : 0.8f);
    const std::uint32_t min_points = 1 + seed % 4, max_points = seed % 3 == 0 ? 40 : 2200000;
    const auto model = Model<TypeParam>::make(min_points, max_points);
    std::vector<std::uint8_t> skip(cloud.size(), 0);
    for (std::size_t i = 0; i < skip.size(); i += 7) skip[i] = seed % 2;
    std::vector<std::uint8_t> usable(cloud.size());
    for (std::size_t i = 0; i < usable.size(); ++i) {
      usable[i] = !skip[i] && Model<TypeParam>::clusterable(model, cloud[i]);
    }
    const PointClusters r = model.cluster(cloud, skip);
    EXPECT_EQ(as_sets(r.clusters),
              brute_force(cloud, Model<TypeParam>::rule(model), min_points, max_points, usable))
        << "seed " << seed;
  }
}

TYPED_TEST(ClustererConformance, OrderIsDeterministicAndThePartitionIgnoresPointOrder) {
  const Cloud3f cloud = random_cloud(99, 2000, 0.5f);
  const auto model = Model<TypeParam>::make(2);
  const PointClusters a = model.cluster(cloud);
  ASSERT_GT(a.clusters.size(), 5u);
  for (std::size_t k = 0; k < a.clusters.size(); ++k) {
    EXPECT_TRUE(std::is_sorted(a.clusters[k].begin(), a.clusters[k].end()));
    if (k > 0) {
      EXPECT_LT(a.clusters[k - 1].front(), a.clusters[k].front());
    }
  }
  EXPECT_EQ(model.cluster(cloud).clusters, a.clusters);
  // Reversed cloud: the same groups of points.
  Cloud3f rev(cloud.rbegin(), cloud.rend());
  Partition back;
  for (const auto& c : model.cluster(rev).clusters) {
    std::set<std::uint32_t> s;
    for (auto i : c) s.insert(static_cast<std::uint32_t>(cloud.size() - 1 - i));
    back.insert(s);
  }
  EXPECT_EQ(back, as_sets(a.clusters));
}

// ---- EuclideanClusterer ----------------------------------------------------------------------

TEST(EuclideanClusterer, ToleranceIsInclusiveAndChainsLink) {
  Cloud3f chain;
  for (int i = 0; i < 10; ++i)
    chain.emplace_back(0.25f * static_cast<float>(i), 0.0f, 0.0f);  // 0.25 m steps
  chain.emplace_back(10.0f, 0.0f, 0.0f);
  const auto r = EuclideanClusterer({.tolerance = 0.3f, .min_points = 1}).cluster(chain);
  ASSERT_EQ(r.clusters.size(), 2u);
  EXPECT_EQ(r.clusters[0].size(), 10u);
  EXPECT_EQ(r.clusters[1], PointIndices{10});
  const auto split = EuclideanClusterer({.tolerance = 0.2f, .min_points = 1}).cluster(chain);
  EXPECT_EQ(split.clusters.size(), 11u);
}

TEST(EuclideanClusterer, RejectsBadParametersAndFarCoordinates) {
  EXPECT_THROW(EuclideanClusterer({.tolerance = 0.0f}), moth::InvalidArgument);
  EXPECT_THROW(EuclideanClusterer({.tolerance = 0.5f, .min_points = 0}), moth::InvalidArgument);
  EXPECT_THROW(EuclideanClusterer({.tolerance = 0.5f, .min_points = 5, .max_points = 4}),
               moth::InvalidArgument);
  const EuclideanClusterer tiny({.tolerance = 1e-3f, .min_points = 1});
  EXPECT_THROW((void)tiny.cluster(Cloud3f{{1e6f, 0, 0}}), moth::InvalidArgument);
}

// ---- AdaptiveClusterer -----------------------------------------------------------------------

TEST(AdaptiveClusterer, DefaultShellsAreTheReferenceCodesVlp16Regions) {
  // yzrobot/adaptive_clustering, VLP-16: region widths 2 3 3 3 3 3 3 2 3 3 m.
  const AdaptiveClusterer c;
  const std::vector<float> expected{2, 5, 8, 11, 14, 17, 20, 22, 25, 28};
  EXPECT_EQ(c.slice_radii(), expected);
  EXPECT_FLOAT_EQ(c.params().slice_tolerance(0), 0.1f);
  EXPECT_FLOAT_EQ(c.params().slice_tolerance(9), 1.0f);
  // HDL-64E in the same code: widths 14 14 14 15 14 m, i.e. θ ≈ 0.4°.
  moth::AdaptiveClusterParams hdl;
  hdl.angular_resolution = 0.4f * 3.14159265f / 180.0f;
  hdl.slices = 5;
  EXPECT_EQ(AdaptiveClusterer(hdl).slice_radii(), (std::vector<float>{14, 28, 42, 57, 71}));
}

TEST(AdaptiveClusterer, ResolutionHelpers) {
  constexpr float kDeg = 3.14159265f / 180.0f;
  EXPECT_NEAR(moth::spinning_lidar_resolution(30.0f * kDeg, 16, 1800), 2.0f * kDeg, 1e-6f);
  EXPECT_NEAR(moth::spinning_lidar_resolution(26.9f * kDeg, 64, 2000), 26.9f / 63.0f * kDeg, 1e-6f);
  EXPECT_NEAR(moth::spinning_lidar_resolution(1.0f * kDeg, 2, 360), 1.0f * kDeg,
              1e-6f);  // azimuth coarser
  // HoloLens 2 long throw, fx ≈ 182 px: 0.31° per pixel.
  EXPECT_NEAR(moth::depth_camera_pixel_angle(182.0f, 190.0f), 2.0f * std::atan(0.5f / 182.0f),
              1e-7f);
  EXPECT_THROW((void)moth::spinning_lidar_resolution(0.5f, 1, 100), moth::InvalidArgument);
  EXPECT_THROW((void)moth::depth_camera_pixel_angle(0.0f, 100.0f), moth::InvalidArgument);
}

TEST(AdaptiveClusterer, ObjectStraddlingAShellBorderStaysWholeUnlessMergingIsOff) {
  // A person-like sheet of points 0.08 m apart crossing the 2 m border (shell 1: 0.1 m, shell
  // 2: 0.2 m).
  Cloud3f cloud;
  for (int i = 0; i < 12; ++i) {
    for (int k = 0; k < 10; ++k) {
      cloud.emplace_back(1.6f + 0.08f * static_cast<float>(i), 0.0f, 0.08f * static_cast<float>(k));
    }
  }
  const AdaptiveClusterer merged;
  const auto m = merged.cluster(cloud);
  ASSERT_EQ(m.clusters.size(), 1u);
  EXPECT_EQ(m.clusters[0].size(), cloud.size());
  moth::AdaptiveClusterParams ref;
  ref.merge_across_slices = false;
  const auto r = AdaptiveClusterer(ref).cluster(cloud);
  EXPECT_EQ(r.clusters.size(), 2u);  // the reference splits it at 2 m
  // Two points 0.15 m apart across the border: linked by the outer tolerance (0.2 m) only.
  const Cloud3f pair{{1.93f, 0.0f, 0.0f}, {2.08f, 0.0f, 0.0f}};
  EXPECT_EQ(AdaptiveClusterer({.min_points = 1}).cluster(pair).clusters.size(), 1u);
  EXPECT_EQ(AdaptiveClusterer({.min_points = 1, .merge_across_slices = false})
                .cluster(pair)
                .clusters.size(),
            2u);
}

TEST(AdaptiveClusterer, ShellsAreCentredOnTheSensorAndEndAtTheOutermost) {
  moth::AdaptiveClusterParams p;
  p.min_points = 1;
  p.sensor_origin = Eigen::Vector3f(100.0f, 0.0f, 1.7f);
  // 0.15 m apart: split near the sensor (0.1 m), joined 3 m out (0.2 m); beyond 28 m dropped.
  const Cloud3f cloud{
      {101.0f, 0, 0}, {101.15f, 0, 0}, {103.0f, 0, 0}, {103.15f, 0, 0}, {130.0f, 0, 0}};
  const auto r = AdaptiveClusterer(p).cluster(cloud);
  EXPECT_EQ(as_sets(r.clusters), (Partition{{0}, {1}, {2, 3}}));
  EXPECT_EQ(r.dropped_points, 1u);
}

TEST(AdaptiveClusterer, RejectsBadParameters) {
  EXPECT_THROW(AdaptiveClusterer({.angular_resolution = 0.0f}), moth::InvalidArgument);
  EXPECT_THROW(AdaptiveClusterer({.slices = 0}), moth::InvalidArgument);
  EXPECT_THROW(AdaptiveClusterer({.delta_d = 0.0f}), moth::InvalidArgument);
  // A shell radius that floors to 0 m everywhere.
  EXPECT_THROW(AdaptiveClusterer({.angular_resolution = 1.5f, .slices = 1}), moth::InvalidArgument);
  moth::AdaptiveClusterParams p;
  p.sensor_origin.x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(AdaptiveClusterer{p}, moth::InvalidArgument);
}

// ---- ClusterSizeFilter -----------------------------------------------------------------------

Cloud3f box_points(const Eigen::Vector3f& lo, const Eigen::Vector3f& size) {
  Cloud3f c;
  for (int i = 0; i <= 4; ++i)
    for (int j = 0; j <= 4; ++j)
      for (int k = 0; k <= 4; ++k)
        c.push_back(lo +
                    size.cwiseProduct(Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j),
                                                      static_cast<float>(k)) /
                                      4.0f));
  return c;
}

TEST(ClusterSizeFilter, KeepsPersonSizedBoxesOnly) {
  const moth::ClusterSizeFilter filter;
  auto keeps = [&](const Eigen::Vector3f& size) {
    const Cloud3f c = box_points(Eigen::Vector3f(3, 1, -1.7f), size);
    PointIndices all(c.size());
    std::iota(all.begin(), all.end(), 0u);
    return filter.keep(c, all);
  };
  EXPECT_TRUE(keeps({0.5f, 0.4f, 1.75f}));  // a person
  EXPECT_TRUE(keeps({0.2f, 0.2f, 0.2f}));   // the study's bounds are inclusive
  EXPECT_TRUE(keeps({1.0f, 1.0f, 2.0f}));
  EXPECT_FALSE(keeps({4.2f, 1.8f, 1.5f}));  // a car
  EXPECT_FALSE(keeps({0.1f, 0.3f, 1.0f}));  // a thin pole side
  EXPECT_FALSE(keeps({0.5f, 0.5f, 2.5f}));  // a door frame, too tall
  EXPECT_FALSE(keeps({0.5f, 0.5f, 0.1f}));  // flat
  const Cloud3f c = box_points(Eigen::Vector3f::Zero(), {0.5f, 0.5f, 1.7f});
  EXPECT_FALSE(filter.keep(c, PointIndices{}));   // empty cluster
  EXPECT_FALSE(filter.keep(c, PointIndices{7}));  // one point: a box of size 0
  // Non-finite points do not count towards the box.
  Cloud3f with_nan = c;
  with_nan.emplace_back(std::numeric_limits<float>::quiet_NaN(), 50.0f, 0.0f);
  PointIndices all(with_nan.size());
  std::iota(all.begin(), all.end(), 0u);
  EXPECT_TRUE(filter.keep(with_nan, all));
  EXPECT_EQ(moth::ClusterSizeFilter::extent(with_nan, all), Eigen::Vector3f(0.5f, 0.5f, 1.7f));
  const auto kept = filter.filter(c, {PointIndices{0, 124}, PointIndices{0, 1}});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0], (PointIndices{0, 124}));
  EXPECT_THROW(moth::ClusterSizeFilter({.min_width = 2.0f}), moth::InvalidArgument);
  EXPECT_THROW(moth::ClusterSizeFilter({.min_height = -1.0f}), moth::InvalidArgument);
}

}  // namespace
