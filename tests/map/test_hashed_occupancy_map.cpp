#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "moth/map/hashed_occupancy_map.hpp"

namespace moth {
namespace {

// A dense fan of beams from the origin onto a wall at x = 2 m (a 41 × 41 patch, 1 cm apart):
// dense enough that the border rule keeps the interior of the cleared cone.
Cloud3f wall_patch(float x = 2.0f) {
  Cloud3f c;
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) c.emplace_back(x, 0.01f * static_cast<float>(i) + 0.05f, 0.01f * static_cast<float>(j) + 0.05f);
  }
  return c;
}

TEST(HashedOccupancyMap, BorderRuleClearsOnlyTheConesInterior) {
  HashedOccupancyMapParams keep;
  keep.free_border = FreeBorderRule::kKeepAll;
  HashedOccupancyMap plain(keep), fov{HashedOccupancyMapParams{}};
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  plain.integrate(wall_patch(), o);
  fov.integrate(wall_patch(), o);
  int plain_free = 0, fov_free = 0;
  plain.for_each_voxel([&](const VoxelKey&, Occupancy s) { plain_free += s == Occupancy::kFree; });
  fov.for_each_voxel([&](const VoxelKey&, Occupancy s) { fov_free += s == Occupancy::kFree; });
  EXPECT_GT(plain_free, 0);
  EXPECT_LT(fov_free, plain_free) << "free voxels bordering unknown space are not counted";
  // The sensor's own voxel lies inside every beam: with the rule, its unknown neighbours drop it.
  EXPECT_EQ(plain.state(plain.key_of(o)), Occupancy::kFree);
  // Endpoints are occupied either way.
  EXPECT_EQ(fov.state(fov.key_of({2.0f, 0.05f, 0.05f})), Occupancy::kOccupied);
}

TEST(HashedOccupancyMap, ArtificialEndpointsClearBeamsWithoutReturn) {
  HashedOccupancyMapParams p;
  p.free_border = FreeBorderRule::kKeepAll;
  p.artificial_endpoint_range = 1.0f;
  HashedOccupancyMap m(p);
  const std::vector<Eigen::Vector3f> dirs = {Eigen::Vector3f(0, 1, 0), Eigen::Vector3f(std::nanf(""), 0, 0)};
  m.integrate(Cloud3f{}, Eigen::Vector3f(0.05f, 0.05f, 0.05f), dirs);
  EXPECT_EQ(m.state(VoxelKey{0, 9, 0}), Occupancy::kFree);
  EXPECT_EQ(m.state(VoxelKey{0, 10, 0}), Occupancy::kFree) << "the sphere point's voxel is free, not occupied";
  EXPECT_EQ(m.state(VoxelKey{0, 11, 0}), Occupancy::kUnknown);
  EXPECT_EQ(m.skipped_points(), 1) << "the NaN direction";
  // Off by default: the same call clears nothing.
  HashedOccupancyMap off;
  off.integrate(Cloud3f{}, Eigen::Vector3f(0.05f, 0.05f, 0.05f), dirs);
  EXPECT_EQ(off.block_count(), 0u);
}

TEST(HashedOccupancyMap, MaxRangeCutsBeamsWithoutEndpoint) {
  HashedOccupancyMapParams p;
  p.free_border = FreeBorderRule::kKeepAll;
  p.max_range = 1.0f;
  HashedOccupancyMap m(p);
  m.integrate(Cloud3f{Eigen::Vector3f(3.05f, 0.05f, 0.05f)}, Eigen::Vector3f(0.05f, 0.05f, 0.05f));
  EXPECT_EQ(m.state(VoxelKey{10, 0, 0}), Occupancy::kFree);
  EXPECT_EQ(m.state(VoxelKey{30, 0, 0}), Occupancy::kUnknown);
}

TEST(HashedOccupancyMap, NonFiniteInputsAreSkippedOrRejected) {
  HashedOccupancyMap m;
  Cloud3f c = wall_patch();
  c.emplace_back(std::numeric_limits<float>::infinity(), 0.0f, 0.0f);
  c.emplace_back(1e12f, 0.0f, 0.0f);  // beyond the key range
  m.observe(c, Eigen::Vector3f::Zero());
  EXPECT_EQ(m.skipped_points(), 2);
  EXPECT_THROW(m.observe(c, Eigen::Vector3f(std::nanf(""), 0, 0)), InvalidArgument);
  HashedOccupancyMapParams bad;
  bad.resolution = 0.0f;
  EXPECT_THROW(HashedOccupancyMap{bad}, InvalidArgument);
}

// Memory stays bounded on a 10-minute walk: the sensor walks 1 m/s along a 600 m corridor at
// 5 Hz, seeing the walls and floor around it. Without eviction the map grows with the distance
// walked; with a 10 m eviction radius it stays at the size of the neighbourhood.
TEST(HashedOccupancyMap, EvictionBoundsMemoryOnATenMinuteWalk) {
  auto walk = [](float eviction_radius, std::size_t& peak_blocks) {
    HashedOccupancyMapParams p;
    p.eviction_radius = eviction_radius;
    HashedOccupancyMap m(p);
    peak_blocks = 0;
    Cloud3f cloud;
    for (int f = 0; f < 3000; ++f) {
      const float x = 0.2f * static_cast<float>(f);
      const Eigen::Vector3f origin(x, 1.0f, 1.6f);
      cloud.clear();
      for (int i = 0; i < 20; ++i) {
        for (int j = 0; j < 5; ++j) {
          const float ahead = x + 0.2f * static_cast<float>(i);
          cloud.emplace_back(ahead, 0.0f, 0.5f * static_cast<float>(j));  // wall y = 0
          cloud.emplace_back(ahead, 2.0f, 0.5f * static_cast<float>(j));  // wall y = 2
          cloud.emplace_back(ahead, 0.4f * static_cast<float>(j), 0.0f);  // floor
        }
      }
      m.integrate(cloud, origin);
      peak_blocks = std::max(peak_blocks, m.block_count());
    }
    return m.memory_bytes();
  };
  std::size_t peak_bounded = 0, peak_unbounded = 0;
  const std::size_t bytes_bounded = walk(10.0f, peak_bounded);
  const std::size_t bytes_unbounded = walk(0.0f, peak_unbounded);
  // 0.8 m blocks within 10 m behind and 4 m ahead of the sensor, 2 m × 2.25 m cross-section.
  EXPECT_LT(peak_bounded, 300u);
  EXPECT_GT(peak_unbounded, 10 * peak_bounded) << "without eviction the map keeps everything";
  EXPECT_LT(bytes_bounded, 2u << 20) << "under 2 MiB";
  EXPECT_GT(bytes_unbounded, bytes_bounded);
}

}  // namespace
}  // namespace moth
