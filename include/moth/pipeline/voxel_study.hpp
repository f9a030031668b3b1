#pragma once
/// \file
/// The HMD study's protocol on simulated data (paper 000 section 7 and Table 1): a HoloLens 2
/// long-throw depth camera maps an empty room while worn (~80 s), is put on a table, and a
/// person walks around for ~75 s, entering and leaving the view six times. The
/// `VoxelMotionPipeline` runs twice on the same frames — with map updates, and with the map
/// frozen after mapping — and each run's reported track positions are compared with the
/// person's true position (planar, as the study), split into moving and stationary samples.
/// Part of `moth::tools`; the engine behind `moth-voxel-study`.

#include <cstdint>
#include <string>
#include <vector>

#include "moth/eval/position_error.hpp"
#include "moth/pipeline/voxel_motion_pipeline.hpp"

namespace moth {

/// What to simulate.
struct VoxelStudyOptions {
  std::uint64_t seed = 20240611;   ///< `sim::kDefaultSeed`.
  double mapping_duration = 80.0;  ///< s (the study: about 1 min 20 s)
  double tracking_duration = 75.0; ///< s (the study: about 1 min 15 s)
  double rate_hz = 5.0;            ///< Depth frame rate (long throw: 5 Hz), in (0, 60].
  float resolution = 0.1f;         ///< Map voxel edge, m (the study: 0.1 m).
  VoxelMotionParams pipeline = default_pipeline();  ///< Everything else.
  /// A track position farther than this (m) from the person is a false position, not an error.
  double gate = 1.0;
  void validate() const;
  /// The pipeline settings moth's results are reported with.
  [[nodiscard]] static VoxelMotionParams default_pipeline();
};

/// A reported track position with no person within the gate.
struct FalsePosition {
  double time = 0.0;         ///< s
  TrackId track = kNoTrack;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world xy, m
};

/// One configuration's results: the study's Table 1 rows and track statistics.
struct VoxelStudyRun {
  bool map_updates = false;
  PositionErrorReport position;   ///< total / stationary / moving mean, max, count
  double detections_per_second = 0.0;  ///< paired track positions per second of tracking phase
  std::int64_t tracks = 0;        ///< confirmed tracks of the tracking phase
  std::int64_t false_tracks = 0;  ///< confirmed tracks never within `gate` of the person
  std::int64_t false_positions = 0;  ///< reported positions farther than `gate` from the person
  std::int64_t mapping_false_tracks = 0;  ///< confirmed tracks during mapping (nobody there)
  double seconds_per_frame = 0.0; ///< pipeline wall time per frame (rendering excluded)
  std::vector<FalsePosition> false_position_list;  ///< tracking and mapping phase
};

/// Results of both configurations.
struct VoxelStudyReport {
  VoxelStudyRun with_updates, without_updates;
  int frames = 0;               ///< frames processed (mapping + tracking)
  double person_in_view_s = 0;  ///< seconds the person was at least 10 % visible
  int view_entries = 0;         ///< times the person entered the view
};

/// Runs the protocol (see the file comment). Deterministic for equal options.
[[nodiscard]] VoxelStudyReport run_voxel_study(const VoxelStudyOptions& options = {});

/// The study's Table 1 voxel-grid columns: with map updates, without.
struct StudyTableColumn {
  double total_mean, total_max;
  std::int64_t total_n;
  double stationary_mean, stationary_max;
  std::int64_t stationary_n;
  double moving_mean, moving_max;
  std::int64_t moving_n;
};
inline constexpr StudyTableColumn kStudyVoxelWithUpdates{0.155, 0.578, 455, 0.021, 0.055, 100, 0.195, 0.578, 351};
inline constexpr StudyTableColumn kStudyVoxelNoUpdates{0.112, 0.331, 472, 0.020, 0.062, 103, 0.140, 0.331, 365};

}  // namespace moth
