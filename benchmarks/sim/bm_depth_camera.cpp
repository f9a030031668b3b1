// Rendering cost of the scene simulator's depth camera: one HoloLens 2 long-throw frame
// (320×288) of the multi-person room with three people, from the static rig. The simulator is
// the built-in default data of the tests and the demo, so its speed bounds their run time; it
// has no peer (the previous unit-test bound was 50 ms a frame, now measured here instead).
#include <benchmark/benchmark.h>

#include <moth/sim/depth_camera.hpp>
#include <moth/sim/scenarios.hpp>

namespace {

void BM_RenderLongThrowRoomWithThreePeople(benchmark::State& state) {
  const moth::sim::Scenario sc = moth::sim::multi_person_room({.seed = 1, .people = 3, .duration = 10});
  const moth::sim::DepthCamera cam(moth::sim::hololens2_long_throw());
  const moth::sim::Scene scene = sc.world.snapshot(moth::Timestamp::from_seconds(3.0));
  const moth::Rigid3d T = sc.rig("static").pose(moth::Timestamp::from_seconds(3.0));
  moth::sim::Rng rng(1);
  for (auto _ : state) {
    const moth::sim::DepthFrame f = cam.render(scene, T, rng);
    benchmark::DoNotOptimize(f.depth.view().row(0));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderLongThrowRoomWithThreePeople)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
