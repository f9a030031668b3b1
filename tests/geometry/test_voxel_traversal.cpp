#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "moth/geometry/voxel_traversal.hpp"

namespace moth {
namespace {

// Length of the part of segment a→b inside voxel k (slab clipping, exact up to rounding).
double length_inside(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const VoxelKey& k, double res) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector3d d = b - a;
  const Eigen::Vector3d lo = k.vector().cast<double>() * res, hi = lo + Eigen::Vector3d::Constant(res);
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (a[i] < lo[i] || a[i] >= hi[i]) return 0.0;
      continue;
    }
    double ta = (lo[i] - a[i]) / d[i], tb = (hi[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0 ? (t1 - t0) * d.norm() : 0.0;
}

std::vector<VoxelKey> walk(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double res) {
  std::vector<VoxelKey> out;
  traverse_voxels(a, b, res, [&](const VoxelKey& k) { out.push_back(k); });
  return out;
}

TEST(VoxelTraversal, SameVoxelVisitsOnce) {
  const auto v = walk({0.01, 0.02, 0.03}, {0.05, 0.06, 0.07}, 0.1);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], (VoxelKey{0, 0, 0}));
}

TEST(VoxelTraversal, AxisAlignedBeamNegativeCoordinates) {
  const auto v = walk({0.05, -0.05, 0.05}, {-0.35, -0.05, 0.05}, 0.1);
  const std::vector<VoxelKey> expected = {{0, -1, 0}, {-1, -1, 0}, {-2, -1, 0}, {-3, -1, 0}, {-4, -1, 0}};
  EXPECT_EQ(v, expected);
}

TEST(VoxelTraversal, StopsWhenVisitReturnsFalse) {
  int n = 0;
  const auto visited = traverse_voxels(Eigen::Vector3d(0.05, 0.05, 0.05), Eigen::Vector3d(2.05, 0.05, 0.05), 0.1,
                                       [&](const VoxelKey&) { return ++n < 3; });
  EXPECT_EQ(n, 3);
  EXPECT_EQ(visited, 3);
}

// Property: on random segments the walk is exactly the set of voxels the segment crosses with
// positive length (exact slab reference over the bounding box), in order, 6-connected, and a
// superset of a 10⁵-step sampling reference.
TEST(VoxelTraversal, MatchesExactAndFineStepReferences) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-1.3, 1.3), resd(0.03, 0.3);
  for (int trial = 0; trial < 300; ++trial) {
    const double res = resd(rng);
    const Eigen::Vector3d a(pos(rng), pos(rng), pos(rng)), b(pos(rng), pos(rng), pos(rng));
    const auto v = walk(a, b, res);
    ASSERT_FALSE(v.empty());
    EXPECT_EQ(v.front(), voxel_of(a, res));
    EXPECT_EQ(v.back(), voxel_of(b, res));
    for (std::size_t i = 1; i < v.size(); ++i) {
      const Eigen::Vector3i d = v[i].vector() - v[i - 1].vector();
      ASSERT_EQ(d.cwiseAbs().sum(), 1) << "not face-connected at step " << i;
    }
    const std::set<VoxelKey> walked(v.begin(), v.end());
    ASSERT_EQ(walked.size(), v.size()) << "a voxel was visited twice";

    std::set<VoxelKey> exact;
    const VoxelKey lo = voxel_of(Eigen::Vector3d(a.cwiseMin(b)), res), hi = voxel_of(Eigen::Vector3d(a.cwiseMax(b)), res);
    for (int x = lo.x; x <= hi.x; ++x) {
      for (int y = lo.y; y <= hi.y; ++y) {
        for (int z = lo.z; z <= hi.z; ++z) {
          if (length_inside(a, b, {x, y, z}, res) > 1e-9) exact.insert({x, y, z});
        }
      }
    }
    exact.insert(voxel_of(a, res));
    exact.insert(voxel_of(b, res));
    EXPECT_EQ(walked, exact) << "trial " << trial;

    std::set<VoxelKey> sampled;
    constexpr int kSteps = 100000;
    for (int s = 0; s <= kSteps; ++s) sampled.insert(voxel_of(Eigen::Vector3d(a + (b - a) * (double(s) / kSteps)), res));
    for (const VoxelKey& k : sampled) EXPECT_TRUE(walked.count(k)) << "sampled voxel missing, trial " << trial;
  }
}

TEST(VoxelTraversal, FloatInputLongBeam) {
  // A 6 m beam at 5 cm: every voxel visited once, ends in the end voxel.
  const Eigen::Vector3f a(0.013f, -0.021f, 1.5f), b(5.1f, 3.3f, -0.2f);
  std::vector<VoxelKey> v;
  traverse_voxels(a, b, 0.05f, [&](const VoxelKey& k) { v.push_back(k); });
  EXPECT_EQ(v.back(), voxel_of(b, 0.05f));
  const Eigen::Vector3i span = (voxel_of(b, 0.05f).vector() - voxel_of(a, 0.05f).vector()).cwiseAbs();
  EXPECT_EQ(static_cast<int>(v.size()), span.sum() + 1);
}

}  // namespace
}  // namespace moth
