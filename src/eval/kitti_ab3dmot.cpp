// AB3DMOT's KITTI evaluator (scripts/KITTI/evaluate.py: trackingEvaluation._loadData,
// compute3rdPartyMetrics, getThresholds and evaluate()), restated on moth's records. The overlaps
// are computed once; each pass only selects the surviving tracks and re-solves the frames whose
// surviving boxes changed.
#include "moth/eval/kitti_ab3dmot.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <set>
#include <utility>

#include "moth/associate/linear_assignment.hpp"
#include "moth/core/error.hpp"
#include "moth/geometry/box3.hpp"
#include "moth/io/kitti_box.hpp"

namespace moth {

namespace {

constexpr double kMaxCost = 1e9;  // the reference's cost of a gated pair

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// The devkit's boxoverlap: 0 unless the intersection has positive width and height.
double box_overlap(const Box2& a, const Box2& b, bool over_a) {
  const double w = std::min(a.max.x(), b.max.x()) - std::max(a.min.x(), b.min.x());
  const double h = std::min(a.max.y(), b.max.y()) - std::max(a.min.y(), b.min.y());
  if (w <= 0.0 || h <= 0.0) return 0.0;
  const double inter = w * h;
  const double area_a = (a.max.x() - a.min.x()) * (a.max.y() - a.min.y());
  const double area_b = (b.max.x() - b.min.x()) * (b.max.y() - b.min.y());
  const double den = over_a ? area_a : area_a + area_b - inter;
  return den > 0.0 ? inter / den : 0.0;
}

struct GtRec {
  int traj = 0;          // dense index of the ground-truth id in its sequence
  bool ignored = false;  // occluded, truncated or neighbouring class
};

struct TrkRec {
  int track = 0;            // dense index of the track in its sequence
  TrackId id = 0;
  bool ignorable = false;   // neighbouring class, too small, or inside DontCare (if unmatched)
  bool overlaps = true;     // false for a tracker DontCare line
};

struct Frame {
  std::vector<GtRec> gt;
  std::vector<TrkRec> trk;
  Eigen::MatrixXd cost;  // gt x trk, gated: 1 - overlap, or kMaxCost
  // Cache of the last assignment: the surviving tracker boxes, and the pairs (gt, trk index).
  std::vector<int> last_active;
  std::vector<std::pair<int, int>> last_pairs;
  bool solved = false;
};

struct Sequence {
  std::vector<Frame> frames;
  int num_traj = 0;  // ground-truth ids (non-DontCare)
  // Per track: its raw scores in the reference's summation order (frame, then file order).
  std::vector<std::vector<double>> raw_scores;
  std::vector<double> score;  // the scores as the reference holds them after the last pass
  std::vector<char> valid;    // per tracker box (flattened), the reference's sticky `valid`
  std::vector<std::size_t> valid_offset;  // per frame, offset into `valid`
};

struct Prepared {
  std::vector<Sequence> seqs;
  std::int64_t num_gt_trajectories = 0;
  std::int64_t num_tracker_trajectories = 0;
  double frame_slots = 0.0;  // sum over the seqmap of end+1 - start + 1
  bool pass_done = false;    // scores hold track means from an earlier pass
};

bool loaded_for(const std::string& type, KittiClass cls) {
  const auto has = [&](const char* s) { return type.find(s) != std::string::npos; };
  if (has("dontcare")) return true;
  switch (cls) {
    case KittiClass::kCar: return has("car") || has("van");
    case KittiClass::kPedestrian: return has("pedestrian") || has("person_sitting");
    case KittiClass::kCyclist: return has("cyclist");
  }
  return false;
}

bool neighbour(const std::string& type, KittiClass cls) {
  return (cls == KittiClass::kCar && type == "van") ||
         (cls == KittiClass::kPedestrian && type == "person_sitting");
}

Prepared prepare(std::span<const KittiSequenceData> data, KittiClass cls, const Ab3dmotKittiParams& p) {
  Prepared out;
  const bool use_3d = p.overlap == Ab3dmotOverlap::kIou3d;
  for (const KittiSequenceData& d : data) {
    const std::string& name = d.entry.name;
    const int n_frames = d.entry.end_frame - d.entry.first_frame + 1;
    out.frame_slots += n_frames;
    int slots = std::max(n_frames, 0);
    struct Loaded {
      const io::KittiObject* r;
      std::string type;
    };
    std::vector<Loaded> gt, tr;
    for (const auto* src : {&d.gt, &d.tracker}) {
      const bool is_gt = src == &d.gt;
      for (std::size_t i = 0; i < src->size(); ++i) {
        const io::KittiObject& r = (*src)[i];
        std::string type = lower(r.type);
        if (!loaded_for(type, cls)) continue;
        if (r.track_id == -1 && type != "dontcare") continue;
        if (r.frame < 0) raise_invalid("AB3DMOT KITTI: sequence ", name, ": frame ", r.frame, " must be >= 0");
        if (!r.box2d.all_finite() || (type != "dontcare" && !r.box3d.all_finite())) {
          raise_invalid("AB3DMOT KITTI: sequence ", name, ": ", is_gt ? "ground-truth" : "tracker",
                        " record ", i, " has non-finite boxes");
        }
        slots = std::max(slots, r.frame + 1);
        (is_gt ? gt : tr).push_back({&r, std::move(type)});
      }
    }
    Sequence s;
    s.frames.resize(static_cast<std::size_t>(slots));
    std::vector<std::vector<Box2>> dontcare(static_cast<std::size_t>(slots));
    std::vector<std::vector<const Loaded*>> gt_f(static_cast<std::size_t>(slots)), tr_f(static_cast<std::size_t>(slots));
    std::unordered_map<TrackId, int> gt_index, trk_index;
    for (const Loaded& l : gt) {
      const auto f = static_cast<std::size_t>(l.r->frame);
      if (l.type == "dontcare") {
        dontcare[f].push_back(l.r->box2d);
        continue;
      }
      const auto [it, inserted] = gt_index.try_emplace(l.r->track_id, static_cast<int>(gt_index.size()));
      (void)it;
      (void)inserted;
      gt_f[f].push_back(&l);
    }
    std::set<std::pair<int, TrackId>> seen;  // the reference's id_frame_cache
    for (const Loaded& l : tr) {
      if (!seen.emplace(l.r->frame, l.r->track_id).second) {
        raise_invalid("AB3DMOT KITTI: sequence ", name, " frame ", l.r->frame, ": tracker id ",
                      l.r->track_id, " occurs more than once");
      }
      if (l.type != "dontcare") {
        trk_index.try_emplace(l.r->track_id, static_cast<int>(trk_index.size()));
      }
      tr_f[static_cast<std::size_t>(l.r->frame)].push_back(&l);
    }
    s.num_traj = static_cast<int>(gt_index.size());
    out.num_gt_trajectories += s.num_traj;
    out.num_tracker_trajectories += static_cast<std::int64_t>(trk_index.size());
    // A tracker DontCare line with an id (never written by a tracker) is a box of its own track.
    for (const Loaded& l : tr) trk_index.try_emplace(l.r->track_id, static_cast<int>(trk_index.size()));
    s.raw_scores.resize(trk_index.size());
    s.score.assign(trk_index.size(), 0.0);

    std::size_t offset = 0;
    for (std::size_t f = 0; f < static_cast<std::size_t>(slots); ++f) {
      Frame& fr = s.frames[f];
      s.valid_offset.push_back(offset);
      for (const Loaded* l : gt_f[f]) {
        const io::KittiObject& r = *l->r;
        const bool ign = r.occluded > p.max_occlusion || static_cast<int>(r.truncated) > p.max_truncation ||
                         neighbour(l->type, cls);
        fr.gt.push_back({gt_index.at(r.track_id), ign});
      }
      std::vector<Box3> gt3, tr3;
      for (const Loaded* l : gt_f[f]) gt3.push_back(io::to_box3(l->r->box3d));
      for (const Loaded* l : tr_f[f]) {
        const io::KittiObject& r = *l->r;
        TrkRec t;
        t.track = trk_index.at(r.track_id);
        t.id = r.track_id;
        bool ign = neighbour(l->type, cls) || std::abs(r.box2d.min.y() - r.box2d.max.y()) <= p.min_height;
        for (std::size_t k = 0; k < dontcare[f].size() && !ign; ++k) {
          ign = box_overlap(r.box2d, dontcare[f][k], true) > p.dontcare_overlap;
        }
        t.ignorable = ign;
        // A tracker "DontCare" line (never written by trackers) overlaps nothing.
        t.overlaps = l->type != "dontcare";
        fr.trk.push_back(t);
        s.raw_scores[static_cast<std::size_t>(t.track)].push_back(r.score.value_or(-1.0));
        tr3.push_back(use_3d && t.overlaps ? io::to_box3(r.box3d) : Box3{});
      }
      offset += fr.trk.size();
      const auto ng = static_cast<Eigen::Index>(fr.gt.size());
      const auto nt = static_cast<Eigen::Index>(fr.trk.size());
      fr.cost.resize(ng, nt);
      const double gate = 1.0 - p.min_overlap;
      for (Eigen::Index i = 0; i < ng; ++i) {
        const io::KittiObject& g = *gt_f[f][static_cast<std::size_t>(i)]->r;
        for (Eigen::Index j = 0; j < nt; ++j) {
          const io::KittiObject& t = *tr_f[f][static_cast<std::size_t>(j)]->r;
          double overlap = 0.0;
          if (!fr.trk[static_cast<std::size_t>(j)].overlaps) {
            overlap = 0.0;
          } else if (use_3d) {
            const Box3& a = gt3[static_cast<std::size_t>(i)];
            const Box3& b = tr3[static_cast<std::size_t>(j)];
            // Cheap reject: footprints whose circumscribed circles do not meet.
            const double reach = 0.5 * (a.size.head<2>().norm() + b.size.head<2>().norm());
            if ((a.centre.head<2>() - b.centre.head<2>()).squaredNorm() <= reach * reach) {
              overlap = iou(a, b);
            }
          } else {
            overlap = box_overlap(g.box2d, t.box2d, false);
          }
          const double c = 1.0 - overlap;
          fr.cost(i, j) = c <= gate ? c : kMaxCost;
        }
      }
    }
    s.valid.assign(offset, 0);
    out.seqs.push_back(std::move(s));
  }
  return out;
}

// Python's sum(list) / float(len(list)): left-to-right double additions.
double mean_in_order(const std::vector<double>& v) {
  double acc = 0.0;
  for (const double x : v) acc += x;
  return acc / static_cast<double>(v.size());
}

double mean_of_copies(double x, std::size_t n) {
  double acc = 0.0;
  for (std::size_t i = 0; i < n; ++i) acc += x;
  return acc / static_cast<double>(n);
}

// One call of compute3rdPartyMetrics(threshold, recall_thres). Mutates the scores and the
// sticky `valid` flags as the reference does; appends the matched boxes' scores to `tp_scores`.
Ab3dmotClearMetrics run_pass(Prepared& prep, double threshold, double recall_thres,
                             std::vector<double>* tp_scores, LinearAssignmentSolver& solver) {
  Ab3dmotClearMetrics m;
  m.score_threshold = threshold;
  m.recall_threshold = recall_thres;
  m.num_gt_trajectories = prep.num_gt_trajectories;
  m.num_tracker_trajectories = prep.num_tracker_trajectories;
  double total_cost = 0.0, modp_sum = 0.0;
  std::int64_t n_gt = 0, n_igt = 0;
  std::int64_t mt = 0, pt = 0, ml = 0, ids = 0, frag = 0, n_ignored_tr = 0;

  std::vector<int> active;
  std::vector<std::int64_t> tracker_of;  // per gt row: matched track id or -1
  std::vector<double> overlap_of;
  std::vector<char> trk_ignored;
  Eigen::MatrixXd sub;
  for (Sequence& s : prep.seqs) {
    std::vector<char> deleted(s.score.size(), 0);
    for (std::size_t k = 0; k < s.score.size(); ++k) {
      const std::size_t n = s.raw_scores[k].size();
      if (n == 0) continue;
      const double avg = prep.pass_done ? mean_of_copies(s.score[k], n) : mean_in_order(s.raw_scores[k]);
      s.score[k] = avg;
      deleted[k] = avg < threshold ? 1 : 0;
    }
    std::vector<std::vector<std::int64_t>> traj(static_cast<std::size_t>(s.num_traj));
    std::vector<std::vector<char>> ign(static_cast<std::size_t>(s.num_traj));

    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      Frame& fr = s.frames[f];
      active.clear();
      for (std::size_t j = 0; j < fr.trk.size(); ++j) {
        if (deleted[static_cast<std::size_t>(fr.trk[j].track)] == 0) active.push_back(static_cast<int>(j));
      }
      const std::size_t ng = fr.gt.size(), nt = active.size();
      n_gt += static_cast<std::int64_t>(ng);
      m.num_tracker += static_cast<std::int64_t>(nt);
      for (const GtRec& g : fr.gt) {
        traj[static_cast<std::size_t>(g.traj)].push_back(-1);
        ign[static_cast<std::size_t>(g.traj)].push_back(0);
      }
      if (!fr.solved || active != fr.last_active) {
        fr.last_pairs.clear();
        if (ng > 0 && nt > 0) {
          sub.resize(static_cast<Eigen::Index>(ng), static_cast<Eigen::Index>(nt));
          for (std::size_t j = 0; j < nt; ++j) sub.col(static_cast<Eigen::Index>(j)) = fr.cost.col(active[j]);
          const LinearAssignment a = solver.solve(sub);
          for (const auto& [r, c] : a.pairs()) fr.last_pairs.emplace_back(r, active[static_cast<std::size_t>(c)]);
        }
        fr.last_active = active;
        fr.solved = true;
      }
      tracker_of.assign(ng, -1);
      overlap_of.assign(ng, 0.0);
      std::int64_t tmptp = 0;
      double tmpc = 0.0;
      char* valid = s.valid.data() + s.valid_offset[f];
      std::vector<int> matched_col(ng, -1);
      for (const auto& [r, j] : fr.last_pairs) {
        const double c = fr.cost(r, j);
        const auto row = static_cast<std::size_t>(r);
        if (c < kMaxCost) {
          tracker_of[row] = fr.trk[static_cast<std::size_t>(j)].id;
          matched_col[row] = j;
          valid[j] = 1;
          total_cost += 1.0 - c;
          tmpc += 1.0 - c;
          overlap_of[row] = 1.0 - c;
          traj[static_cast<std::size_t>(fr.gt[row].traj)].back() = tracker_of[row];
          ++m.tp;
          ++tmptp;
          if (tp_scores != nullptr) tp_scores->push_back(s.score[static_cast<std::size_t>(fr.trk[static_cast<std::size_t>(j)].track)]);
        } else {
          ++m.fn;
        }
      }
      // Ignored tracker boxes: never matched so far, and ignorable.
      std::int64_t n_ignored_trk = 0;
      trk_ignored.assign(fr.trk.size(), 0);
      for (const int j : active) {
        if (fr.trk[static_cast<std::size_t>(j)].ignorable && valid[j] == 0) {
          trk_ignored[static_cast<std::size_t>(j)] = 1;
          ++n_ignored_trk;
        }
      }
      std::int64_t ignored_fn = 0, ignored_tp = 0, ignored_pairs = 0;
      for (std::size_t r = 0; r < ng; ++r) {
        if (!fr.gt[r].ignored) continue;
        ign[static_cast<std::size_t>(fr.gt[r].traj)].back() = 1;
        if (tracker_of[r] < 0) {
          ++ignored_fn;
        } else {
          ++ignored_tp;
          if (trk_ignored[static_cast<std::size_t>(matched_col[r])] != 0) ++ignored_pairs;
          tmpc -= overlap_of[r];
        }
      }
      tmptp -= ignored_tp;
      m.ignored_tp += ignored_tp;
      n_gt -= ignored_fn + ignored_tp;
      n_igt += ignored_fn + ignored_tp;
      m.num_ignored_tracker += n_ignored_trk;
      const auto num_pairs = static_cast<std::int64_t>(std::min(ng, nt));
      m.fn += static_cast<std::int64_t>(ng) - num_pairs - ignored_fn;
      m.ignored_fn += ignored_fn;
      m.fp += static_cast<std::int64_t>(nt) - tmptp - n_ignored_trk - ignored_tp + ignored_pairs;
      modp_sum += tmptp != 0 ? tmpc / static_cast<double>(tmptp) : 1.0;
    }

    // Trajectory statistics (the devkit's rules, verbatim).
    for (std::size_t k = 0; k < traj.size(); ++k) {
      const std::vector<std::int64_t>& g = traj[k];
      const std::vector<char>& ig = ign[k];
      const std::size_t len = g.size();
      if (len == 0) continue;
      if (std::all_of(ig.begin(), ig.end(), [](char x) { return x != 0; })) {
        ++n_ignored_tr;
        continue;
      }
      if (std::all_of(g.begin(), g.end(), [](std::int64_t x) { return x == -1; })) {
        ++ml;
        continue;
      }
      std::int64_t last_id = g[0];
      std::int64_t tracked = g[0] >= 0 ? 1 : 0;
      std::int64_t num_ignored = 0;
      for (const char x : ig) num_ignored += x != 0 ? 1 : 0;
      for (std::size_t f = 1; f < len; ++f) {
        if (ig[f] != 0) {
          last_id = -1;
          continue;
        }
        if (last_id != g[f] && last_id != -1 && g[f] != -1 && g[f - 1] != -1) ++ids;
        if (f < len - 1 && g[f - 1] != g[f] && last_id != -1 && g[f] != -1 && g[f + 1] != -1) ++frag;
        if (g[f] != -1) {
          ++tracked;
          last_id = g[f];
        }
      }
      if (len > 1 && g[len - 2] != g[len - 1] && last_id != -1 && g[len - 1] != -1 && ig[len - 1] == 0) ++frag;
      const double ratio = static_cast<double>(tracked) / static_cast<double>(static_cast<std::int64_t>(len) - num_ignored);
      if (ratio > 0.8) {
        ++mt;
      } else if (ratio < 0.2) {
        ++ml;
      } else {
        ++pt;
      }
    }
  }
  prep.pass_done = true;

  m.id_switches = ids;
  m.fragmentations = frag;
  m.mostly_tracked = mt;
  m.partially_tracked = pt;
  m.mostly_lost = ml;
  m.num_ignored_trajectories = n_ignored_tr;
  m.num_gt = n_gt;
  m.num_ignored_gt = n_igt;
  const std::int64_t counted = prep.num_gt_trajectories - n_ignored_tr;
  if (counted != 0) {
    m.mt = static_cast<double>(mt) / static_cast<double>(counted);
    m.pt = static_cast<double>(pt) / static_cast<double>(counted);
    m.ml = static_cast<double>(ml) / static_cast<double>(counted);
  }
  const auto d = [](std::int64_t x) { return static_cast<double>(x); };
  if (m.fp + m.tp != 0 && m.tp + m.fn != 0) {
    m.recall = d(m.tp) / d(m.tp + m.fn);
    m.precision = d(m.tp) / d(m.fp + m.tp);
  }
  if (m.recall + m.precision != 0.0) m.f1 = 2.0 * (m.precision * m.recall) / (m.precision + m.recall);
  if (prep.frame_slots != 0.0) {
    m.far = d(m.fp) / prep.frame_slots;
    m.modp = modp_sum / prep.frame_slots;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (n_gt == 0) {
    m.mota = m.moda = m.smota = m.motal = -kInf;
  } else {
    m.mota = 1.0 - d(m.fn + m.fp + ids) / d(n_gt);
    m.moda = 1.0 - d(m.fn + m.fp) / d(n_gt);
    const double s = 1.0 - (d(m.fn + m.fp + ids) - (1.0 - recall_thres) * d(n_gt)) / (recall_thres * d(n_gt));
    m.smota = std::min(1.0, std::max(0.0, s));
    m.motal = ids == 0 ? m.mota : 1.0 - (d(m.fn + m.fp) + std::log10(d(ids))) / d(n_gt);
  }
  m.motp = m.tp == 0 ? 0.0 : total_cost / d(m.tp);
  return m;
}

// getThresholds: recall points 1/(n-1), 2/(n-1), ... from the TP scores of the first pass.
void thresholds_from_scores(std::vector<double> scores, std::int64_t num_gt, int num_sample_points,
                            std::vector<double>& thresholds, std::vector<double>& recalls) {
  std::sort(scores.begin(), scores.end(), [](double a, double b) { return a > b; });
  const double step = 1.0 / (static_cast<double>(num_sample_points) - 1.0);
  double current = 0.0;
  const double n = static_cast<double>(num_gt);
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const bool last = i + 1 == scores.size();
    const double l_recall = static_cast<double>(i + 1) / n;
    const double r_recall = last ? l_recall : static_cast<double>(i + 2) / n;
    if ((r_recall - current) < (current - l_recall) && !last) continue;
    thresholds.push_back(scores[i]);
    recalls.push_back(current);
    current += step;
  }
  if (!thresholds.empty()) {  // the first one, at recall 0, is dropped
    thresholds.erase(thresholds.begin());
    recalls.erase(recalls.begin());
  }
}

}  // namespace

void Ab3dmotKittiParams::validate() const {
  if (!(min_overlap > 0.0 && min_overlap <= 1.0)) {
    raise_invalid("Ab3dmotKittiParams::min_overlap = ", min_overlap, " must be in (0, 1]");
  }
  if (max_truncation < 0) raise_invalid("Ab3dmotKittiParams::max_truncation = ", max_truncation, " must be >= 0");
  if (max_occlusion < 0) raise_invalid("Ab3dmotKittiParams::max_occlusion = ", max_occlusion, " must be >= 0");
  if (!std::isfinite(min_height) || min_height < 0.0) {
    raise_invalid("Ab3dmotKittiParams::min_height = ", min_height, " must be finite and >= 0");
  }
  require_in_range("Ab3dmotKittiParams::dontcare_overlap", dontcare_overlap, 0.0, 1.0);
  if (num_sample_points < 2) {
    raise_invalid("Ab3dmotKittiParams::num_sample_points = ", num_sample_points, " must be >= 2");
  }
}

Ab3dmotKittiResult evaluate_ab3dmot_kitti(std::span<const KittiSequenceData> data, KittiClass cls,
                                          const Ab3dmotKittiParams& params) {
  params.validate();
  Prepared prep = prepare(data, cls, params);
  LinearAssignmentSolver solver;
  Ab3dmotKittiResult out;
  out.has_tracker_output = prep.num_tracker_trajectories > 0;

  std::vector<double> tp_scores;
  out.all = run_pass(prep, -10000.0, 1.0, &tp_scores, solver);
  std::vector<double> thresholds, recalls;
  thresholds_from_scores(std::move(tp_scores), out.all.tp + out.all.fn, params.num_sample_points,
                         thresholds, recalls);

  double best_mota = 0.0, sum_smota = 0.0, sum_mota = 0.0, sum_motp = 0.0;
  for (std::size_t i = 0; i < thresholds.size(); ++i) {
    Ab3dmotClearMetrics m = run_pass(prep, thresholds[i], recalls[i], nullptr, solver);
    sum_mota += m.mota;
    sum_motp += m.motp;
    sum_smota += m.smota;
    if (m.mota > best_mota) {
      best_mota = m.mota;
      out.best_threshold = thresholds[i];
      out.best_recall = recalls[i];
    }
    out.recall_points.push_back(m);
  }
  out.best = run_pass(prep, out.best_threshold, 1.0, nullptr, solver);
  const double den = static_cast<double>(params.num_sample_points) - 1.0;
  out.samota = sum_smota / den;
  out.amota = sum_mota / den;
  out.amotp = sum_motp / den;
  return out;
}

}  // namespace moth
