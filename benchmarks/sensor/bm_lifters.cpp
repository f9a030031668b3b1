// The 2D → 3D lifters of the UAV study on VGA images: YOLO-MAD (MadLifter) of 10 person boxes
// on a depth image, U-disparity obstacles of a whole disparity image, YOLO & U-disparity of one
// box. The scene is ray-cast: a camera 1.2 m above a floor, a wall at 9 m, ten people-like
// blobs 2.5–7 m away, Gaussian depth noise (σ = 1 % of depth) and 3 % dropouts.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "moth/pipeline/box_lift_pipeline.hpp"
#include "moth/sensor/detector_2d.hpp"
#include "moth/sensor/disparity.hpp"
#include "moth/sensor/lifter.hpp"
#include "moth/sensor/mad_lifter.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sensor/u_disparity.hpp"

namespace {

struct Blob {
  double z, x0, x1, y0, y1;
};

struct Scene {
  moth::PinholeIntrinsics k{640, 480, 525.0, 525.0, 319.5, 239.5};
  moth::StereoRig rig{0.12, 525.0};
  std::vector<Blob> blobs;
  std::vector<moth::Box2> boxes;
  moth::Image<float> depth, disparity;
  moth::Image<std::uint16_t> depth_mm;

  Scene() {
    const double h = 1.2;
    for (int i = 0; i < 10; ++i) {
      const double z = 2.5 + 0.5 * i, x = -1.6 + 0.35 * i;
      blobs.push_back({z, x - 0.25, x + 0.25, h - 1.75, h});
    }
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    depth = moth::Image<float>(k.width, k.height, 0.0f);
    depth_mm = moth::Image<std::uint16_t>(k.width, k.height, 0);
    for (int v = 0; v < k.height; ++v) {
      for (int u = 0; u < k.width; ++u) {
        const double rx = (u - k.cx) / k.fx, ry = (v - k.cy) / k.fy;
        double best = 9.0;
        if (ry > 0.0) best = std::min(best, h / ry);
        for (const Blob& b : blobs) {
          if (rx * b.z >= b.x0 && rx * b.z <= b.x1 && ry * b.z >= b.y0 && ry * b.z <= b.y1) {
            best = std::min(best, b.z);
          }
        }
        if (uni(rng) < 0.03) continue;
        const double z = best * (1.0 + 0.01 * noise(rng));
        depth(u, v) = static_cast<float>(z);
        depth_mm(u, v) = static_cast<std::uint16_t>(z * 1000.0);
      }
    }
    disparity = moth::disparity_image<float>(depth.view(), 1.0, rig);
    for (const Blob& b : blobs) {  // detector boxes: the projection plus a 10 % margin
      const double u0 = k.fx * b.x0 / b.z + k.cx, u1 = k.fx * b.x1 / b.z + k.cx;
      const double v0 = k.fy * b.y0 / b.z + k.cy, v1 = k.fy * b.y1 / b.z + k.cy;
      const double mu = 0.1 * (u1 - u0), mv = 0.1 * (v1 - v0);
      boxes.push_back(moth::Box2::from_corners(u0 - mu, v0 - mv, u1 + mu, v1 + mv));
    }
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

double box_pixels(const Scene& s) {
  double n = 0;
  for (const moth::Box2& b : s.boxes) n += b.area();
  return n;
}

// YOLO-MAD of the ten boxes (n = 15), float metres; arg 0: pixel_stride, arg 1: keep_pixels.
void BM_MadLift10Boxes(benchmark::State& state) {
  const Scene& s = scene();
  const moth::PinholeCamera camera(s.k);
  moth::MadLifter lifter(moth::MadLifterParams{.pixel_stride = static_cast<int>(state.range(0)),
                                               .keep_pixels = state.range(1) != 0});
  const moth::DepthOrDisparity range = moth::DepthOrDisparity::depth(s.depth.view());
  moth::LiftResult out;
  int lifted = 0;
  for (auto _ : state) {
    lifted = 0;
    for (const moth::Box2& b : s.boxes) lifted += lifter.lift_into(b, range, camera, out) ? 1 : 0;
    benchmark::DoNotOptimize(out.position);
  }
  state.counters["lifted"] = lifted;
  state.counters["box_px"] = box_pixels(s);
}
BENCHMARK(BM_MadLift10Boxes)
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Unit(benchmark::kMicrosecond);

// The same through the Lifter concept's optional-returning lift (allocates each result).
void BM_MadLift10BoxesOptional(benchmark::State& state) {
  const Scene& s = scene();
  const moth::PinholeCamera camera(s.k);
  moth::MadLifter lifter;
  const moth::DepthOrDisparity range = moth::DepthOrDisparity::depth(s.depth.view());
  for (auto _ : state) {
    for (const moth::Box2& b : s.boxes) benchmark::DoNotOptimize(lifter.lift(b, range, camera));
  }
}
BENCHMARK(BM_MadLift10BoxesOptional)->Unit(benchmark::kMicrosecond);

// YOLO-MAD of the ten boxes on uint16 millimetres.
void BM_MadLift10BoxesU16(benchmark::State& state) {
  const Scene& s = scene();
  const moth::PinholeCamera camera(s.k);
  moth::MadLifter lifter;
  const moth::DepthOrDisparity range = moth::DepthOrDisparity::depth(s.depth_mm.view(), 0.001);
  moth::LiftResult out;
  for (auto _ : state) {
    for (const moth::Box2& b : s.boxes)
      benchmark::DoNotOptimize(lifter.lift_into(b, range, camera, out));
  }
}
BENCHMARK(BM_MadLift10BoxesU16)->Unit(benchmark::kMicrosecond);

// The camera seen only through the CameraModel concept (no `linear_pinhole`, no `ray_row`): the
// lifters read the ray table one `ray(u, v)` call a pixel, as MadLifter does for a distorted
// lens and UDisparityLifter for a camera model without `ray_row`.
struct RayTableOnly {
  const moth::PinholeCamera* cam;
  [[nodiscard]] int width() const { return cam->width(); }
  [[nodiscard]] int height() const { return cam->height(); }
  [[nodiscard]] Eigen::Vector3f ray(int u, int v) const { return cam->ray(u, v); }
  [[nodiscard]] std::optional<Eigen::Vector2f> project(const Eigen::Vector3f& p) const {
    return cam->project(p);
  }
};

// BM_MadLift10Boxes/1/0 through the ray table (the path before the closed form, and the path
// of distorted or ray-map cameras).
void BM_MadLift10BoxesRayTable(benchmark::State& state) {
  const Scene& s = scene();
  const moth::PinholeCamera pinhole(s.k);
  const RayTableOnly camera{&pinhole};
  moth::MadLifter lifter(moth::MadLifterParams{.keep_pixels = false});
  const moth::DepthOrDisparity range = moth::DepthOrDisparity::depth(s.depth.view());
  moth::LiftResult out;
  for (auto _ : state) {
    for (const moth::Box2& b : s.boxes) benchmark::DoNotOptimize(lifter.lift_into(b, range, camera, out));
  }
}
BENCHMARK(BM_MadLift10BoxesRayTable)->Unit(benchmark::kMicrosecond);

moth::UDisparityParams u_params(bool ground, bool keep_pixels = true) {
  moth::UDisparityParams p;
  p.bin_width = 1.0;
  p.max_disparity = 64.0;
  p.ground.enabled = ground;
  p.keep_pixels = keep_pixels;
  return p;
}

// U-disparity obstacles of the whole VGA disparity image; arg 0: V-disparity floor removal,
// arg 1: keep_pixels. /1/1 is what the pipelines use: the UAV study's U-disparity method and
// BoxLiftPipeline take each obstacle's world box from its points, so they keep them (the
// default); /1/0 is for a caller that wants positions and camera-frame boxes only.
// The timed loop of both whole-image cases: `lifter.obstacles` on the scene's disparity image
// through `camera`; counters: obstacles found, floor line found.
template <class Camera>
void run_u_disparity_vga(benchmark::State& state, const Camera& camera,
                         moth::UDisparityLifter& lifter) {
  const Scene& s = scene();
  const moth::DepthOrDisparity range = moth::DepthOrDisparity::disparity(s.disparity.view(), s.rig);
  std::size_t found = 0;
  for (auto _ : state) {
    found = lifter.obstacles(range, camera).size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["obstacles"] = static_cast<double>(found);
  state.counters["floor"] = lifter.ground_line() ? 1 : 0;
}

void BM_UDisparityVga(benchmark::State& state) {
  const moth::PinholeCamera camera(scene().k);
  moth::UDisparityLifter lifter(u_params(state.range(0) != 0, state.range(1) != 0));
  run_u_disparity_vga(state, camera, lifter);
}
BENCHMARK(BM_UDisparityVga)
    ->Args({1, 1})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({0, 0})
    ->Unit(benchmark::kMicrosecond);

// BM_UDisparityVga/1/0 through a camera seen only through the CameraModel concept (no
// `ray_row`): one `ray(u, v)` call a pixel, the path of cameras that do not expose their rays
// by rows.
void BM_UDisparityVgaRayCalls(benchmark::State& state) {
  const moth::PinholeCamera pinhole(scene().k);
  const RayTableOnly camera{&pinhole};
  moth::UDisparityLifter lifter(u_params(true, false));
  run_u_disparity_vga(state, camera, lifter);
}
BENCHMARK(BM_UDisparityVgaRayCalls)->Unit(benchmark::kMicrosecond);

// YOLO & U-disparity of the ten boxes (the box's U-disparity, floor from its rows); pixels and
// points kept, as BoxLiftPipeline uses it.
void BM_UDisparity10Boxes(benchmark::State& state) {
  const Scene& s = scene();
  const moth::PinholeCamera camera(s.k);
  moth::UDisparityLifter lifter(u_params(true));
  const moth::DepthOrDisparity range = moth::DepthOrDisparity::disparity(s.disparity.view(), s.rig);
  int lifted = 0;
  for (auto _ : state) {
    lifted = 0;
    for (const moth::Box2& b : s.boxes) lifted += lifter.lift(b, range, camera) ? 1 : 0;
  }
  state.counters["lifted"] = lifted;
}
BENCHMARK(BM_UDisparity10Boxes)->Unit(benchmark::kMicrosecond);

// The ten boxes every frame, as a detector whose own time is nil (the detector's time is not
// part of the lifting pipeline's frame; HOG's is measured by the detector's own benchmark).
struct FixedBoxes {
  std::vector<moth::Detection2D> boxes;
  [[nodiscard]] std::vector<moth::Detection2D> detect(int /*image*/, std::int64_t /*frame*/) const {
    return boxes;
  }
};

// One whole BoxLiftPipeline frame without the detector: ten boxes lifted by YOLO-MAD (n = 15,
// every pixel, float metres), made 3D detections and tracked by the default constant-velocity
// tracker (Hungarian per label); 10 tracks in steady state.
void BM_BoxLiftPipelineFrame(benchmark::State& state) {
  const Scene& s = scene();
  FixedBoxes detector;
  for (const moth::Box2& b : s.boxes) detector.boxes.push_back({b, moth::classes::kPerson, 1.0});
  moth::BoxLiftPipeline pipeline(moth::PinholeCamera(s.k), detector);
  const moth::DepthOrDisparity range = moth::DepthOrDisparity::depth(s.depth.view());
  double t = 0.0;
  std::size_t tracks = 0;
  for (auto _ : state) {
    t += 0.1;
    tracks = pipeline.step(0, range, moth::Rigid3d::Identity(), moth::Timestamp::from_seconds(t))
                 .tracks.size();
    benchmark::DoNotOptimize(tracks);
  }
  state.counters["tracks"] = static_cast<double>(tracks);
}
BENCHMARK(BM_BoxLiftPipelineFrame)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
