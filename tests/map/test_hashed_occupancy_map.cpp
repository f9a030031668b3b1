#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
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

// The dense scratch grid is a fast path only: on random clouds (clustered surfaces, scattered
// points, non-finite points) seen from a moving origin, under every combination of beam mode,
// border rule, range cut and artificial endpoints, it gives the same observation and the same
// map as walking the blocks directly, frame by frame. Both of the grid's ways of reaching the
// beams are covered: point by point when the range limit may cut beams, and the batched index
// pass (`voxel_grid_indices`) otherwise.
TEST(HashedOccupancyMapProperty, ScratchGridMatchesWalkingTheBlocks) {
  using States = std::map<VoxelKey, Occupancy>;
  auto observed = [](const HashedOccupancyMap& m) {
    States s;
    m.for_each_observed([&](const VoxelKey& k, Occupancy o) { EXPECT_TRUE(s.emplace(k, o).second) << "twice"; });
    return s;
  };
  auto stored = [](const HashedOccupancyMap& m) {
    States s;
    m.for_each_voxel([&](const VoxelKey& k, Occupancy o) { s.emplace(k, o); });
    return s;
  };
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int compared = 0;
  for (int config = 0; config < 24; ++config) {
    HashedOccupancyMapParams p;
    p.resolution = (config & 8) ? 0.05f : 0.1f;
    p.beams = (config & 1) ? BeamMode::kEveryPoint : BeamMode::kOnePerEndpointVoxel;
    p.free_border = (config & 2) ? FreeBorderRule::kKeepAll : FreeBorderRule::kUnknownInMap;
    // 2.5 m cuts beams (the per-beam path); 20 m cuts none (the batched per-point path).
    p.max_range = (config & 4) ? 2.5f : ((config & 16) ? 20.0f : -1.0f);
    p.artificial_endpoint_range = (config & 20) ? 1.5f : 0.0f;
    HashedOccupancyMapParams direct = p;
    direct.max_scratch_voxels = 0;
    HashedOccupancyMap fast(p), slow(direct);
    for (int frame = 0; frame < 4; ++frame) {
      const Eigen::Vector3f origin(0.3f * static_cast<float>(frame) + 0.01f * u(rng), 0.5f * u(rng), 1.5f + 0.1f * u(rng));
      Cloud3f cloud;
      for (int s = 0; s < 6; ++s) {  // surface patches: runs of points in shared voxels
        const Eigen::Vector3f c = origin + Eigen::Vector3f(3.0f * u(rng), 3.0f * u(rng), 1.5f * u(rng));
        for (int i = 0; i < 200; ++i) cloud.push_back(c + 0.2f * Eigen::Vector3f(u(rng), u(rng), 0.1f * u(rng)));
      }
      for (int i = 0; i < 100; ++i) cloud.push_back(origin + 4.0f * Eigen::Vector3f(u(rng), u(rng), 0.5f * u(rng)));
      cloud.emplace_back(std::nanf(""), 0.0f, 0.0f);
      cloud.emplace_back(std::numeric_limits<float>::infinity(), 1.0f, 0.0f);
      std::vector<Eigen::Vector3f> no_return;
      for (int i = 0; i < 50; ++i) no_return.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
      fast.observe(cloud, origin, no_return);
      slow.observe(cloud, origin, no_return);
      ASSERT_EQ(fast.skipped_points(), slow.skipped_points());
      const States of = observed(fast), os = observed(slow);
      ASSERT_GT(of.size(), 100u);
      ASSERT_TRUE(of == os) << "config " << config << " frame " << frame << ": " << of.size() << " vs " << os.size();
      for (const auto& [k, o] : os) ASSERT_EQ(fast.observed(k), o);
      fast.commit();
      slow.commit();
      ASSERT_TRUE(stored(fast) == stored(slow)) << "config " << config << " frame " << frame;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 96);
}

// A frame whose box exceeds the scratch limit (a far outlier) takes the direct walk and still
// records the far beam as well as the near ones.
TEST(HashedOccupancyMap, FramesBeyondTheScratchLimitWalkTheBlocks) {
  HashedOccupancyMapParams p;
  p.max_scratch_voxels = 64 * 64 * 64;
  p.free_border = FreeBorderRule::kKeepAll;
  HashedOccupancyMap small(p), large(p);
  Cloud3f near = wall_patch();
  small.integrate(near, Eigen::Vector3f(0.05f, 0.05f, 0.05f));
  near.emplace_back(30.0f, 0.05f, 0.05f);  // 300 voxels away: the box no longer fits
  large.integrate(near, Eigen::Vector3f(0.05f, 0.05f, 0.05f));
  EXPECT_EQ(large.state(VoxelKey{300, 0, 0}), Occupancy::kOccupied);
  EXPECT_EQ(large.state(VoxelKey{150, 0, 0}), Occupancy::kFree);
  EXPECT_EQ(small.state(VoxelKey{150, 0, 0}), Occupancy::kUnknown);
  EXPECT_EQ(large.state(small.key_of({2.0f, 0.05f, 0.05f})), Occupancy::kOccupied);
}

}  // namespace
}  // namespace moth
