#pragma once
/// \file
/// The evaluators' input: plain per-frame records of ground-truth and tracker ids with the
/// similarity between them, never pipeline internals. Build the similarity with the helpers in
/// `moth/eval/similarity.hpp` (2D/3D box IoU, positions) or any callback.
///
/// The records are what TrackEval calls the preprocessed data of one sequence and one class:
/// whatever filtering a benchmark prescribes (KITTI's DontCare regions, distractor classes,
/// minimum heights, ...) happens before, in the caller.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace moth {

/// One frame: the ground-truth objects and tracker outputs present, by id, in a fixed order,
/// and `similarity(g, t)` in [0, 1] between ground truth `g` and tracker output `t` (1 = perfect
/// overlap; typically an IoU). Ids are arbitrary integers, unique within a frame; the same id in
/// different frames is the same object (ground truth) or the same track (tracker). The row and
/// column order is kept: it decides ties in the optimal matching exactly as in TrackEval.
struct EvalFrame {
  std::vector<std::int64_t> gt_ids;       ///< Ground-truth object ids, unique in the frame.
  std::vector<std::int64_t> tracker_ids;  ///< Tracker output ids, unique in the frame.
  /// `gt_ids.size() × tracker_ids.size()`, entries finite in [0, 1]. May be left empty (0×0)
  /// when either list is empty.
  Eigen::MatrixXd similarity;
};

/// A sequence of frames in time order (one evaluation unit, e.g. one KITTI sequence and class).
struct EvalSequence {
  std::vector<EvalFrame> frames;  ///< Frames in time order; a frame may be empty.
};

/// Throws `InvalidArgument` (naming the frame, the field and the value) unless every frame has a
/// similarity matrix of the right size (or 0×0 when a side is empty) with entries in [0, 1] and
/// no id repeats within a frame. Every evaluator calls this first.
void validate(const EvalSequence& sequence);

/// Number of ground-truth detections (entries of all `gt_ids`) in the sequence.
[[nodiscard]] std::int64_t num_gt_detections(const EvalSequence& sequence);
/// Number of tracker detections (entries of all `tracker_ids`) in the sequence.
[[nodiscard]] std::int64_t num_tracker_detections(const EvalSequence& sequence);

}  // namespace moth
