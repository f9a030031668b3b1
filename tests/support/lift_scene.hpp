#pragma once
// Synthetic scenes for the lifter and lifting-pipeline tests: a pinhole camera looking along +z
// (camera frame: x right, y down, z forward) at a floor (the plane y = camera_height), a wall
// (z = wall) and upright rectangles facing the camera (people-like blobs), ray-cast per pixel
// centre into z-depth (metres) and disparity (pixels; 0 where nothing is hit).

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "moth/core/image_view.hpp"
#include "moth/sensor/disparity.hpp"
#include "moth/sensor/pinhole_camera.hpp"

namespace moth::test {

struct Blob {
  double z = 3.0;                // distance of the facing side, m
  double x0 = -0.25, x1 = 0.25;  // lateral extent, m
  double y0 = -0.8, y1 = 1.0;    // vertical extent (y down), m
};

struct LiftScene {
  PinholeIntrinsics k;
  StereoRig rig{0.12, 0.0};
  double camera_height = 1.0;  // floor at y = +camera_height; <= 0: no floor
  double wall = 8.0;           // wall plane z, m; <= 0: no wall
  std::vector<Blob> blobs;

  [[nodiscard]] PinholeCamera camera() const { return PinholeCamera(k); }

  // z-depth of pixel (u, v), 0 when nothing is hit.
  [[nodiscard]] double depth(int u, int v) const {
    const double x = (u - k.cx) / k.fx, y = (v - k.cy) / k.fy;  // ray (x, y, 1)
    double best = std::numeric_limits<double>::infinity();
    if (wall > 0.0) best = wall;
    if (camera_height > 0.0 && y > 0.0) best = std::min(best, camera_height / y);
    for (const Blob& b : blobs) {
      const double px = x * b.z, py = y * b.z;
      if (px >= b.x0 && px <= b.x1 && py >= b.y0 && py <= b.y1) best = std::min(best, b.z);
    }
    return std::isfinite(best) ? best : 0.0;
  }

  [[nodiscard]] Image<float> depth_image() const {
    Image<float> img(k.width, k.height, 0.0f);
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) img(u, v) = static_cast<float>(depth(u, v));
    return img;
  }
  [[nodiscard]] Image<float> disparity_image() const {
    const Image<float> z = depth_image();
    return moth::disparity_image<float>(z.view(), 1.0, rig);
  }
};

// 160 × 120, f = 150 px, camera 1 m above the floor, a wall at 8 m.
inline LiftScene small_scene() {
  LiftScene s;
  s.k.width = 160, s.k.height = 120, s.k.fx = s.k.fy = 150.0, s.k.cx = 79.5, s.k.cy = 59.5;
  s.rig.focal_length = 150.0;
  return s;
}

}  // namespace moth::test
