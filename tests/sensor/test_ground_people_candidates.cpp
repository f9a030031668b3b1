// GroundPeopleCandidates (the depth stage of Munaro & Menegatti's ground-based RGB-D people
// detector) on constructed camera-frame clouds: a floor seen by a camera looking down, upright
// "people" (boxes of person height), two standing close (head-based sub-clustering must split
// them), objects too low or too tall, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>
#include <random>
#include <vector>

#include "moth/sensor/ground_people_candidates.hpp"

namespace {

using moth::Cloud3f;
using moth::GroundPeopleCandidates;
using moth::GroundPeopleParams;

// A world frame with z up, the floor at z = 0; the camera 1.2 m up, looking along +y, tilted
// down by `tilt` rad. Points are sampled on the floor and on the surfaces of boxes standing on
// it, 2 cm apart, and returned in the camera's optical frame (x right, y down, z forward).
struct Scene {
  double tilt = 0.5;
  Cloud3f world;
  void floor(double x0, double x1, double y0, double y1) {
    for (double x = x0; x <= x1; x += 0.02)
      for (double y = y0; y <= y1; y += 0.02) world.emplace_back(float(x), float(y), 0.0f);
  }
  // An upright box (a person's body: width × depth × height), centre (cx, cy) on the floor,
  // its top rounded to a head: the top 0.25 m only 0.2 m wide.
  void person(double cx, double cy, double height, double width = 0.45) {
    for (double z = 0.0; z <= height; z += 0.02) {
      const double half = z > height - 0.25 ? 0.1 : 0.5 * width;
      for (double x = -half; x <= half; x += 0.02) {
        world.emplace_back(float(cx + x), float(cy - 0.12), float(z));  // the side facing us
      }
    }
  }
  [[nodiscard]] Cloud3f camera_cloud() const {
    // camera axes in the world: x right = world x; z forward = (0, cos t, −sin t); y down = z × x.
    const Eigen::Vector3d xc(1, 0, 0), zc(0, std::cos(tilt), -std::sin(tilt));
    const Eigen::Vector3d yc = zc.cross(xc);
    const Eigen::Vector3d c(0, 0, 1.2);
    Cloud3f out;
    for (const Eigen::Vector3f& p : world) {
      const Eigen::Vector3d d = p.cast<double>() - c;
      const Eigen::Vector3d q(d.dot(xc), d.dot(yc), d.dot(zc));
      if (q.z() > 0.3) out.push_back(q.cast<float>());
    }
    return out;
  }
};

TEST(GroundPeopleCandidates, FindsEachStandingPersonAndTheFloor) {
  Scene s;
  s.floor(-3, 3, 0.5, 7);
  s.person(-1.0, 3.0, 1.75);
  s.person(1.2, 4.5, 1.60);
  GroundPeopleCandidates det;
  const auto r = det.detect(s.camera_cloud());
  ASSERT_TRUE(r.ground.has_value());
  // The floor is 1.2 m below the camera: n · 0 + offset = signed height of the camera.
  EXPECT_NEAR(r.ground->offset, 1.2f, 0.03f);
  ASSERT_EQ(r.candidates.size(), 2u);
  std::vector<float> heights{r.candidates[0].height, r.candidates[1].height};
  std::sort(heights.begin(), heights.end());
  EXPECT_NEAR(heights[0], 1.60f, 0.07f);
  EXPECT_NEAR(heights[1], 1.75f, 0.07f);
  for (const auto& c : r.candidates) {
    // The foot lies on the floor, below the head along the floor's normal.
    EXPECT_NEAR(r.ground->signed_distance(c.foot), 0.0f, 1e-3f);
    EXPECT_NEAR((c.top - c.foot).norm(), c.height, 1e-3f);
  }
}

TEST(GroundPeopleCandidates, SplitsTwoPeopleStandingCloseByTheirHeads) {
  Scene s;
  s.floor(-3, 3, 0.5, 7);
  s.person(-0.25, 3.0, 1.75);  // shoulders 5 cm apart: one Euclidean cluster
  s.person(0.25, 3.0, 1.70);
  GroundPeopleCandidates det;
  const auto r = det.detect(s.camera_cloud());
  EXPECT_EQ(r.clusters, 1u);
  ASSERT_EQ(r.candidates.size(), 2u);
  EXPECT_GT(std::abs(r.candidates[0].top.x() - r.candidates[1].top.x()), 0.35f);
}

TEST(GroundPeopleCandidates, RejectsObjectsOutsideThePersonHeightRange) {
  Scene s;
  s.floor(-3, 3, 0.5, 7);
  s.person(-1.0, 3.0, 0.9);  // a desk's height
  s.person(1.0, 3.0, 2.8);   // a cupboard
  GroundPeopleCandidates det;
  const auto r = det.detect(s.camera_cloud());
  ASSERT_TRUE(r.ground.has_value());
  EXPECT_TRUE(r.candidates.empty());
}

TEST(GroundPeopleCandidates, ImageBoxSpansHeadToFootAtHalfTheWidth) {
  moth::PersonCandidate c;
  c.top = {0.0f, -0.6f, 3.0f};
  c.foot = {0.0f, 1.2f, 3.0f};
  const auto project = [](const Eigen::Vector3f& p) -> std::optional<Eigen::Vector2d> {
    return Eigen::Vector2d(500.0 * p.x() / p.z() + 320.0, 500.0 * p.y() / p.z() + 240.0);
  };
  const auto box = GroundPeopleCandidates::image_box(c, project);
  ASSERT_TRUE(box.has_value());
  EXPECT_NEAR(box->min.y(), 140.0, 1e-4);
  EXPECT_NEAR(box->max.y(), 440.0, 1e-4);
  EXPECT_NEAR(box->max.x() - box->min.x(), 150.0, 1e-4);
  const auto behind = [](const Eigen::Vector3f&) -> std::optional<Eigen::Vector2d> { return {}; };
  EXPECT_FALSE(GroundPeopleCandidates::image_box(c, behind).has_value());
}

TEST(GroundPeopleCandidates, EmptyOrAllNanCloudGivesNoGroundAndNoCandidates) {
  GroundPeopleCandidates det;
  const auto empty = det.detect({});
  EXPECT_FALSE(empty.ground.has_value());
  EXPECT_TRUE(empty.candidates.empty());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto nans = det.detect(Cloud3f(1000, Eigen::Vector3f(nan, nan, nan)));
  EXPECT_EQ(nans.points, 0u);
  EXPECT_FALSE(nans.ground.has_value());
  // A wall facing the camera has no floor: no candidates.
  Cloud3f wall;
  for (float x = -2; x <= 2; x += 0.02f)
    for (float y = -1; y <= 1; y += 0.02f) wall.emplace_back(x, y, 3.0f);
  const auto w = det.detect(wall);
  EXPECT_FALSE(w.ground.has_value());
  EXPECT_TRUE(w.candidates.empty());
}

// The AVX2 path (finite points packed eight at a time) against the portable one: the same
// result, bit for bit, on random scenes with NaN, infinite and partly non-finite points
// scattered through the cloud (and a size that is no multiple of the vector width). Passes
// trivially where the processor has no AVX2.
TEST(GroundPeopleCandidates, SimdPathEqualsPortablePathOnRandomScenes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-1.5, 1.5), uy(2.0, 4.5), uh(1.4, 2.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (int trial = 0; trial < 4; ++trial) {
    Scene s;
    s.floor(-2, 2, 0.5, 5);
    const int people = 1 + trial % 3;
    for (int k = 0; k < people; ++k) s.person(ux(rng), uy(rng), uh(rng));
    Cloud3f cloud = s.camera_cloud();
    std::uniform_int_distribution<std::size_t> at(0, cloud.size() - 1);
    for (int k = 0; k < 2000 + trial; ++k) {
      Eigen::Vector3f& p = cloud[at(rng)];
      switch (k % 5) {
        case 0: p = Eigen::Vector3f::Constant(nan); break;
        case 1: p.x() = nan; break;
        case 2: p.y() = inf; break;
        case 3: p.z() = -inf; break;
        default: p.z() = nan; break;
      }
    }
    GroundPeopleParams fast_params, plain_params;
    plain_params.simd = false;
    GroundPeopleCandidates fast(fast_params), plain(plain_params);
    const auto a = fast.detect(cloud), b = plain.detect(cloud);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.clusters, b.clusters);
    ASSERT_EQ(a.ground.has_value(), b.ground.has_value());
    if (a.ground) {
      EXPECT_EQ(a.ground->normal, b.ground->normal);
      EXPECT_EQ(a.ground->offset, b.ground->offset);
    }
    ASSERT_EQ(a.candidates.size(), b.candidates.size()) << "trial " << trial;
    for (std::size_t k = 0; k < a.candidates.size(); ++k) {
      EXPECT_EQ(a.candidates[k].top, b.candidates[k].top);
      EXPECT_EQ(a.candidates[k].foot, b.candidates[k].foot);
      EXPECT_EQ(a.candidates[k].centroid, b.candidates[k].centroid);
      EXPECT_EQ(a.candidates[k].height, b.candidates[k].height);
      EXPECT_EQ(a.candidates[k].width, b.candidates[k].width);
      EXPECT_EQ(a.candidates[k].points, b.candidates[k].points);
    }
  }
}

TEST(GroundPeopleCandidates, InvalidParametersThrow) {
  EXPECT_THROW(GroundPeopleCandidates(GroundPeopleParams{.voxel_size = 0.0f}), moth::InvalidArgument);
  EXPECT_THROW(GroundPeopleCandidates(GroundPeopleParams{.min_height = 2.0f, .max_height = 1.0f}),
               moth::InvalidArgument);
  EXPECT_THROW(GroundPeopleCandidates(GroundPeopleParams{.min_points = 0}), moth::InvalidArgument);
  EXPECT_THROW(GroundPeopleCandidates(GroundPeopleParams{.max_camera_tilt = 2.0f}),
               moth::InvalidArgument);
}

// The downsampler's recent-voxel cache (direct-mapped, 64 voxels along x) and its hash table
// (sized from the previous call, grown by rehashing) only decide how fast a voxel is found:
// a depth-camera-like raster that spans hundreds of voxels along x, revisits each voxel on the
// next rows and aliases in the cache, and calls of growing size (tables sized too small) give
// every voxel once, in first-seen order, with its centroid and point count.
TEST(VoxelDownsample, CacheAliasingAndTableGrowthKeepEveryVoxel) {
  moth::VoxelDownsampler ds;
  moth::Cloud3f out;
  for (const int rows : {4, 40, 160}) {
    moth::Cloud3f in;
    for (int v = 0; v < rows; ++v) {
      for (int u = 0; u < 1200; ++u) {  // x over 60 m at 5 cm voxels: 1200 voxels
        in.emplace_back(0.05f * static_cast<float>(u) + 0.0123f, 0.011f * static_cast<float>(v),
                        2.0f + 0.3f * std::sin(0.01f * static_cast<float>(u)));
      }
    }
    ds.downsample(in, 0.05f, out);
    const float inv = 1.0f / 0.05f;
    std::map<std::tuple<int, int, int>, std::size_t> index;
    std::vector<Eigen::Vector3d> sum;
    std::vector<std::size_t> count;
    for (const Eigen::Vector3f& p : in) {
      const std::tuple<int, int, int> key{static_cast<int>(std::floor(p.x() * inv)),
                                          static_cast<int>(std::floor(p.y() * inv)),
                                          static_cast<int>(std::floor(p.z() * inv))};
      const auto [it, added] = index.try_emplace(key, sum.size());
      if (added) sum.emplace_back(Eigen::Vector3d::Zero()), count.push_back(0);
      sum[it->second] += p.cast<double>();
      ++count[it->second];
    }
    ASSERT_EQ(out.size(), sum.size()) << rows << " rows";
    for (std::size_t k = 0; k < out.size(); ++k) {
      EXPECT_EQ(ds.points_in_voxel(k), count[k]);
      EXPECT_LT((out[k].cast<double>() - sum[k] / static_cast<double>(count[k])).norm(), 1e-5)
          << "voxel " << k;
    }
  }
}

}  // namespace
