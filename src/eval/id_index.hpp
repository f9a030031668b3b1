#pragma once
// Internal to moth::tools (not installed): relabels a sequence's ids to contiguous indices, as
// TrackEval's datasets do before calling the metrics (sorted unique ids -> 0, 1, ...).

#include <cstdint>
#include <vector>

#include "moth/eval/sequence.hpp"

namespace moth::detail {

/// A sequence's ids as contiguous indices per frame, with per-id detection counts.
struct IdIndex {
  std::vector<std::vector<int>> gt;       ///< Per frame, the index of each ground truth.
  std::vector<std::vector<int>> tracker;  ///< Per frame, the index of each tracker output.
  int num_gt_ids = 0;                     ///< Distinct ground-truth ids.
  int num_tracker_ids = 0;                ///< Distinct tracker ids.
  std::vector<double> gt_count;           ///< Detections per ground-truth id.
  std::vector<double> tracker_count;      ///< Detections per tracker id.
  std::int64_t num_gt_dets = 0;           ///< All ground-truth detections.
  std::int64_t num_tracker_dets = 0;      ///< All tracker detections.
};

/// Builds the index (the sequence must be valid).
IdIndex index_ids(const EvalSequence& sequence);

/// The similarity of one frame as a gt × tracker matrix (0×0 frames expanded to the right
/// empty shape).
const Eigen::MatrixXd& frame_similarity(const EvalFrame& frame, Eigen::MatrixXd& storage);

}  // namespace moth::detail
