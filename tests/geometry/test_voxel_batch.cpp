#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "moth/geometry/voxel_batch.hpp"

namespace moth {
namespace {

// Random packed clouds of every length 0..49 (so the four- and eight-at-a-time paths meet every
// tail), on every instruction set the machine has, with
// NaN, ±inf, values beyond the key range, exact voxel boundaries, negative and positive
// coordinates: the batch functions must give exactly the scalar definitions' results.
TEST(VoxelBatchProperty, MatchesTheScalarDefinitions) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::uniform_int_distribution<int> kind(0, 39), step(-30, 30);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int rejected_seen = 0, accepted_seen = 0;
  std::vector<SimdIsa> isas;
  for (const SimdIsa isa :
       {SimdIsa::kScalar, SimdIsa::kSse2, SimdIsa::kAvx2}) {
    if (simd_isa_available(isa)) isas.push_back(isa);
  }
  std::cout << "[ info     ] instruction sets tested:";
  for (const SimdIsa isa : isas) std::cout << ' ' << static_cast<int>(isa);
  std::cout << " (0 scalar, 1 SSE2, 2 AVX2)\n";
  for (int trial = 0; trial < 3000; ++trial) {
    const float res = (trial % 3 == 0) ? 0.05f : ((trial % 3 == 1) ? 0.1f : 0.013f);
    const std::size_t n = static_cast<std::size_t>(trial % 50);
    std::vector<float> xyz(3 * n);
    for (float& v : xyz) {
      switch (kind(rng)) {
        case 0:
          v = std::nanf("");
          break;
        case 1:
          v = (trial % 2) ? kInf : -kInf;
          break;
        case 2:
          v = -1e30f;
          break;
        case 3:
          v = res * static_cast<float>(step(rng));
          break;  // on a voxel boundary
        case 4:
          v = static_cast<float>(kMaxVoxelCoordinate) * res;
          break;  // just outside the key range
        default:
          v = u(rng);
      }
    }
    const Eigen::Vector3f origin(u(rng), u(rng), u(rng));
    Eigen::Vector3f lo = origin, hi = origin;
    std::size_t rejected = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      if (!voxel_in_range(p, res)) {
        ++rejected;
        continue;
      }
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const VoxelKey klo = voxel_of(lo, res), khi = voxel_of(hi, res);
    const VoxelGridShape grid{klo + VoxelKey{-1, -2, -3}, khi.x - klo.x + 3, khi.y - klo.y + 5,
                              khi.z - klo.z + 7};
    for (const SimdIsa isa : isas) {
      SCOPED_TRACE(::testing::Message() << "isa " << static_cast<int>(isa) << ", trial " << trial);
      const PointBox box = accepted_points_box(xyz.data(), n, origin, res, isa);
      ASSERT_EQ(box.lo, lo);
      ASSERT_EQ(box.hi, hi);

      std::vector<std::int32_t> index(n, 12345);
      ASSERT_EQ(voxel_grid_indices(xyz.data(), n, res, grid, index.data(), isa), rejected);
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        std::int32_t want = -1;
        if (voxel_in_range(p, res)) {
          const VoxelKey k = voxel_of(p, res);
          want = (k.x - grid.lo.x) + grid.nx * ((k.y - grid.lo.y) + grid.ny * (k.z - grid.lo.z));
          ASSERT_GE(want, 0);
          ASSERT_LT(want, grid.cells());
          ++accepted_seen;
        } else {
          ++rejected_seen;
        }
        ASSERT_EQ(index[i], want) << "point " << i;
      }
    }
  }
  EXPECT_GT(rejected_seen, 1000);
  EXPECT_GT(accepted_seen, 10000);
}

TEST(VoxelBatch, EmptyCloudGivesTheOriginsBox) {
  const Eigen::Vector3f origin(1.0f, -2.0f, 3.0f);
  const PointBox box = accepted_points_box(nullptr, 0, origin, 0.1f);
  EXPECT_EQ(box.lo, origin);
  EXPECT_EQ(box.hi, origin);
  EXPECT_EQ(voxel_grid_indices(nullptr, 0, 0.1f, VoxelGridShape{}, nullptr), 0u);
}

}  // namespace
}  // namespace moth
