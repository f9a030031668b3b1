#pragma once
/// \file
/// KITTI tracking text formats: ground-truth labels and tracker results (`KittiObject`), and the
/// PointRCNN detections that AB3DMOT ships (`KittiDetection`). Readers, writers, per-frame
/// grouping and AB3DMOT's per-sequence class merge. Part of `moth::tools`.
///
/// Label / result format, one object per line, space separated (KITTI tracking devkit):
///
///     frame track_id type truncated occluded alpha x1 y1 x2 y2 h w l x y z ry [score]
///
/// (17 fields for labels, 18 with the score for results). Detection format (AB3DMOT,
/// Weng et al., "3D Multi-Object Tracking: A Baseline and New Evaluation Metrics", IROS 2020),
/// comma separated:
///
///     frame, type_id, x1, y1, x2, y2, score, h, w, l, x, y, z, ry, alpha
///
/// with type_id 1 Pedestrian, 2 Car, 3 Cyclist. 2D boxes are image pixels; 3D boxes are KITTI
/// camera boxes (`KittiBox3`, see `moth/io/kitti_box.hpp` for the conversion to `Box3`).
///
/// Reading: empty files are valid; blank lines, leading/trailing spaces or tabs and CRLF line
/// endings are accepted. Any malformed line throws `moth::InvalidArgument` whose message starts
/// with `<source>:<line>: ` (1-based line) and states the reason: wrong field count, a field that
/// is not a number / integer, a non-finite value, a negative frame, an unknown type_id, a negative
/// box size, an out-of-range truncation / occlusion / track id.

#include <filesystem>
#include <iosfwd>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/types.hpp"
#include "moth/geometry/box2.hpp"
#include "moth/io/kitti_box.hpp"

namespace moth::io {

/// One line of a KITTI tracking label or result file.
///
/// Invariants (checked by the readers and writers): `frame >= 0`; `track_id >= -1` (-1 for
/// DontCare); `type` a non-empty token without whitespace; `truncated` in [-1, 2] (KITTI tracking
/// truncation level 0, 1, 2, or a fraction in [0, 1]; -1 for DontCare); `occluded` in [-1, 3];
/// every number finite; `box2d.max >= box2d.min`; `box3d` sizes >= 0 except for DontCare, whose
/// 3D fields are sentinels.
struct KittiObject {
  int frame = 0;                    ///< Frame index in the sequence (0-based).
  TrackId track_id = kNoTrack;      ///< Object / track identity; -1 for DontCare.
  /// KITTI type exactly as in the file: Car, Van, Truck, Pedestrian, Person_sitting, Cyclist,
  /// Tram, Misc, DontCare (any other token is preserved too). Authoritative for writing.
  std::string type;
  /// moth class of `type` (Pedestrian → `classes::kPerson`, Car → `kCar`, Cyclist → `kCyclist`,
  /// via `class_from_name`), `kUnknownClass` for the other KITTI types.
  ClassId class_id = kUnknownClass;
  double truncated = 0.0;           ///< Truncation (see the struct invariants).
  int occluded = 0;                 ///< Occlusion level 0 (visible) .. 3 (unknown); -1 DontCare.
  double alpha = 0.0;               ///< Observation angle, radians (-10 for DontCare).
  Box2 box2d;                       ///< Image box (x1, y1) – (x2, y2), pixels.
  KittiBox3 box3d;                  ///< 3D box, KITTI camera convention.
  std::optional<double> score;      ///< Confidence (result files); absent in label files.

  /// Field-wise equality (`score` absent equals only absent).
  friend bool operator==(const KittiObject&, const KittiObject&) = default;
};

/// One line of an AB3DMOT / PointRCNN detection file.
///
/// Invariants (checked by the readers and writers): `frame >= 0`; `type_id` in {1, 2, 3};
/// every number finite; `box2d.max >= box2d.min`; `box3d` sizes >= 0. `score` may be negative
/// (PointRCNN's raw confidence).
struct KittiDetection {
  int frame = 0;                    ///< Frame index in the sequence (0-based).
  int type_id = 0;                  ///< 1 Pedestrian, 2 Car, 3 Cyclist.
  ClassId class_id = kUnknownClass; ///< moth class of `type_id` (kPerson, kCar, kCyclist).
  Box2 box2d;                       ///< Image box (x1, y1) – (x2, y2), pixels.
  double score = 0.0;               ///< Detector confidence (any finite value).
  KittiBox3 box3d;                  ///< 3D box, KITTI camera convention.
  double alpha = 0.0;               ///< Observation angle, radians.

  /// Field-wise equality.
  friend bool operator==(const KittiDetection&, const KittiDetection&) = default;
};

/// The moth class of a KITTI type name (Pedestrian → kPerson, Car, Cyclist), `kUnknownClass` for
/// every other type (Van, Truck, Person_sitting, Tram, Misc, DontCare, ...).
[[nodiscard]] ClassId kitti_class_from_type(std::string_view type) noexcept;

/// The KITTI type name of a moth class: "Pedestrian", "Car" or "Cyclist"; nullopt otherwise.
[[nodiscard]] std::optional<std::string_view> kitti_type_name(ClassId id) noexcept;

/// The moth class of an AB3DMOT detection type_id (1 kPerson, 2 kCar, 3 kCyclist); nullopt
/// for other ids.
[[nodiscard]] std::optional<ClassId> kitti_class_from_type_id(int type_id) noexcept;

/// The AB3DMOT detection type_id of a moth class (kPerson 1, kCar 2, kCyclist 3); nullopt
/// otherwise.
[[nodiscard]] std::optional<int> kitti_type_id_from_class(ClassId id) noexcept;

/// Parses label / result lines from `text`; `source` names the text in error messages (a path).
/// Throws `InvalidArgument` ("<source>:<line>: <reason>") on the first malformed line.
[[nodiscard]] std::vector<KittiObject> parse_kitti_objects(std::string_view text,
                                                           std::string_view source = "<text>");

/// Reads a label or result file (per-line records, file order). Throws `InvalidArgument` naming
/// the path when it cannot be read, or "<path>:<line>: <reason>" for a malformed line.
[[nodiscard]] std::vector<KittiObject> read_kitti_objects(const std::filesystem::path& path);

/// Parses detection lines from `text`; errors as for `parse_kitti_objects`.
[[nodiscard]] std::vector<KittiDetection> parse_kitti_detections(
    std::string_view text, std::string_view source = "<text>");

/// Reads a detection file (per-line records, file order); errors as for `read_kitti_objects`.
[[nodiscard]] std::vector<KittiDetection> read_kitti_detections(
    const std::filesystem::path& path);

/// Writes records in the KITTI result format, one line each ending in '\n': `frame`, `track_id`
/// and `occluded` as integers, `truncated` in its shortest exact form ("0", "1", "0.5"), every
/// other number fixed with `decimals` decimals (default 6, AB3DMOT's `%f`), and the score column
/// when `score` is present (a record without score gives a 17-field label line). With the
/// defaults this reproduces AB3DMOT result files and KITTI label files byte for byte, and
/// `parse(write(x)) == x` for every record whose numbers have at most `decimals` decimals.
/// A record with an empty `type` is written with `kitti_type_name(class_id)`.
/// Throws `InvalidArgument` naming the record index and reason for a record that breaks the
/// `KittiObject` invariants or whose `class_id` disagrees with `type`, and for `decimals`
/// outside [0, 17].
void write_kitti_objects(std::ostream& os, std::span<const KittiObject> records,
                         int decimals = 6);

/// Writes records to the file `path` (created or truncated) as `write_kitti_objects(os, ...)`.
/// Throws `InvalidArgument` naming the path when it cannot be opened or written.
void write_kitti_objects(const std::filesystem::path& path, std::span<const KittiObject> records,
                         int decimals = 6);

/// Writes detections in the comma-separated AB3DMOT format, `frame` and `type_id` as integers
/// and every other number with `decimals` decimals (default 4, as AB3DMOT's shipped files, which
/// this reproduces byte for byte). Throws `InvalidArgument` for a record breaking the
/// `KittiDetection` invariants or a `class_id` inconsistent with `type_id`, and for `decimals`
/// outside [0, 17].
void write_kitti_detections(std::ostream& os, std::span<const KittiDetection> records,
                            int decimals = 4);

/// Writes detections to the file `path`; throws `InvalidArgument` naming the path when it cannot
/// be opened or written.
void write_kitti_detections(const std::filesystem::path& path,
                            std::span<const KittiDetection> records, int decimals = 4);

/// The result record AB3DMOT writes for detection `d` confirmed as track `track_id`: the type
/// name of `d.type_id`, truncated = occluded = 0, and `d`'s alpha, boxes and score. Throws
/// `InvalidArgument` for an unknown `type_id` or `track_id < 0`.
[[nodiscard]] KittiObject to_kitti_object(const KittiDetection& d, TrackId track_id);

/// Concatenates `per_class` in the given order and sorts the result stably by frame: the
/// per-sequence merge of AB3DMOT's `combine_trk_cat.py` (lines of one frame keep the order of
/// `per_class`, then their file order).
[[nodiscard]] std::vector<KittiObject> merge_by_frame(
    std::span<const std::vector<KittiObject>> per_class);

/// AB3DMOT's merge of one sequence's per-class results as evaluated: Car lines, then Pedestrian,
/// then Cyclist, stably sorted by frame (`merge_by_frame({car, pedestrian, cyclist})`).
[[nodiscard]] std::vector<KittiObject> merge_ab3dmot_classes(
    const std::vector<KittiObject>& car, const std::vector<KittiObject>& pedestrian,
    const std::vector<KittiObject>& cyclist);

/// Groups records by frame: element `f` holds the records with `frame == f` in input order.
/// The result has `num_frames` elements when given, else `1 + max frame` (empty input: none).
/// Works for `KittiObject` and `KittiDetection` (any type with an `int frame` member).
/// Throws `InvalidArgument` when a record's frame is negative or `>= num_frames`.
template <class Record>
[[nodiscard]] std::vector<std::vector<Record>> group_by_frame(
    const std::vector<Record>& records, std::optional<int> num_frames = std::nullopt) {
  int n = 0;
  if (num_frames) {
    if (*num_frames < 0) raise_invalid("group_by_frame: num_frames = ", *num_frames, " must be >= 0");
    n = *num_frames;
  } else {
    for (const Record& r : records) {
      // frame == INT_MAX cannot be grouped (n would overflow); it is reported below.
      if (r.frame >= n && r.frame < std::numeric_limits<int>::max()) n = r.frame + 1;
    }
  }
  std::vector<std::vector<Record>> out(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < records.size(); ++i) {
    const int f = records[i].frame;
    if (f < 0 || f >= n) {
      raise_invalid("group_by_frame: records[", i, "].frame = ", f, " is out of range; allowed [0, ",
                    n - 1, "]");
    }
    out[static_cast<std::size_t>(f)].push_back(records[i]);
  }
  return out;
}

}  // namespace moth::io
