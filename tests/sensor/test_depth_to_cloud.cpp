// DepthToCloud against the simulator: noiseless HoloLens 2 long-throw (radial range) and
// Kinect-like (z-depth) frames of a furnished room; and against a per-pixel reference on random
// images (every invalid kind, random parameters, both pixel types and encodings).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <algorithm>
#include <tuple>
#include <type_traits>
#include <vector>

#include "moth/sensor.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/rig.hpp"
#include "moth/sim/scenarios.hpp"

namespace {

using moth::DepthCloud;
using moth::DepthEncoding;
using moth::DepthToCloud;
using moth::DepthToCloudParams;
using moth::Image;
using moth::PinholeCamera;
using moth::PinholeIntrinsics;
using moth::Rigid3d;
using Eigen::Vector3d;
using Eigen::Vector3f;
namespace sim = moth::sim;

sim::World room() {
  sim::World w;
  sim::add_room(w, sim::RoomParams{});
  w.add_static(moth::Box3{Vector3d(4.0, 3.0, 0.5), Vector3d(1.0, 1.0, 1.0), 0.3});
  w.add_static(sim::Sphere{Vector3d(3.5, 1.8, 1.2), 0.4});
  return w;
}

const Rigid3d kPose = sim::look_at(Vector3d(1.0, 1.5, 1.6), Vector3d(5.0, 3.0, 0.8));

PinholeCamera pinhole_of(const sim::DepthCameraParams& p) {
  PinholeIntrinsics k;
  k.width = p.width, k.height = p.height, k.fx = p.fx, k.fy = p.fy, k.cx = p.cx, k.cy = p.cy;
  return PinholeCamera(k);
}
DepthEncoding encoding_of(const sim::DepthCameraParams& p) {
  return p.kind == sim::DepthKind::kRadial ? DepthEncoding::kRadial : DepthEncoding::kZ;
}

struct Case {
  const char* name;
  sim::DepthCameraParams camera;
};
std::vector<Case> cases() {
  return {{"long_throw", sim::hololens2_long_throw().noiseless()}, {"kinect", sim::kinect_like().noiseless()}};
}

sim::DepthFrame render(const sim::DepthCameraParams& p, const sim::World& w, const Rigid3d& pose) {
  sim::Rng rng(3);
  return sim::DepthCamera(p).render(w, pose, moth::Timestamp::from_seconds(0.0), rng);
}

DepthToCloudParams plain_params(const sim::DepthCameraParams& p) {
  DepthToCloudParams q;
  q.encoding = encoding_of(p);
  q.min_depth = 0.05f;
  q.max_depth = 20.0f;
  q.cluster = false;
  return q;
}

void expect_counts_add_up(const DepthCloud& c) {
  EXPECT_EQ(c.pixels, c.invalid + c.out_of_range + c.no_ray + c.clustered_out + c.kept);
}

TEST(DepthToCloud, PointsAreTheSimulatorsBackProjections) {
  const sim::World w = room();
  for (const Case& tc : cases()) {
    SCOPED_TRACE(tc.name);
    const sim::DepthCamera simcam(tc.camera);
    const sim::DepthFrame f = render(tc.camera, w, kPose);
    DepthToCloud stage(pinhole_of(tc.camera), plain_params(tc.camera));
    const DepthCloud c = stage(f.depth.view(), kPose);
    expect_counts_add_up(c);
    EXPECT_EQ(c.no_ray + c.out_of_range + c.clustered_out, 0);
    EXPECT_TRUE(c.origin.isApprox(kPose.translation().cast<float>()));
    std::size_t n = 0;
    const sim::Scene scene = w.snapshot(moth::Timestamp::from_seconds(0.0));
    for (int v = 0; v < tc.camera.height; ++v) {
      for (int u = 0; u < tc.camera.width; ++u) {
        if (!(f.depth(u, v) > 0.0f)) continue;
        ASSERT_LT(n, c.points.size());
        const Vector3d expected = kPose * simcam.back_project(u, v, f.depth(u, v));
        ASSERT_LE((c.points[n].cast<double>() - expected).norm(), 1e-4) << u << "," << v;
        ++n;
      }
    }
    EXPECT_EQ(n, c.points.size());
    EXPECT_GT(n, std::size_t(tc.camera.width * tc.camera.height * 4 / 10));
    // And every point is on a surface: casting towards it hits at its distance.
    for (std::size_t i = 0; i < c.points.size(); i += 97) {
      const Vector3d d = c.points[i].cast<double>() - kPose.translation();
      const auto hit = scene.cast(kPose.translation(), d.normalized(), 50.0);
      ASSERT_TRUE(hit.has_value());
      ASSERT_NEAR(hit->distance, d.norm(), 1e-4);
    }
  }
}

TEST(DepthToCloud, WorldTransformIsApplied) {
  const sim::World w = room();
  for (const Case& tc : cases()) {
    SCOPED_TRACE(tc.name);
    const sim::DepthFrame f = render(tc.camera, w, kPose);
    DepthToCloud stage(pinhole_of(tc.camera), plain_params(tc.camera));
    const DepthCloud world = stage(f.depth.view(), kPose);
    const DepthCloud sensor = stage(f.depth.view(), Rigid3d::Identity());
    ASSERT_EQ(world.points.size(), sensor.points.size());
    for (std::size_t i = 0; i < world.points.size(); ++i) {
      ASSERT_LE((world.points[i].cast<double>() - kPose * sensor.points[i].cast<double>()).norm(), 1e-4);
    }
  }
}

TEST(DepthToCloud, RangeLimitsApplyToTheDecodedValue) {
  const sim::World w = room();
  for (const Case& tc : cases()) {
    SCOPED_TRACE(tc.name);
    const sim::DepthFrame f = render(tc.camera, w, kPose);
    DepthToCloudParams p = plain_params(tc.camera);
    p.min_depth = 1.5f;
    p.max_depth = 3.0f;
    DepthToCloud stage(pinhole_of(tc.camera), p);
    const DepthCloud c = stage(f.depth.view(), Rigid3d::Identity());
    int outside = 0, invalid = 0;
    for (int v = 0; v < tc.camera.height; ++v) {
      for (int u = 0; u < tc.camera.width; ++u) {
        const float d = f.depth(u, v);
        invalid += !(d > 0.0f);
        outside += d > 0.0f && (d < 1.5f || d > 3.0f);
      }
    }
    EXPECT_EQ(c.invalid, invalid);
    EXPECT_EQ(c.out_of_range, outside);
    EXPECT_GT(outside, 1000);
    expect_counts_add_up(c);
    for (const Vector3f& q : c.points) {
      const float value = p.encoding == DepthEncoding::kRadial ? q.norm() : q.z();
      ASSERT_GE(value, 1.5f - 1e-4f);
      ASSERT_LE(value, 3.0f + 1e-4f);
    }
  }
}

TEST(DepthToCloud, DownsamplingKeepsOneCentroidPerVoxel) {
  const sim::World w = room();
  for (const Case& tc : cases()) {
    SCOPED_TRACE(tc.name);
    const sim::DepthFrame f = render(tc.camera, w, kPose);
    DepthToCloudParams p = plain_params(tc.camera);
    DepthToCloud full(pinhole_of(tc.camera), p);
    p.downsample_voxel = 0.1f;
    DepthToCloud down(pinhole_of(tc.camera), p);
    const DepthCloud a = full(f.depth.view(), kPose), b = down(f.depth.view(), kPose);
    using Key = std::tuple<int, int, int>;
    auto key = [](const Vector3f& q) {
      const float inv = 1.0f / 0.1f;
      return Key{int(std::floor(q.x() * inv)), int(std::floor(q.y() * inv)), int(std::floor(q.z() * inv))};
    };
    std::map<Key, std::pair<Eigen::Vector3d, int>> voxels;
    for (const Vector3f& q : a.points) {
      auto& [sum, n] = voxels.try_emplace(key(q), Eigen::Vector3d::Zero(), 0).first->second;
      sum += q.cast<double>(), ++n;
    }
    EXPECT_EQ(b.points.size(), voxels.size());
    EXPECT_LT(b.points.size(), a.points.size() / 5);
    EXPECT_EQ(b.kept, a.kept);
    std::set<Key> seen;
    for (const Vector3f& c : b.points) {
      // The centroid of a voxel's points lies inside the voxel (within float rounding).
      Key k = key(c);
      auto it = voxels.find(k);
      if (it == voxels.end()) {  // on a face: find the voxel whose mean it is
        for (auto& [kk, val] : voxels) {
          if ((val.first / val.second - c.cast<double>()).norm() < 1e-5) k = kk, it = voxels.find(kk);
        }
      }
      ASSERT_NE(it, voxels.end());
      const Eigen::Vector3d mean = it->second.first / it->second.second;
      ASSERT_LE((mean - c.cast<double>()).norm(), 1e-5);
      const Eigen::Vector3d lo(std::get<0>(k) * 0.1, std::get<1>(k) * 0.1, std::get<2>(k) * 0.1);
      ASSERT_TRUE(((c.cast<double>() - lo).array() >= -1e-5).all() && ((c.cast<double>() - lo).array() <= 0.1 + 1e-5).all());
      ASSERT_TRUE(seen.insert(k).second) << "two points in one voxel";
    }
  }
}

TEST(DepthToCloud, ClusteringDropsFlyingPixelSpecks) {
  const sim::World w = room();
  for (const Case& tc : cases()) {
    SCOPED_TRACE(tc.name);
    sim::DepthFrame f = render(tc.camera, w, kPose);
    DepthToCloudParams p = plain_params(tc.camera);
    p.cluster = true;
    DepthToCloud on(pinhole_of(tc.camera), p);
    const DepthCloud base = on(f.depth.view(), kPose);  // the scene's own small clusters (grazing edges)
    // 60 isolated specks, 0.5 m in front of the surface behind them.
    std::vector<std::pair<int, int>> specks;
    for (int k = 0; k < 60; ++k) {
      const int u = 10 + (k * 37) % (tc.camera.width - 20), v = 10 + (k * 53) % (tc.camera.height - 20);
      if (f.depth(u, v) > 1.0f) {
        f.depth(u, v) -= 0.5f;
        specks.push_back({u, v});
      }
    }
    ASSERT_GT(specks.size(), 20u);
    p.cluster = false;
    DepthToCloud off(pinhole_of(tc.camera), p);
    const DepthCloud a = off(f.depth.view(), kPose), b = on(f.depth.view(), kPose);
    expect_counts_add_up(b);
    EXPECT_EQ(b.clustered_out, base.clustered_out + static_cast<int>(specks.size()));
    EXPECT_EQ(b.points.size() + specks.size(), base.points.size());
    EXPECT_EQ(a.points.size(), b.points.size() + std::size_t(b.clustered_out));
    const sim::DepthCamera simcam(tc.camera);
    for (auto [u, v] : specks) {
      EXPECT_EQ(on.labels()(u, v), 0);
      const Vector3f speck = (kPose * simcam.back_project(u, v, f.depth(u, v))).cast<float>();
      for (const Vector3f& q : b.points) ASSERT_GT((q - speck).norm(), 1e-3f);
    }
  }
}

TEST(DepthToCloud, NoReturnDirectionsAreWorldFrameRays) {
  sim::World w;
  w.add_static(sim::Plane{Vector3d::Zero(), Vector3d::UnitZ()});  // only a floor: the upper half sees nothing
  const sim::DepthCameraParams cp = sim::hololens2_long_throw().noiseless();
  const Rigid3d pose = sim::look_at(Vector3d(0, 0, 1.5), Vector3d(5, 0, 1.5));
  const sim::DepthFrame f = render(cp, w, pose);
  DepthToCloudParams p = plain_params(cp);
  p.no_return_stride = 4;
  const PinholeCamera cam = pinhole_of(cp);
  DepthToCloud stage(cam, p);
  const DepthCloud c = stage(f.depth.view(), pose);
  std::size_t expected = 0;
  for (int v = 0; v < cp.height; v += 4) {
    for (int u = 0; u < cp.width; u += 4) {
      if (f.depth(u, v) > 0.0f) continue;
      ASSERT_LT(expected, c.no_return_directions.size());
      const Vector3f d = c.no_return_directions[expected++];
      EXPECT_NEAR(d.norm(), 1.0f, 1e-5f);
      EXPECT_LE((d - pose.linear().cast<float>() * cam.ray(u, v)).norm(), 1e-5f);
      EXPECT_GT(d.z(), -0.25f - 1e-3f);  // up, level, or at floor beyond max_range = 6 m from 1.5 m high
    }
  }
  EXPECT_EQ(c.no_return_directions.size(), expected);
  EXPECT_GT(expected, 1000u);
}

TEST(DepthToCloud, Uint16MillimetresMatchFloatMetres) {
  const sim::World w = room();
  const sim::DepthCameraParams cp = sim::kinect_like().noiseless();
  const sim::DepthFrame f = render(cp, w, kPose);
  Image<std::uint16_t> mm(cp.width, cp.height);
  Image<float> rounded(cp.width, cp.height);
  for (int v = 0; v < cp.height; ++v) {
    for (int u = 0; u < cp.width; ++u) {
      mm(u, v) = static_cast<std::uint16_t>(std::lround(f.depth(u, v) * 1000.0f));
      rounded(u, v) = static_cast<float>(mm(u, v)) * 0.001f;
    }
  }
  DepthToCloudParams p = plain_params(cp);
  p.cluster = true;
  p.downsample_voxel = 0.05f;
  DepthToCloud stage(pinhole_of(cp), p);
  const DepthCloud a = stage(mm.view(), kPose), b = stage(rounded.view(), kPose);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_LE((a.points[i] - b.points[i]).norm(), 1e-5f);
}

TEST(DepthToCloud, RayMapCameraGivesThePinholesCloud) {
  const sim::World w = room();
  const sim::DepthCameraParams cp = sim::hololens2_long_throw().noiseless();
  const sim::DepthFrame f = render(cp, w, kPose);
  const PinholeCamera pin = pinhole_of(cp);
  std::vector<Eigen::Vector2f> table;
  for (int v = 0; v < cp.height; ++v)
    for (int u = 0; u < cp.width; ++u) table.emplace_back(pin.ray(u, v).x() / pin.ray(u, v).z(), pin.ray(u, v).y() / pin.ray(u, v).z());
  for (int u = 0; u < cp.width; ++u) table[std::size_t(u)] = Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN());
  DepthToCloudParams p = plain_params(cp);
  p.cluster = true;
  DepthToCloud a(pin, p);
  DepthToCloud b(moth::RayMapCamera(cp.width, cp.height, table), p);
  const DepthCloud ca = a(f.depth.view(), kPose), cb = b(f.depth.view(), kPose);
  EXPECT_EQ(cb.no_ray, cp.width - (ca.invalid - cb.invalid));  // the unmapped top row
  EXPECT_EQ(cb.points.size() + std::size_t(cb.no_ray), ca.points.size());
  expect_counts_add_up(cb);
}

TEST(DepthToCloud, RejectsBadInput) {
  const sim::DepthCameraParams cp = sim::hololens2_long_throw().noiseless();
  DepthToCloud stage(pinhole_of(cp), plain_params(cp));
  DepthCloud out;
  // Wrong size: both sizes named.
  const Image<float> small(100, 50, 1.0f);
  try {
    stage.convert(small.view(), kPose, out);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("100x50"), std::string::npos) << what;
    EXPECT_NE(what.find("320x288"), std::string::npos) << what;
  }
  const Image<float> ok(320, 288, 2.0f);
  Rigid3d bad = kPose;
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(stage.convert(ok.view(), bad, out), moth::InvalidArgument);
  Rigid3d scaled = kPose;
  scaled.linear() *= 2.0;
  EXPECT_THROW(stage.convert(ok.view(), scaled, out), moth::InvalidArgument);
  DepthToCloudParams p = plain_params(cp);
  p.max_depth = 0.01f;
  EXPECT_THROW(DepthToCloud(pinhole_of(cp), p), moth::InvalidArgument);
  p = plain_params(cp);
  p.downsample_voxel = -1.0f;
  EXPECT_THROW(DepthToCloud(pinhole_of(cp), p), moth::InvalidArgument);
}

TEST(DepthToCloud, MillimetresFedAsMetresAreCaught) {
  const sim::World w = room();
  const sim::DepthCameraParams cp = sim::hololens2_long_throw().noiseless();
  const sim::DepthFrame f = render(cp, w, kPose);
  Image<float> mm(cp.width, cp.height);
  Image<std::uint16_t> mm16(cp.width, cp.height);
  for (int v = 0; v < cp.height; ++v) {
    for (int u = 0; u < cp.width; ++u) {
      mm(u, v) = f.depth(u, v) * 1000.0f;
      mm16(u, v) = static_cast<std::uint16_t>(std::lround(f.depth(u, v) * 1000.0f));
    }
  }
  DepthToCloudParams p;  // defaults: max_depth 6 m, float_scale 1, depth_scale 0.001
  p.encoding = encoding_of(cp);
  DepthToCloud stage(pinhole_of(cp), p);
  DepthCloud out;
  out.pixels = -7;  // unchanged when it throws
  try {
    stage.convert(mm.view(), kPose, out);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("millimetres"), std::string::npos) << what;
    EXPECT_NE(what.find("float_scale = 0.001"), std::string::npos) << what;
  }
  EXPECT_EQ(out.pixels, -7);
  EXPECT_NO_THROW(stage.convert(mm16.view(), kPose, out));  // uint16 mm with depth_scale 0.001 is right
  EXPECT_GT(out.points.size(), 1000u);
  p.depth_scale = 1.0;
  DepthToCloud wrong(pinhole_of(cp), p);
  try {
    wrong.convert(mm16.view(), kPose, out);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("depth_scale = 0.001"), std::string::npos) << e.what();
  }
  // Fewer than 100 valid pixels: no guess, no throw.
  Image<float> few(cp.width, cp.height, 0.0f);
  for (int u = 0; u < 50; ++u) few(u, 10) = 3000.0f;
  EXPECT_NO_THROW(stage.convert(few.view(), kPose, out));
  EXPECT_EQ(out.out_of_range, 50);
}

TEST(DepthToCloud, EmptyAndAllInvalidImagesGiveEmptyClouds) {
  const sim::DepthCameraParams cp = sim::hololens2_long_throw().noiseless();
  DepthToCloudParams p = plain_params(cp);
  p.cluster = true;
  p.downsample_voxel = 0.1f;
  p.no_return_stride = 0;
  DepthToCloud stage(pinhole_of(cp), p);
  DepthCloud out;
  out.points.resize(5);
  const Image<float> zeros(cp.width, cp.height, 0.0f);
  EXPECT_NO_THROW(stage.convert(zeros.view(), kPose, out));
  EXPECT_TRUE(out.points.empty());
  EXPECT_EQ(out.invalid, out.pixels);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  Image<float> junk(cp.width, cp.height, nan);
  for (int u = 0; u < cp.width; ++u) junk(u, 0) = inf, junk(u, 1) = -inf, junk(u, 2) = -1.0f;
  EXPECT_NO_THROW(stage.convert(junk.view(), kPose, out));
  EXPECT_TRUE(out.points.empty());
  EXPECT_EQ(out.invalid, cp.width * cp.height);
}

TEST(VoxelDownsample, MatchesBruteForceAndIsDeterministic) {
  std::vector<Vector3f> in;
  std::uint32_t s = 1;
  auto r = [&s] { s = s * 1664525u + 1013904223u; return float(s >> 8) / float(1 << 24); };
  for (int i = 0; i < 20000; ++i) in.emplace_back(4.0f * r() - 2.0f, 3.0f * r(), -1.0f + r());
  moth::Cloud3f out, again;
  moth::VoxelDownsampler ds;
  ds.downsample(in, 0.25f, out);
  ds.downsample(in, 0.25f, again);
  EXPECT_EQ(out, again);
  std::map<std::tuple<int, int, int>, int> first;
  for (const Vector3f& q : in) {
    first.try_emplace({int(std::floor(q.x() * 4.0f)), int(std::floor(q.y() * 4.0f)), int(std::floor(q.z() * 4.0f))},
                      int(first.size()));
  }
  EXPECT_EQ(out.size(), first.size());
  moth::Cloud3f once;
  moth::voxel_centroid_downsample(in, 0.25f, once);
  EXPECT_EQ(once, out);
  EXPECT_THROW(ds.downsample(in, 0.0f, out), moth::InvalidArgument);
  in.push_back(Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  EXPECT_THROW(ds.downsample(in, 0.25f, out), moth::InvalidArgument);
}

// ---- Per-pixel reference of the documented semantics (file comment of depth_to_cloud.hpp) ----

template <class Camera>
Vector3f direction_of(const Camera& cam, int u, int v, DepthEncoding e) {
  const Vector3f ray = cam.ray(u, v);
  if (!ray.allFinite() || !(ray.squaredNorm() > 0.5f)) return Vector3f::Zero();
  if (e == DepthEncoding::kRadial) return ray.normalized();
  return ray.z() > 1e-6f ? Vector3f(ray / ray.z()) : Vector3f::Zero();
}

// The world point with the same float operations as the stage, so that voxel keys agree exactly.
Vector3f to_world(const Eigen::Matrix3f& R, const Vector3f& t, const Vector3f& dir, float d) {
  const float x = dir.x() * d, y = dir.y() * d, z = dir.z() * d;
  return {R(0, 0) * x + R(0, 1) * y + R(0, 2) * z + t.x(), R(1, 0) * x + R(1, 1) * y + R(1, 2) * z + t.y(),
          R(2, 0) * x + R(2, 1) * y + R(2, 2) * z + t.z()};
}

template <class T, class Camera>
DepthCloud reference_convert(const Camera& cam, const DepthToCloudParams& p, const Image<T>& img, const Rigid3d& pose) {
  const int w = img.width(), h = img.height();
  const float scale = static_cast<float>(std::is_same_v<T, float> ? p.float_scale : p.depth_scale);
  const Eigen::Matrix3f R = pose.linear().cast<float>();
  const Vector3f t = pose.translation().cast<float>();
  auto valid = [](float d) { return d > 0.0f && std::isfinite(d); };
  DepthCloud out;
  out.origin = t;
  out.pixels = w * h;
  Image<float> metres(w, h, 0.0f);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float d = static_cast<float>(img(u, v)) * scale;
      if (!valid(d)) {
        ++out.invalid;
      } else if (d < p.min_depth || d > p.max_depth) {
        ++out.out_of_range;
      } else if (direction_of(cam, u, v, p.encoding).squaredNorm() == 0.0f) {
        ++out.no_ray;
      } else {
        metres(u, v) = d;
      }
    }
  }
  moth::DepthClusterer clusterer;
  const Image<std::int32_t>* labels = p.cluster ? &clusterer.label(metres.view(), p.clustering) : nullptr;
  if (labels != nullptr) out.clustered_out = static_cast<int>(clusterer.dropped_pixels());
  moth::Cloud3f points;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const bool keep = labels != nullptr ? (*labels)(u, v) > 0 : metres(u, v) > 0.0f;
      if (keep) points.push_back(to_world(R, t, direction_of(cam, u, v, p.encoding), metres(u, v)));
    }
  }
  out.kept = static_cast<int>(points.size());
  if (p.downsample_voxel > 0.0f) {
    const float inv = 1.0f / p.downsample_voxel;
    std::map<std::tuple<int, int, int>, std::size_t> index;
    std::vector<Eigen::Vector3d> sums;
    std::vector<int> counts;
    for (const Vector3f& q : points) {
      const auto key = std::make_tuple(int(std::floor(q.x() * inv)), int(std::floor(q.y() * inv)), int(std::floor(q.z() * inv)));
      const auto [it, added] = index.try_emplace(key, sums.size());
      if (added) sums.emplace_back(Eigen::Vector3d::Zero()), counts.push_back(0);
      sums[it->second] += q.cast<double>();
      ++counts[it->second];
    }
    for (std::size_t k = 0; k < sums.size(); ++k) out.points.push_back((sums[k] / counts[k]).cast<float>());
  } else {
    out.points = points;
  }
  if (p.no_return_stride > 0) {
    for (int v = 0; v < h; v += p.no_return_stride) {
      for (int u = 0; u < w; u += p.no_return_stride) {
        const Vector3f dir = direction_of(cam, u, v, p.encoding);
        if (!valid(static_cast<float>(img(u, v)) * scale) && dir.squaredNorm() > 0.0f)
          out.no_return_directions.push_back(R * dir.normalized());
      }
    }
  }
  return out;
}

// Planes with noise, then holes of every invalid kind and values beyond the range limits.
template <class T>
Image<T> random_image(std::mt19937& rng, int w, int h, float units_per_metre) {
  std::uniform_real_distribution<float> U01(0.0f, 1.0f);
  Image<float> m(w, h, 1.0f + 3.0f * U01(rng));
  const int patches = static_cast<int>(rng() % 6);
  for (int k = 0; k < patches; ++k) {
    const int u0 = static_cast<int>(rng() % unsigned(w)), v0 = static_cast<int>(rng() % unsigned(h));
    const int u1 = std::min(w, u0 + 1 + static_cast<int>(rng() % unsigned(w)));
    const int v1 = std::min(h, v0 + 1 + static_cast<int>(rng() % unsigned(h)));
    const float base = 0.3f + 5.0f * U01(rng), gu = 0.05f * (U01(rng) - 0.5f);
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) m(u, v) = base + gu * float(u - u0);
  }
  const float noise = 0.02f * U01(rng), holes = 0.3f * U01(rng);
  std::normal_distribution<float> N(0.0f, 1.0f);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const float bad[7] = {0.0f, std::numeric_limits<float>::quiet_NaN(), kInf, -kInf, -1.0f, 0.05f, 8.0f};
  // No returns in blocks, as a sensor gives them (zeros; whole rows and long stretches, which
  // the AVX2 decoding and the clusterer skip).
  Image<std::uint8_t> no_return(w, h, 0);
  const int blocks = static_cast<int>(rng() % 4);
  for (int k = 0; k < blocks; ++k) {
    const bool full_rows = rng() % 2 == 0;
    const int u0 = full_rows ? 0 : static_cast<int>(rng() % unsigned(w));
    const int u1 = full_rows ? w : std::min(w, u0 + 1 + static_cast<int>(rng() % 40));
    const int v0 = static_cast<int>(rng() % unsigned(h)), v1 = std::min(h, v0 + 1 + static_cast<int>(rng() % 8));
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) no_return(u, v) = 1;
  }
  Image<T> img(w, h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      float d = m(u, v) + noise * N(rng);
      if (U01(rng) < holes) d = bad[rng() % 7];
      if (no_return(u, v) != 0) d = 0.0f;
      if constexpr (std::is_same_v<T, float>) {
        img(u, v) = d * units_per_metre;
      } else {
        const float q = d * units_per_metre;
        img(u, v) = std::isfinite(q) && q > 0.0f && q < 65535.0f ? static_cast<T>(std::lround(q)) : T{0};
      }
    }
  }
  return img;
}

void expect_matches_reference(const DepthCloud& got, const DepthCloud& want, const std::string& what) {
  EXPECT_EQ(got.pixels, want.pixels) << what;
  EXPECT_EQ(got.invalid, want.invalid) << what;
  EXPECT_EQ(got.out_of_range, want.out_of_range) << what;
  EXPECT_EQ(got.no_ray, want.no_ray) << what;
  EXPECT_EQ(got.clustered_out, want.clustered_out) << what;
  EXPECT_EQ(got.kept, want.kept) << what;
  expect_counts_add_up(got);
  EXPECT_TRUE(got.origin.isApprox(want.origin)) << what;
  ASSERT_EQ(got.points.size(), want.points.size()) << what;
  for (std::size_t k = 0; k < got.points.size(); ++k)  // summation order may differ: 1e-5 m
    ASSERT_LE((got.points[k] - want.points[k]).norm(), 1e-5f) << what << " point " << k;
  ASSERT_EQ(got.no_return_directions.size(), want.no_return_directions.size()) << what;
  for (std::size_t k = 0; k < got.no_return_directions.size(); ++k)
    ASSERT_LE((got.no_return_directions[k] - want.no_return_directions[k]).norm(), 1e-6f) << what;
}

template <class T>
void run_random_trials(std::uint32_t seed, int trials) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U01(0.0f, 1.0f);
  for (int trial = 0; trial < trials; ++trial) {
    const int w = 2 + static_cast<int>(rng() % 90), h = 2 + static_cast<int>(rng() % 40);
    PinholeIntrinsics k;
    k.width = w, k.height = h;
    k.fx = k.fy = 20.0 + 60.0 * double(U01(rng));
    k.cx = 0.5 * w + 3.0 * double(U01(rng) - 0.5f), k.cy = 0.5 * h + 3.0 * double(U01(rng) - 0.5f);
    const PinholeCamera pin(k);
    DepthToCloudParams p;
    p.encoding = rng() % 2 == 0 ? DepthEncoding::kRadial : DepthEncoding::kZ;
    const bool millimetres = std::is_same_v<T, std::uint16_t> || rng() % 4 == 0;
    p.depth_scale = 0.001;
    p.float_scale = millimetres ? 0.001 : 1.0;
    p.min_depth = 0.1f + 0.4f * U01(rng);
    p.max_depth = p.min_depth + 1.0f + 6.0f * U01(rng);
    p.cluster = rng() % 4 != 0;
    p.clustering.max_jump = 0.01f + 0.1f * U01(rng);
    p.clustering.relative_jump = 0.03f * U01(rng);
    p.clustering.min_cluster_pixels = 1 + static_cast<int>(rng() % 30);
    p.clustering.eight_connected = rng() % 2 == 0;
    p.downsample_voxel = rng() % 3 == 0 ? 0.0f : 0.02f + 0.5f * U01(rng);
    p.no_return_stride = static_cast<int>(rng() % 4);
    const Image<T> img = random_image<T>(rng, w, h, millimetres ? 1000.0f : 1.0f);
    const Rigid3d pose = Rigid3d(Eigen::Translation3d(Vector3d(20.0 * double(U01(rng)) - 10.0, 3.0 * double(U01(rng)), 1.5)) *
                                 Eigen::AngleAxisd(6.0 * double(U01(rng)), Vector3d(U01(rng), U01(rng), 0.5).normalized()));
    const std::string what = "trial " + std::to_string(trial) + " (" + std::to_string(w) + "x" + std::to_string(h) + ")";
    DepthToCloud stage(pin, p);
    DepthCloud out;
    stage.convert(img.view(), pose, out);
    expect_matches_reference(out, reference_convert(pin, p, img, pose), what);
    // The baseline code (no AVX2 even where the processor has it) gives exactly the same.
    DepthToCloudParams baseline_params = p;
    baseline_params.simd = false;
    const DepthCloud baseline = DepthToCloud(pin, baseline_params)(img.view(), pose);
    EXPECT_TRUE(baseline.points == out.points) << what << ": baseline code";
    EXPECT_TRUE(baseline.no_return_directions == out.no_return_directions) << what << ": baseline code";
    EXPECT_EQ(baseline.kept, out.kept) << what;
    EXPECT_EQ(baseline.clustered_out, out.clustered_out) << what;
    EXPECT_EQ(baseline.invalid, out.invalid) << what;
    EXPECT_EQ(baseline.out_of_range, out.out_of_range) << what;
    EXPECT_EQ(baseline.no_ray, out.no_ray) << what;
    stage.convert(img.view(), pose, out);  // a reused output and stage give the same again
    expect_matches_reference(out, reference_convert(pin, p, img, pose), what + " again");
    // A ray table with holes: pixels without a ray.
    std::vector<Eigen::Vector2f> table;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const Vector3f r = pin.ray(u, v);
        table.push_back(rng() % 8 == 0 ? Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN())
                                       : Eigen::Vector2f(r.x() / r.z(), r.y() / r.z()));
      }
    }
    const moth::RayMapCamera map(w, h, table);
    DepthToCloud mapped(map, p);
    expect_matches_reference(mapped(img.view(), pose), reference_convert(map, p, img, pose), what + " ray map");
  }
}

TEST(DepthToCloud, MatchesAPerPixelReferenceOnRandomFloatImages) { run_random_trials<float>(5, 150); }

TEST(DepthToCloud, MatchesAPerPixelReferenceOnRandomUint16Images) { run_random_trials<std::uint16_t>(6, 150); }

TEST(VoxelDownsample, AddPointsMatchesAddAndChecksTheGrid) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> U(-3.0f, 3.0f);
  moth::VoxelDownsampler a, b;
  for (int trial = 0; trial < 50; ++trial) {
    const std::size_t n = rng() % 500;
    std::vector<float> x(n), y(n), z(n);
    float cx = U(rng), cy = U(rng), cz = U(rng);
    for (std::size_t k = 0; k < n; ++k) {  // a random walk: stretches of one voxel, as from a depth row
      cx += 0.02f * U(rng), cy += 0.02f * U(rng), cz += 0.02f * U(rng);
      x[k] = cx, y[k] = cy, z[k] = cz;
    }
    const float voxel = 0.05f + 0.3f * float(rng() % 100) / 100.0f;
    moth::Cloud3f one_by_one, blocks, blocks_avx2;
    a.begin(voxel, n);
    for (std::size_t k = 0; k < n; ++k) a.add(Vector3f(x[k], y[k], z[k]));
    a.finish(one_by_one);
    // The exact double-precision centroids, voxels in first-seen order (the grid of the class:
    // floor(coordinate · (1 / voxel)) in float): the fixed-point fractions are within 1e-6 m.
    const float inv = 1.0f / voxel;
    std::map<std::tuple<int, int, int>, std::size_t> order;
    std::vector<Eigen::Vector3d> sums;
    std::vector<std::size_t> counts;
    for (std::size_t k = 0; k < n; ++k) {
      const auto key = std::make_tuple(int(std::floor(x[k] * inv)), int(std::floor(y[k] * inv)), int(std::floor(z[k] * inv)));
      const auto [it, added] = order.try_emplace(key, sums.size());
      if (added) sums.emplace_back(Eigen::Vector3d::Zero()), counts.push_back(0);
      sums[it->second] += Eigen::Vector3d(x[k], y[k], z[k]);
      ++counts[it->second];
    }
    ASSERT_EQ(one_by_one.size(), sums.size()) << "trial " << trial;
    for (std::size_t k = 0; k < sums.size(); ++k) {
      EXPECT_EQ(a.points_in_voxel(k), counts[k]);
      EXPECT_LE((one_by_one[k].cast<double>() - sums[k] / double(counts[k])).norm(), 1e-6) << "trial " << trial;
    }
    const std::uint32_t spans_seed = static_cast<std::uint32_t>(rng());
    const auto add_in_spans = [&](moth::VoxelDownsampler& d, auto add_span, moth::Cloud3f& out) {
      std::mt19937 spans(spans_seed);
      d.begin(voxel, n);
      for (std::size_t k = 0; k < n;) {  // uneven spans, across block boundaries
        const std::size_t m = std::min<std::size_t>(n - k, 1 + spans() % 150);
        add_span(x.data() + k, y.data() + k, z.data() + k, m);
        k += m;
      }
      d.finish(out);
    };
    add_in_spans(b, [&](const float* px, const float* py, const float* pz, std::size_t m) { b.add_points(px, py, pz, m); }, blocks);
    // Integer sums do not depend on their order: blocks give exactly the centroids of `add`.
    EXPECT_TRUE(blocks == one_by_one) << "trial " << trial;
    for (std::size_t k = 0; k < blocks.size(); ++k) EXPECT_EQ(b.points_in_voxel(k), a.points_in_voxel(k));
    if (moth::simd_isa_available(moth::SimdIsa::kAvx2)) {
      add_in_spans(b, [&](const float* px, const float* py, const float* pz, std::size_t m) {
        b.add_points<moth::SimdIsa::kAvx2>(px, py, pz, m);
      }, blocks_avx2);
      EXPECT_TRUE(blocks_avx2 == one_by_one) << "trial " << trial << ": AVX2 blocks";
    }
  }
  for (const std::size_t bad : {std::size_t{3}, std::size_t{70}, std::size_t{99}}) {  // full and partial blocks
    for (const float value : {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                              std::numeric_limits<float>::quiet_NaN(), 2e6f /* beyond kMaxVoxelIndex voxels of 0.1 m */}) {
      std::vector<float> x(100, 1.0f), y(100, 1.0f), z(100, 1.0f);
      z[bad] = value;
      b.begin(0.1f, 100);
      EXPECT_THROW(b.add_points(x.data(), y.data(), z.data(), 100), moth::InvalidArgument) << bad << " " << value;
      if (moth::simd_isa_available(moth::SimdIsa::kAvx2)) {
        b.begin(0.1f, 100);
        EXPECT_THROW(b.add_points<moth::SimdIsa::kAvx2>(x.data(), y.data(), z.data(), 100), moth::InvalidArgument)
            << bad << " " << value;
      }
    }
  }
}

// The encoding has no default: a parameter that silently bends every cloud must be chosen.
TEST(DepthToCloud, AnUnsetEncodingIsRefused) {
  const sim::DepthCameraParams cp = sim::kinect_like();
  DepthToCloudParams p;
  EXPECT_EQ(p.encoding, DepthEncoding::kUnspecified);
  try {
    DepthToCloud stage(pinhole_of(cp), p);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("DepthToCloudParams.encoding"), std::string::npos) << e.what();
  }
  p.encoding = DepthEncoding::kZ;
  EXPECT_NO_THROW(DepthToCloud(pinhole_of(cp), p));
}

}  // namespace
