// MadLifter (YOLO-MAD, the UAV study's eqs. 1–2): exact results on constructed scenes, the
// selection-based fast path against a sort-based reference on random images, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "moth/sensor/disparity.hpp"
#include "moth/sensor/lifter.hpp"
#include "moth/sensor/mad_lifter.hpp"
#include "moth/sensor/near_surface.hpp"
#include "moth/sensor/pinhole_camera.hpp"

namespace {

using moth::Box2;
using moth::Image;
using moth::LiftResult;
using moth::MadLifter;
using moth::MadLifterParams;
using moth::PinholeCamera;
using moth::PinholeIntrinsics;
using moth::DepthOrDisparity;
using moth::StereoRig;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PinholeCamera camera(int w = 64, int h = 48, double k1 = 0.0) {
  PinholeIntrinsics k;
  k.width = w, k.height = h, k.fx = k.fy = 50.0, k.cx = (w - 1) / 2.0, k.cy = (h - 1) / 2.0;
  k.k1 = k1;
  return PinholeCamera(k);
}

// The study's equations by sorting (the reference the fast path must equal).
float sorted_median(std::vector<float> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
}

struct Reference {
  std::vector<std::int32_t> pixels;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3f lo, hi;
};

std::optional<Reference> reference_lift(const Box2& box, const DepthOrDisparity& range,
                                        const PinholeCamera& cam, double n_mad) {
  std::vector<float> d;
  std::vector<std::int32_t> idx;
  for (int v = 0; v < range.height(); ++v) {
    for (int u = 0; u < range.width(); ++u) {
      if (!box.contains(Eigen::Vector2d(u, v))) continue;
      const float z = range.depth_at(u, v);
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      d.push_back(z);
      idx.push_back(v * range.width() + u);
    }
  }
  if (d.empty()) return std::nullopt;
  const float med = sorted_median(d);
  std::vector<float> dev;
  for (float z : d) dev.push_back(std::abs(z - med));
  const float band = static_cast<float>(n_mad) * sorted_median(dev);
  Reference ref;
  std::vector<float> xs, ys, zs;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!(std::abs(d[i] - med) <= band)) continue;
    const int u = idx[i] % range.width(), v = idx[i] / range.width();
    Eigen::Vector3f p;
    if (cam.linear_pinhole()) {  // the closed form of the file comment
      const moth::PinholeIntrinsics& k = cam.intrinsics();
      p = Eigen::Vector3f(d[i] * static_cast<float>((u - k.cx) / k.fx),
                          d[i] * static_cast<float>((v - k.cy) / k.fy), d[i]);
    } else {
      const Eigen::Vector3f ray = cam.ray(u, v);
      const float sc = d[i] / ray.z();
      p = Eigen::Vector3f(ray.x() * sc, ray.y() * sc, d[i]);  // z is the depth itself
    }
    ref.pixels.push_back(idx[i]);
    xs.push_back(p.x()), ys.push_back(p.y()), zs.push_back(p.z());
    ref.lo = ref.pixels.size() == 1 ? p : Eigen::Vector3f(ref.lo.cwiseMin(p));
    ref.hi = ref.pixels.size() == 1 ? p : Eigen::Vector3f(ref.hi.cwiseMax(p));
  }
  if (ref.pixels.empty()) return std::nullopt;
  ref.position = Eigen::Vector3d(sorted_median(xs), sorted_median(ys), sorted_median(zs));
  return ref;
}

TEST(MadLifter, FlatPatchAtKnownDepthGivesItsExactPosition) {
  const PinholeCamera cam = camera();
  Image<float> depth(64, 48, 0.0f);
  for (int v = 10; v <= 30; ++v)
    for (int u = 20; u <= 40; ++u) depth(u, v) = 2.5f;
  MadLifter lifter;
  const auto r =
      lifter.lift(Box2::from_corners(20, 10, 40, 30), DepthOrDisparity::depth(depth.view()), cam);
  ASSERT_TRUE(r);
  // Pixels 20..40 are symmetric about cx = 31.5 only up to one column: medians are exact.
  const double fx = 50.0, cx = 31.5, cy = 23.5;
  EXPECT_NEAR(r->position.x(), (30.0 - cx) / fx * 2.5, 1e-6);
  EXPECT_NEAR(r->position.y(), (20.0 - cy) / fx * 2.5, 1e-6);
  EXPECT_NEAR(r->position.z(), 2.5, 1e-6);
  EXPECT_EQ(r->pixels_used, 21 * 21);
  EXPECT_EQ(r->pixels_valid, 21 * 21);
  EXPECT_EQ(r->pixels.size(), r->points.size());
  EXPECT_NEAR(r->box.size.x(), 20.0 / fx * 2.5, 1e-5);
  EXPECT_NEAR(r->box.size.y(), 20.0 / fx * 2.5, 1e-5);
  EXPECT_NEAR(r->box.size.z(), 0.0, 1e-6);
  EXPECT_EQ(r->box.yaw, 0.0);
}

TEST(MadLifter, PersonInFrontOfWallKeepsOnlyThePerson) {
  const PinholeCamera cam = camera();
  Image<float> depth(64, 48, 5.0f);  // a wall at 5 m behind everything
  // A person-like blob at 2 m: a torso column and a head, covering most of the box.
  for (int v = 8; v <= 44; ++v)
    for (int u = 24; u <= 38; ++u) depth(u, v) = 2.0f + 0.01f * float((u + v) % 5);
  for (int v = 2; v < 8; ++v)
    for (int u = 28; u <= 34; ++u) depth(u, v) = 2.02f;
  MadLifter lifter;
  const Box2 box = Box2::from_corners(20, 2, 42, 44);
  const auto r = lifter.lift(box, DepthOrDisparity::depth(depth.view()), cam);
  ASSERT_TRUE(r);
  EXPECT_LT(r->box.size.z(), 0.1);  // the wall's depth is outside the band
  EXPECT_NEAR(r->position.z(), 2.02, 0.021);
  for (const Eigen::Vector3f& p : r->points) EXPECT_LT(p.z(), 2.1f);
  EXPECT_EQ(r->pixels_used, 37 * 15 + 6 * 7);
  EXPECT_GT(r->pixels_valid, r->pixels_used);
}

TEST(MadLifter, MatchesTheSortBasedReferenceOnRandomImages) {
  std::mt19937 rng(13);
  const PinholeCamera cam = camera(64, 48, -0.05);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Image<float> depth(64, 48);
    Image<std::uint16_t> mm(64, 48);
    const float object = 1.0f + 4.0f * uni(rng), background = object + 0.5f + 3.0f * uni(rng);
    for (int v = 0; v < 48; ++v) {
      for (int u = 0; u < 64; ++u) {
        const float x = uni(rng);
        float z = x < 0.5f ? object + 0.2f * (uni(rng) - 0.5f) : background + uni(rng);
        if (x > 0.92f) z = 0.0f;
        if (x > 0.95f) z = kNaN;
        if (x > 0.98f) z = -1.0f;
        depth(u, v) = z;
        mm(u, v) = std::isfinite(z) && z > 0.0f ? static_cast<std::uint16_t>(z * 1000.0f) : 0;
      }
    }
    const double x1 = -10 + 70 * uni(rng), y1 = -10 + 55 * uni(rng);
    const Box2 box = Box2::from_corners(x1, y1, x1 + 40 * uni(rng), y1 + 40 * uni(rng));
    const double n_mad = trial % 3 == 0 ? 15.0 : 0.5 + 3.0 * uni(rng);
    MadLifter lifter(MadLifterParams{.n = n_mad});
    const Image<float> disparity = moth::disparity_image<float>(depth.view(), 1.0, {0.12, 50.0});
    const DepthOrDisparity inputs[] = {DepthOrDisparity::depth(depth.view()),
                                 DepthOrDisparity::depth(mm.view(), 0.001),
                                 DepthOrDisparity::disparity(disparity.view(), {0.12, 50.0})};
    for (const DepthOrDisparity& range : inputs) {
      const auto ref = reference_lift(box, range, cam, n_mad);
      const auto got = lifter.lift(box, range, cam);
      ASSERT_EQ(ref.has_value(), got.has_value()) << "trial " << trial;
      if (!ref) continue;
      ++compared;
      ASSERT_EQ(got->pixels, ref->pixels) << "trial " << trial;
      EXPECT_EQ(got->position, ref->position) << "trial " << trial;
      EXPECT_NEAR((got->box.centre - 0.5 * (ref->lo + ref->hi).cast<double>()).norm(), 0.0, 1e-6);
      EXPECT_NEAR((got->box.size - (ref->hi - ref->lo).cast<double>()).norm(), 0.0, 1e-6);
    }
  }
  EXPECT_GT(compared, 300);
}

// As above on boxes of up to 9,000 pixels (the sample-bracketed medians' size) with +inf
// pixels too, one lifter reused across boxes of changing shape (scratch regrown and reused),
// boxes over the border, pixel lists on and off.
TEST(MadLifter, MatchesTheSortBasedReferenceOnLargerRandomBoxes) {
  std::mt19937 rng(17);
  const PinholeCamera cam = camera(128, 96, -0.05);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  MadLifter keep(MadLifterParams{}), no_keep(MadLifterParams{.keep_pixels = false});
  int compared = 0;
  for (int trial = 0; trial < 16; ++trial) {
    Image<float> depth(128, 96);
    const float object = 1.0f + 4.0f * uni(rng), background = object + 0.5f + 3.0f * uni(rng);
    for (int v = 0; v < 96; ++v) {
      for (int u = 0; u < 128; ++u) {
        const float x = uni(rng);
        float z = x < 0.6f ? object + 0.2f * (uni(rng) - 0.5f) : background + uni(rng);
        if (x > 0.90f) z = 0.0f;
        if (x > 0.94f) z = kNaN;
        if (x > 0.97f) z = std::numeric_limits<float>::infinity();
        if (x > 0.99f) z = -1.0f;
        depth(u, v) = z;
      }
    }
    const double x1 = -20 + 100 * uni(rng), y1 = -20 + 60 * uni(rng);
    const Box2 box = Box2::from_corners(x1, y1, x1 + 20 + 110 * uni(rng), y1 + 20 + 90 * uni(rng));
    const DepthOrDisparity range = DepthOrDisparity::depth(depth.view());
    const auto ref = reference_lift(box, range, cam, 15.0);
    const auto got = keep.lift(box, range, cam);
    const auto bare = no_keep.lift(box, range, cam);
    ASSERT_EQ(ref.has_value(), got.has_value()) << "trial " << trial;
    ASSERT_EQ(ref.has_value(), bare.has_value()) << "trial " << trial;
    if (!ref) continue;
    ++compared;
    ASSERT_EQ(got->pixels, ref->pixels) << "trial " << trial;
    ASSERT_EQ(got->points.size(), got->pixels.size());
    EXPECT_EQ(got->position, ref->position) << "trial " << trial;
    EXPECT_EQ(bare->position, ref->position) << "trial " << trial;
    EXPECT_TRUE(bare->pixels.empty() && bare->points.empty());
    EXPECT_EQ(bare->pixels_used, static_cast<int>(ref->pixels.size()));
    EXPECT_NEAR((got->box.size - (ref->hi - ref->lo).cast<double>()).norm(), 0.0, 1e-6);
    EXPECT_NEAR((bare->box.size - (ref->hi - ref->lo).cast<double>()).norm(), 0.0, 1e-6);
  }
  EXPECT_GT(compared, 10);
}

TEST(MadLifter, PixelStrideReadsEveryKthColumnAndRow) {
  const PinholeCamera cam = camera();
  Image<float> depth(64, 48, 3.0f);
  MadLifter lifter(MadLifterParams{.pixel_stride = 4});
  const auto r =
      lifter.lift(Box2::from_corners(0, 0, 63, 47), DepthOrDisparity::depth(depth.view()), cam);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->pixels_used, 16 * 12);
  for (std::int32_t i : r->pixels) EXPECT_EQ((i % 64) % 4 + (i / 64) % 4, 0);
}

TEST(MadLifter, BoxOutsideTheImageOrEmptyAfterClippingGivesTheEmptyResult) {
  const PinholeCamera cam = camera();
  Image<float> depth(64, 48, 2.0f);
  MadLifter lifter;
  const DepthOrDisparity range = DepthOrDisparity::depth(depth.view());
  EXPECT_FALSE(lifter.lift(Box2::from_corners(100, 10, 120, 30), range, cam));
  EXPECT_FALSE(lifter.lift(Box2::from_corners(-30, -30, -1, -1), range, cam));
  EXPECT_FALSE(lifter.lift(Box2::from_corners(10.2, 10.2, 10.8, 20), range, cam));  // no centre
  EXPECT_FALSE(lifter.lift(Box2::from_corners(30, 30, 20, 20), range, cam));        // inverted
  EXPECT_FALSE(lifter.lift(Box2::from_corners(1e300, 0, 1e301, 5), range, cam));
  // A box overlapping the border is clipped to it.
  const auto r = lifter.lift(Box2::from_corners(-20, -20, 4, 4), range, cam);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->pixels_used, 25);
}

TEST(MadLifter, BoxWithoutValidDepthGivesTheEmptyResult) {
  const PinholeCamera cam = camera();
  Image<float> depth(64, 48, 0.0f);
  for (int u = 0; u < 64; ++u) depth(u, 5) = kNaN, depth(u, 6) = -2.0f;
  depth(3, 7) = std::numeric_limits<float>::infinity();
  MadLifter lifter;
  const auto r =
      lifter.lift(Box2::from_corners(0, 0, 63, 47), DepthOrDisparity::depth(depth.view()), cam);
  EXPECT_FALSE(r);
  Image<std::uint16_t> mm(64, 48, 0);
  EXPECT_FALSE(
      lifter.lift(Box2::from_corners(0, 0, 63, 47), DepthOrDisparity::depth(mm.view(), 0.001), cam));
}

TEST(MadLifter, NanDepthAndNonPositiveDisparityAreSkipped) {
  const PinholeCamera cam = camera();
  Image<float> depth(64, 48, 2.0f), disparity(64, 48, 3.0f);
  for (int u = 0; u < 64; ++u) {
    depth(u, 20) = kNaN;
    disparity(u, 20) = kNaN, disparity(u, 21) = 0.0f, disparity(u, 22) = -4.0f;
  }
  MadLifter lifter;
  const Box2 box = Box2::from_corners(10, 18, 19, 23);  // 10 columns × 6 rows
  const auto a = lifter.lift(box, DepthOrDisparity::depth(depth.view()), cam);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->pixels_valid, 50);
  const StereoRig rig{0.12, 50.0};
  const auto b = lifter.lift(box, DepthOrDisparity::disparity(disparity.view(), rig), cam);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->pixels_valid, 30);
  EXPECT_NEAR(b->position.z(), 0.12 * 50.0 / 3.0, 1e-6);
}

TEST(MadLifter, MismatchedSizesAndNonFiniteBoxesThrow) {
  const PinholeCamera cam = camera();
  Image<float> depth(32, 48, 2.0f);
  MadLifter lifter;
  EXPECT_THROW(
      (void)lifter.lift(Box2::from_corners(0, 0, 5, 5), DepthOrDisparity::depth(depth.view()), cam),
      moth::InvalidArgument);
  Image<float> ok(64, 48, 2.0f);
  EXPECT_THROW(
      (void)lifter.lift(Box2::from_corners(0, kNaN, 5, 5), DepthOrDisparity::depth(ok.view()), cam),
      moth::InvalidArgument);
}

TEST(MadLifter, InvalidParametersAndScalesThrow) {
  EXPECT_THROW(MadLifter(MadLifterParams{.n = 0.0}), moth::InvalidArgument);
  EXPECT_THROW(MadLifter(MadLifterParams{.min_band = -1.0}), moth::InvalidArgument);
  EXPECT_THROW(MadLifter(MadLifterParams{.min_pixels = 0}), moth::InvalidArgument);
  EXPECT_THROW(MadLifter(MadLifterParams{.pixel_stride = 0}), moth::InvalidArgument);
  Image<std::uint16_t> mm(4, 4, 1000);
  EXPECT_THROW((void)DepthOrDisparity::depth(mm.view(), 0.0), moth::InvalidArgument);
  Image<float> d(4, 4, 1.0f);
  EXPECT_THROW((void)DepthOrDisparity::disparity(d.view(), StereoRig{0.0, 50.0}), moth::InvalidArgument);
}

TEST(Disparity, DepthAndDisparityConvertBothWaysAndInvalidMapsToZero) {
  const StereoRig rig{0.12, 700.0};
  EXPECT_FLOAT_EQ(moth::disparity_from_depth(2.0f, rig), 42.0f);
  EXPECT_FLOAT_EQ(moth::depth_from_disparity(42.0f, rig), 2.0f);
  EXPECT_EQ(moth::depth_from_disparity(0.0f, rig), 0.0f);
  EXPECT_EQ(moth::depth_from_disparity(-1.0f, rig), 0.0f);
  EXPECT_EQ(moth::depth_from_disparity(kNaN, rig), 0.0f);
  EXPECT_EQ(moth::disparity_from_depth(kNaN, rig), 0.0f);
  EXPECT_EQ(moth::disparity_from_depth(std::numeric_limits<float>::infinity(), rig), 0.0f);
  Image<std::uint16_t> mm(3, 1, 0);
  mm(1, 0) = 2000;
  const Image<float> disp = moth::disparity_image<std::uint16_t>(mm.view(), 0.001, rig);
  EXPECT_EQ(disp(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(disp(1, 0), 42.0f);
  const Image<float> back = moth::depth_image(disp.view(), rig);
  EXPECT_FLOAT_EQ(back(1, 0), 2.0f);
  EXPECT_EQ(back(0, 0), 0.0f);
}

}  // namespace

// The radix selection behind both lifters' medians against sorting, on sizes around its
// small-input cut-over and far above it, with heavy duplicates, negatives, signed zeros and
// values spread over many binades (several histogram levels).
TEST(OrderStatistics, MedianEqualsTheSortedMedianOnRandomArrays) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  moth::detail::OrderStatistics select;
  const std::size_t sizes[] = {1, 2, 3, 47, 48, 49, 191, 192, 193, 194, 1000, 1001, 25000, 100001};
  for (std::size_t n : sizes) {
    for (int kind = 0; kind < 5; ++kind) {
      std::vector<float> v(n);
      for (float& x : v) {
        switch (kind) {
          case 0: x = 2.5f + 0.025f * (uni(rng) - 0.5f); break;            // one depth, noisy
          case 1: x = std::round(uni(rng) * 8.0f) * 0.001f; break;          // few distinct values
          case 2: x = (uni(rng) - 0.5f) * 4.0f; break;                      // both signs
          case 3: x = std::ldexp(uni(rng), static_cast<int>(uni(rng) * 60) - 30); break;
          default: x = uni(rng) < 0.5f ? -0.0f : (uni(rng) < 0.5f ? 0.0f : 1.0f); break;
        }
      }
      const std::vector<float> before = v;
      EXPECT_EQ(select.median(v.data(), n), sorted_median(v)) << "n " << n << " kind " << kind;
      EXPECT_EQ(v, before) << "the input must not be reordered";
      if (n >= 2) {
        std::vector<float> s = v;
        std::sort(s.begin(), s.end());
        const std::size_t k = n / 3 + 1;
        const auto [a, b] = select.rank_pair(v.data(), n, k - 1, k);
        EXPECT_EQ(a, s[k - 1]) << "n " << n << " kind " << kind;
        EXPECT_EQ(b, s[k]) << "n " << n << " kind " << kind;
      }
    }
  }
}

// median_by (values read in place over a range the caller gives, the lifters' fast path)
// against sorting, with ranges exactly the values' extent and wider than it.
TEST(OrderStatistics, MedianByEqualsTheSortedMedianOverAGivenRange) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  moth::detail::OrderStatistics select;
  const std::size_t sizes[] = {1, 2, 5, 191, 192, 193, 511, 512, 513, 4000, 25001, 60000};
  for (std::size_t n : sizes) {
    for (int kind = 0; kind < 4; ++kind) {
      std::vector<float> v(n);
      for (float& x : v) {
        switch (kind) {
          case 0: x = 2.5f + 0.025f * (uni(rng) - 0.5f); break;
          case 1: x = std::round(uni(rng) * 5.0f) * 0.25f; break;
          case 2: x = (uni(rng) - 0.5f) * 4.0f; break;
          default: x = uni(rng) < 0.6f ? 3.0f + 0.05f * uni(rng) : 9.0f * uni(rng); break;
        }
      }
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      const auto at = [&v](std::size_t i) { return v[i]; };
      EXPECT_EQ(select.median_by(n, at, *lo, *hi), sorted_median(v)) << "n " << n << " kind " << kind;
      EXPECT_EQ(select.median_by(n, at, *lo - 1.0f, *hi + 1.0f), sorted_median(v))
          << "n " << n << " kind " << kind;
      // Deviations from the median, as MadLifter reads them.
      const float m = sorted_median(v);
      std::vector<float> dev(n);
      for (std::size_t i = 0; i < n; ++i) dev[i] = std::abs(v[i] - m);
      EXPECT_EQ(select.median_by(
                    n, [&](std::size_t i) { return std::abs(v[i] - m); }, 0.0f,
                    std::max(*hi - m, m - *lo)),
                sorted_median(dev))
          << "n " << n << " kind " << kind;
    }
  }
}

// Boxes far larger than the random-image test's (tens of thousands of pixels, several radix
// levels per median), on a noisy person-in-front-of-a-wall scene, against the reference.
TEST(MadLifter, MatchesTheSortBasedReferenceOnLargeBoxes) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  PinholeIntrinsics k;
  k.width = 320, k.height = 240, k.fx = k.fy = 260.0, k.cx = 159.5, k.cy = 119.5;
  const PinholeCamera cam(k);
  for (int trial = 0; trial < 3; ++trial) {
    Image<float> depth(320, 240);
    for (int v = 0; v < 240; ++v) {
      for (int u = 0; u < 320; ++u) {
        const bool person = u > 100 && u < 220 && v > 20;
        const float z = person ? 2.0f + 0.5f * static_cast<float>(trial) : 8.0f;
        depth(u, v) = uni(rng) < 0.03f ? 0.0f : z * (1.0f + 0.01f * noise(rng));
      }
    }
    const Box2 box = Box2::from_corners(80, 10, 240, 239);
    const DepthOrDisparity range = DepthOrDisparity::depth(depth.view());
    const auto ref = reference_lift(box, range, cam, 15.0);
    MadLifter lifter;
    const auto got = lifter.lift(box, range, cam);
    ASSERT_TRUE(ref && got);
    EXPECT_EQ(got->pixels, ref->pixels);
    EXPECT_EQ(got->position, ref->position);
    EXPECT_NEAR((got->box.size - (ref->hi - ref->lo).cast<double>()).norm(), 0.0, 1e-6);
  }
}

// median_sampled (sample-bracketed selection, the lifters' path for large inputs) against
// sorting, for values and deviations, including sorted and reversed orders, a period equal to
// the sample step, and values that defeat the sample (100 at every sampled index: the bracket
// misses and the exact fallback must answer), and the bracket kernels against each other.
TEST(OrderStatistics, MedianSampledEqualsTheSortedMedian) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  moth::detail::OrderStatistics select;
  const std::size_t sizes[] = {2047, 2048, 2049, 4097, 9000, 20001};
  for (std::size_t n : sizes) {
    for (int kind = 0; kind < 7; ++kind) {
      std::vector<float> v(n);
      const std::size_t step = n / 256;  // the sample's step (kSample = 256)
      std::vector<bool> sampled(n, false);
      for (std::size_t i = 0; i < 256; ++i)
        sampled[moth::detail::OrderStatistics::sample_index(i, step)] = true;
      for (std::size_t i = 0; i < n; ++i) {
        float& x = v[i];
        switch (kind) {
          case 0: x = 2.5f + 0.025f * (uni(rng) - 0.5f); break;
          case 1: x = std::round(uni(rng) * 5.0f) * 0.25f; break;
          case 2: x = static_cast<float>(i) * 0.001f; break;                 // sorted
          case 3: x = static_cast<float>(n - i) * 0.001f; break;             // reversed
          case 4:
            x = sampled[i] ? 100.0f : 1.0f + uni(rng);
            break;  // the sample sees 100
          case 5:
            x = i % step == step / 2 ? 100.0f : 1.0f + uni(rng);
            break;  // periodic
          default: x = uni(rng) < 0.6f ? 3.0f + 0.05f * uni(rng) : 9.0f * uni(rng); break;
        }
      }
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      EXPECT_EQ(select.median_sampled(v.data(), n, *lo, *hi), sorted_median(v))
          << "n " << n << " kind " << kind;
      const float m = sorted_median(v);
      std::vector<float> dev(n);
      for (std::size_t i = 0; i < n; ++i) dev[i] = std::abs(v[i] - m);
      EXPECT_EQ(select.median_sampled(v.data(), n, 0.0f, std::max(*hi - m, m - *lo), true, m),
                sorted_median(dev))
          << "n " << n << " kind " << kind;
      // The dispatched kernel (AVX2 where available) and the scalar one agree exactly.
      std::vector<float> a(n + 8), b(n + 8);
      const float blo = m - 0.01f, bhi = m + 0.5f;
      const auto ra = moth::detail::bracket(v.data(), n, false, 0.0f, blo, bhi, a.data());
      const auto rb = moth::detail::bracket_scalar(v.data(), n, false, 0.0f, blo, bhi, b.data());
      ASSERT_EQ(ra, rb) << "n " << n << " kind " << kind;
      a.resize(ra.second), b.resize(rb.second);
      EXPECT_EQ(a, b) << "n " << n << " kind " << kind;
    }
  }
}

namespace {

// A PinholeCamera seen only through the CameraModel concept (no `linear_pinhole`): the lifter
// must take the ray-table path.
struct RaysOnly {
  const PinholeCamera* cam;
  [[nodiscard]] int width() const { return cam->width(); }
  [[nodiscard]] int height() const { return cam->height(); }
  [[nodiscard]] Eigen::Vector3f ray(int u, int v) const { return cam->ray(u, v); }
  [[nodiscard]] std::optional<Eigen::Vector2f> project(const Eigen::Vector3f& p) const {
    return cam->project(p);
  }
};
static_assert(moth::CameraModel<RaysOnly> && !moth::ReportsLinearPinhole<RaysOnly>);

}  // namespace

// The closed-form points of a distortion-free pinhole against the ray-table path: the same
// pixels, and every coordinate of the points, medians and extents within float rounding
// (8 ulps of the largest coordinate), at strides 1 and 3, pixel lists on and off.
TEST(MadLifter, ClosedFormRaysMatchTheRayTableWithinRounding) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  PinholeIntrinsics k;
  k.width = 160, k.height = 120, k.fx = 131.3, k.fy = 127.9, k.cx = 81.2, k.cy = 57.7;
  const PinholeCamera cam(k);
  ASSERT_TRUE(cam.linear_pinhole().has_value());
  const RaysOnly table{&cam};
  int compared = 0;
  for (int trial = 0; trial < 24; ++trial) {
    Image<float> depth(160, 120);
    const float object = 0.5f + 6.0f * uni(rng), background = object + 0.5f + 3.0f * uni(rng);
    for (int v = 0; v < 120; ++v) {
      for (int u = 0; u < 160; ++u) {
        const float x = uni(rng);
        depth(u, v) = x > 0.93f ? 0.0f : x < 0.6f ? object * (1.0f + 0.02f * (uni(rng) - 0.5f))
                                                  : background + uni(rng);
      }
    }
    const double x1 = -20 + 170 * uni(rng), y1 = -20 + 130 * uni(rng);
    const Box2 box = Box2::from_corners(x1, y1, x1 + 10 + 120 * uni(rng), y1 + 10 + 90 * uni(rng));
    const DepthOrDisparity range = DepthOrDisparity::depth(depth.view());
    const MadLifterParams params{.pixel_stride = trial % 4 == 3 ? 3 : 1, .keep_pixels = trial % 2 == 0};
    MadLifter closed(params), general(params);
    const auto a = closed.lift(box, range, cam);
    const auto b = general.lift(box, range, table);
    ASSERT_EQ(a.has_value(), b.has_value()) << "trial " << trial;
    if (!a) continue;
    ++compared;
    ASSERT_EQ(a->pixels, b->pixels) << "trial " << trial;
    ASSERT_EQ(a->pixels_used, b->pixels_used);
    ASSERT_EQ(a->points.size(), b->points.size());
    const double scale = b->box.centre.cwiseAbs().maxCoeff() + b->box.size.maxCoeff();
    const double tol = 8.0 * std::numeric_limits<float>::epsilon() * scale;
    for (std::size_t i = 0; i < a->points.size(); ++i) {
      ASSERT_LE((a->points[i] - b->points[i]).cwiseAbs().maxCoeff(), tol) << "trial " << trial;
      ASSERT_EQ(a->points[i].z(), b->points[i].z());
    }
    EXPECT_LE((a->position - b->position).cwiseAbs().maxCoeff(), tol) << "trial " << trial;
    EXPECT_EQ(a->position.z(), b->position.z());
    EXPECT_LE((a->box.centre - b->box.centre).cwiseAbs().maxCoeff(), tol) << "trial " << trial;
    EXPECT_LE((a->box.size - b->box.size).cwiseAbs().maxCoeff(), 2.0 * tol) << "trial " << trial;
  }
  EXPECT_GT(compared, 15);
  // A distorted camera reports no linear map (the table path).
  k.k1 = -0.05;
  EXPECT_FALSE(PinholeCamera(k).linear_pinhole().has_value());
}

// near_surface_limit: a person (about half the box) in front of a wall 5 m behind is split off
// at its own median + n · MAD; a person alone (a depth ramp front to back, which Otsu also
// splits) has no limit; non-finite depths are skipped; bad parameters throw.
TEST(NearSurface, SplitsOffTheWallBehindAndLeavesASingleSurfaceAlone) {
  std::mt19937 rng(7);
  std::normal_distribution<double> person(5.0, 0.05), wall(10.0, 0.12);
  std::vector<double> depths;
  for (int i = 0; i < 520; ++i) depths.push_back(person(rng));
  for (int i = 0; i < 480; ++i) depths.push_back(wall(rng));
  const std::optional<double> limit = moth::near_surface_limit(depths, 15.0);
  ASSERT_TRUE(limit.has_value());
  EXPECT_GT(*limit, 5.3);  // every person depth (6 sigma) is kept
  EXPECT_LT(*limit, 9.4);  // every wall depth (5 sigma) is dropped
  // The same with NaN, inf, 0 and negative depths mixed in: they are skipped.
  std::vector<double> noisy = depths;
  noisy.insert(noisy.begin() + 100, {std::numeric_limits<double>::quiet_NaN(),
                                     std::numeric_limits<double>::infinity(), 0.0, -3.0});
  const std::optional<double> noisy_limit = moth::near_surface_limit(noisy, 15.0);
  ASSERT_TRUE(noisy_limit.has_value());
  EXPECT_DOUBLE_EQ(*noisy_limit, *limit);

  // One surface: a person's depth ramp of 0.4 m with noise, and a flat patch.
  std::uniform_real_distribution<double> ramp(4.8, 5.2);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<double> alone;
  for (int i = 0; i < 1000; ++i) alone.push_back(ramp(rng) + noise(rng));
  EXPECT_FALSE(moth::near_surface_limit(alone, 15.0).has_value());
  EXPECT_FALSE(moth::near_surface_limit(std::vector<double>(50, 3.0), 15.0).has_value());
  // Too few usable depths.
  EXPECT_FALSE(moth::near_surface_limit(std::vector<double>{}, 15.0).has_value());
  EXPECT_FALSE(moth::near_surface_limit(std::vector<double>{4.0}, 15.0).has_value());
  EXPECT_FALSE(moth::near_surface_limit(std::vector<double>(8, std::numeric_limits<double>::quiet_NaN()), 15.0)
                   .has_value());
  // Bad parameters.
  EXPECT_THROW((void)moth::near_surface_limit(depths, 0.0), moth::InvalidArgument);
  EXPECT_THROW((void)moth::near_surface_limit(depths, std::numeric_limits<double>::quiet_NaN()),
               moth::InvalidArgument);
  EXPECT_THROW((void)moth::near_surface_limit(depths, 15.0, 1), moth::InvalidArgument);
}

// MadLifterParams::near_surface: a person filling half of the box, the wall behind the other
// half. Eq. 2's band then spans both (the MAD is the gap) and the 3D box reaches the wall; with
// the option the wall's pixels are dropped first and only the person is kept. A box holding
// one surface lifts the same with and without it.
TEST(MadLifter, NearSurfaceOptionDropsTheWallBehindAHalfFilledBox) {
  const PinholeCamera cam = camera();
  Image<float> depth(64, 48, 0.0f);
  const Box2 box = Box2::from_corners(20, 4, 43, 43);  // 24 x 40 pixels
  for (int v = 4; v <= 43; ++v) {
    for (int u = 20; u <= 43; ++u) {
      // Columns 20–31 (half the box): the person at 2 m, a 0.2 m ramp; the rest the wall.
      depth(u, v) = u <= 31 ? 2.0f + 0.02f * float(u - 20) + 0.001f * float(v % 3) : 6.0f + 0.001f * float(v % 7);
    }
  }
  const DepthOrDisparity range = DepthOrDisparity::depth(depth.view());
  MadLifter plain;
  const auto all = plain.lift(box, range, cam);
  ASSERT_TRUE(all);
  EXPECT_GT(all->box.size.z(), 3.0);  // the band kept the wall
  MadLifterParams p;
  p.near_surface = true;
  MadLifter near(p);
  const auto person = near.lift(box, range, cam);
  ASSERT_TRUE(person);
  EXPECT_EQ(person->pixels_valid, 24 * 40);  // every valid pixel of the box, the wall's too
  EXPECT_EQ(person->pixels_used, 12 * 40);
  EXPECT_LT(person->box.size.z(), 0.25);
  EXPECT_NEAR(person->position.z(), 2.1, 0.05);
  for (const Eigen::Vector3f& q : person->points) EXPECT_LT(q.z(), 2.3f);

  // One surface (the person's columns only): the same lift with and without the option.
  const Box2 inner = Box2::from_corners(20, 4, 31, 43);
  const auto a = plain.lift(inner, range, cam), b = near.lift(inner, range, cam);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->pixels, b->pixels);
  EXPECT_EQ(a->position, b->position);
}
