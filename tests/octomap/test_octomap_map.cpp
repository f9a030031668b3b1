// OctomapOccupancyMap: the OccupancyMap conformance suite (map/occupancy_map_conformance.hpp; moth's
// own backend runs it in tests/map) over OctoMap's two insertion modes, the key mapping, and
// property tests on simulated HoloLens 2 depth frames: moth's and OctoMap's backends agree on the
// map's free and occupied voxels.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "moth/map/hashed_occupancy_map.hpp"
#include "moth/octomap/octomap_occupancy_map.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/scenarios.hpp"
#include "map/occupancy_map_conformance.hpp"

namespace {

using moth::BeamMode;
using moth::Cloud3f;
using moth::HashedOccupancyMap;
using moth::HashedOccupancyMapParams;
using moth::Occupancy;
using moth::OccupancyMapParams;
using moth::OctomapInsertion;
using moth::OctomapOccupancyMap;
using moth::VoxelKey;
using moth::testing::jaccard;
using moth::testing::keys_in;
using moth::testing::map_voxels;
using moth::testing::observed_voxels;
using moth::testing::VoxelStates;

HashedOccupancyMapParams hashed_params(const OccupancyMapParams& p, BeamMode beams) {
  HashedOccupancyMapParams hp;
  static_cast<OccupancyMapParams&>(hp) = p;
  hp.beams = beams;
  return hp;
}

/// OctoMap's tree with OctoMap's own beams (computeUpdate).
struct OctomapComputeUpdate {
  using Map = OctomapOccupancyMap;
  static Map make(const OccupancyMapParams& p) { return Map(p, OctomapInsertion::kComputeUpdate); }
};
/// OctoMap's tree with moth's beams.
struct OctomapMothBeams {
  using Map = OctomapOccupancyMap;
  static Map make(const OccupancyMapParams& p) { return Map(p, OctomapInsertion::kMothBeams); }
};

}  // namespace

// The suite's names live in moth::testing; the instantiation must see them unqualified.
namespace moth::testing {
using Backends = ::testing::Types<OctomapComputeUpdate, OctomapMothBeams>;
INSTANTIATE_TYPED_TEST_SUITE_P(Backends, OccupancyMapConformance, Backends);
}  // namespace moth::testing

namespace {

TEST(OctomapOccupancyMap, KeysAreMothKeysPlusTwoToTheFifteen) {
  const octomap::OcTreeKey k = moth::to_octomap_key({-3, 0, 32767});
  EXPECT_EQ(k[0], 32765);
  EXPECT_EQ(k[1], 32768);
  EXPECT_EQ(k[2], 65535);
  EXPECT_EQ(moth::from_octomap_key(k), (VoxelKey{-3, 0, 32767}));
  EXPECT_THROW((void)moth::to_octomap_key({32768, 0, 0}), moth::InvalidArgument);
  EXPECT_THROW((void)moth::to_octomap_key({0, -32768, 0}), moth::InvalidArgument);

  // The same grid: OctoMap's key of a point is moth's voxel of it, shifted.
  OctomapOccupancyMap m(OccupancyMapParams{.resolution = 0.05f}, OctomapInsertion::kComputeUpdate);
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(0.12f, -0.31f, 2.04f), Eigen::Vector3f(-7.777f, 3.333f, -0.01f)}) {
    EXPECT_EQ(moth::from_octomap_key(m.octree().coordToKey(octomap::point3d(p.x(), p.y(), p.z()))), m.key_of(p));
  }
  EXPECT_THROW((void)m.state({40000, 0, 0}), moth::InvalidArgument);
  EXPECT_THROW(m.observe(Cloud3f{}, Eigen::Vector3f(2000.0f, 0.0f, 0.0f)), moth::InvalidArgument);
  // Points beyond the key range are skipped, not wrapped.
  m.observe(Cloud3f{Eigen::Vector3f(2000.0f, 0.0f, 0.0f), Eigen::Vector3f(0.3f, 0.0f, 0.0f)}, Eigen::Vector3f::Zero());
  EXPECT_EQ(m.skipped_points(), 1);
}

TEST(OctomapOccupancyMap, ConfiguresTheTreeFromTheParameters) {
  OccupancyMapParams p;
  p.resolution = 0.2f;
  p.prob_hit = 0.8f;
  p.prob_miss = 0.3f;
  p.clamp_min = 0.2f;
  p.clamp_max = 0.9f;
  p.occupied_threshold = 0.6f;
  const OctomapOccupancyMap m(p, OctomapInsertion::kMothBeams);
  EXPECT_DOUBLE_EQ(m.octree().getResolution(), static_cast<double>(0.2f));
  EXPECT_NEAR(m.octree().getProbHit(), 0.8, 1e-6);
  EXPECT_NEAR(m.octree().getProbMiss(), 0.3, 1e-6);
  EXPECT_NEAR(m.octree().getClampingThresMin(), 0.2, 1e-6);
  EXPECT_NEAR(m.octree().getClampingThresMax(), 0.9, 1e-6);
  EXPECT_NEAR(m.octree().getOccupancyThres(), 0.6, 1e-6);
  EXPECT_EQ(m.params().insertion, OctomapInsertion::kMothBeams);
  p.prob_hit = 0.4f;
  EXPECT_THROW(OctomapOccupancyMap(p, OctomapInsertion::kComputeUpdate), moth::InvalidArgument);
}

// for_each_voxel expands a pruned leaf into the voxels it covers.
TEST(OctomapOccupancyMap, ForEachVoxelExpandsPrunedLeaves) {
  OccupancyMapParams p;
  p.free_border = moth::FreeBorderRule::kKeepAll;
  OctomapOccupancyMap m(p, OctomapInsertion::kMothBeams);
  // Beams ending in every voxel of the 4 × 4 × 4 cube [8, 12)³: after pruning, one leaf of
  // depth 14 holds them all.
  Cloud3f cloud;
  for (int z = 8; z < 12; ++z) {
    for (int y = 8; y < 12; ++y) {
      for (int x = 8; x < 12; ++x) cloud.push_back(m.centre_of({x, y, z}));
    }
  }
  m.integrate(cloud, m.centre_of({0, 0, 0}));
  const VoxelStates before = map_voxels(m);
  m.octree().prune();
  int deep_leaves = 0;
  for (auto it = m.octree().begin_leafs(); it != m.octree().end_leafs(); ++it) deep_leaves += it.getDepth() < 16;
  EXPECT_GE(deep_leaves, 1);
  EXPECT_EQ(map_voxels(m), before);
  for (int x = 8; x < 12; ++x) EXPECT_EQ(m.state({x, 9, 10}), Occupancy::kOccupied);
}

// Artificial endpoints: a no-return direction clears its beam up to the configured range.
TEST(OctomapOccupancyMap, ArtificialEndpointsClearUpToTheirRange) {
  OccupancyMapParams p;
  p.free_border = moth::FreeBorderRule::kKeepAll;
  p.artificial_endpoint_range = 1.0f;
  const Eigen::Vector3f origin(0.05f, 0.05f, 0.05f);
  const std::vector<Eigen::Vector3f> dirs{Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 0, 0)};
  for (const OctomapInsertion mode : {OctomapInsertion::kMothBeams, OctomapInsertion::kComputeUpdate}) {
    OctomapOccupancyMap m(p, mode);
    HashedOccupancyMap h(hashed_params(p, BeamMode::kEveryPoint));
    m.observe(Cloud3f{}, origin, dirs);
    h.observe(Cloud3f{}, origin, dirs);
    EXPECT_EQ(m.skipped_points(), 1);  // the zero direction
    for (int i = 0; i < 10; ++i) EXPECT_EQ(m.observed({i, 0, 0}), Occupancy::kFree) << i;
    EXPECT_EQ(m.observed({11, 0, 0}), Occupancy::kUnknown);
    if (mode == OctomapInsertion::kMothBeams) {
      EXPECT_EQ(observed_voxels(m), observed_voxels(h));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Property tests on simulated frames.

struct Frame {
  Cloud3f points;  ///< world frame, m
  Eigen::Vector3f origin;
};

/// `count` HoloLens 2 long-throw frames of the HMD study's mapping phase (the wearer walking
/// and looking around), every valid pixel back-projected to the world frame.
std::vector<Frame> hmd_frames(int count) {
  const moth::sim::Scenario sc = moth::sim::hmd_study_scene();
  const moth::sim::DepthCamera camera(sc.camera);
  const auto& rig = sc.rig("hmd");
  moth::sim::Rng rng(7);
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    const moth::Timestamp t = moth::Timestamp::from_seconds(4.0 + 2.5 * i);
    const moth::Rigid3d T_world_sensor = rig.pose(t);
    const moth::sim::DepthFrame f = camera.render(sc.world, T_world_sensor, t, rng);
    Frame out;
    out.origin = T_world_sensor.translation().cast<float>();
    for (int v = 0; v < f.depth.height(); ++v) {
      for (int u = 0; u < f.depth.width(); ++u) {
        const float d = f.depth(u, v);
        if (!(d > 0.0f)) continue;
        out.points.push_back((T_world_sensor * camera.back_project(u, v, static_cast<double>(d))).cast<float>());
      }
    }
    frames.push_back(std::move(out));
  }
  return frames;
}

const std::vector<Frame>& frames() {
  static const std::vector<Frame> f = hmd_frames(5);
  return f;
}

void report(const std::string& what, double value) {
  ::testing::Test::RecordProperty(what, std::to_string(value));
  std::printf("[ metric   ] %s = %.6f\n", what.c_str(), value);
}

// OctoMap's tree fed moth's beams is the same map as moth's own backend, frame by frame.
TEST(OctomapOccupancyMapProperty, MothBeamsMatchHashedMapExactly) {
  const OccupancyMapParams p;  // defaults: 0.1 m, the study's border rule
  HashedOccupancyMap hashed(hashed_params(p, BeamMode::kEveryPoint));
  OctomapOccupancyMap octo(p, OctomapInsertion::kMothBeams);
  for (std::size_t i = 0; i < frames().size(); ++i) {
    const Frame& f = frames()[i];
    ASSERT_GT(f.points.size(), 10000u);
    hashed.observe(f.points, f.origin);
    octo.observe(f.points, f.origin);
    const VoxelStates oh = observed_voxels(hashed), oo = observed_voxels(octo);
    EXPECT_EQ(oo.size(), oh.size()) << "frame " << i;
    EXPECT_TRUE(oo == oh) << "frame " << i << ": observations differ";
    hashed.commit();
    octo.commit();
  }
  const VoxelStates mh = map_voxels(hashed), mo = map_voxels(octo);
  const auto occ = keys_in(mh, Occupancy::kOccupied), fre = keys_in(mh, Occupancy::kFree);
  report("moth_beams_occupied_voxels", static_cast<double>(occ.size()));
  report("moth_beams_free_voxels", static_cast<double>(fre.size()));
  EXPECT_GT(occ.size(), 1000u);
  EXPECT_GT(fre.size(), 10000u);
  EXPECT_TRUE(keys_in(mo, Occupancy::kOccupied) == occ);
  EXPECT_TRUE(keys_in(mo, Occupancy::kFree) == fre);
  for (const auto& [k, s] : mh) {
    ASSERT_NEAR(octo.probability(k), hashed.probability(k), 1e-5f);
  }
}

// OctoMap's own computeUpdate walks beams with its DDA, which can differ from the exact walk at
// near-ties (float rounding at voxel boundaries): the maps agree up to a Jaccard index ≥ 0.98.
// The bound is an allowance for such ties, not a measured value minus slack: on these five
// frames the maps are identical (0 voxels differing, both Jaccard indices 1.0; measured with the
// library of commit 023804f, `build/default/tests/moth_test_octomap
// --gtest_filter='OctomapOccupancyMapProperty.*'`, default preset; see the metric lines).
TEST(OctomapOccupancyMapProperty, ComputeUpdateNearlyMatchesHashedMap) {
  const OccupancyMapParams p;
  HashedOccupancyMap hashed(hashed_params(p, BeamMode::kEveryPoint));
  OctomapOccupancyMap octo(p, OctomapInsertion::kComputeUpdate);
  for (const Frame& f : frames()) {
    hashed.integrate(f.points, f.origin);
    octo.integrate(f.points, f.origin);
  }
  const VoxelStates mh = map_voxels(hashed), mo = map_voxels(octo);
  const auto occ_h = keys_in(mh, Occupancy::kOccupied), occ_o = keys_in(mo, Occupancy::kOccupied);
  const auto free_h = keys_in(mh, Occupancy::kFree), free_o = keys_in(mo, Occupancy::kFree);
  const double j_occ = jaccard(occ_h, occ_o);
  const double j_free = jaccard(free_h, free_o);
  auto differing = [](const std::set<VoxelKey>& a, const std::set<VoxelKey>& b) {
    std::size_t n = 0;
    for (const VoxelKey& k : a) n += b.count(k) == 0;
    for (const VoxelKey& k : b) n += a.count(k) == 0;
    return static_cast<double>(n);
  };
  report("compute_update_occupied_voxels_differing", differing(occ_h, occ_o));
  report("compute_update_free_voxels_differing", differing(free_h, free_o));
  report("compute_update_jaccard_occupied", j_occ);
  report("compute_update_jaccard_free", j_free);
  EXPECT_GE(j_occ, 0.98);
  EXPECT_GE(j_free, 0.98);
}

// One beam per endpoint voxel: each frame's occupied voxels are exactly those of a beam per
// point, and its free space nearly so. Over several frames the map's occupied sets then differ
// slightly too, and only through the free space: a voxel hit once and crossed by fewer beams of
// later frames keeps a higher probability (a few voxels per ten thousand on these frames).
// Measured (library of commit 023804f, `build/default/tests/moth_test_octomap
// --gtest_filter='OctomapOccupancyMapProperty.*'`, default preset): worst frame's free Jaccard
// 0.984, map occupied 0.9994 (6 per ten thousand), map free 0.9936; the bounds 0.95, 0.99 and
// 0.95 (older than this note) sit below them.
TEST(OctomapOccupancyMapProperty, OnePerEndpointVoxelMatchesEveryPoint) {
  const OccupancyMapParams p;
  HashedOccupancyMap every(hashed_params(p, BeamMode::kEveryPoint));
  HashedOccupancyMap one(hashed_params(p, BeamMode::kOnePerEndpointVoxel));
  double worst_frame_free = 1.0;
  for (std::size_t i = 0; i < frames().size(); ++i) {
    const Frame& f = frames()[i];
    every.observe(f.points, f.origin);
    one.observe(f.points, f.origin);
    const VoxelStates oe = observed_voxels(every), oo = observed_voxels(one);
    EXPECT_TRUE(keys_in(oe, Occupancy::kOccupied) == keys_in(oo, Occupancy::kOccupied)) << "frame " << i;
    const double j_free = jaccard(keys_in(oe, Occupancy::kFree), keys_in(oo, Occupancy::kFree));
    EXPECT_GE(j_free, 0.95) << "frame " << i;
    worst_frame_free = std::min(worst_frame_free, j_free);
    every.commit();
    one.commit();
  }
  const VoxelStates me = map_voxels(every), mo = map_voxels(one);
  const auto occ_e = keys_in(me, Occupancy::kOccupied), occ_o = keys_in(mo, Occupancy::kOccupied);
  const double j_occ = jaccard(occ_e, occ_o);
  const double j_free = jaccard(keys_in(me, Occupancy::kFree), keys_in(mo, Occupancy::kFree));
  report("one_per_endpoint_worst_frame_jaccard_free", worst_frame_free);
  report("one_per_endpoint_map_jaccard_occupied", j_occ);
  report("one_per_endpoint_map_jaccard_free", j_free);
  EXPECT_GE(j_occ, 0.99);
  EXPECT_GE(j_free, 0.95);
}

}  // namespace
