#pragma once
/// \file
/// The soak run, the engine behind `moth-soak`: `VoxelMotionPipeline` with a HoloLens 2 preset
/// (long throw: 60 simulated minutes at 5 Hz; AHAT: 10 minutes at 45 Hz) on simulated depth
/// frames while the head-mounted rig walks laps through a building (`sim::building_walk`:
/// corridor, 10 rooms, people walking) and comes back to where it started. Per frame it records
/// resident memory, the occupancy map's size, the pipeline's frame time (without rendering) and
/// the renderer's, tracks and detections; at the end it checks the goals: memory stays bounded
/// (the map's size levels off under eviction), the last minute's median frame time is within
/// 10 % of the first minute's, and every frame gave an output. Part of `moth::tools`.
///
/// The depth frames are rendered by `sim::DepthCamera` (`hololens2_long_throw` or
/// `hololens2_ahat`) and handed to the pipeline as the device does: `uint16_t` millimetres of
/// range along each pixel's ray, with exact sensor poses.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "moth/pipeline/voxel_motion_pipeline.hpp"

namespace moth {

/// The pipeline preset a soak run exercises.
enum class SoakPreset : std::uint8_t {
  kLongThrow,  ///< `presets::hololens2_long_throw`, 320 × 288 at 5 Hz, 10 cm voxels.
  kAhat,       ///< `presets::hololens2_ahat`, 512 × 512 at 45 Hz, 5 cm voxels.
};

/// "long-throw" or "ahat".
[[nodiscard]] const char* soak_preset_name(SoakPreset preset) noexcept;
/// The preset called `name` ("long-throw", "ahat"); throws `InvalidArgument` otherwise.
[[nodiscard]] SoakPreset parse_soak_preset(const std::string& name);

/// What to run. Fields ≤ 0 where noted take the preset's default.
struct SoakOptions {
  SoakPreset preset = SoakPreset::kLongThrow;
  /// Simulated time, s, in [1, 36000]; ≤ 0: the preset's (long throw 3600, AHAT 600).
  double duration = 0.0;
  /// Frame rate, Hz, in [0.1, 100]; ≤ 0: the preset's (long throw 5, AHAT 45).
  double rate_hz = 0.0;
  std::uint64_t seed = 20240611;  ///< Scene and noise seed (`sim::kDefaultSeed`).
  /// Stop after this many frames (a short run; the scene is the full duration's); ≤ 0: all.
  std::int64_t max_frames = 0;
  /// Simulated time of the first frame, s, in [0, duration): a run of one stretch of the walk
  /// (the scene and the frame numbers are the full run's). The map starts empty there; with
  /// eviction it holds only the sensor's recent neighbourhood, so a lead-in of ~20 s reproduces
  /// a moment of the full run (AHAT: 84,092 known voxels at 303.6 s from a start at 280 s, 84,046
  /// in the full run of session 11).
  double start_time = 0.0;
  int people = 10;                ///< in [0, 64]
  /// Map blocks farther than this (m) from the sensor are evicted
  /// (`HashedOccupancyMapParams::eviction_radius`); < 0: the preset's soak default (long
  /// throw 12 m, twice the 6 m depth range; AHAT 4 m); 0: no eviction.
  double eviction_radius = -1.0;
  /// Count the map's known voxels every this many frames (a pass over every block), ≥ 1; the
  /// block count is recorded every frame.
  int voxel_count_every = 1;

  /// Throws `InvalidArgument` naming the first bad field.
  void validate() const;
  [[nodiscard]] double resolved_duration() const noexcept;
  [[nodiscard]] double resolved_rate() const noexcept;
  [[nodiscard]] float resolved_eviction_radius() const noexcept;
  /// Index of the first frame (at `start_time` or the first after it).
  [[nodiscard]] std::int64_t first_frame() const noexcept;
  /// Frames the run processes: from `first_frame()` to duration × rate, capped by `max_frames`.
  [[nodiscard]] std::int64_t frame_count() const noexcept;
};

/// One frame's record.
struct SoakSample {
  std::int64_t frame = 0;
  double time = 0.0;              ///< Simulated time, s.
  double rss_mib = 0.0;           ///< Resident memory of the process after the frame, MiB.
  std::size_t map_blocks = 0;     ///< Allocated map blocks.
  std::size_t map_voxels = 0;     ///< Known map voxels (last count, see `voxel_count_every`).
  double map_mib = 0.0;           ///< Heap held by the map (`memory_bytes`), MiB.
  double step_ms = 0.0;           ///< `VoxelMotionPipeline::step` wall time, ms.
  /// ... and the thread's CPU time in it, ms (on a shared machine, the part that is the
  /// pipeline's own work rather than waiting for a core).
  double step_cpu_ms = 0.0;
  double render_ms = 0.0;         ///< Scene snapshot, rendering and conversion to mm, ms.
  std::size_t cloud_points = 0;   ///< Points the pipeline integrated.
  std::size_t dynamic_voxels = 0;
  std::size_t clusters = 0;
  std::size_t detections = 0;
  std::size_t tracks = 0;         ///< Tracks reported this frame.
  /// People the sensor could see (truth): within its maximum range and view cone.
  std::size_t people_in_range = 0;
  Eigen::Vector2d rig_xy = Eigen::Vector2d::Zero();  ///< Sensor position, m.
};

/// The goals' measures (see the file comment) over a run's samples.
struct SoakSummary {
  std::int64_t frames = 0;          ///< Frames run.
  std::int64_t outputs = 0;         ///< Frames that gave an output record.
  std::int64_t track_records = 0;   ///< Σ tracks over frames.
  std::int64_t distinct_tracks = 0; ///< Distinct track ids reported.
  double duration = 0.0;            ///< Simulated time covered, s.
  double rss_start_mib = 0.0, rss_end_mib = 0.0, rss_max_mib = 0.0;
  /// The window the level-off test compares with the first half: the last 10 minutes, or the
  /// second half when the run is shorter than 20 minutes, s.
  double tail_window = 0.0;
  std::size_t voxels_first_half_max = 0, voxels_tail_max = 0;
  double rss_first_half_max = 0.0, rss_tail_max = 0.0;
  /// Median step time over the first and last minute (or tenth of the run when shorter), ms.
  double step_first_median_ms = 0.0, step_last_median_ms = 0.0;
  double step_cpu_first_median_ms = 0.0, step_cpu_last_median_ms = 0.0;  ///< the same, CPU time
  double render_mean_ms = 0.0, step_mean_ms = 0.0;
  double timing_window = 0.0;       ///< The first/last window's length, s.
  bool map_bounded = false;     ///< tail max ≤ 1.1 × first half's, for voxels and RSS.
  bool time_stable = false;     ///< |last − first| ≤ 10 % of first (wall time).
  bool cpu_time_stable = false; ///< the same for the CPU time.
  bool nothing_lost = false;    ///< outputs == frames and the track records add up.
  double wall_seconds = 0.0;    ///< Wall time of the run.
};

/// What `run_soak` returns.
struct SoakReport {
  std::vector<SoakSample> samples;
  SoakSummary summary;
  double lap_length = 0.0;  ///< m
  int laps = 0;             ///< whole laps in the full duration
  Eigen::Vector2d building_size = Eigen::Vector2d::Zero();  ///< m
  Eigen::Vector2d start = Eigen::Vector2d::Zero();          ///< lap start, m
  float voxel = 0.0f;             ///< map resolution, m
  float eviction_radius = 0.0f;   ///< m (0: none)
};

/// Called after each frame with its record and the pipeline's output (e.g. to write tracks as
/// they come); a throw ends the run.
using SoakFrameCallback = std::function<void(const SoakSample&, const VoxelMotionFrame&)>;

/// Runs the soak (see the file comment), calling `on_frame` after each frame when set.
/// Deterministic for equal options except for the timings and memory. Throws `InvalidArgument`
/// for invalid options.
[[nodiscard]] SoakReport run_soak(const SoakOptions& options, const SoakFrameCallback& on_frame = {});

/// The goals' measures of `samples` (frames in order, at `rate_hz`), given the number of track
/// records a consumer received (`track_records_seen`, e.g. rows written): `nothing_lost` needs
/// it to equal Σ tracks. `wall_seconds` is left 0.
[[nodiscard]] SoakSummary summarise_soak(std::span<const SoakSample> samples, std::int64_t frames_expected,
                                         std::int64_t track_records_seen, std::int64_t distinct_tracks);

/// The header line of a soak CSV (one `SoakSample` a row, `DIR/soak_PRESET.csv` of `moth-soak`).
inline constexpr const char* kSoakCsvHeader =
    "frame,time,rss_mib,map_blocks,map_voxels,map_mib,step_ms,step_cpu_ms,render_ms,cloud_points,dynamic_voxels,"
    "clusters,detections,tracks,people_in_range,rig_x,rig_y";
/// Writes `s` as one CSV row (newline included).
void write_soak_row(std::ostream& os, const SoakSample& s);
/// The rows of a soak CSV read from `in` (`name` for messages). A partial last line (a run
/// stopped mid-write) is dropped; a bad header or a bad line before the last throws
/// `std::runtime_error` naming `name` and the line.
[[nodiscard]] std::vector<SoakSample> read_soak_csv(std::istream& in, const std::string& name);

/// Resident set size of this process, MiB (/proc/self/statm; 0 where unavailable).
[[nodiscard]] double resident_mib();

}  // namespace moth
