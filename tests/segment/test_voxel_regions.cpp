#include <gtest/gtest.h>

#include <numeric>
#include <random>
#include <set>

#include "moth/segment/voxel_regions.hpp"

namespace moth {
namespace {

// Brute force: O(n²) union-find over all pairs within the neighbourhood.
std::vector<std::set<VoxelKey>> brute_force(std::vector<VoxelKey> keys, int connectivity, int min_voxels) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<std::size_t> parent(keys.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i];
    return i;
  };
  for (std::size_t i = 0; i < keys.size(); ++i) {
    for (std::size_t j = i + 1; j < keys.size(); ++j) {
      const Eigen::Vector3i d = (keys[i].vector() - keys[j].vector()).cwiseAbs();
      const int order = d.sum();
      if (d.maxCoeff() > 1) continue;
      if ((connectivity == 6 && order > 1) || (connectivity == 18 && order > 2)) continue;
      parent[root(i)] = root(j);
    }
  }
  std::map<std::size_t, std::set<VoxelKey>> groups;
  for (std::size_t i = 0; i < keys.size(); ++i) groups[root(i)].insert(keys[i]);
  std::vector<std::set<VoxelKey>> out;
  for (auto& [r, g] : groups) {
    if (static_cast<int>(g.size()) >= min_voxels) out.push_back(g);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(VoxelRegions, MatchesBruteForceOnRandomSets) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coord(-6, 6);
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<VoxelKey> keys(static_cast<std::size_t>(50 + trial * 5));
    for (auto& k : keys) k = {coord(rng), coord(rng), coord(rng)};
    for (const int conn : {6, 18, 26}) {
      RegionGrowingParams p;
      p.connectivity = conn;
      p.min_voxels = 1 + trial % 4;
      const auto clusters = grow_regions(keys, 0.1f, p);
      std::vector<std::set<VoxelKey>> got;
      for (const auto& c : clusters) got.emplace_back(c.voxels.begin(), c.voxels.end());
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, brute_force(keys, conn, p.min_voxels)) << "trial " << trial << " connectivity " << conn;
    }
  }
}

TEST(VoxelRegions, ExtentAndCentroid) {
  const std::vector<VoxelKey> keys = {{0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {5, 5, 5}};
  RegionGrowingParams p;
  p.min_voxels = 2;
  const auto c = grow_regions(keys, 0.1f, p);
  ASSERT_EQ(c.size(), 1u);  // {5,5,5} is alone
  EXPECT_EQ(c[0].voxels.size(), 3u);
  EXPECT_NEAR(c[0].min.x(), 0.0f, 1e-6f);
  EXPECT_NEAR(c[0].max.x(), 0.2f, 1e-6f);
  EXPECT_NEAR(c[0].max.z(), 0.2f, 1e-6f);
  EXPECT_NEAR(c[0].centroid.x(), (0.05f + 0.15f + 0.15f) / 3.0f, 1e-6f);
}

TEST(VoxelRegions, EmptyInputAndBadParams) {
  EXPECT_TRUE(grow_regions({}, 0.1f).empty());
  RegionGrowingParams p;
  p.connectivity = 8;
  EXPECT_THROW((void)grow_regions({}, 0.1f, p), InvalidArgument);
  EXPECT_THROW((void)grow_regions({}, 0.0f), InvalidArgument);
}

}  // namespace
}  // namespace moth
