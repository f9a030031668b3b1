// Whole-tracker throughput on the shared KITTI PointRCNN detections (all three classes, the
// 10 train sequences, 4100 frames): frames per second of moth's KITTI tracker with its default
// configuration and with AB3DMOT's settings. AB3DMOT reports about 200 FPS (Python); the goal is
// more than 10,000 FPS on one core. Needs the data (MOTH_DATA_DIR, default ../shared/data):
// without it the benchmark reports an error and measures nothing.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <moth/io/kitti.hpp>
#include <moth/io/seqmap.hpp>
#include <moth/tools/kitti_tracking.hpp>

namespace fs = std::filesystem;

namespace {

struct Sequence {
  std::vector<moth::io::KittiDetection> detections;
  int frames = 0;
};

fs::path data_dir() {
  if (const char* env = std::getenv("MOTH_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return fs::path(MOTH_SOURCE_DIR) / ".." / "shared" / "data";
}

const std::vector<Sequence>& sequences() {
  static const std::vector<Sequence> seqs = [] {
    std::vector<Sequence> out;
    const fs::path kitti = data_dir() / "kitti-tracking";
    if (!fs::exists(kitti)) return out;
    for (const auto& e : moth::io::read_seqmap(kitti / "evaluate_tracking.seqmap.train")) {
      Sequence s;
      s.frames = e.end_frame;
      for (const char* cls : {"Car", "Pedestrian", "Cyclist"}) {
        const fs::path p = kitti / "detections" / (std::string("pointrcnn_") + cls) / (e.name + ".txt");
        if (!fs::exists(p)) continue;
        auto d = moth::io::read_kitti_detections(p);
        s.detections.insert(s.detections.end(), d.begin(), d.end());
      }
      out.push_back(std::move(s));
    }
    return out;
  }();
  return seqs;
}

void run(benchmark::State& state, const moth::KittiTrackingConfig& config) {
  const auto& seqs = sequences();
  if (seqs.empty()) {
    state.SkipWithError("KITTI data not found (set MOTH_DATA_DIR)");
    return;
  }
  std::int64_t frames = 0;
  for (auto _ : state) {
    for (const auto& s : seqs) {
      auto rows = moth::track_kitti_sequence(s.detections, s.frames, config);
      benchmark::DoNotOptimize(rows.data());
      frames += s.frames;
    }
  }
  state.counters["frames_per_second"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_KittiTrackerDefaults(benchmark::State& state) { run(state, moth::KittiTrackingConfig::defaults()); }
void BM_KittiTrackerAb3dmotSettings(benchmark::State& state) { run(state, moth::KittiTrackingConfig::ab3dmot()); }

}  // namespace

BENCHMARK(BM_KittiTrackerDefaults)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KittiTrackerAb3dmotSettings)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
