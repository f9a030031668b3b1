#pragma once
/// \file
/// The KITTI 3D MOT evaluation of AB3DMOT (Weng et al., "3D Multi-Object Tracking: A Baseline
/// and New Evaluation Metrics", IROS 2020; xinshuoweng/AB3DMOT `scripts/KITTI/evaluate.py`, the
/// KITTI devkit's `trackingEvaluation` extended with 3D IoU and the recall sweep behind sAMOTA,
/// AMOTA and AMOTP). Part of `moth::tools`.
///
/// Reproduced exactly, including the reference's quirks (they change the numbers):
/// - Loading: a record is used for class `c` when its lower-cased type contains "car" or "van"
///   (car), "pedestrian" or "person_sitting" (pedestrian), "cyclist" (cyclist), or "dontcare".
///   Records with track id -1 that are not DontCare are dropped. Ground-truth DontCare boxes
///   are the DontCare regions. A result line without score has score -1.
/// - Frames: a sequence has `end+1 - start + 1` frame slots (the devkit's count, one more than
///   the frames; it enters FAR and MODP), extended when a record lies beyond.
/// - One pass ("compute3rdPartyMetrics") at a score threshold: every track whose mean score
///   over its records is below the threshold is dropped. Per frame, ground truth and the
///   remaining tracker boxes are assigned by the Hungarian method on cost `1 - overlap`, where
///   pairs with `1 - overlap > 1 - min_overlap` cost 1e9 (assigned pairs with that cost count
///   as misses). Overlap: exact 3D IoU of the KITTI boxes (`io::to_box3`, `moth::iou`), or the
///   2D box IoU in 2D mode.
/// - Ignored ground truth: occlusion > 2, truncation > 0 (both truncated to integers), or the
///   neighbouring class (van for car, person_sitting for pedestrian). Ignored tracker boxes:
///   not matched in this or any earlier pass (the reference keeps a per-box `valid` flag across
///   passes), and of the neighbouring class, or at most 25 px tall, or more than half inside a
///   DontCare region. TP counts every assigned pair, ignored ones included; FN excludes ignored
///   ground truth; FP = tracker boxes - non-ignored TP - ignored tracker boxes - ignored TP +
///   pairs where both are ignored. MOTA = 1 - (FN + FP + IDSW) / n_gt with n_gt the non-ignored
///   ground truth; MOTP = summed overlap / TP.
/// - ID switches, fragmentations and MT/PT/ML from each ground-truth trajectory (its frames in
///   order, ignored frames interrupting it) with the devkit's exact rules; MT/PT/ML ratios over
///   the trajectories that are not entirely ignored.
/// - The sweep: a first pass without threshold; the mean scores of its matched tracker boxes,
///   sorted descending, give thresholds at recall points 1/40, 2/40, ... (`getThresholds`,
///   `num_sample_points` 41). One pass per threshold gives MOTA, MOTP and
///   sMOTA = clamp(1 - (FN + FP + IDSW - (1 - r) n_gt) / (r n_gt), 0, 1); AMOTA, AMOTP and
///   sAMOTA are their sums divided by 40 (unreached recall points count as 0). A last pass at
///   the threshold of the highest MOTA gives the "best single threshold" results. The
///   reference's in-place replacement of scores by their track means, pass after pass, is
///   reproduced to the bit (it decides which track sits exactly at a threshold).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "moth/eval/kitti.hpp"

namespace moth {

/// The overlap AB3DMOT's evaluator matches with.
enum class Ab3dmotOverlap {
  kIou3d,  ///< Exact 3D IoU of the 3D boxes ("3D" mode, default threshold 0.25).
  kIou2d,  ///< IoU of the 2D image boxes ("2D" mode, default threshold 0.5).
};

/// Parameters of the AB3DMOT KITTI evaluation; the defaults are those of
/// `evaluate.py pointrcnn_val_H1 1 3D 0.25`.
struct Ab3dmotKittiParams {
  Ab3dmotOverlap overlap = Ab3dmotOverlap::kIou3d;  ///< 3D or 2D matching.
  double min_overlap = 0.25;       ///< Minimum overlap of a match, in (0, 1].
  int max_truncation = 0;          ///< Ground truth with larger truncation is ignored (>= 0).
  int max_occlusion = 2;           ///< Ground truth with larger occlusion is ignored (>= 0).
  double min_height = 25.0;        ///< Unmatched tracker boxes this tall or less (px) are ignored.
  double dontcare_overlap = 0.5;   ///< Unmatched boxes more inside a DontCare box are ignored.
  int num_sample_points = 41;      ///< Recall points + 1 (41: steps of 1/40), >= 2.
  /// Throws `InvalidArgument` unless every field is in the range stated above (and finite).
  void validate() const;
};

/// The results of one pass of the evaluator at one score threshold (percent values are
/// fractions here: MOTA 0.78 prints as 78 %).
struct Ab3dmotClearMetrics {
  double score_threshold = 0.0;   ///< Tracks with mean score below this were dropped.
  double recall_threshold = 1.0;  ///< Recall point r used by sMOTA (1 outside the sweep).
  std::int64_t tp = 0;            ///< Assigned pairs, ignored ground truth included.
  std::int64_t ignored_tp = 0;    ///< Assigned pairs whose ground truth is ignored.
  std::int64_t fp = 0;            ///< False positives (see the file comment).
  std::int64_t fn = 0;            ///< Missed non-ignored ground truth.
  std::int64_t ignored_fn = 0;    ///< Missed ignored ground truth.
  std::int64_t id_switches = 0;   ///< IDSW.
  std::int64_t fragmentations = 0;///< FRAG.
  std::int64_t num_gt = 0;        ///< Non-ignored ground-truth boxes (n_gt).
  std::int64_t num_ignored_gt = 0;///< Ignored ground-truth boxes.
  std::int64_t num_tracker = 0;   ///< Tracker boxes after the score threshold.
  std::int64_t num_ignored_tracker = 0;  ///< Ignored tracker boxes.
  std::int64_t num_gt_trajectories = 0;  ///< Ground-truth ids (neighbouring class included).
  std::int64_t num_ignored_trajectories = 0;  ///< Ground-truth ids ignored in every frame.
  std::int64_t num_tracker_trajectories = 0;  ///< Tracker ids loaded (before thresholding).
  std::int64_t mostly_tracked = 0;     ///< Trajectories tracked in > 80 % of their frames.
  std::int64_t partially_tracked = 0;  ///< Tracked in [20 %, 80 %].
  std::int64_t mostly_lost = 0;        ///< Tracked in < 20 % (or never).
  double mt = 0.0;         ///< MT ratio over the non-ignored trajectories.
  double pt = 0.0;         ///< PT ratio.
  double ml = 0.0;         ///< ML ratio.
  double mota = 0.0;       ///< 1 - (FN + FP + IDSW) / n_gt (-inf when n_gt = 0).
  double moda = 0.0;       ///< 1 - (FN + FP) / n_gt (-inf when n_gt = 0).
  double motal = 0.0;      ///< MOTA with log10(IDSW) (-inf when n_gt = 0).
  double smota = 0.0;      ///< Scaled MOTA at `recall_threshold`, in [0, 1] (-inf when n_gt = 0).
  double motp = 0.0;       ///< Mean overlap of the TPs (0 without TP).
  double modp = 0.0;       ///< Sum over frame slots of the per-frame MODP / frame slots.
  double recall = 0.0;     ///< TP / (TP + FN).
  double precision = 0.0;  ///< TP / (TP + FP).
  double f1 = 0.0;         ///< Harmonic mean of precision and recall.
  double far = 0.0;        ///< FP per frame slot.
};

/// The full AB3DMOT evaluation of one class.
struct Ab3dmotKittiResult {
  Ab3dmotClearMetrics all;    ///< First pass, no threshold (its TP scores drive the sweep).
  std::vector<Ab3dmotClearMetrics> recall_points;  ///< One pass per reached recall point.
  Ab3dmotClearMetrics best;   ///< Last pass, at `best_threshold` (recall threshold 1).
  double samota = 0.0;        ///< Sum of the sweep's sMOTA / (num_sample_points - 1).
  double amota = 0.0;         ///< Sum of the sweep's MOTA / (num_sample_points - 1).
  double amotp = 0.0;         ///< Sum of the sweep's MOTP / (num_sample_points - 1).
  double best_threshold = -10000.0;  ///< Threshold of the highest MOTA (-10000 when none > 0).
  std::optional<double> best_recall; ///< Its recall point, when one had MOTA > 0.
  /// False when the tracker output has no track of the class: the reference then skips the
  /// class entirely (prints nothing); the numbers here are still computed.
  bool has_tracker_output = false;
};

/// Evaluates one class over all sequences with AB3DMOT's KITTI protocol (file comment).
/// Throws `InvalidArgument` for invalid parameters, non-finite boxes, or a tracker track id
/// repeated within a frame (the reference refuses such files).
[[nodiscard]] Ab3dmotKittiResult evaluate_ab3dmot_kitti(std::span<const KittiSequenceData> data,
                                                        KittiClass cls,
                                                        const Ab3dmotKittiParams& params = {});

}  // namespace moth
