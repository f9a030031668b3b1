// moth's EuclideanClusterer against PCL's pcl::EuclideanClusterExtraction: on random clouds with
// the same tolerance and size limits both give the same partition (compared as sets of sets;
// PCL orders clusters differently). Also reads pcl::PointCloud through the adapter.
#include <gtest/gtest.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <cstdint>
#include <moth/pcl/point_cloud.hpp>
#include <moth/segment/euclidean_clusterer.hpp>
#include <random>
#include <set>
#include <vector>

namespace {

using Partition = std::set<std::set<std::uint32_t>>;

pcl::PointCloud<pcl::PointXYZ>::Ptr random_cloud(std::uint32_t seed, int n) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 0.4f + 0.1f * static_cast<float>(seed % 5));
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::vector<Eigen::Vector3f> centres;
  for (int k = 0; k < 15; ++k) centres.emplace_back(20.0f * u(gen), 20.0f * u(gen), u(gen));
  for (int i = 0; i < n; ++i) {
    if (i % 3 == 0) {
      cloud->push_back(pcl::PointXYZ(20.0f * u(gen), 20.0f * u(gen), 2.0f * u(gen)));
    } else {
      const auto& m = centres[static_cast<std::size_t>(i) % centres.size()];
      cloud->push_back(pcl::PointXYZ(m.x() + g(gen), m.y() + g(gen), m.z() + g(gen)));
    }
  }
  return cloud;
}

Partition pcl_partition(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, float tolerance,
                        int min_size, int max_size) {
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(min_size);
  ec.setMaxClusterSize(max_size);
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> out;
  ec.extract(out);
  Partition p;
  for (const auto& c : out) p.insert(std::set<std::uint32_t>(c.indices.begin(), c.indices.end()));
  return p;
}

TEST(EuclideanClustererVsPcl, SamePartitionOnRandomClouds) {
  int compared = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const auto cloud = random_cloud(seed, 800 + 200 * static_cast<int>(seed));
    const float tolerance = 0.2f + 0.05f * static_cast<float>(seed % 7);
    const std::uint32_t min_size = 1 + seed % 5;
    const std::uint32_t max_size = seed % 4 == 0 ? 60 : 1000000;
    const moth::EuclideanClusterer moth_ec(
        {.tolerance = tolerance, .min_points = min_size, .max_points = max_size});
    const auto ours = moth_ec.cluster(*cloud);
    Partition mine;
    for (const auto& c : ours.clusters) mine.insert(std::set<std::uint32_t>(c.begin(), c.end()));
    const Partition theirs =
        pcl_partition(cloud, tolerance, static_cast<int>(min_size), static_cast<int>(max_size));
    EXPECT_EQ(mine, theirs) << "seed " << seed << ", tolerance " << tolerance;
    EXPECT_GT(theirs.size(), 1u);
    ++compared;
  }
  EXPECT_EQ(compared, 20);
}

TEST(EuclideanClustererVsPcl, ReadsPclCloudsWithIntensity) {
  pcl::PointCloud<pcl::PointXYZI> cloud;
  for (int i = 0; i < 5; ++i) {
    pcl::PointXYZI p;
    p.x = 0.1f * static_cast<float>(i);
    p.y = p.z = 0.0f;
    p.intensity = 1.0f;
    cloud.push_back(p);
  }
  const auto r = moth::EuclideanClusterer({.tolerance = 0.15f, .min_points = 1}).cluster(cloud);
  ASSERT_EQ(r.clusters.size(), 1u);
  EXPECT_EQ(r.clusters[0].size(), 5u);
}

}  // namespace
