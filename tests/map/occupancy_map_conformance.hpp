#pragma once
/// \file
/// The typed conformance suite of the `OccupancyMap` concept (moth/map/occupancy_map.hpp), for
/// every backend. A backend joins with a *backend traits* type
///
///     struct MyBackend {
///       using Map = MyMap;                                        // models OccupancyMap
///       static Map make(const moth::OccupancyMapParams& params);  // one beam per point
///     };
///
/// whose map also offers `probability(key)` (occupancy probability, 0.5 when unknown) and
/// `skipped_points()` (points the last `observe` skipped), and then
///
///     using Backends = ::testing::Types<MyBackend, ...>;
///     INSTANTIATE_TYPED_TEST_SUITE_P(MyPrefix, OccupancyMapConformance, Backends);
///
/// Every check is phrased through the concept's members, so it holds for any backend with the
/// beam model of the concept: each crossed voxel free, the end voxel occupied, occupied wins in a
/// frame, OctoMap's clamped log-odds. The beams run through voxel centres, away from grid
/// boundaries, so that every exact or DDA beam walk gives the same voxels.
///
/// Needs Eigen and the core only: `HashedOccupancyMap` runs it in tests/map (always built),
/// `OctomapOccupancyMap` in tests/octomap (when OctoMap is found).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/point_cloud.hpp"
#include "moth/geometry/voxel_key.hpp"
#include "moth/map/occupancy_map.hpp"

namespace moth::testing {

/// Voxel → occupancy, ordered, for whole-map comparisons.
using VoxelStates = std::map<VoxelKey, Occupancy>;

/// Every known voxel of `m` with its state.
template <OccupancyMap M>
VoxelStates map_voxels(const M& m) {
  VoxelStates out;
  m.for_each_voxel([&](const VoxelKey& k, Occupancy s) { out.emplace(k, s); });
  return out;
}

/// The last observation of `m`; fails the test if a voxel is reported twice.
template <OccupancyMap M>
VoxelStates observed_voxels(const M& m) {
  VoxelStates out;
  m.for_each_observed([&](const VoxelKey& k, Occupancy s) {
    EXPECT_TRUE(out.emplace(k, s).second) << "voxel (" << k.x << ", " << k.y << ", " << k.z << ") observed twice";
  });
  return out;
}

/// The voxels of `states` in state `s`.
inline std::set<VoxelKey> keys_in(const VoxelStates& states, Occupancy s) {
  std::set<VoxelKey> out;
  for (const auto& [k, v] : states) {
    if (v == s) out.insert(k);
  }
  return out;
}

/// |a ∩ b| / |a ∪ b| (1 for two empty sets).
inline double jaccard(const std::set<VoxelKey>& a, const std::set<VoxelKey>& b) {
  std::size_t common = 0;
  for (const VoxelKey& k : a) common += b.count(k);
  const std::size_t all = a.size() + b.size() - common;
  return all == 0 ? 1.0 : static_cast<double>(common) / static_cast<double>(all);
}

/// Centre of voxel `k` at `res`, m.
inline Eigen::Vector3f centre(const VoxelKey& k, float res) { return voxel_centre(k, res); }

/// Parameters of the plain beam model at 0.1 m: every crossed voxel free.
inline OccupancyMapParams keep_all_params() {
  OccupancyMapParams p;
  p.resolution = 0.1f;
  p.free_border = FreeBorderRule::kKeepAll;
  return p;
}

/// A dense cone of beams at 0.1 m from voxel (0, 0, 0)'s centre to the centres of voxels
/// (20, i, j), |i|, |j| ≤ 10: a 21 × 21 wall about 2 m away.
inline Cloud3f dense_cone() {
  Cloud3f cloud;
  for (int j = -10; j <= 10; ++j) {
    for (int i = -10; i <= 10; ++i) cloud.push_back(centre({20, i, j}, 0.1f));
  }
  return cloud;
}

template <class Backend>
class OccupancyMapConformance : public ::testing::Test {
 protected:
  using Map = typename Backend::Map;
  static_assert(OccupancyMap<Map>, "the backend's Map must model moth::OccupancyMap");
  static Map make(const OccupancyMapParams& p) { return Backend::make(p); }
};

TYPED_TEST_SUITE_P(OccupancyMapConformance);

// One beam along each axis direction from a voxel centre: the ten voxels it crosses are free,
// its end voxel occupied, nothing else is touched, and nothing is in the map before commit().
TYPED_TEST_P(OccupancyMapConformance, SingleBeamAlongAxisFreesCrossedVoxelsAndOccupiesEnd) {
  constexpr float res = 0.1f;
  for (int axis = 0; axis < 3; ++axis) {
    for (const int sign : {1, -1}) {
      auto m = this->make(keep_all_params());
      EXPECT_FLOAT_EQ(static_cast<float>(m.resolution()), res);
      const VoxelKey start{3, -2, 5};
      auto along = [&](int i) {
        Eigen::Vector3i v = start.vector();
        v[axis] += sign * i;
        return VoxelKey{v.x(), v.y(), v.z()};
      };
      const Cloud3f cloud{centre(along(10), res)};
      m.observe(cloud, centre(start, res));
      const VoxelStates obs = observed_voxels(m);
      ASSERT_EQ(obs.size(), 11u) << "axis " << axis << " sign " << sign;
      for (int i = 0; i < 10; ++i) {
        EXPECT_EQ(m.observed(along(i)), Occupancy::kFree) << "axis " << axis << " sign " << sign << " voxel " << i;
        EXPECT_EQ(m.state(along(i)), Occupancy::kUnknown);
      }
      EXPECT_EQ(m.observed(along(10)), Occupancy::kOccupied);
      EXPECT_EQ(m.observed(along(11)), Occupancy::kUnknown);
      EXPECT_EQ(m.observed(along(-1)), Occupancy::kUnknown);
      EXPECT_TRUE(map_voxels(m).empty());

      m.commit();
      for (int i = 0; i < 10; ++i) EXPECT_EQ(m.state(along(i)), Occupancy::kFree) << "voxel " << i;
      EXPECT_EQ(m.state(along(10)), Occupancy::kOccupied);
      EXPECT_EQ(m.state(along(11)), Occupancy::kUnknown);
      EXPECT_NEAR(m.probability(along(10)), 0.7f, 1e-5f);
      EXPECT_NEAR(m.probability(along(0)), 0.4f, 1e-5f);
      EXPECT_EQ(map_voxels(m), obs);
    }
  }
}

// observe() alone changes nothing in the map, whatever was there before.
TYPED_TEST_P(OccupancyMapConformance, ObserveWithoutCommitLeavesStateUnchanged) {
  constexpr float res = 0.1f;
  auto m = this->make(keep_all_params());
  const Eigen::Vector3f origin = centre({0, 0, 0}, res);
  m.integrate(Cloud3f{centre({12, 0, 0}, res), centre({0, 9, 0}, res)}, origin);
  const VoxelStates before = map_voxels(m);
  ASSERT_EQ(before.size(), 22u);

  // Crosses the occupied end of the first frame and new voxels.
  m.observe(Cloud3f{centre({15, 0, 0}, res), centre({0, 0, 7}, res)}, origin);
  EXPECT_EQ(m.observed({12, 0, 0}), Occupancy::kFree);
  EXPECT_EQ(m.observed({0, 0, 7}), Occupancy::kOccupied);
  EXPECT_EQ(map_voxels(m), before);
  for (const auto& [k, s] : observed_voxels(m)) {
    const auto it = before.find(k);
    EXPECT_EQ(m.state(k), it == before.end() ? Occupancy::kUnknown : it->second);
  }
  EXPECT_EQ(m.state({12, 0, 0}), Occupancy::kOccupied);
}

// A second commit() of the same observation has no effect.
TYPED_TEST_P(OccupancyMapConformance, CommitTwiceEqualsCommitOnce) {
  constexpr float res = 0.1f;
  auto once = this->make(keep_all_params());
  auto twice = this->make(keep_all_params());
  const Cloud3f cloud{centre({8, 1, 0}, res), centre({0, 8, -1}, res), centre({-8, 0, 3}, res)};
  const Eigen::Vector3f origin = centre({0, 0, 0}, res);
  once.observe(cloud, origin);
  once.commit();
  twice.observe(cloud, origin);
  twice.commit();
  twice.commit();
  const VoxelStates a = map_voxels(once);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(map_voxels(twice), a);
  for (const auto& [k, s] : a) EXPECT_EQ(twice.probability(k), once.probability(k));
  // A later frame also sees the same map.
  twice.integrate(cloud, origin);
  once.integrate(cloud, origin);
  for (const auto& [k, s] : a) EXPECT_EQ(twice.probability(k), once.probability(k));
}

// Within one frame a voxel that ends one beam and is crossed by another is occupied, and updated
// once (one hit), whichever beam comes first.
TYPED_TEST_P(OccupancyMapConformance, OccupiedWinsOverFreeInOneFrame) {
  constexpr float res = 0.1f;
  const Eigen::Vector3f origin = centre({0, 0, 0}, res);
  const Eigen::Vector3f through = centre({10, 0, 0}, res), ends = centre({5, 0, 0}, res);
  for (const Cloud3f& cloud : {Cloud3f{through, ends}, Cloud3f{ends, through}}) {
    auto m = this->make(keep_all_params());
    m.observe(cloud, origin);
    EXPECT_EQ(m.observed({5, 0, 0}), Occupancy::kOccupied);
    EXPECT_EQ(m.observed({4, 0, 0}), Occupancy::kFree);
    EXPECT_EQ(m.observed({6, 0, 0}), Occupancy::kFree);
    EXPECT_EQ(observed_voxels(m).size(), 11u);
    m.commit();
    EXPECT_EQ(m.state({5, 0, 0}), Occupancy::kOccupied);
    EXPECT_NEAR(m.probability({5, 0, 0}), 0.7f, 1e-5f);  // one hit, no miss
    EXPECT_NEAR(m.probability({4, 0, 0}), 0.4f, 1e-5f);  // one miss, not two
  }
}

// Many frames of misses drive a voxel to clamp_min and no further; one hit then moves it by
// exactly one hit's log-odds from the clamp.
TYPED_TEST_P(OccupancyMapConformance, RepeatedMissesClampAtClampMin) {
  constexpr float res = 0.1f;
  const OccupancyMapParams p = keep_all_params();
  auto m = this->make(p);
  const Eigen::Vector3f origin = centre({0, 0, 0}, res);
  const Cloud3f cloud{centre({6, 0, 0}, res)};
  float previous = 0.5f;
  for (int frame = 0; frame < 40; ++frame) {
    m.integrate(cloud, origin);
    const float prob = m.probability({3, 0, 0});
    EXPECT_GE(prob, p.clamp_min - 1e-5f) << "frame " << frame;
    EXPECT_LE(prob, previous + 1e-6f) << "frame " << frame;
    previous = prob;
  }
  EXPECT_NEAR(previous, p.clamp_min, 1e-4f);
  EXPECT_EQ(m.state({3, 0, 0}), Occupancy::kFree);
  EXPECT_NEAR(m.probability({6, 0, 0}), p.clamp_max, 1e-4f);  // the end: clamped above
  EXPECT_EQ(m.state({6, 0, 0}), Occupancy::kOccupied);
  // One hit from the clamp: logit(clamp_min) + logit(prob_hit).
  m.integrate(Cloud3f{centre({3, 0, 0}, res)}, origin);
  const float expected = 1.0f / (1.0f + std::exp(-(logit(p.clamp_min) + logit(p.prob_hit))));
  EXPECT_NEAR(m.probability({3, 0, 0}), expected, 1e-4f);
}

// The study's border rule: a lone beam's free voxels all border unknown space and are dropped;
// its end stays occupied. Inside a dense cone of beams the free voxels are kept, except those
// at the cone's surface (the origin's voxel borders the unseen space behind the sensor).
TYPED_TEST_P(OccupancyMapConformance, BorderRuleDropsIsolatedBeamFreeVoxels) {
  constexpr float res = 0.1f;
  OccupancyMapParams p = keep_all_params();
  p.free_border = FreeBorderRule::kUnknownInMap;
  const Eigen::Vector3f origin = centre({0, 0, 0}, res);
  {
    auto m = this->make(p);
    m.observe(Cloud3f{centre({10, 0, 0}, res)}, origin);
    const VoxelStates obs = observed_voxels(m);
    ASSERT_EQ(obs.size(), 1u);
    EXPECT_EQ(obs.begin()->first, (VoxelKey{10, 0, 0}));
    EXPECT_EQ(obs.begin()->second, Occupancy::kOccupied);
    for (int i = 0; i < 10; ++i) EXPECT_EQ(m.observed({i, 0, 0}), Occupancy::kUnknown);
    m.commit();
    const VoxelStates map = map_voxels(m);
    ASSERT_EQ(map.size(), 1u);
    EXPECT_EQ(m.state({10, 0, 0}), Occupancy::kOccupied);
    EXPECT_EQ(m.state({5, 0, 0}), Occupancy::kUnknown);
  }
  {
    auto m = this->make(p);
    m.observe(dense_cone(), origin);
    EXPECT_EQ(m.observed({10, 0, 0}), Occupancy::kFree);  // deep inside the cone
    EXPECT_EQ(m.observed({15, 3, -2}), Occupancy::kFree);
    EXPECT_EQ(m.observed({0, 0, 0}), Occupancy::kUnknown);  // borders the space behind
    EXPECT_EQ(m.observed({20, 0, 0}), Occupancy::kOccupied);
    // With the same beams and every free voxel kept, the rule only removes voxels.
    auto all = this->make(keep_all_params());
    all.observe(dense_cone(), origin);
    const VoxelStates kept = observed_voxels(m), every = observed_voxels(all);
    EXPECT_EQ(keys_in(kept, Occupancy::kOccupied), keys_in(every, Occupancy::kOccupied));
    const auto kept_free = keys_in(kept, Occupancy::kFree), every_free = keys_in(every, Occupancy::kFree);
    EXPECT_LT(kept_free.size(), every_free.size());
    EXPECT_GT(kept_free.size(), every_free.size() / 2);
    for (const VoxelKey& k : kept_free) EXPECT_TRUE(every_free.count(k));
  }
}

// Non-finite points are skipped (and counted); the rest of the frame is integrated as without
// them.
TYPED_TEST_P(OccupancyMapConformance, NonFinitePointsAreSkipped) {
  constexpr float res = 0.1f;
  constexpr float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const Eigen::Vector3f origin = centre({0, 0, 0}, res);
  const Cloud3f clean{centre({7, 0, 0}, res), centre({0, -6, 2}, res)};
  const Cloud3f dirty{Eigen::Vector3f(nan, 0, 0), clean[0], Eigen::Vector3f(0, inf, 0), Eigen::Vector3f(0, 0, -inf),
                      clean[1], Eigen::Vector3f(nan, nan, nan)};
  auto a = this->make(keep_all_params());
  auto b = this->make(keep_all_params());
  a.observe(clean, origin);
  b.observe(dirty, origin);
  EXPECT_EQ(a.skipped_points(), 0);
  EXPECT_EQ(b.skipped_points(), 4);
  EXPECT_EQ(observed_voxels(b), observed_voxels(a));
  a.commit();
  b.commit();
  EXPECT_EQ(map_voxels(b), map_voxels(a));
}

// A non-finite origin is bad input: InvalidArgument, and the map is untouched.
TYPED_TEST_P(OccupancyMapConformance, NonFiniteOriginThrows) {
  constexpr float res = 0.1f;
  constexpr float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  auto m = this->make(keep_all_params());
  const Cloud3f cloud{centre({7, 0, 0}, res)};
  m.integrate(cloud, centre({0, 0, 0}, res));
  const VoxelStates before = map_voxels(m);
  for (const Eigen::Vector3f& origin :
       {Eigen::Vector3f(nan, 0, 0), Eigen::Vector3f(0, inf, 0), Eigen::Vector3f(0, 0, -inf)}) {
    EXPECT_THROW(m.observe(cloud, origin), InvalidArgument);
    EXPECT_THROW(m.integrate(cloud, origin), InvalidArgument);
  }
  EXPECT_EQ(map_voxels(m), before);
}

REGISTER_TYPED_TEST_SUITE_P(OccupancyMapConformance, SingleBeamAlongAxisFreesCrossedVoxelsAndOccupiesEnd,
                            ObserveWithoutCommitLeavesStateUnchanged, CommitTwiceEqualsCommitOnce,
                            OccupiedWinsOverFreeInOneFrame, RepeatedMissesClampAtClampMin,
                            BorderRuleDropsIsolatedBeamFreeVoxels, NonFinitePointsAreSkipped, NonFiniteOriginThrows);

}  // namespace moth::testing
