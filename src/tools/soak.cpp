// The soak run (see moth/tools/soak.hpp).

#include "moth/tools/soak.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <ctime>
#include <utility>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "moth/core/error.hpp"
#include "moth/pipeline/voxel_motion_presets.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sim/building.hpp"
#include "moth/sim/depth_camera.hpp"

namespace moth {

const char* soak_preset_name(SoakPreset preset) noexcept {
  return preset == SoakPreset::kAhat ? "ahat" : "long-throw";
}

SoakPreset parse_soak_preset(const std::string& name) {
  if (name == "long-throw") return SoakPreset::kLongThrow;
  if (name == "ahat") return SoakPreset::kAhat;
  raise_invalid("soak preset '", name, "' is not one of long-throw, ahat");
}

void SoakOptions::validate() const {
  if (duration > 0.0) require_in_range("SoakOptions.duration", duration, 1.0, 36000.0);
  if (rate_hz > 0.0) require_in_range("SoakOptions.rate_hz", rate_hz, 0.1, 100.0);
  if (!std::isfinite(duration)) raise_invalid("SoakOptions.duration must be finite");
  if (!std::isfinite(rate_hz)) raise_invalid("SoakOptions.rate_hz must be finite");
  require_in_range("SoakOptions.people", people, 0, 64);
  if (!std::isfinite(eviction_radius)) raise_invalid("SoakOptions.eviction_radius must be finite");
  require_in_range("SoakOptions.voxel_count_every", voxel_count_every, 1, 1000000);
  if (!(start_time >= 0.0) || !(start_time < resolved_duration())) {
    raise_invalid("SoakOptions.start_time must lie in [0, ", resolved_duration(), ") s, got ", start_time);
  }
}

double SoakOptions::resolved_duration() const noexcept {
  if (duration > 0.0) return duration;
  return preset == SoakPreset::kAhat ? 600.0 : 3600.0;
}
double SoakOptions::resolved_rate() const noexcept {
  if (rate_hz > 0.0) return rate_hz;
  return preset == SoakPreset::kAhat ? 45.0 : 5.0;
}
float SoakOptions::resolved_eviction_radius() const noexcept {
  if (eviction_radius >= 0.0) return static_cast<float>(eviction_radius);
  return preset == SoakPreset::kAhat ? 4.0f : 12.0f;
}
std::int64_t SoakOptions::first_frame() const noexcept {
  return static_cast<std::int64_t>(std::ceil(start_time * resolved_rate() - 1e-9));
}
std::int64_t SoakOptions::frame_count() const noexcept {
  const auto all = static_cast<std::int64_t>(std::floor(resolved_duration() * resolved_rate() + 1e-9));
  const std::int64_t n = std::max<std::int64_t>(0, all - first_frame());
  return max_frames > 0 ? std::min(n, max_frames) : n;
}

void write_soak_row(std::ostream& os, const SoakSample& s) {
  char b[512];
  std::snprintf(b, sizeof b, "%lld,%.4f,%.2f,%zu,%zu,%.3f,%.3f,%.3f,%.3f,%zu,%zu,%zu,%zu,%zu,%zu,%.3f,%.3f\n",
                static_cast<long long>(s.frame), s.time, s.rss_mib, s.map_blocks, s.map_voxels, s.map_mib, s.step_ms,
                s.step_cpu_ms, s.render_ms, s.cloud_points, s.dynamic_voxels, s.clusters, s.detections, s.tracks,
                s.people_in_range, s.rig_xy.x(), s.rig_xy.y());
  os << b;
}

std::vector<SoakSample> read_soak_csv(std::istream& in, const std::string& name) {
  std::string line;
  if (!std::getline(in, line) || line != kSoakCsvHeader) {
    throw std::runtime_error(name + ": line 1 is not the soak CSV header");
  }
  std::vector<SoakSample> out;
  long n = 1;
  while (std::getline(in, line)) {
    ++n;
    SoakSample s;
    long long frame = 0;
    double x = 0.0, y = 0.0;
    const int got = std::sscanf(line.c_str(), "%lld,%lf,%lf,%zu,%zu,%lf,%lf,%lf,%lf,%zu,%zu,%zu,%zu,%zu,%zu,%lf,%lf",
                                &frame, &s.time, &s.rss_mib, &s.map_blocks, &s.map_voxels, &s.map_mib, &s.step_ms,
                                &s.step_cpu_ms, &s.render_ms, &s.cloud_points, &s.dynamic_voxels, &s.clusters,
                                &s.detections, &s.tracks, &s.people_in_range, &x, &y);
    if (got != 17) {
      // A run stopped mid-write leaves at most a partial last line: stop there.
      if (in.peek() == std::char_traits<char>::eof()) break;
      throw std::runtime_error(name + ": line " + std::to_string(n) + " has " + std::to_string(got) +
                               " of 17 fields");
    }
    s.frame = frame;
    s.rig_xy = {x, y};
    out.push_back(s);
  }
  return out;
}

double resident_mib() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0.0;
  long size = 0, resident = 0;
  const int got = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  if (got != 2) return 0.0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

namespace {

// CPU time of the calling thread, ms: unlike wall time, it does not count time the thread
// waited for a core on a shared machine.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  const double hi = *mid;
  return 0.5 * (hi + *std::max_element(v.begin(), mid));
}

// Writes pixels [u0, u0 + w) × [v0, v0 + h) of `depth` (range, m) as millimetres into `mm` at
// (du, dv) onwards: the device's encoding, 0 for none.
void to_millimetres(const Image<float>& depth, int u0, int v0, int w, int h, int du, int dv,
                    Image<std::uint16_t>& mm) {
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float m = depth(u0 + u, v0 + v);
      mm(du + u, dv + v) = static_cast<std::uint16_t>(std::clamp(std::lround(m * 1000.0f), 0L, 65535L));
    }
  }
}

}  // namespace

SoakSummary summarise_soak(std::span<const SoakSample> samples, std::int64_t frames_expected,
                           std::int64_t track_records_seen, std::int64_t distinct_tracks) {
  SoakSummary s;
  s.frames = frames_expected;
  s.outputs = static_cast<std::int64_t>(samples.size());
  s.distinct_tracks = distinct_tracks;
  if (samples.empty()) return s;
  const double t0 = samples.front().time, t1 = samples.back().time;
  // The span the samples cover: one frame interval beyond the last (a frame stands for its
  // interval), estimated from the samples themselves.
  const double dt = samples.size() > 1 ? (t1 - t0) / static_cast<double>(samples.size() - 1) : 0.0;
  s.duration = t1 - t0 + dt;
  s.rss_start_mib = samples.front().rss_mib;
  s.rss_end_mib = samples.back().rss_mib;
  s.tail_window = s.duration >= 1200.0 ? 600.0 : 0.5 * s.duration;
  s.timing_window = std::min(60.0, 0.1 * s.duration);
  const double half = t0 + 0.5 * s.duration, tail = t0 + s.duration - s.tail_window;
  std::vector<double> first, last, first_cpu, last_cpu;
  double step_sum = 0.0, render_sum = 0.0;
  for (const SoakSample& x : samples) {
    s.track_records += static_cast<std::int64_t>(x.tracks);
    s.rss_max_mib = std::max(s.rss_max_mib, x.rss_mib);
    if (x.time < half) {
      s.voxels_first_half_max = std::max(s.voxels_first_half_max, x.map_voxels);
      s.rss_first_half_max = std::max(s.rss_first_half_max, x.rss_mib);
    }
    if (x.time >= tail) {
      s.voxels_tail_max = std::max(s.voxels_tail_max, x.map_voxels);
      s.rss_tail_max = std::max(s.rss_tail_max, x.rss_mib);
    }
    if (x.time < t0 + s.timing_window) {
      first.push_back(x.step_ms);
      first_cpu.push_back(x.step_cpu_ms);
    }
    if (x.time >= t0 + s.duration - s.timing_window) {
      last.push_back(x.step_ms);
      last_cpu.push_back(x.step_cpu_ms);
    }
    step_sum += x.step_ms;
    render_sum += x.render_ms;
  }
  s.step_mean_ms = step_sum / static_cast<double>(samples.size());
  s.render_mean_ms = render_sum / static_cast<double>(samples.size());
  s.step_first_median_ms = median(first);
  s.step_last_median_ms = median(last);
  s.step_cpu_first_median_ms = median(first_cpu);
  s.step_cpu_last_median_ms = median(last_cpu);
  s.map_bounded = static_cast<double>(s.voxels_tail_max) <= 1.1 * static_cast<double>(s.voxels_first_half_max) &&
                  s.rss_tail_max <= 1.1 * s.rss_first_half_max;
  auto stable = [](double a, double b) { return a > 0.0 && std::abs(b - a) <= 0.1 * a; };
  s.time_stable = stable(s.step_first_median_ms, s.step_last_median_ms);
  s.cpu_time_stable = stable(s.step_cpu_first_median_ms, s.step_cpu_last_median_ms);
  s.nothing_lost = s.outputs == s.frames && track_records_seen == s.track_records;
  return s;
}

SoakReport run_soak(const SoakOptions& o, const SoakFrameCallback& on_frame) {
  o.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const bool ahat = o.preset == SoakPreset::kAhat;
  const double duration = o.resolved_duration(), rate = o.resolved_rate();

  sim::BuildingParams bp;
  bp.seed = o.seed;
  bp.people = o.people;
  bp.duration = duration;
  const sim::Building building = sim::building_walk(bp);

  const sim::DepthCameraParams cam = ahat ? sim::hololens2_ahat() : sim::hololens2_long_throw();
  const sim::DepthCamera camera(cam);
  const PinholeCamera model(PinholeIntrinsics{cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy});
  VoxelMotionConfig config = ahat ? presets::hololens2_ahat_config() : presets::hololens2_long_throw_config();
  config.map.eviction_radius = o.resolved_eviction_radius();
  VoxelMotionPipeline<PinholeCamera> pipeline(VoxelMotionPreset<PinholeCamera>{model, config});

  SoakReport report;
  report.lap_length = building.lap_length;
  report.laps = building.laps;
  report.building_size = building.size;
  report.start = building.start;
  report.voxel = config.map.resolution;
  report.eviction_radius = config.map.eviction_radius;

  const std::int64_t frames = o.frame_count(), first = o.first_frame();
  // Every record's memory is touched now, so that the records do not show as growth in the
  // resident memory they measure.
  report.samples.resize(static_cast<std::size_t>(frames));
  sim::Rng rng = sim::Rng(o.seed).fork(3000 + static_cast<std::uint64_t>(o.preset));
  // Culling radius: what the camera can reach, plus a margin for a body part's bound.
  const double reach = cam.max_range + 0.5;
  Image<std::uint16_t> mm(cam.width, cam.height, 0);
  std::set<TrackId> ids;
  std::size_t voxels = 0;
  for (std::int64_t k = 0; k < frames; ++k) {
    const std::int64_t f = first + k;
    const double ts = static_cast<double>(f) / rate;
    const Timestamp t = Timestamp::from_seconds(ts);
    const Rigid3d T_world_sensor = building.rig.pose(t);
    const auto r0 = std::chrono::steady_clock::now();
    const sim::Scene scene = sim::snapshot_near(
        building.world, t,
        sim::pinhole_reach(T_world_sensor, reach, cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy));
    const sim::DepthFrame frame = camera.render(scene, T_world_sensor, rng);
    to_millimetres(frame.depth, 0, 0, cam.width, cam.height, 0, 0, mm);
    const auto r1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_ms();
    const VoxelMotionFrame& out = pipeline.step(mm.view(), T_world_sensor, t);
    const double c2 = thread_cpu_ms();
    const auto r2 = std::chrono::steady_clock::now();

    SoakSample s;
    s.frame = f;
    s.time = ts;
    s.render_ms = std::chrono::duration<double, std::milli>(r1 - r0).count();
    s.step_ms = std::chrono::duration<double, std::milli>(r2 - r1).count();
    s.step_cpu_ms = c2 - c1;
    const HashedOccupancyMap& map = pipeline.map();
    s.map_blocks = map.block_count();
    s.map_mib = static_cast<double>(map.memory_bytes()) / (1024.0 * 1024.0);
    if (k % o.voxel_count_every == 0) {
      voxels = 0;
      map.for_each_voxel([&voxels](const VoxelKey&, Occupancy) { ++voxels; });
    }
    s.map_voxels = voxels;
    s.cloud_points = out.cloud_points;
    s.dynamic_voxels = out.dynamic_voxels.size();
    s.clusters = out.clusters.size();
    s.detections = out.detections.size();
    s.tracks = out.tracks.size();
    for (const auto& trk : out.tracks) ids.insert(trk.id);
    for (const auto& a : scene.actors()) {
      if ((a.box.centre - T_world_sensor.translation()).norm() <= cam.max_range) ++s.people_in_range;
    }
    s.rig_xy = T_world_sensor.translation().head<2>();
    s.rss_mib = resident_mib();
    if (on_frame) on_frame(s, out);
    report.samples[static_cast<std::size_t>(k)] = s;
  }
  std::int64_t records = 0;
  for (const SoakSample& s : report.samples) records += static_cast<std::int64_t>(s.tracks);
  report.summary = summarise_soak(report.samples, frames, records, static_cast<std::int64_t>(ids.size()));
  report.summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return report;
}

}  // namespace moth
