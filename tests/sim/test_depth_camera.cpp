#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "moth/sim/depth_camera.hpp"
#include "moth/sim/ground_truth.hpp"
#include "moth/sim/rig.hpp"
#include "moth/sim/scenarios.hpp"

namespace {

using namespace moth::sim;
using Eigen::Vector3d;
using moth::Rigid3d;
using moth::Timestamp;

Timestamp at(double s) { return Timestamp::from_seconds(s); }

/// A small camera for fast tests.
DepthCameraParams small_camera() {
  DepthCameraParams p;
  p.width = 64;
  p.height = 48;
  p.fx = p.fy = 50.0;
  p.cx = 31.5;
  p.cy = 23.5;
  return p;
}

/// A world with one wall: the plane x = `distance`, seen by a camera at the origin looking +x.
World wall_world(double distance) {
  World w;
  w.add_static(Plane{Vector3d(distance, 0, 0), -Vector3d::UnitX()});
  return w;
}
const Rigid3d kLookX = look_at(Vector3d::Zero(), Vector3d::UnitX());

TEST(SimDepthCamera, FlatWallNoiseStatistics) {
  DepthCameraParams p = small_camera().noiseless();
  p.noise_a = 0.01;
  p.noise_b = 0.004;
  p.max_range = 10.0;
  const DepthCamera cam(p);
  const World w = wall_world(3.0);
  Rng rng(1);
  double s1 = 0, s2 = 0;
  int n = 0;
  for (int frame = 0; frame < 10; ++frame) {
    const DepthFrame f = cam.render(w, kLookX, at(0), rng);
    for (int v = 0; v < p.height; ++v) {
      for (int u = 0; u < p.width; ++u) {
        ASSERT_GT(f.depth(u, v), 0.0f);
        const double r = 3.0 / cam.ray(u, v).z();  // radial range to the wall
        const double z = (f.depth(u, v) - r) / (p.noise_a + p.noise_b * r * r);
        s1 += z, s2 += z * z, ++n;
      }
    }
  }
  const double mean = s1 / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(sd, 1.0, 0.03);
}

TEST(SimDepthCamera, ZDepthOfAPerpendicularWallIsConstant) {
  DepthCameraParams p = small_camera().noiseless();
  p.kind = DepthKind::kZ;
  const DepthCamera cam(p);
  Rng rng(1);
  const DepthFrame f = cam.render(wall_world(2.5), kLookX, at(0), rng);
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) {
      EXPECT_NEAR(f.depth(u, v), 2.5f, 1e-5f);
      EXPECT_EQ(f.labels(u, v), kLabelStatic);
      const Vector3d q = cam.back_project(u, v, f.depth(u, v));
      EXPECT_NEAR(q.z(), 2.5, 1e-5);
    }
  }
  // Beyond max range: no return.
  const DepthFrame far = cam.render(wall_world(p.max_range + 0.5), kLookX, at(0), rng);
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) EXPECT_EQ(far.depth(u, v), 0.0f);
  }
}

TEST(SimDepthCamera, AhatWrapsRangeModulo1055) {
  DepthCameraParams p = hololens2_ahat().noiseless();
  p.width = p.height = 32;
  p.cx = p.cy = 15.5;
  p.fx = p.fy = 40.0;
  const DepthCamera cam(p);
  Rng rng(1);
  for (double d : {0.6, 1.5, 2.5}) {
    const DepthFrame f = cam.render(wall_world(d), kLookX, at(0), rng);
    for (int v = 0; v < p.height; v += 5) {
      for (int u = 0; u < p.width; u += 5) {
        const double r = d / cam.ray(u, v).z();
        if (r > p.max_range) {
          EXPECT_EQ(f.depth(u, v), 0.0f);
          continue;
        }
        EXPECT_NEAR(f.depth(u, v), std::fmod(r, 1.055), 1e-5);
        EXPECT_LT(f.depth(u, v), 1.055f);
      }
    }
  }
}

TEST(SimDepthCamera, GlassReturnsNothing) {
  World w = wall_world(4.0);
  // A glass pane covering the upper-left quarter of the view, half way to the wall.
  w.add_static(moth::Box3{Vector3d(2.0, 1.0, 1.0), Vector3d(0.01, 2.0, 2.0), 0.0}, Material::kGlass);
  const DepthCamera cam(small_camera().noiseless());
  Rng rng(1);
  const DepthFrame f = cam.render(w, kLookX, at(0), rng);
  int glass = 0, wall = 0;
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const Vector3d d = kLookX.linear() * cam.ray(u, v);
      const auto hit = w.cast(Vector3d::Zero(), d, 100.0, at(0));
      ASSERT_TRUE(hit);
      if (hit->material == Material::kGlass) {
        EXPECT_EQ(f.depth(u, v), 0.0f);
        EXPECT_EQ(f.labels(u, v), kLabelNone);
        ++glass;
      } else {
        EXPECT_GT(f.depth(u, v), 3.9f);
        ++wall;
      }
    }
  }
  EXPECT_GT(glass, 300);
  EXPECT_GT(wall, 300);
}

TEST(SimDepthCamera, DropoutAndFlyingPixels) {
  DepthCameraParams p = small_camera().noiseless();
  p.dropout_probability = 0.2;
  Rng rng(3);
  {
    const DepthFrame f = DepthCamera(p).render(wall_world(3.0), kLookX, at(0), rng);
    int invalid = 0;
    for (int v = 0; v < 48; ++v)
      for (int u = 0; u < 64; ++u) invalid += f.depth(u, v) == 0.0f;
    EXPECT_NEAR(invalid / (64.0 * 48.0), 0.2, 0.03);
  }
  // A box in front of the wall: flying pixels appear only at its silhouette, between the two
  // depths.
  p.dropout_probability = 0.0;
  p.flying_pixel_probability = 1.0;
  World w = wall_world(4.0);
  w.add_static(moth::Box3{Vector3d(2.0, 0.0, 0.0), Vector3d(0.2, 1.0, 1.0), 0.0});
  const DepthCamera cam(p);
  const DepthFrame f = cam.render(w, kLookX, at(0), rng);
  const DepthFrame clean = DepthCamera(small_camera().noiseless()).render(w, kLookX, at(0), rng);
  int mixed = 0;
  for (int v = 1; v < 47; ++v) {
    for (int u = 1; u < 63; ++u) {
      const bool edge = std::abs(clean.depth(u + 1, v) - clean.depth(u, v)) > 0.5f ||
                        std::abs(clean.depth(u - 1, v) - clean.depth(u, v)) > 0.5f ||
                        std::abs(clean.depth(u, v + 1) - clean.depth(u, v)) > 0.5f ||
                        std::abs(clean.depth(u, v - 1) - clean.depth(u, v)) > 0.5f;
      if (f.labels(u, v) == kLabelMixed) {
        ++mixed;
        EXPECT_TRUE(edge);
        EXPECT_GE(f.depth(u, v), 1.9f);
        EXPECT_LE(f.depth(u, v), 4.0f / static_cast<float>(cam.ray(u, v).z()) + 1e-4f);
      } else {
        EXPECT_FALSE(edge) << "with probability 1 every edge pixel flies";
        EXPECT_EQ(f.depth(u, v), clean.depth(u, v));
      }
    }
  }
  EXPECT_GT(mixed, 20);
}

// Ground truth agrees with the rendered rays: actor pixels back-project into the actor's box, and
// rays aimed at an actor's torso hit it inside its box.
TEST(SimDepthCamera, LabelsBackProjectInsideGroundTruthBoxes) {
  const Scenario sc = multi_person_room({.seed = 5, .people = 3, .duration = 10});
  const DepthCamera exact(sc.camera.noiseless());
  const DepthCamera noisy(sc.camera);
  Rng rng(2);
  int actor_pixels = 0, torso_hits = 0;
  for (double t : {1.0, 4.0, 8.0}) {
    const Scene scene = sc.world.snapshot(at(t));
    const auto gt = ground_truth(sc.world, at(t));
    for (const auto& named : sc.rigs) {
      const Rigid3d T = named.rig.pose(at(t));
      for (const DepthCamera* cam : {&exact, &noisy}) {
        const DepthFrame f = cam->render(scene, T, rng);
        for (int v = 0; v < f.depth.height(); ++v) {
          for (int u = 0; u < f.depth.width(); ++u) {
            const auto label = f.labels(u, v);
            if (label <= 0) continue;
            const auto it = std::find_if(gt.begin(), gt.end(), [&](const ActorTruth& g) { return g.id == label; });
            ASSERT_NE(it, gt.end());
            const double d = f.depth(u, v);
            const Vector3d p = T * cam->back_project(u, v, d);
            const double tol = cam == &exact ? 1e-6 : 5.0 * (sc.camera.noise_a + sc.camera.noise_b * d * d);
            moth::Box3 grown = it->box;
            grown.size.array() += 2.0 * tol;
            EXPECT_TRUE(grown.contains(p)) << "actor " << label << " pixel (" << u << "," << v << ")";
            ++actor_pixels;
          }
        }
      }
      for (const auto& g : gt) {
        const Vector3d torso(g.centre.x(), g.centre.y(), g.box.bottom() + 0.7 * g.box.size.z());
        const Vector3d o = T.translation();
        const auto hit = scene.cast(o, (torso - o).normalized(), 100.0);
        ASSERT_TRUE(hit);
        if (hit->actor == g.id) {
          moth::Box3 grown = g.box;
          grown.size.array() += 0.04;
          EXPECT_TRUE(grown.contains(hit->point));
          ++torso_hits;
        } else {
          EXPECT_LT(hit->distance, (torso - o).norm()) << "a miss must be an occluder in front";
        }
      }
    }
  }
  EXPECT_GT(actor_pixels, 1000);
  EXPECT_GT(torso_hits, 8);
}

TEST(SimDepthCamera, VisibilityUsesOcclusionNotJustTheFrustum) {
  World w = wall_world(6.0);
  w.add_static(moth::Box3{Vector3d(2.0, 0.0, 0.0), Vector3d(0.2, 1.0, 3.0), 0.0});  // occluder
  BallParams bp;
  bp.id = 3;
  bp.velocity = Vector3d::Zero();
  bp.radius = 0.2;
  bp.floor_z = -10.0;
  bp.position = Vector3d(4.0, 0.0, 0.0);  // behind the occluder
  w.add_actor(Ball(bp));
  bp.id = 4;
  bp.position = Vector3d(4.0, 1.5, 0.0);  // in the open
  w.add_actor(Ball(bp));
  const DepthCamera cam(small_camera());
  const Scene scene = w.snapshot(at(0));
  const Visibility hidden = visibility(scene, 3, cam, kLookX);
  const Visibility open = visibility(scene, 4, cam, kLookX);
  EXPECT_GT(hidden.in_view, 0);
  EXPECT_EQ(hidden.visible, 0);
  EXPECT_FALSE(hidden.is_visible());
  EXPECT_TRUE(open.is_visible());
  EXPECT_DOUBLE_EQ(open.fraction(), 1.0);
  EXPECT_EQ(visibility(scene, 99, cam, kLookX).samples, 0);
}

TEST(SimDepthCamera, InvalidParametersThrow) {
  DepthCameraParams p;
  p.width = 0;
  EXPECT_THROW(DepthCamera{p}, moth::InvalidArgument);
  p = DepthCameraParams{};
  p.fx = std::nan("");
  EXPECT_THROW(DepthCamera{p}, moth::InvalidArgument);
  p = DepthCameraParams{};
  p.max_range = p.min_range;
  EXPECT_THROW(DepthCamera{p}, moth::InvalidArgument);
  p = DepthCameraParams{};
  p.dropout_probability = 1.5;
  try {
    DepthCamera bad(p);
    FAIL();
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("dropout_probability"), std::string::npos);
  }
}

}  // namespace
