// CameraModel conformance (one typed suite over every model) and property tests of the
// distortion and of ray maps with holes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sensor/ray_map_camera.hpp"

namespace {

using moth::PinholeCamera;
using moth::PinholeIntrinsics;
using moth::RayMapCamera;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// HoloLens 2 long-throw-like intrinsics.
PinholeIntrinsics long_throw(bool distorted) {
  PinholeIntrinsics k;
  k.width = 320;
  k.height = 288;
  k.fx = k.fy = 208.5;
  k.cx = 159.5;
  k.cy = 143.5;
  if (distorted) {
    k.k1 = -0.1, k.k2 = 0.02, k.p1 = 0.001, k.p2 = -0.001;
  }
  return k;
}

/// The unit-plane table of a camera's rays (what research mode gives), NaN where it has none.
std::vector<Eigen::Vector2f> table_of(const PinholeCamera& cam) {
  std::vector<Eigen::Vector2f> t;
  for (int v = 0; v < cam.height(); ++v) {
    for (int u = 0; u < cam.width(); ++u) {
      const Eigen::Vector3f r = cam.ray(u, v);
      t.push_back(r.z() > 0 ? Eigen::Vector2f(r.x() / r.z(), r.y() / r.z()) : Eigen::Vector2f(kNaN, kNaN));
    }
  }
  return t;
}

struct PinholePlain {
  using Camera = PinholeCamera;
  static Camera make() { return PinholeCamera(long_throw(false)); }
};
struct PinholeDistorted {
  using Camera = PinholeCamera;
  static Camera make() { return PinholeCamera(long_throw(true)); }
};
struct RayMapFromPinhole {
  using Camera = RayMapCamera;
  static Camera make() {
    const PinholeCamera pin(long_throw(true));
    return RayMapCamera(pin.width(), pin.height(), table_of(pin));
  }
};

template <class Maker>
class CameraModelConformance : public ::testing::Test {
 protected:
  using Camera = typename Maker::Camera;
  static_assert(moth::CameraModel<Camera>);
  Camera cam_ = Maker::make();
};

using Models = ::testing::Types<PinholePlain, PinholeDistorted, RayMapFromPinhole>;
TYPED_TEST_SUITE(CameraModelConformance, Models);

TYPED_TEST(CameraModelConformance, SizeMatchesCalibration) {
  EXPECT_EQ(this->cam_.width(), 320);
  EXPECT_EQ(this->cam_.height(), 288);
}

TYPED_TEST(CameraModelConformance, RaysAreUnitAndInFront) {
  const auto& cam = this->cam_;
  for (int v = 0; v < cam.height(); ++v) {
    for (int u = 0; u < cam.width(); ++u) {
      const Eigen::Vector3f r = cam.ray(u, v);
      ASSERT_NEAR(r.norm(), 1.0f, 1e-5f) << u << "," << v;
      ASSERT_GT(r.z(), 0.0f) << u << "," << v;
    }
  }
  // The centre pixel looks (nearly) along +z, the right half to +x, the lower half to +y.
  EXPECT_GT(cam.ray(160, 144).z(), 0.999f);
  EXPECT_GT(cam.ray(300, 144).x(), 0.3f);
  EXPECT_GT(cam.ray(160, 280).y(), 0.3f);
}

TYPED_TEST(CameraModelConformance, PixelsOutsideTheImageHaveNoRay) {
  const auto& cam = this->cam_;
  EXPECT_EQ(cam.ray(-1, 0), Eigen::Vector3f::Zero());
  EXPECT_EQ(cam.ray(cam.width(), 0), Eigen::Vector3f::Zero());
  EXPECT_EQ(cam.ray(0, cam.height()), Eigen::Vector3f::Zero());
}

TYPED_TEST(CameraModelConformance, ProjectInvertsRay) {
  const auto& cam = this->cam_;
  for (int v = 0; v < cam.height(); v += 7) {
    for (int u = 0; u < cam.width(); u += 7) {
      for (float d : {0.3f, 1.7f, 6.0f}) {
        const auto uv = cam.project(cam.ray(u, v) * d);
        ASSERT_TRUE(uv.has_value()) << u << "," << v;
        ASSERT_NEAR(uv->x(), float(u), 0.05f) << u << "," << v << " d=" << d;
        ASSERT_NEAR(uv->y(), float(v), 0.05f) << u << "," << v << " d=" << d;
      }
    }
  }
  // The corners too.
  for (auto [u, v] : {std::pair{0, 0}, std::pair{319, 0}, std::pair{0, 287}, std::pair{319, 287}}) {
    const auto uv = cam.project(cam.ray(u, v) * 2.0f);
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR(uv->x(), float(u), 0.05f);
    EXPECT_NEAR(uv->y(), float(v), 0.05f);
  }
}

TYPED_TEST(CameraModelConformance, PointsBehindTheCameraDoNotProject) {
  const auto& cam = this->cam_;
  EXPECT_FALSE(cam.project(Eigen::Vector3f(0.0f, 0.0f, -1.0f)).has_value());
  EXPECT_FALSE(cam.project(Eigen::Vector3f(0.1f, 0.1f, 0.0f)).has_value());
  EXPECT_FALSE(cam.project(-2.0f * cam.ray(40, 50)).has_value());
  EXPECT_FALSE(cam.project(Eigen::Vector3f(kNaN, 0.0f, 1.0f)).has_value());
}

// ---------------------------------------------------------------------------------------------

TEST(PinholeCamera, DistortionRoundTripOnRandomSubpixels) {
  const PinholeCamera cam(long_throw(true));
  const PinholeIntrinsics& k = cam.intrinsics();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.5, k.width - 0.5), V(-0.5, k.height - 0.5);
  for (int i = 0; i < 5000; ++i) {
    const double u = U(rng), v = V(rng);
    const auto xy = cam.unit_plane(u, v);
    ASSERT_TRUE(xy.has_value());
    const Eigen::Vector2d d = cam.distort(*xy);
    ASSERT_NEAR(k.fx * d.x() + k.cx, u, 1e-6);
    ASSERT_NEAR(k.fy * d.y() + k.cy, v, 1e-6);
    const auto uv = cam.project(Eigen::Vector3f(float(xy->x()), float(xy->y()), 1.0f) * 3.0f);
    ASSERT_TRUE(uv.has_value());
    ASSERT_NEAR(uv->x(), u, 2e-3);
    ASSERT_NEAR(uv->y(), v, 2e-3);
  }
}

TEST(PinholeCamera, DistortionMovesPixels) {
  const PinholeCamera plain(long_throw(false)), distorted(long_throw(true));
  // Barrel distortion (k1 < 0) pulls the corners in: the corner ray of the distorted camera
  // is wider than the plain one's.
  EXPECT_GT(std::abs(distorted.ray(0, 0).x()), std::abs(plain.ray(0, 0).x()) + 1e-3f);
  EXPECT_NEAR(distorted.ray(160, 144).z(), 1.0f, 1e-5f);
}

TEST(PinholeCamera, RejectsBadIntrinsics) {
  PinholeIntrinsics k = long_throw(false);
  k.fx = 0.0;
  EXPECT_THROW(PinholeCamera{k}, moth::InvalidArgument);
  k = long_throw(false);
  k.width = 0;
  EXPECT_THROW(PinholeCamera{k}, moth::InvalidArgument);
  k = long_throw(false);
  k.k1 = std::numeric_limits<double>::infinity();
  EXPECT_THROW(PinholeCamera{k}, moth::InvalidArgument);
}

TEST(PinholeCamera, StrongDistortionFoldIsOutsideTheModel) {
  PinholeIntrinsics k = long_throw(false);
  k.k1 = -0.5;  // r (1 − 0.5 r²) stops increasing at r² = 2/3
  const PinholeCamera cam(k);
  EXPECT_NEAR(cam.max_unit_plane_r2(), 0.95 / 1.5, 0.01);
  EXPECT_FALSE(cam.project(Eigen::Vector3f(1.0f, 0.0f, 1.0f)).has_value());
  EXPECT_TRUE(cam.project(Eigen::Vector3f(0.5f, 0.0f, 1.0f)).has_value());
}

TEST(RayMapCamera, NanEntriesHaveNoRayAndDoNotProject) {
  const PinholeCamera pin(long_throw(true));
  std::vector<Eigen::Vector2f> t = table_of(pin);
  const int w = pin.width();
  auto at = [&](int u, int v) -> Eigen::Vector2f& { return t[std::size_t(v) * std::size_t(w) + std::size_t(u)]; };
  for (int v = 100; v < 140; ++v)
    for (int u = 60; u < 100; ++u) at(u, v) = Eigen::Vector2f(kNaN, kNaN);  // a 40×40 hole
  at(250, 200) = Eigen::Vector2f(kNaN, kNaN);  // an isolated hole
  for (int u = 0; u < w; ++u) at(u, 0) = Eigen::Vector2f(kNaN, kNaN);  // no top row
  const RayMapCamera cam(w, pin.height(), t);
  EXPECT_EQ(cam.valid_pixels(), std::size_t(320 * 288 - 1600 - 1 - 320));
  EXPECT_EQ(cam.ray(80, 120), Eigen::Vector3f::Zero());
  EXPECT_EQ(cam.ray(250, 200), Eigen::Vector3f::Zero());
  EXPECT_EQ(cam.ray(5, 0), Eigen::Vector3f::Zero());
  // The middle of the big hole maps to nothing.
  EXPECT_FALSE(cam.project(pin.ray(80, 120) * 2.0f).has_value());
  // Next to the isolated hole: the nearest mapped pixel, within a pixel.
  const auto near_hole = cam.project(pin.ray(250, 200) * 2.0f);
  if (near_hole) {
    EXPECT_LE((*near_hole - Eigen::Vector2f(250, 200)).norm(), 1.01f);
  }
  // Mapped pixels away from the holes still invert exactly.
  for (auto [u, v] : {std::pair{10, 10}, std::pair{200, 50}, std::pair{300, 280}, std::pair{59, 120}}) {
    const auto uv = cam.project(pin.ray(u, v) * 1.5f);
    ASSERT_TRUE(uv.has_value()) << u << "," << v;
    EXPECT_NEAR(uv->x(), float(u), 0.05f);
    EXPECT_NEAR(uv->y(), float(v), 0.05f);
  }
  // Far outside the table.
  EXPECT_FALSE(cam.project(Eigen::Vector3f(5.0f, 0.0f, 1.0f)).has_value());
}

TEST(RayMapCamera, ConstructorChecksTheTable) {
  std::vector<Eigen::Vector2f> t(12, Eigen::Vector2f(0.1f, 0.2f));
  EXPECT_NO_THROW(RayMapCamera(4, 3, t));
  EXPECT_THROW(RayMapCamera(4, 4, t), moth::InvalidArgument);
  EXPECT_THROW(RayMapCamera(1, 12, t), moth::InvalidArgument);
  t[5] = Eigen::Vector2f(kNaN, 0.3f);
  try {
    RayMapCamera cam(4, 3, t);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("(1, 1)"), std::string::npos) << e.what();
  }
  t[5] = Eigen::Vector2f(std::numeric_limits<float>::infinity(), 0.3f);
  EXPECT_THROW(RayMapCamera(4, 3, t), moth::InvalidArgument);
}

}  // namespace
