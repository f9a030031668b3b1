// Whole-frame cost of the VoxelMotionPipeline — depth image → cloud → occupancy map → six-case
// differencing → dynamic clusters → tracker — on simulated HoloLens 2 frames of the HMD study
// scene: AHAT (512×512, 0.05 m voxels) and long throw (320×288, 0.1 m voxels), with the headset on
// the table and the person walking. The map is built first (the mapping phase at the sensor's
// rate), then each iteration processes one frame, cycling through 30 rendered frames with
// increasing timestamps. Goal (issue 4): a whole AHAT frame in under 5 ms on one core.
#include <benchmark/benchmark.h>

#include <vector>

#include <moth/pipeline/voxel_motion_pipeline.hpp>
#include <moth/pipeline/voxel_motion_presets.hpp>
#include <moth/sensor/pinhole_camera.hpp>
#include <moth/sim/depth_camera.hpp>
#include <moth/sim/scenarios.hpp>

namespace {

struct Setup {
  moth::sim::DepthCameraParams camera;
  moth::VoxelMotionConfig (*config)();  ///< The sensor's preset.
};

struct Frames {
  std::vector<moth::sim::DepthFrame> mapping, tracking;
};

Frames render(const moth::sim::DepthCameraParams& cp) {
  moth::sim::HmdStudyParams sp;
  sp.mapping_duration = 20.0;
  const moth::sim::Scenario s = moth::sim::hmd_study_scene(sp);
  const moth::sim::DepthCamera cam(cp);
  const moth::sim::AnyRig& rig = s.rig("hmd");
  moth::sim::Rng rng(1);
  Frames f;
  for (double t = 0.0; t < sp.mapping_duration; t += 0.5) {
    const auto ts = moth::Timestamp::from_seconds(t);
    f.mapping.push_back(cam.render(s.world.snapshot(ts), rig.pose(ts), rng));
  }
  // Tracking phase: the person enters the view about 8 s after the headset is put down.
  for (int k = 0; k < 30; ++k) {
    const auto ts = moth::Timestamp::from_seconds(sp.mapping_duration + 8.0 + k / cp.frame_rate);
    f.tracking.push_back(cam.render(s.world.snapshot(ts), rig.pose(ts), rng));
  }
  return f;
}

void BM_VoxelMotionFrame(benchmark::State& state, Setup setup) {
  const Frames frames = render(setup.camera);
  const auto& cp = setup.camera;
  moth::VoxelMotionPipeline pipeline(moth::VoxelMotionPreset<moth::PinholeCamera>{
      moth::PinholeCamera(moth::PinholeIntrinsics{cp.width, cp.height, cp.fx, cp.fy, cp.cx, cp.cy}),
      setup.config()});
  double t = 0.0;
  for (const auto& f : frames.mapping) {
    (void)pipeline.step(f.depth.view(), f.T_world_sensor, moth::Timestamp::from_seconds(t));
    t += 0.5;
  }
  pipeline.set_map_updates(false);
  std::size_t i = 0, points = 0, dynamic = 0;
  for (auto _ : state) {
    const auto& f = frames.tracking[i++ % frames.tracking.size()];
    t += 1.0 / cp.frame_rate;
    const auto& out = pipeline.step(f.depth.view(), f.T_world_sensor, moth::Timestamp::from_seconds(t));
    points += out.cloud_points;
    dynamic += out.dynamic_voxels.size();
    benchmark::DoNotOptimize(out.tracks.data());
  }
  state.counters["points"] = benchmark::Counter(static_cast<double>(points) / static_cast<double>(state.iterations()));
  state.counters["dynamic_voxels"] =
      benchmark::Counter(static_cast<double>(dynamic) / static_cast<double>(state.iterations()));
  state.SetItemsProcessed(state.iterations());
}

// AHAT reports range modulo 1.055 m: only the first metre is unambiguous (hands, a close person).
// The presets: AHAT 5 cm voxels, 2.5 cm downsampling, depth to 1.05 m; long throw 10 cm voxels,
// 5 cm downsampling, depth to 6 m.
BENCHMARK_CAPTURE(BM_VoxelMotionFrame, ahat_512x512_5cm,
                  Setup{moth::sim::hololens2_ahat(), &moth::presets::hololens2_ahat_config})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VoxelMotionFrame, long_throw_320x288_10cm,
                  Setup{moth::sim::hololens2_long_throw(), &moth::presets::hololens2_long_throw_config})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
