// Occupancy-map integration, one depth frame at a time, in steady state: moth's
// HashedOccupancyMap against OctoMap's OcTree (default insertPointCloud and its fastest mode)
// and moth's OctoMap backend, all on the same simulated HoloLens 2 frames of the HMD study's
// mapping phase (the wearer walking and looking around):
//   - long throw (320 × 288, to 6 m) at 0.1 m, the study's resolution;
//   - AHAT (512 × 512, ranges wrapped at 1.055 m, used as the sensor reports them) at 0.05 m.
// Every valid pixel is back-projected to the world frame (no downsampling). Each map first
// integrates a few frames, then every iteration integrates the next frame, cycling through them;
// OctoMap's Pointcloud of each frame is built outside the timed region. items/s are points/s.
#include <benchmark/benchmark.h>

#include <octomap/OcTree.h>
#include <octomap/Pointcloud.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "moth/map/hashed_occupancy_map.hpp"
#include "moth/octomap/octomap_occupancy_map.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/scenarios.hpp"

namespace {

/// The frames one benchmark cycles through, as moth clouds and as OctoMap point clouds.
struct FrameSet {
  std::string name;
  float resolution = 0.1f;  ///< map voxel edge, m
  std::vector<moth::Cloud3f> clouds;  ///< world frame, m
  std::vector<Eigen::Vector3f> origins;
  std::vector<octomap::Pointcloud> scans;
  std::size_t mean_points = 0;
};

constexpr int kFrames = 8;  ///< frames rendered per sensor, 1 s apart
constexpr int kWarmup = 3;  ///< frames integrated before timing

FrameSet render(const std::string& name, const moth::sim::DepthCameraParams& params, float resolution) {
  const moth::sim::Scenario sc = moth::sim::hmd_study_scene();
  const moth::sim::DepthCamera camera(params);
  const auto& rig = sc.rig("hmd");
  moth::sim::Rng rng(11);
  FrameSet fs;
  fs.name = name;
  fs.resolution = resolution;
  std::size_t total = 0;
  for (int i = 0; i < kFrames; ++i) {
    const moth::Timestamp t = moth::Timestamp::from_seconds(10.0 + 1.0 * i);  // mapping phase
    const moth::Rigid3d T_world_sensor = rig.pose(t);
    const moth::sim::DepthFrame f = camera.render(sc.world, T_world_sensor, t, rng);
    moth::Cloud3f cloud;
    octomap::Pointcloud scan;
    for (int v = 0; v < f.depth.height(); ++v) {
      for (int u = 0; u < f.depth.width(); ++u) {
        const float d = f.depth(u, v);
        if (!(d > 0.0f)) continue;
        const Eigen::Vector3f p = (T_world_sensor * camera.back_project(u, v, static_cast<double>(d))).cast<float>();
        cloud.push_back(p);
        scan.push_back(p.x(), p.y(), p.z());
      }
    }
    total += cloud.size();
    fs.origins.push_back(T_world_sensor.translation().cast<float>());
    fs.clouds.push_back(std::move(cloud));
    fs.scans.push_back(std::move(scan));
  }
  fs.mean_points = total / kFrames;
  return fs;
}

/// moth's map, the default border rule (the study's), beams per `Mode`.
template <moth::BeamMode Mode>
struct HashedRunner {
  explicit HashedRunner(float res) : map(params(res)) {}
  static moth::HashedOccupancyMapParams params(float res) {
    moth::HashedOccupancyMapParams p;
    p.resolution = res;
    p.beams = Mode;
    return p;
  }
  void run(const FrameSet& fs, std::size_t i) { map.integrate(fs.clouds[i], fs.origins[i]); }
  moth::HashedOccupancyMap map;
};

/// OctoMap as most users call it: `insertPointCloud(scan, origin)` (one beam per point,
/// non-lazy updates with pruning).
struct OctomapDefaultRunner {
  explicit OctomapDefaultRunner(float res) : tree(static_cast<double>(res)) {}
  void run(const FrameSet& fs, std::size_t i) {
    const Eigen::Vector3f& o = fs.origins[i];
    tree.insertPointCloud(fs.scans[i], octomap::point3d(o.x(), o.y(), o.z()));
  }
  octomap::OcTree tree;
};

/// OctoMap's fastest mode: one beam per endpoint voxel (to its centre), lazy updates, then the
/// inner nodes once.
struct OctomapFastestRunner {
  explicit OctomapFastestRunner(float res) : tree(static_cast<double>(res)) {}
  void run(const FrameSet& fs, std::size_t i) {
    const Eigen::Vector3f& o = fs.origins[i];
    tree.insertPointCloud(fs.scans[i], octomap::point3d(o.x(), o.y(), o.z()), -1.0, /*lazy_eval=*/true,
                          /*discretize=*/true);
    tree.updateInnerOccupancy();
  }
  octomap::OcTree tree;
};

/// moth's OctoMap backend (default border rule) in the given insertion mode.
template <moth::OctomapInsertion Mode>
struct OctomapBackendRunner {
  explicit OctomapBackendRunner(float res) : map(params(res), Mode) {}
  static moth::OccupancyMapParams params(float res) {
    moth::OccupancyMapParams p;
    p.resolution = res;
    return p;
  }
  void run(const FrameSet& fs, std::size_t i) { map.integrate(fs.clouds[i], fs.origins[i]); }
  moth::OctomapOccupancyMap map;
};

template <class Runner>
void integrate_frame(benchmark::State& state, const FrameSet* fs) {
  Runner runner(fs->resolution);
  for (std::size_t i = 0; i < kWarmup; ++i) runner.run(*fs, i);
  std::size_t next = kWarmup;
  std::int64_t points = 0;
  for (auto _ : state) {
    const std::size_t i = next % fs->clouds.size();
    runner.run(*fs, i);
    benchmark::ClobberMemory();
    points += static_cast<std::int64_t>(fs->clouds[i].size());
    ++next;
  }
  state.SetItemsProcessed(points);
  state.counters["points_per_frame"] = static_cast<double>(fs->mean_points);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // Rendered once, before any timing; the FrameSets outlive the run.
  static const std::vector<FrameSet> sets = {
      render("long_throw_0.10m", moth::sim::hololens2_long_throw(), 0.1f),
      render("ahat_0.05m", moth::sim::hololens2_ahat(), 0.05f),
  };
  for (const FrameSet& fs : sets) {
    const FrameSet* f = &fs;
    auto add = [&](const char* what, void (*fn)(benchmark::State&, const FrameSet*)) {
      benchmark::RegisterBenchmark((fs.name + "/" + what).c_str(), fn, f)->Unit(benchmark::kMillisecond);
    };
    add("moth_hashed_one_per_endpoint_voxel", integrate_frame<HashedRunner<moth::BeamMode::kOnePerEndpointVoxel>>);
    add("moth_hashed_every_point", integrate_frame<HashedRunner<moth::BeamMode::kEveryPoint>>);
    add("octomap_default", integrate_frame<OctomapDefaultRunner>);
    add("octomap_fastest_lazy_discretize", integrate_frame<OctomapFastestRunner>);
    add("moth_octomap_backend_compute_update",
        integrate_frame<OctomapBackendRunner<moth::OctomapInsertion::kComputeUpdate>>);
    add("moth_octomap_backend_moth_beams", integrate_frame<OctomapBackendRunner<moth::OctomapInsertion::kMothBeams>>);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
