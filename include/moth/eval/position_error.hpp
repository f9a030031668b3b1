#pragma once
/// \file
/// Position-error statistics of tracked objects against ground-truth positions, as in the HMD
/// study's Table 1 (Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking via Head-Mounted
/// Displays", VAM-HRI 2023): mean / max / count of the error overall and split by whether the
/// ground truth was stationary or moving, plus RMSE, ADE/FDE over trajectories, the mean 3D IoU
/// of matched boxes, and a CloudCompare-style cloud-to-cloud distance between trajectories.

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <vector>

#include "moth/geometry/box3.hpp"

namespace moth {

/// One instant: ground-truth and estimated positions (metres, one common frame, e.g. world),
/// optionally with boxes.
struct PositionFrame {
  double time = 0.0;                               ///< Seconds; strictly increasing over frames.
  std::vector<std::int64_t> gt_ids;                ///< Ground-truth object ids, unique per frame.
  std::vector<Eigen::Vector3d> gt_positions;       ///< One per `gt_ids`.
  std::vector<std::int64_t> estimate_ids;          ///< Estimate ids (used by `kById`), unique.
  std::vector<Eigen::Vector3d> estimate_positions; ///< One per `estimate_ids`.
  std::vector<Box3> gt_boxes;        ///< Empty, or one per ground truth (for the mean IoU).
  std::vector<Box3> estimate_boxes;  ///< Empty, or one per estimate.
};

/// How estimates are paired with ground truth in each frame.
enum class PositionAssociation {
  /// Already associated by the caller: an estimate pairs with the ground truth of equal id.
  kById,
  /// One-to-one assignment minimising the summed distance, pairs farther than `gate` excluded
  /// (optimal, not greedy: `solve_linear_assignment(distance, gate)`).
  kNearest,
};

/// Parameters of `evaluate_position_error`.
struct PositionErrorParams {
  /// A ground truth moving slower than this (m/s) counts as stationary, otherwise as moving.
  double moving_speed_threshold = 0.1;
  PositionAssociation association = PositionAssociation::kNearest;  ///< Pairing rule.
  /// Largest distance (m) of a `kNearest` pair; > 0, may be +inf.
  double gate = std::numeric_limits<double>::infinity();
  /// Measure distances and speeds in the xy plane only (the HMD study disregarded height).
  bool planar = false;
  /// Throws `InvalidArgument` unless the threshold is finite and >= 0 and the gate is > 0.
  void validate() const;
};

/// Statistics of a set of errors (metres). All zero when `count == 0`.
struct ErrorStats {
  std::int64_t count = 0;  ///< Number of paired samples.
  double mean = 0.0;       ///< Mean error.
  double max = 0.0;        ///< Largest error.
  double rmse = 0.0;       ///< Root mean square error.
};

/// The report of `evaluate_position_error`.
struct PositionErrorReport {
  ErrorStats total;       ///< Every pair ("Total error").
  ErrorStats stationary;  ///< Pairs whose ground truth moved slower than the threshold.
  ErrorStats moving;      ///< Pairs whose ground truth moved at or above the threshold.
  /// ADE: per ground-truth trajectory, the mean error of its pairs; averaged over trajectories
  /// (each trajectory weighs equally, unlike `total.mean`).
  double ade = 0.0;
  /// FDE: per trajectory, the error of its last pair in time; averaged over trajectories.
  double fde = 0.0;
  std::int64_t trajectories = 0;         ///< Ground-truth ids with at least one pair.
  std::int64_t unmatched_gt = 0;         ///< Ground-truth samples left unpaired.
  std::int64_t unmatched_estimates = 0;  ///< Estimates left unpaired.
  double mean_iou = 0.0;       ///< Mean 3D IoU (`moth::iou`) of paired boxes, when given.
  std::int64_t iou_count = 0;  ///< Number of paired boxes averaged in `mean_iou`.
};

/// Pairs estimates with ground truth per frame and reports the errors. The ground-truth speed of
/// a sample is the central difference between the previous and next frames in which the same
/// ground-truth id appears (one-sided at the ends of its track; 0, hence stationary, for an id
/// seen once). Throws `InvalidArgument` on size mismatches, duplicate ids, non-finite values or
/// times that do not increase.
[[nodiscard]] PositionErrorReport evaluate_position_error(const std::vector<PositionFrame>& frames,
                                                          const PositionErrorParams& params = {});

/// Distance statistics from each point of `compared` to its nearest point of `reference`
/// (CloudCompare's cloud-to-cloud distance, as in the study's Table 1).
struct CloudDistanceStats {
  std::int64_t count = 0;  ///< Points of `compared`.
  double mean = 0.0;       ///< Mean nearest distance (m).
  double std_dev = 0.0;    ///< Population standard deviation (m).
  double max = 0.0;        ///< Largest nearest distance (m).
};

/// Cloud-to-cloud distance from `compared` to `reference` (brute force, O(n·m); fine for
/// trajectories of thousands of points). `planar` ignores z. Throws when `reference` is empty
/// while `compared` is not, or on non-finite points.
[[nodiscard]] CloudDistanceStats cloud_to_cloud_distance(
    const std::vector<Eigen::Vector3d>& compared, const std::vector<Eigen::Vector3d>& reference,
    bool planar = false);

}  // namespace moth
