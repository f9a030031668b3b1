// TrackEval's KITTI 2D-box protocol (trackeval/datasets/kitti_2d_box.py, _base_dataset.py),
// restated step by step on moth's records; the metrics are moth's TrackEval ports.
#include "moth/eval/kitti.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <string>
#include <unordered_set>

#include "moth/core/error.hpp"
#include "moth/eval/matching.hpp"
#include "moth/eval/similarity.hpp"

namespace moth {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// TrackEval's class_name_to_class_id. "person_sitting" (the KITTI devkit's name) joins TrackEval's
// "person"; types TrackEval does not know get 0 and are never evaluated.
enum TrackEvalClass : int {
  kOther = 0, kTeCar = 1, kTeVan = 2, kTePedestrian = 4, kTePerson = 5, kTeDontCare = 9
};

int trackeval_class(std::string_view type) {
  const std::string t = lower(type);
  if (t == "car" || t == "car_2") return kTeCar;
  if (t == "van") return kTeVan;
  if (t == "pedestrian") return kTePedestrian;
  if (t == "person" || t == "person_sitting") return kTePerson;
  if (t == "dontcare") return kTeDontCare;
  return kOther;  // truck, cyclist, tram, misc, ...: loaded by TrackEval, never evaluated
}

struct Row {
  TrackId id = 0;
  int cls = kOther;
  int truncation = 0;  // astype(int)
  int occlusion = 0;
  Box2 box;
};

struct Frames {
  std::vector<std::vector<Row>> rows;
  std::vector<std::vector<Box2>> ignore;  // DontCare regions (ground truth only)
};

// _load_raw_file: DontCare ground truth becomes ignore regions, negative ids are dropped. The
// valid-class filter of _load_simple_text_file has no effect there (its `continue` only leaves
// the inner loop), so every other class is kept and separated later by class id.
Frames load(const std::vector<io::KittiObject>& records, int num_frames, bool is_gt,
            const std::string& seq) {
  Frames out;
  out.rows.resize(static_cast<std::size_t>(num_frames));
  out.ignore.resize(static_cast<std::size_t>(num_frames));
  for (std::size_t i = 0; i < records.size(); ++i) {
    const io::KittiObject& r = records[i];
    if (r.frame < 0 || r.frame >= num_frames) {
      raise_invalid("TrackEval KITTI: sequence ", seq, ": ", is_gt ? "ground-truth" : "tracker",
                    " record ", i, " has frame ", r.frame, "; allowed [0, ", num_frames - 1,
                    "] by the seqmap");
    }
    if (!r.box2d.all_finite()) {
      raise_invalid("TrackEval KITTI: sequence ", seq, ": record ", i, " has a non-finite 2D box");
    }
    const auto f = static_cast<std::size_t>(r.frame);
    const int cls = trackeval_class(r.type);
    if (is_gt && cls == kTeDontCare) {
      out.ignore[f].push_back(r.box2d);
      continue;
    }
    if (r.track_id < 0) continue;
    out.rows[f].push_back(Row{r.track_id, cls, static_cast<int>(r.truncated), r.occluded, r.box2d});
  }
  return out;
}

}  // namespace

std::string_view kitti_class_name(KittiClass c) noexcept {
  switch (c) {
    case KittiClass::kCar: return "car";
    case KittiClass::kPedestrian: return "pedestrian";
    case KittiClass::kCyclist: return "cyclist";
  }
  return "unknown";
}

std::optional<KittiClass> kitti_class_from_name(std::string_view name) noexcept {
  std::string n;
  for (const char c : name) n.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (n == "car") return KittiClass::kCar;
  if (n == "pedestrian") return KittiClass::kPedestrian;
  if (n == "cyclist") return KittiClass::kCyclist;
  return std::nullopt;
}

std::vector<KittiSequenceData> read_kitti_sequences(const std::filesystem::path& gt_dir,
                                                    const std::filesystem::path& results_dir,
                                                    std::span<const io::SeqmapEntry> seqmap,
                                                    std::vector<std::string>* missing_results) {
  std::vector<KittiSequenceData> out;
  out.reserve(seqmap.size());
  for (const io::SeqmapEntry& e : seqmap) {
    KittiSequenceData d;
    d.entry = e;
    const std::filesystem::path gt = gt_dir / (e.name + ".txt");
    if (!std::filesystem::exists(gt)) {
      raise_invalid("read_kitti_sequences: ground-truth file ", gt.string(), " of sequence ", e.name,
                    " does not exist");
    }
    d.gt = io::read_kitti_objects(gt);
    const std::filesystem::path res = results_dir / (e.name + ".txt");
    if (std::filesystem::exists(res)) {
      d.tracker = io::read_kitti_objects(res);
    } else if (missing_results != nullptr) {
      missing_results->push_back(e.name);
    }
    out.push_back(std::move(d));
  }
  return out;
}

void TrackEvalKittiParams::validate() const {
  if (max_occlusion < 0) raise_invalid("TrackEvalKittiParams::max_occlusion = ", max_occlusion, " must be >= 0");
  if (max_truncation < 0) raise_invalid("TrackEvalKittiParams::max_truncation = ", max_truncation, " must be >= 0");
  if (!std::isfinite(min_height) || min_height < 0.0) {
    raise_invalid("TrackEvalKittiParams::min_height = ", min_height, " must be finite and >= 0");
  }
  require_in_range("TrackEvalKittiParams::match_threshold", match_threshold, 0.0, 1.0);
  require_in_range("TrackEvalKittiParams::ignore_region_ioa", ignore_region_ioa, 0.0, 1.0);
  clear.validate();
  identity.validate();
}

TrackEvalKittiSequence trackeval_kitti_preprocess(const KittiSequenceData& data, KittiClass cls,
                                                  const TrackEvalKittiParams& params) {
  params.validate();
  if (cls == KittiClass::kCyclist) {
    raise_invalid("trackeval_kitti_preprocess: class cyclist is not part of TrackEval's KITTI "
                  "protocol; allowed car, pedestrian");
  }
  const int num_frames = data.entry.end_frame;
  if (num_frames < 0) raise_invalid("trackeval_kitti_preprocess: end_frame = ", num_frames, " must be >= 0");
  const std::string& seq = data.entry.name;
  const Frames gt = load(data.gt, num_frames, true, seq);
  const Frames tr = load(data.tracker, num_frames, false, seq);
  const int cls_id = cls == KittiClass::kCar ? kTeCar : kTePedestrian;
  const int distractor = cls == KittiClass::kCar ? kTeVan : kTePerson;
  constexpr double eps = kTrackEvalEps;
  const double max_occ = params.max_occlusion, max_trunc = params.max_truncation;

  TrackEvalKittiSequence out;
  out.sequence.frames.resize(static_cast<std::size_t>(num_frames));
  std::set<TrackId> gt_ids, tracker_ids;
  std::vector<const Row*> g, k;
  std::vector<Box2> gb, kb;
  for (std::size_t t = 0; t < static_cast<std::size_t>(num_frames); ++t) {
    g.clear();
    k.clear();
    gb.clear();
    kb.clear();
    for (const Row& r : gt.rows[t]) {
      if (r.cls == cls_id || r.cls == distractor) {
        g.push_back(&r);
        gb.push_back(r.box);
      }
    }
    for (const Row& r : tr.rows[t]) {
      if (r.cls == cls_id) {
        k.push_back(&r);
        kb.push_back(r.box);
      }
    }
    const Eigen::MatrixXd sim = box2_iou_similarity(gb, kb);

    // Step 2: match, and remove tracker boxes matched to distractors / ignored ground truth.
    std::vector<char> remove(k.size(), 0), matched(k.size(), 0);
    if (!g.empty() && !k.empty()) {
      for (const auto& [row, col] : match_above_threshold(sim, params.match_threshold)) {
        const Row& m = *g[static_cast<std::size_t>(row)];
        matched[static_cast<std::size_t>(col)] = 1;
        if (m.cls == distractor || m.occlusion > max_occ + eps || m.truncation > max_trunc + eps) {
          remove[static_cast<std::size_t>(col)] = 1;
        }
      }
    }
    // Step 3: unmatched boxes too small or inside a DontCare region.
    for (std::size_t j = 0; j < k.size(); ++j) {
      if (matched[j] != 0) continue;
      const double height = kb[j].max.y() - kb[j].min.y();
      bool drop = height <= params.min_height + eps;
      for (const Box2& region : gt.ignore[t]) {
        if (drop) break;
        drop = trackeval_box_ioa(kb[j], region) > params.ignore_region_ioa + eps;
      }
      if (drop) remove[j] = 1;
    }
    // Step 4: keep the evaluated ground truth only.
    EvalFrame& frame = out.sequence.frames[t];
    std::vector<Eigen::Index> rows, cols;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const Row& r = *g[i];
      if (r.occlusion <= params.max_occlusion && r.truncation <= params.max_truncation && r.cls == cls_id) {
        frame.gt_ids.push_back(r.id);
        rows.push_back(static_cast<Eigen::Index>(i));
      }
    }
    for (std::size_t j = 0; j < k.size(); ++j) {
      if (remove[j] == 0) {
        frame.tracker_ids.push_back(k[j]->id);
        cols.push_back(static_cast<Eigen::Index>(j));
      }
    }
    frame.similarity.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t j = 0; j < cols.size(); ++j) {
        frame.similarity(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = sim(rows[i], cols[j]);
      }
    }
    // TrackEval's _check_unique_ids.
    for (const auto* ids : {&frame.gt_ids, &frame.tracker_ids}) {
      std::unordered_set<TrackId> seen;
      for (const TrackId id : *ids) {
        if (!seen.insert(id).second) {
          raise_invalid("TrackEval KITTI: sequence ", seq, " frame ", t, ": ",
                        ids == &frame.gt_ids ? "ground truth" : "tracker", " has id ", id,
                        " more than once");
        }
      }
    }
    gt_ids.insert(frame.gt_ids.begin(), frame.gt_ids.end());
    tracker_ids.insert(frame.tracker_ids.begin(), frame.tracker_ids.end());
    out.num_gt_dets += static_cast<std::int64_t>(frame.gt_ids.size());
    out.num_tracker_dets += static_cast<std::int64_t>(frame.tracker_ids.size());
  }
  out.num_gt_ids = static_cast<std::int64_t>(gt_ids.size());
  out.num_tracker_ids = static_cast<std::int64_t>(tracker_ids.size());
  return out;
}

TrackEvalKittiResult evaluate_trackeval_kitti(std::span<const KittiSequenceData> data, KittiClass cls,
                                              const TrackEvalKittiParams& params) {
  TrackEvalKittiResult out;
  std::vector<HotaMetrics> hota;
  std::vector<ClearMetrics> clear;
  std::vector<IdentityMetrics> identity;
  for (const KittiSequenceData& d : data) {
    const TrackEvalKittiSequence p = trackeval_kitti_preprocess(d, cls, params);
    TrackEvalKittiResult::Sequence s;
    s.name = d.entry.name;
    s.hota = evaluate_hota(p.sequence);
    s.clear = evaluate_clear(p.sequence, params.clear);
    s.identity = evaluate_identity(p.sequence, params.identity);
    s.num_gt_dets = p.num_gt_dets;
    s.num_tracker_dets = p.num_tracker_dets;
    s.num_gt_ids = p.num_gt_ids;
    s.num_tracker_ids = p.num_tracker_ids;
    hota.push_back(s.hota);
    clear.push_back(s.clear);
    identity.push_back(s.identity);
    out.num_gt_dets += s.num_gt_dets;
    out.num_tracker_dets += s.num_tracker_dets;
    out.num_gt_ids += s.num_gt_ids;
    out.num_tracker_ids += s.num_tracker_ids;
    out.sequences.push_back(std::move(s));
  }
  out.hota = combine_hota(hota);
  out.clear = combine_clear(clear);
  out.identity = combine_identity(identity);
  return out;
}

}  // namespace moth
