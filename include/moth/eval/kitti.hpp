#pragma once
/// \file
/// The KITTI tracking benchmark as TrackEval evaluates it (JonathonLuiten/TrackEval,
/// `trackeval/datasets/kitti_2d_box.py` with `scripts/run_kitti.py`'s defaults): the 2D-box
/// protocol whose preprocessing turns KITTI label and result files into `EvalSequence`s, then
/// HOTA (Luiten et al., IJCV 2020), CLEAR MOT and Identity metrics combined over sequences.
/// Part of `moth::tools`. The AB3DMOT 3D protocol is in `moth/eval/kitti_ab3dmot.hpp`.
///
/// TrackEval's KITTI protocol, reproduced rule by rule:
/// - Sequences and lengths come from the seqmap: a sequence has frames `0 .. end+1 - 1` (its
///   fourth column; the start column is ignored, as in TrackEval). A record outside that range
///   is an error.
/// - Ground-truth `DontCare` boxes become ignore regions; records with a negative track id are
///   dropped. Types are matched case-insensitively: car (also "car_2"), van, pedestrian, person
///   (KITTI tracking's "Person", sitting people; "Person_sitting" is treated the same), and the
///   other KITTI types, which are never evaluated. Truncation and occlusion are truncated to
///   integers (NumPy's `astype(int)`).
/// - Evaluated classes car and pedestrian. Distractors: van for car, person for pedestrian.
/// - Similarity: TrackEval's box IoU (`trackeval_box_iou`, no +1 pixel).
/// - Per frame, the ground truth of the class and its distractors is matched to the tracker
///   boxes of the class (`match_above_threshold(iou, 0.5)`). Tracker boxes matched to a
///   distractor, or to ground truth with occlusion > 2 or truncation > 0, are removed.
///   Unmatched tracker boxes are removed when their height `y2 - y1 <= 25` px, or when more
///   than 0.5 of their area lies in one DontCare region (`trackeval_box_ioa`).
/// - Then only ground truth of the class with occlusion <= 2 and truncation <= 0 is kept.
/// - HOTA, CLEAR (threshold 0.5) and Identity (threshold 0.5) per sequence, combined with
///   `combine_hota` / `combine_clear` / `combine_identity`.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "moth/eval/clear.hpp"
#include "moth/eval/hota.hpp"
#include "moth/eval/identity.hpp"
#include "moth/eval/sequence.hpp"
#include "moth/io/kitti.hpp"
#include "moth/io/seqmap.hpp"

namespace moth {

/// A KITTI class that the benchmark evaluates. TrackEval's protocol has car and pedestrian;
/// AB3DMOT's also has cyclist.
enum class KittiClass {
  kCar,         ///< "Car" (distractor / neighbouring class: "Van").
  kPedestrian,  ///< "Pedestrian" (distractor: sitting people, "Person" / "Person_sitting").
  kCyclist,     ///< "Cyclist" (no distractor class).
};

/// Lower-case name of a class: "car", "pedestrian", "cyclist".
[[nodiscard]] std::string_view kitti_class_name(KittiClass c) noexcept;

/// The class named `name` (case-insensitive: "car", "pedestrian", "cyclist"); nullopt otherwise.
[[nodiscard]] std::optional<KittiClass> kitti_class_from_name(std::string_view name) noexcept;

/// One sequence to evaluate: its seqmap entry, its ground truth (label file records) and the
/// tracker's records (result file), both in file order. File order matters only where the
/// references depend on it (assignment ties; AB3DMOT's score averaging).
struct KittiSequenceData {
  io::SeqmapEntry entry;                ///< Name and frame range from the seqmap.
  std::vector<io::KittiObject> gt;      ///< Ground-truth records (`label_02/<name>.txt`).
  std::vector<io::KittiObject> tracker; ///< Tracker records (`<results>/<name>.txt`).
};

/// Reads the ground truth `gt_dir/<name>.txt` and results `results_dir/<name>.txt` of every
/// seqmap entry. A missing ground-truth file is an error (`InvalidArgument` naming the path);
/// a missing result file is read as an empty one (no output for that sequence) and its
/// sequence name is appended to `missing_results` when given. Malformed lines throw as
/// `io::read_kitti_objects` does ("<path>:<line>: <reason>").
[[nodiscard]] std::vector<KittiSequenceData> read_kitti_sequences(
    const std::filesystem::path& gt_dir, const std::filesystem::path& results_dir,
    std::span<const io::SeqmapEntry> seqmap, std::vector<std::string>* missing_results = nullptr);

/// Parameters of TrackEval's KITTI 2D-box protocol. The defaults are TrackEval's (hard-coded
/// there); change them only to study the protocol.
struct TrackEvalKittiParams {
  int max_occlusion = 2;          ///< Ground truth with larger occlusion level is a distractor.
  int max_truncation = 0;         ///< Ground truth with larger truncation level is a distractor.
  double min_height = 25.0;       ///< Unmatched tracker boxes this tall or less (px) are removed.
  double match_threshold = 0.5;   ///< IoU of the preprocessing match, in [0, 1].
  double ignore_region_ioa = 0.5; ///< Unmatched boxes more inside a DontCare box are removed.
  ClearParams clear{};            ///< CLEAR matching threshold (0.5).
  IdentityParams identity{};      ///< Identity co-occurrence threshold (0.5).
  /// Throws `InvalidArgument` unless the levels are >= 0, `min_height` is finite and >= 0,
  /// the thresholds are in [0, 1] and the metric parameters are valid.
  void validate() const;
};

/// TrackEval's preprocessed data of one sequence and class: the `EvalSequence` the metrics run
/// on (ids as in the files; frame `t` of the result is frame `t` of the sequence), with
/// TrackEval's "Count" figures.
struct TrackEvalKittiSequence {
  EvalSequence sequence;            ///< Kept ground truth and tracker boxes per frame.
  std::int64_t num_gt_dets = 0;     ///< Kept ground-truth detections.
  std::int64_t num_tracker_dets = 0;///< Kept tracker detections.
  std::int64_t num_gt_ids = 0;      ///< Distinct kept ground-truth ids.
  std::int64_t num_tracker_ids = 0; ///< Distinct kept tracker ids.
};

/// TrackEval's `get_raw_seq_data` + `get_preprocessed_seq_data` for one sequence and class.
/// Throws `InvalidArgument` for `KittiClass::kCyclist` (not part of TrackEval's KITTI
/// protocol), a record whose frame is outside `[0, entry.end_frame)`, non-finite boxes, or a
/// track id repeated within a frame after preprocessing (TrackEval's `_check_unique_ids`).
[[nodiscard]] TrackEvalKittiSequence trackeval_kitti_preprocess(const KittiSequenceData& data,
                                                                KittiClass cls,
                                                                const TrackEvalKittiParams& params = {});

/// Per-sequence and combined TrackEval results for one class.
struct TrackEvalKittiResult {
  /// One entry per sequence, in input order.
  struct Sequence {
    std::string name;               ///< Sequence name.
    HotaMetrics hota;               ///< HOTA of the sequence.
    ClearMetrics clear;             ///< CLEAR of the sequence.
    IdentityMetrics identity;       ///< Identity of the sequence.
    std::int64_t num_gt_dets = 0;   ///< Count: GT_Dets.
    std::int64_t num_tracker_dets = 0; ///< Count: Dets.
    std::int64_t num_gt_ids = 0;    ///< Count: GT_IDs.
    std::int64_t num_tracker_ids = 0;  ///< Count: IDs.
  };
  std::vector<Sequence> sequences;  ///< Per-sequence results.
  HotaMetrics hota;                 ///< `combine_hota` over the sequences.
  ClearMetrics clear;               ///< `combine_clear` over the sequences.
  IdentityMetrics identity;         ///< `combine_identity` over the sequences.
  std::int64_t num_gt_dets = 0;     ///< Sum of GT_Dets.
  std::int64_t num_tracker_dets = 0;///< Sum of Dets.
  std::int64_t num_gt_ids = 0;      ///< Sum of GT_IDs (ids are counted per sequence).
  std::int64_t num_tracker_ids = 0; ///< Sum of IDs.
};

/// Evaluates one class over all sequences with TrackEval's KITTI 2D-box protocol (see the file
/// comment). Errors as `trackeval_kitti_preprocess`.
[[nodiscard]] TrackEvalKittiResult evaluate_trackeval_kitti(std::span<const KittiSequenceData> data,
                                                            KittiClass cls,
                                                            const TrackEvalKittiParams& params = {});

}  // namespace moth
