// UDisparityLifter: the column histograms against brute force, the V-disparity floor line, the
// obstacle segments and box lifting on a ray-cast scene, depth and disparity inputs, bad input.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "moth/sensor/lifter.hpp"
#include "moth/sensor/u_disparity.hpp"
#include "support/lift_scene.hpp"

namespace {

using moth::Box2;
using moth::DepthOrDisparity;
using moth::Image;
using moth::UDisparityLifter;
using moth::UDisparityParams;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

UDisparityParams scene_params() {
  UDisparityParams p;
  p.bin_width = 0.25;
  p.max_disparity = 32.0;
  p.min_pixels = 30;
  return p;
}

moth::test::LiftScene person_scene() {
  moth::test::LiftScene s = moth::test::small_scene();
  s.blobs.push_back({.z = 4.0, .x0 = -0.25, .x1 = 0.25, .y0 = -0.8, .y1 = 1.0});
  return s;
}

TEST(UDisparity, ColumnHistogramsMatchBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  const moth::test::LiftScene s = moth::test::small_scene();
  const moth::PinholeCamera cam = s.camera();
  Image<float> disp(160, 120);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const float x = uni(rng);
      disp(u, v) = x < 0.1f ? 0.0f : x < 0.15f ? kNaN : x < 0.2f ? -3.0f : 40.0f * uni(rng);
    }
  UDisparityParams p = scene_params();
  p.ground.enabled = false;
  UDisparityLifter lifter(p);
  (void)lifter.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), cam);
  const moth::UDisparityMap map = lifter.u_disparity();
  ASSERT_EQ(map.columns, 160);
  ASSERT_EQ(map.bins, 128);
  for (int u = 0; u < 160; ++u) {
    std::vector<int> expect(128, 0);
    for (int v = 0; v < 120; ++v) {
      const float d = disp(u, v);
      if (d > 0.0f && d < 32.0f) ++expect[static_cast<int>(d / 0.25f)];
    }
    for (int b = 0; b < 128; ++b) ASSERT_EQ(map.at(b, u), expect[b]) << "u " << u << " bin " << b;
  }
}

TEST(UDisparity, VDisparityFindsTheFloorLine) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> disp = s.disparity_image();
  UDisparityLifter lifter(scene_params());
  (void)lifter.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_TRUE(lifter.ground_line());
  // Floor y = h: d = f·B / z = B·(v − cy) / h.
  EXPECT_NEAR(lifter.ground_line()->slope, 0.12, 0.01);
  EXPECT_NEAR(lifter.ground_line()->disparity(100.0), 0.12 * (100.0 - 59.5), 0.3);
  EXPECT_GE(lifter.ground_line()->rows, 40);
}

TEST(UDisparity, ObstaclesAreThePersonAndTheWallNotTheFloor) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> disp = s.disparity_image();
  UDisparityLifter lifter(scene_params());
  const auto& obstacles =
      lifter.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_EQ(obstacles.size(), 2u);
  // Most pixels first: the wall, then the person.
  EXPECT_NEAR(obstacles[0].position.z(), 8.0, 1e-3);
  const moth::LiftResult& person = obstacles[1];
  EXPECT_NEAR(person.position.z(), 4.0, 1e-3);
  EXPECT_NEAR(person.position.x(), 0.0, 0.03);
  EXPECT_NEAR(person.box.size.x(), 0.5, 0.06);
  EXPECT_NEAR(person.box.centre.y() - 0.5 * person.box.size.y(), -0.8, 0.03);  // head
  EXPECT_NEAR(person.box.centre.y() + 0.5 * person.box.size.y(), 1.0, 0.15);   // feet, floor cut
  EXPECT_NEAR(person.box.size.z(), 0.0, 1e-3);
  // Without the floor line the floor at the wall's foot joins the wall's segment.
  UDisparityParams no_floor = scene_params();
  no_floor.ground.enabled = false;
  UDisparityLifter raw(no_floor);
  const auto& merged = raw.obstacles(DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_FALSE(merged.empty());
  EXPECT_GT(merged[0].box.size.z(), 0.3);
  EXPECT_LT(obstacles[0].box.size.z(), 1e-3);
}

TEST(UDisparity, BoxRestrictedLiftIsThePersonFromDepthOrDisparity) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> depth = s.depth_image(), disp = s.disparity_image();
  UDisparityParams p = scene_params();
  p.depth_rig = s.rig;
  UDisparityLifter lifter(p);
  // A detector's box around the person with background on both sides and the floor below.
  const Box2 box = Box2::from_corners(60, 25, 100, 105);
  const auto a = lifter.lift(box, DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->position.z(), 4.0, 1e-3);
  EXPECT_NEAR(a->box.size.x(), 0.5, 0.06);
  EXPECT_NEAR(a->box.size.z(), 0.0, 1e-3);
  const auto b = lifter.lift(box, DepthOrDisparity::depth(depth.view()), s.camera());
  ASSERT_TRUE(b);
  EXPECT_NEAR((a->position - b->position).norm(), 0.0, 1e-4);
  EXPECT_EQ(a->pixels_used, b->pixels_used);
  // The whole-image mode picks the segment with most pixels in the box: the same person.
  UDisparityParams whole = p;
  whole.restrict_to_box = false;
  UDisparityLifter w(whole);
  const Box2 tight = Box2::from_corners(66, 27, 93, 100);
  const auto c = w.lift(tight, DepthOrDisparity::disparity(disp.view(), s.rig), s.camera());
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->position.z(), 4.0, 1e-3);
}

TEST(UDisparity, BadInputGivesTheEmptyResultOrThrows) {
  const moth::test::LiftScene s = person_scene();
  const Image<float> depth = s.depth_image(), disp = s.disparity_image();
  UDisparityLifter lifter(scene_params());
  const DepthOrDisparity range = DepthOrDisparity::disparity(disp.view(), s.rig);
  EXPECT_FALSE(lifter.lift(Box2::from_corners(200, 10, 220, 30), range, s.camera()));  // outside
  EXPECT_FALSE(lifter.lift(Box2::from_corners(5.2, 5.2, 5.8, 9), range, s.camera()));  // no centre
  // No valid disparity: zero, negative and NaN are skipped.
  Image<float> bad(160, 120, 0.0f);
  for (int u = 0; u < 160; ++u) bad(u, 3) = -1.0f, bad(u, 4) = kNaN;
  EXPECT_FALSE(lifter.lift(Box2::from_corners(0, 0, 159, 119),
                           DepthOrDisparity::disparity(bad.view(), s.rig), s.camera()));
  EXPECT_TRUE(lifter.obstacles(DepthOrDisparity::disparity(bad.view(), s.rig), s.camera()).empty());
  // A depth image without depth_rig, and mismatched sizes.
  EXPECT_THROW((void)lifter.lift(Box2::from_corners(60, 25, 100, 105),
                                 DepthOrDisparity::depth(depth.view()), s.camera()),
               moth::InvalidArgument);
  Image<float> small(80, 120, 1.0f);
  EXPECT_THROW((void)lifter.lift(Box2::from_corners(0, 0, 5, 5),
                                 DepthOrDisparity::disparity(small.view(), s.rig), s.camera()),
               moth::InvalidArgument);
  EXPECT_THROW((void)lifter.obstacles(DepthOrDisparity::disparity(small.view(), s.rig), s.camera()),
               moth::InvalidArgument);
}

TEST(UDisparity, InvalidParametersThrow) {
  UDisparityParams p;
  p.bin_width = 0.0;
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
  p = {};
  p.ground.min_camera_height = 1.0, p.ground.max_camera_height = 0.5;
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
  p = {};
  p.depth_rig = moth::StereoRig{-0.1, 500.0};
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
  p = {};
  p.max_disparity = 8192.0, p.bin_width = 0.01;
  EXPECT_THROW(UDisparityLifter{p}, moth::InvalidArgument);
}

// The segments computed the plain way from the lifter's own U-disparity map and floor line
// (both checked elsewhere): cells over the height threshold, 8-connected by a flood fill,
// each segment's pixels in raster order, back-projected, medians by sorting.
struct ReferenceSegment {
  std::vector<std::int32_t> pixels;
  std::vector<Eigen::Vector3f> points;
  int in_box = 0;
};

float sorted_median(std::vector<float> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<ReferenceSegment> reference_segments(const UDisparityLifter& lifter,
                                                 const Image<float>& disp,
                                                 const moth::StereoRig& rig,
                                                 const moth::PinholeCamera& cam,
                                                 const moth::PixelRect& box) {
  const UDisparityParams& p = lifter.params();
  const moth::UDisparityMap map = lifter.u_disparity();
  const int bins = map.bins, cols = map.columns;
  const auto& line = lifter.ground_line();
  const float inv_bin = static_cast<float>(1.0 / p.bin_width);
  const float max_d = static_cast<float>(p.max_disparity);
  const float tol = static_cast<float>(p.ground.tolerance);
  std::vector<int> label(static_cast<std::size_t>(bins) * cols, -1);
  const auto over = [&](int b, int i) {
    const double d = (b + 0.5) * p.bin_width;
    const double t = std::ceil(std::max<double>(p.min_count, p.min_height * d / rig.baseline));
    return map.at(b, map.u0 + i) >= static_cast<std::int32_t>(t);
  };
  int nseg = 0;
  for (int b = 0; b < bins; ++b) {
    for (int i = 0; i < cols; ++i) {
      if (label[b * cols + i] >= 0 || !over(b, i)) continue;
      std::vector<std::pair<int, int>> todo{{b, i}};
      label[b * cols + i] = nseg;
      while (!todo.empty()) {
        const auto [cb, ci] = todo.back();
        todo.pop_back();
        for (int nb = cb - 1; nb <= cb + 1; ++nb) {
          for (int ni = ci - 1; ni <= ci + 1; ++ni) {
            if (nb < 0 || nb >= bins || ni < 0 || ni >= cols) continue;
            if (label[nb * cols + ni] >= 0 || !over(nb, ni)) continue;
            label[nb * cols + ni] = nseg;
            todo.push_back({nb, ni});
          }
        }
      }
      ++nseg;
    }
  }
  std::vector<ReferenceSegment> segs(static_cast<std::size_t>(nseg));
  const float fb = static_cast<float>(rig.fb());
  for (int v = box.v0; v <= box.v1; ++v) {
    const float floor_d = line ? static_cast<float>(line->disparity(v)) : -1e30f;
    for (int i = 0; i < cols; ++i) {
      const int u = map.u0 + i;
      const float raw = disp(u, v);
      if (!(raw > 0.0f) || !(raw < max_d) || std::abs(raw - floor_d) <= tol) continue;
      const int b = std::min(static_cast<int>(raw * inv_bin), bins - 1);
      const int s = label[b * cols + i];
      if (s < 0) continue;
      const Eigen::Vector3f ray = cam.ray(u, v);
      const float z = fb / raw, sc = z / ray.z();
      segs[s].pixels.push_back(v * disp.width() + u);
      segs[s].points.emplace_back(ray.x() * sc, ray.y() * sc, z);
    }
  }
  std::vector<ReferenceSegment> kept;
  for (ReferenceSegment& r : segs) {
    if (r.pixels.size() >= static_cast<std::size_t>(p.min_pixels)) kept.push_back(std::move(r));
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [](const auto& a, const auto& b) { return a.pixels.size() > b.pixels.size(); });
  return kept;
}

void expect_matches(const moth::LiftResult& r, const ReferenceSegment& ref, bool with_pixels) {
  ASSERT_EQ(r.pixels_used, static_cast<int>(ref.pixels.size()));
  // The spread: the shared SoA summary of the reference points in the same order, bit for bit.
  std::vector<float> xs, ys, zs;
  for (const Eigen::Vector3f& q : ref.points)
    xs.push_back(q.x()), ys.push_back(q.y()), zs.push_back(q.z());
  moth::detail::OrderStatistics select;
  moth::LiftResult summary;
  moth::detail::summarise_soa(xs.data(), ys.data(), zs.data(), xs.size(), select, summary);
  EXPECT_EQ(r.spread, summary.spread);
  if (with_pixels) {
    ASSERT_EQ(r.pixels, ref.pixels);
    ASSERT_EQ(r.points.size(), ref.points.size());
    for (std::size_t i = 0; i < ref.points.size(); ++i) ASSERT_EQ(r.points[i], ref.points[i]) << i;
  } else {
    EXPECT_TRUE(r.points.empty());
    EXPECT_TRUE(r.pixels.empty());
  }
  Eigen::Vector3f lo = ref.points.front(), hi = lo;
  for (const Eigen::Vector3f& q : ref.points) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const Eigen::Vector3d l = lo.cast<double>(), h = hi.cast<double>();
  for (int a = 0; a < 3; ++a) {
    std::vector<float> axis;
    for (const Eigen::Vector3f& q : ref.points) axis.push_back(q[a]);
    EXPECT_EQ(r.position[a], static_cast<double>(sorted_median(axis))) << "axis " << a;
    EXPECT_EQ(r.box.centre[a], 0.5 * (l[a] + h[a])) << "axis " << a;
    EXPECT_EQ(r.box.size[a], h[a] - l[a]) << "axis " << a;
  }
}

// A camera that offers only the `CameraModel` members (no `ray_row`): the ray-call path.
struct RaysOnly {
  const moth::PinholeCamera* cam;
  [[nodiscard]] int width() const { return cam->width(); }
  [[nodiscard]] int height() const { return cam->height(); }
  [[nodiscard]] Eigen::Vector3f ray(int u, int v) const { return cam->ray(u, v); }
  [[nodiscard]] std::optional<Eigen::Vector2f> project(const Eigen::Vector3f& p) const {
    return cam->project(p);
  }
};
static_assert(!moth::ExposesRayRows<RaysOnly>);
static_assert(moth::ExposesRayRows<moth::PinholeCamera>);

// The row-vectorised segment pass against the plain reference on random small scenes: random
// blobs, noise and dropouts, floor removal on and off, several bin widths; pixels, points,
// medians and extents are exact, with and without keep_pixels.
TEST(UDisparity, SegmentsMatchThePlainReferenceOnRandomScenes) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    moth::test::LiftScene s = moth::test::small_scene();
    const int blobs = 1 + trial % 4;
    for (int i = 0; i < blobs; ++i) {
      const double z = 2.0 + 5.0 * uni(rng), x = -1.5 + 3.0 * uni(rng);
      s.blobs.push_back({.z = z, .x0 = x - 0.3, .x1 = x + 0.3, .y0 = -0.9, .y1 = 1.0});
    }
    Image<float> disp = s.disparity_image();
    std::normal_distribution<float> noise(0.0f, 1.0f);
    for (int v = 0; v < disp.height(); ++v) {
      for (int u = 0; u < disp.width(); ++u) {
        const double x = uni(rng);
        disp(u, v) = x < 0.03 ? 0.0f : x < 0.04 ? kNaN : disp(u, v) * (1.0f + 0.01f * noise(rng));
      }
    }
    UDisparityParams p = scene_params();
    p.bin_width = trial % 3 == 0 ? 0.25 : trial % 3 == 1 ? 0.5 : 0.3;
    p.ground.enabled = trial % 2 == 0;
    const moth::PinholeCamera cam = s.camera();
    const DepthOrDisparity range = DepthOrDisparity::disparity(disp.view(), s.rig);
    const moth::PixelRect all{0, 0, disp.width() - 1, disp.height() - 1};
    for (const bool keep : {true, false}) {
      p.keep_pixels = keep;
      UDisparityLifter lifter(p);
      const std::vector<moth::LiftResult>& got = lifter.obstacles(range, cam);
      const std::vector<ReferenceSegment> want = reference_segments(lifter, disp, s.rig, cam, all);
      ASSERT_EQ(got.size(), want.size()) << "trial " << trial;
      ASSERT_FALSE(got.empty()) << "trial " << trial;
      for (std::size_t k = 0; k < got.size(); ++k) {
        SCOPED_TRACE(testing::Message() << "trial " << trial << " segment " << k);
        expect_matches(got[k], want[k], keep);
      }
      // A camera seen through `ray` only (no `ray_row`) takes the other pass-3 path.
      UDisparityLifter by_ray(p);
      const std::vector<moth::LiftResult>& other = by_ray.obstacles(range, RaysOnly{&cam});
      ASSERT_EQ(other.size(), want.size()) << "trial " << trial;
      for (std::size_t k = 0; k < other.size(); ++k) {
        SCOPED_TRACE(testing::Message() << "trial " << trial << " segment " << k << ", rays only");
        expect_matches(other[k], want[k], keep);
      }
    }
    // YOLO & U-disparity of a random box: the box's biggest segment.
    const double u0 = 140.0 * uni(rng), v0 = 100.0 * uni(rng);
    const Box2 box =
        Box2::from_corners(u0, v0, u0 + 10.0 + 60.0 * uni(rng), v0 + 20.0 + 60.0 * uni(rng));
    p.keep_pixels = true;
    UDisparityLifter lifter(p);
    const auto lifted = lifter.lift(box, range, cam);
    const moth::PixelRect r = moth::clip_box(box, disp.width(), disp.height());
    const std::vector<ReferenceSegment> want = reference_segments(lifter, disp, s.rig, cam, r);
    ASSERT_EQ(lifted.has_value(), !want.empty()) << "trial " << trial;
    if (lifted) {
      SCOPED_TRACE(testing::Message() << "trial " << trial << " box");
      expect_matches(*lifted, want.front(), true);
    }
  }
}

// The row kernels' lanes against their plain loops, bit for bit, on random rows (every width
// from 1 to 70, so every tail length; invalid, out-of-range and floor disparities; rays with
// z ≤ 0 or NaN).
TEST(UDisparity, RowKernelsMatchTheirPlainLoops) {
#ifdef MOTH_SIMD_AVX2
  if (!moth::simd_isa_available(moth::SimdIsa::kAvx2)) GTEST_SKIP() << "no AVX2 on this processor";
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  const std::uint16_t skip = 40;
  for (std::size_t n = 1; n <= 70; ++n) {
    std::vector<float> d(n), xyz(3 * n);
    std::vector<std::int32_t> labels((skip + 1u) * n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      const float x = uni(rng);
      d[i] = x < 0.1f    ? 0.0f
             : x < 0.15f ? kNaN
             : x < 0.2f  ? -2.0f
             : x < 0.25f ? 45.0f
                         : 39.9f * uni(rng);
      xyz[3 * i] = uni(rng) - 0.5f, xyz[3 * i + 1] = uni(rng) - 0.5f;
      const float r = uni(rng);
      xyz[3 * i + 2] = r < 0.05f ? 0.0f : r < 0.08f ? kNaN : 0.5f + r;
    }
    for (std::size_t c = 0; c < skip * n; ++c)
      labels[c] = uni(rng) < 0.3f ? -1 : static_cast<std::int32_t>(c % 3);
    if (n % 3 == 0)
      std::fill(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(n, 16)),
                0.0f);
    std::vector<std::uint16_t> b0(n), b1(n);
    moth::detail::bin_row_plain(d.data(), n, 1.0f, 40.0f, 20.0f, 0.5f, skip, b0.data());
    moth::detail::bin_row_avx2(d.data(), n, 1.0f, 40.0f, 20.0f, 0.5f, skip, b1.data());
    ASSERT_EQ(b0, b1) << "n " << n;
    // The one-pass kernel: lanes against the plain loop, straight into three segments' regions
    // (points and pixel indices kept, a box's columns counted), once with the labels as drawn
    // (groups mixing segments) and once with every labelled cell in segment 1 (whole groups).
    std::size_t k0 = 0;
    for (int single = 0; single < 2; ++single) {
      std::vector<std::int32_t> lab = labels;
      if (single == 1) {
        for (std::int32_t& l : lab) l = l >= 0 ? 1 : -1;
      }
      const std::size_t cap = n + 8;  // a segment's region: at most n pixels, 8 spare
      struct Out {
        std::vector<float> x, y, z, pts[3];
        std::vector<std::int32_t> pix[3], in_box;
        std::vector<std::size_t> fill, offsets;
        float* pts_ptr[3];
        std::int32_t* pix_ptr[3];
      } out[2];
      for (Out& o : out) {
        o.x.assign(3 * cap, 0.0f), o.y.assign(3 * cap, 0.0f), o.z.assign(3 * cap, 0.0f);
        o.offsets = {0, cap, 2 * cap};
        o.fill = o.offsets;
        o.in_box.assign(3, 0);
        for (int t = 0; t < 3; ++t) {
          o.pts[t].assign(3 * cap, 0.0f), o.pix[t].assign(cap, 0);
          o.pts_ptr[t] = o.pts[t].data(), o.pix_ptr[t] = o.pix[t].data();
        }
      }
      const auto sink = [&](Out& o) {
        return moth::detail::SegmentSink{o.x.data(),
                                         o.y.data(),
                                         o.z.data(),
                                         o.fill.data(),
                                         o.offsets.data(),
                                         o.pts_ptr,
                                         o.pix_ptr,
                                         1000,
                                         o.in_box.data(),
                                         3,
                                         static_cast<std::int32_t>(n / 2)};
      };
      moth::detail::segment_scatter_plain(b0.data(), n, lab.data(), d.data(), xyz.data(), 63.0f,
                                          sink(out[0]));
      moth::detail::segment_scatter_avx2(b0.data(), n, skip, lab.data(), d.data(), xyz.data(),
                                         63.0f, sink(out[1]));
      ASSERT_EQ(out[0].fill, out[1].fill) << "n " << n;
      ASSERT_EQ(out[0].in_box, out[1].in_box) << "n " << n;
      std::size_t total = 0;
      for (std::size_t t = 0; t < 3; ++t) {
        const std::size_t o0 = out[0].offsets[t], m = out[0].fill[t] - o0;
        total += m;
        for (std::size_t k = o0; k < o0 + m; ++k) {
          ASSERT_EQ(std::bit_cast<std::uint32_t>(out[0].x[k]),
                    std::bit_cast<std::uint32_t>(out[1].x[k]));
          ASSERT_EQ(std::bit_cast<std::uint32_t>(out[0].y[k]),
                    std::bit_cast<std::uint32_t>(out[1].y[k]));
          ASSERT_EQ(std::bit_cast<std::uint32_t>(out[0].z[k]),
                    std::bit_cast<std::uint32_t>(out[1].z[k]));
        }
        for (std::size_t k = 0; k < m; ++k) {
          ASSERT_EQ(out[0].pix[t][k], out[1].pix[t][k]) << "n " << n << " segment " << t;
          for (std::size_t a = 0; a < 3; ++a) {
            ASSERT_EQ(std::bit_cast<std::uint32_t>(out[0].pts[t][3 * k + a]),
                      std::bit_cast<std::uint32_t>(out[1].pts[t][3 * k + a]));
          }
          // The kept points are the SoA points interleaved.
          ASSERT_EQ(std::bit_cast<std::uint32_t>(out[0].pts[t][3 * k]),
                    std::bit_cast<std::uint32_t>(out[0].x[o0 + k]));
        }
      }
      if (single == 0) k0 = total;
    }
    // The pixels stored are those of the definition: a segment's cell and a ray (z > 0).
    std::size_t expected = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool seg = labels[static_cast<std::size_t>(b0[i]) * n + i] >= 0;
      expected += seg && xyz[3 * i + 2] > 0.0f ? 1 : 0;
    }
    ASSERT_EQ(k0, expected) << "n " << n;
  }
#else
  GTEST_SKIP() << "no AVX2 path in this build";
#endif
}

// The large-input sample of median_sampled (kLargeSample = 2048 values from kLargeSampled =
// 65536 on: whole-image segments) against sorting, including a sorted order, a period equal to
// its step, and 100 at every sampled index (the bracket misses: the exact fallback answers).
TEST(UDisparity, LargeSampleMedianEqualsTheSortedMedian) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  moth::detail::OrderStatistics select;
  for (const std::size_t n : {std::size_t{65535}, std::size_t{65536}, std::size_t{70001}}) {
    for (int kind = 0; kind < 5; ++kind) {
      std::vector<float> v(n);
      const std::size_t step = n / 2048;
      std::vector<bool> sampled(n, false);
      for (std::size_t i = 0; i < 2048; ++i)
        sampled[moth::detail::OrderStatistics::sample_index(i, step)] = true;
      for (std::size_t i = 0; i < n; ++i) {
        v[i] = kind == 0   ? 7.0f + 0.07f * (uni(rng) - 0.5f)
               : kind == 1 ? static_cast<float>(i) * 0.001f
               : kind == 2 ? (i % step == step / 2 ? 100.0f : 1.0f + uni(rng))
               : kind == 3 ? (sampled[i] ? 100.0f : 1.0f + uni(rng))
                           : std::round(uni(rng) * 5.0f) * 0.25f;
      }
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      EXPECT_EQ(select.median_sampled(v.data(), n, *lo, *hi), sorted_median(v))
          << "n " << n << " kind " << kind;
    }
  }
}

static_assert(moth::Lifter<UDisparityLifter, moth::PinholeCamera>);

}  // namespace
