#pragma once
/// \file
/// moth's main job on built-in data: people walking in a simulated room, seen by a static and a
/// head-mounted rig; per frame a simulated detector (range-dependent noise, misses for partly
/// hidden people, label confusion, clutter) feeds a ground-plane tracker (constant-velocity
/// Kalman filter, Mahalanobis cost with a χ² gate, GNN association, tentative → confirmed
/// tracks, as the HMD study's tracker), and the tracks are scored against ground truth (HOTA,
/// CLEAR, IDF1, and the study's Table 1 position errors). Part of `moth::tools`; the engine
/// behind `moth-demo`.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "moth/core/types.hpp"
#include "moth/eval/clear.hpp"
#include "moth/eval/hota.hpp"
#include "moth/eval/identity.hpp"
#include "moth/eval/position_error.hpp"
#include "moth/track/constant_velocity_tracker.hpp"

namespace moth {

/// What to simulate and how to track it.
struct SimTrackingOptions {
  std::uint64_t seed = 20240611;  ///< Scene and noise seed (`sim::kDefaultSeed`).
  int people = 4;                 ///< in [1, 32]
  double duration = 40.0;         ///< s, in [1, 3600]
  double rate_hz = 5.0;           ///< Frame rate (HoloLens 2 long throw: 5 Hz), in (0, 100]
  double min_visible_fraction = 0.1;  ///< A person counts as visible (ground truth) above this.
  double acceleration_psd = 1.0;      ///< Tracker's constant-velocity process noise, m²/s³.
  double gate_probability = 0.999;    ///< χ² gate of the Mahalanobis cost.
  double max_distance = 0.8;          ///< ... and a distance gate, m (a person walks ~0.3 m a frame)
  int confirm_hits = 3;               ///< tentative → confirmed after this many hits ...
  int confirm_window = 5;             ///< ... within this many frames
  int max_misses = 15;                ///< deleted after more misses (15: the HMD study)
  void validate() const;
  /// The tracker's parameters (the fields above).
  [[nodiscard]] GroundPlaneTrackerParams tracker_params() const;
};

/// Ground truth or a track at one instant, for plots.
struct SimTrackPoint {
  double time = 0.0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< World xy, m.
};

/// Results for one rig.
struct SimRigReport {
  std::string rig;
  int frames = 0;
  std::int64_t detections = 0;      ///< Simulated detections, clutter included.
  std::int64_t false_detections = 0;
  HotaMetrics hota;
  ClearMetrics clear;
  IdentityMetrics identity;
  PositionErrorReport position;
  std::map<std::int64_t, std::vector<SimTrackPoint>> truth;   ///< Visible ground truth per actor.
  std::map<std::int64_t, std::vector<SimTrackPoint>> tracks;  ///< Reported tracks per id.
  std::vector<Eigen::Vector2d> rig_path;                      ///< Sensor xy per frame.
  double seconds = 0.0;  ///< Wall time of simulation + tracking + scoring.
};

/// Results of the whole run.
struct SimTrackingReport {
  std::vector<SimRigReport> rigs;
  Eigen::Vector2d room_size = Eigen::Vector2d::Zero();  ///< Room spans [0, x] × [0, y], m.
};

/// Runs the main job (see the file comment). Deterministic for equal options. Throws
/// `InvalidArgument` for invalid options.
[[nodiscard]] SimTrackingReport run_sim_tracking(const SimTrackingOptions& options = {});

}  // namespace moth
