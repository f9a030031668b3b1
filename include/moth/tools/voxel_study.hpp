#pragma once
/// \file
/// The HMD study's protocols on simulated data (Bösing, Puljiz & Hein, "MOTH: Moving Object
/// Tracking via Head-Mounted Displays", VAM-HRI 2023, section 7 and Table 1). A HoloLens 2
/// long-throw depth camera maps an empty room while worn, is put on a table, and a person walks
/// in view: either inside a tracking area for 97 s with stops (Experiment 3, where Table 1 comes
/// from: `sim::hmd_tracking_scene`) or entering and leaving the view six times in ~75 s
/// (Experiment 1: `sim::hmd_study_scene`). The `VoxelMotionPipeline` runs twice on the same
/// frames — with map updates, and with the map frozen after mapping — and each run's reported
/// track positions are compared with the person's true position (planar, as the study), split
/// into moving and stationary samples.
/// Part of `moth::tools`; the engine behind `moth-voxel-study`.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "moth/eval/position_error.hpp"
#include "moth/pipeline/voxel_motion_pipeline.hpp"
#include "moth/pipeline/voxel_motion_presets.hpp"

namespace moth {

/// Which of the HMD study's data sets `run_voxel_study` simulates.
enum class StudyProtocol {
  /// Experiment 3, the source of Table 1: 30 s mapping, then a person walks inside a tracking
  /// area in view for 97 s, ~22 % of the time standing still (`sim::hmd_tracking_scene`).
  kTracking,
  /// Experiment 1: 80 s mapping, then a person enters and leaves the view six times in 75 s
  /// (`sim::hmd_study_scene`).
  kEntries,
};

/// What to simulate.
struct VoxelStudyOptions {
  StudyProtocol protocol = StudyProtocol::kTracking;  ///< Which data set.
  std::uint64_t seed = 20240611;   ///< `sim::kDefaultSeed`.
  /// Headset worn, nobody present, s, in [10, 600]; unset: the protocol's (`mapping_seconds`).
  std::optional<double> mapping_duration;
  /// Person walking, s, in [10, 600] (kTracking) or [40, 600] (kEntries); unset: the
  /// protocol's (`tracking_seconds`).
  std::optional<double> tracking_duration;
  double rate_hz = 5.0;            ///< Depth frame rate (long throw: 5 Hz), in (0, 60].
  /// The pipeline's stages: the HoloLens 2 long-throw preset (10 cm voxels, the study's) with
  /// `centre_offset` 0.1 m (see `default_pipeline`).
  VoxelMotionConfig pipeline = default_pipeline();
  /// A track position farther than this (m) from the person is a false position, not an error.
  double gate = 1.0;
  void validate() const;
  /// `mapping_duration`, or the protocol's: 30 s (kTracking; the study does not say) or 80 s
  /// (kEntries; the study: about 1 min 20 s).
  [[nodiscard]] double mapping_seconds() const;
  /// `tracking_duration`, or the protocol's: 97 s (kTracking, the study's) or 75 s (kEntries;
  /// the study: about 1 min 15 s).
  [[nodiscard]] double tracking_seconds() const;
  /// The pipeline settings moth's results are reported with: `presets::hololens2_long_throw`
  /// with `centre_offset` = 0.1 m. The offset moves each detection from the visible surface
  /// towards the body's centre; 0.1 m was chosen for this simulator's ground-truth point (the
  /// centre of the box around the body parts), so it is the study tool's choice, not a preset's.
  [[nodiscard]] static VoxelMotionConfig default_pipeline();
};

/// A reported track position with no person within the gate.
struct FalsePosition {
  double time = 0.0;         ///< s
  TrackId track = kNoTrack;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world xy, m
};

/// One tracking-phase frame of one configuration, for diagnosis (`moth-voxel-study --verbose`).
struct StudyRunFrame {
  std::int32_t dynamic_voxels = 0;  ///< Dynamic voxels the pipeline reported.
  std::int32_t clusters = 0;        ///< Dynamic-voxel clusters ...
  std::int32_t person_clusters = 0; ///< ... of which classified as person.
  std::int32_t detections = 0;      ///< Detections handed to the tracker.
  std::int32_t tracks = 0;          ///< Confirmed tracks reported.
  TrackId track = kNoTrack;         ///< The reported track nearest the person, within `gate`.
  double error = 0.0;               ///< Its planar distance to the person, m (when `track` is set).
};

/// One configuration's results: the study's Table 1 rows and track statistics.
struct VoxelStudyRun {
  bool map_updates = false;
  PositionErrorReport position;   ///< total / stationary / moving mean, max, count
  /// Paired track positions per second of the person's walk (`tracking_seconds`); the study's
  /// Table 1 gives 472 / 97 s = 4.87 /s without map updates, 455 / 97 s = 4.69 /s with.
  double detections_per_second = 0.0;
  std::int64_t tracks = 0;        ///< confirmed tracks of the tracking phase
  std::int64_t false_tracks = 0;  ///< confirmed tracks never within `gate` of the person
  std::int64_t false_positions = 0;  ///< reported positions farther than `gate` from the person
  std::int64_t mapping_false_tracks = 0;  ///< confirmed tracks during mapping (nobody there)
  double seconds_per_frame = 0.0; ///< pipeline wall time per frame (rendering excluded)
  std::vector<FalsePosition> false_position_list;  ///< tracking and mapping phase
  std::vector<StudyRunFrame> frame_list;  ///< one per `VoxelStudyReport::frame_list` entry
};

/// The person (id 1) in one tracking-phase frame.
struct StudyFrame {
  double time = 0.0;              ///< s
  bool present = false;           ///< The person exists (the fields below are set).
  double visible_fraction = 0.0;  ///< `sim::visibility(...).fraction()`, in [0, 1].
  double speed = 0.0;             ///< Walking speed, m/s.
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< Box centre, world xy, m.
};

/// Results of both configurations.
struct VoxelStudyReport {
  VoxelStudyRun with_updates, without_updates;
  StudyProtocol protocol = StudyProtocol::kTracking;  ///< What was simulated.
  double mapping_seconds = 0.0;   ///< s, as run
  double tracking_seconds = 0.0;  ///< s, as run (the person's walk)
  int frames = 0;               ///< frames processed (mapping + tracking)
  /// Tracking-phase frames in which the person was at least 10 % visible: the detections a
  /// run could have made; `position.total.count / possible_frames` is its detection rate.
  int possible_frames = 0;
  double person_in_view_s = 0;  ///< seconds the person was at least 10 % visible
  int view_entries = 0;         ///< times the person entered the view
  std::vector<StudyFrame> frame_list;  ///< every tracking-phase frame
};

/// Runs the protocol (see the file comment). Deterministic for equal options.
[[nodiscard]] VoxelStudyReport run_voxel_study(const VoxelStudyOptions& options = {});

/// Length of the study's Experiment 3 recording behind Table 1, s.
inline constexpr double kStudyTrackingSeconds = 97.0;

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
