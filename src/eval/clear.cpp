// CLEAR MOT metrics, following TrackEval's trackeval/metrics/clear.py step by step.
#include "moth/eval/clear.hpp"

#include <algorithm>
#include <cmath>

#include "id_index.hpp"
#include "moth/core/error.hpp"
#include "moth/eval/matching.hpp"

namespace moth {

namespace {

constexpr int kNone = -1;  // "no tracker id" (TrackEval's NaN)

// TrackEval's CLEAR._compute_final_fields.
void compute_final_fields(ClearMetrics& r) {
  const auto d = [](std::int64_t x) { return std::max(1.0, static_cast<double>(x)); };
  const auto f = [](std::int64_t x) { return static_cast<double>(x); };
  const std::int64_t num_gt_ids = r.mostly_tracked + r.mostly_lost + r.partially_tracked;
  r.mt_ratio = f(r.mostly_tracked) / d(num_gt_ids);
  r.ml_ratio = f(r.mostly_lost) / d(num_gt_ids);
  r.pt_ratio = f(r.partially_tracked) / d(num_gt_ids);
  r.recall = f(r.tp) / d(r.tp + r.fn);
  r.precision = f(r.tp) / d(r.tp + r.fp);
  r.moda = f(r.tp - r.fp) / d(r.tp + r.fn);
  r.mota = f(r.tp - r.fp - r.id_switches) / d(r.tp + r.fn);
  r.motp = r.motp_sum / d(r.tp);
  r.smota = (r.motp_sum - f(r.fp) - f(r.id_switches)) / d(r.tp + r.fn);
  r.f1 = f(r.tp) / std::max(1.0, f(r.tp) + 0.5 * f(r.fn) + 0.5 * f(r.fp));
  r.fp_per_frame = f(r.fp) / d(r.frames);
  const double safe_log_idsw = r.id_switches > 0 ? std::log10(f(r.id_switches)) : 0.0;
  r.motal = (f(r.tp) - f(r.fp) - safe_log_idsw) / d(r.tp + r.fn);
}

}  // namespace

void ClearParams::validate() const { require_in_range("ClearParams::threshold", threshold, 0.0, 1.0); }

ClearMetrics evaluate_clear(const EvalSequence& sequence, const ClearParams& params) {
  params.validate();
  validate(sequence);
  const detail::IdIndex ids = detail::index_ids(sequence);
  ClearMetrics res;

  // TrackEval returns early, without the derived fields, when a side is empty.
  if (ids.num_tracker_dets == 0) {
    res.fn = ids.num_gt_dets;
    res.mostly_lost = ids.num_gt_ids;
    res.ml_ratio = 1.0;
    return res;
  }
  if (ids.num_gt_dets == 0) {
    res.fp = ids.num_tracker_dets;
    res.ml_ratio = 1.0;
    return res;
  }

  const auto num_gt = static_cast<std::size_t>(ids.num_gt_ids);
  std::vector<double> gt_id_count(num_gt, 0.0), gt_matched_count(num_gt, 0.0);
  std::vector<std::int64_t> gt_frag_count(num_gt, 0);
  // Last tracker id each gt was matched to (for IDSW), and the one of the previous evaluated
  // frame only (for the continuity bonus and fragmentation).
  std::vector<int> prev_tracker_id(num_gt, kNone), prev_timestep_tracker_id(num_gt, kNone);
  std::vector<int> next_timestep(num_gt, kNone);
  Eigen::MatrixXd storage, score;

  for (std::size_t t = 0; t < sequence.frames.size(); ++t) {
    const std::vector<int>& gt_t = ids.gt[t];
    const std::vector<int>& tr_t = ids.tracker[t];
    if (gt_t.empty()) {
      res.fp += static_cast<std::int64_t>(tr_t.size());
      continue;
    }
    if (tr_t.empty()) {
      res.fn += static_cast<std::int64_t>(gt_t.size());
      for (const int g : gt_t) gt_id_count[static_cast<std::size_t>(g)] += 1.0;
      continue;
    }
    const Eigen::MatrixXd& sim = detail::frame_similarity(sequence.frames[t], storage);
    const auto rows = static_cast<Eigen::Index>(gt_t.size());
    const auto cols = static_cast<Eigen::Index>(tr_t.size());
    score.resize(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j) {
      for (Eigen::Index i = 0; i < rows; ++i) {
        const double s = sim(i, j);
        const bool continues =
            tr_t[static_cast<std::size_t>(j)] ==
            prev_timestep_tracker_id[static_cast<std::size_t>(gt_t[static_cast<std::size_t>(i)])];
        // score = 1000 * continues + similarity, zeroed below the threshold (TrackEval masks
        // on the similarity, with `threshold - eps`).
        score(i, j) =
            s < params.threshold - kTrackEvalEps ? 0.0 : 1000.0 * (continues ? 1.0 : 0.0) + s;
      }
    }
    const std::vector<MatchPair> matches = match_positive(score);

    // IDSW against the last match of each gt at any earlier time.
    for (const auto& [row, col] : matches) {
      const auto g = static_cast<std::size_t>(gt_t[static_cast<std::size_t>(row)]);
      const int tr = tr_t[static_cast<std::size_t>(col)];
      if (prev_tracker_id[g] != kNone && prev_tracker_id[g] != tr) ++res.id_switches;
    }

    for (const int g : gt_t) gt_id_count[static_cast<std::size_t>(g)] += 1.0;
    std::fill(next_timestep.begin(), next_timestep.end(), kNone);
    for (const auto& [row, col] : matches) {
      const auto g = static_cast<std::size_t>(gt_t[static_cast<std::size_t>(row)]);
      const int tr = tr_t[static_cast<std::size_t>(col)];
      gt_matched_count[g] += 1.0;
      prev_tracker_id[g] = tr;
      next_timestep[g] = tr;
    }
    // A fragment starts wherever a gt is tracked now but was not in the previous frame.
    for (std::size_t g = 0; g < num_gt; ++g) {
      if (prev_timestep_tracker_id[g] == kNone && next_timestep[g] != kNone) ++gt_frag_count[g];
    }
    prev_timestep_tracker_id.swap(next_timestep);

    const auto num_matches = static_cast<std::int64_t>(matches.size());
    res.tp += num_matches;
    res.fn += static_cast<std::int64_t>(gt_t.size()) - num_matches;
    res.fp += static_cast<std::int64_t>(tr_t.size()) - num_matches;
    // Summed per frame first, then accumulated, as TrackEval does (same rounding).
    double frame_sum = 0.0;
    for (const auto& [row, col] : matches) frame_sum += sim(row, col);
    if (num_matches > 0) res.motp_sum += frame_sum;
  }

  for (std::size_t g = 0; g < num_gt; ++g) {
    if (!(gt_id_count[g] > 0.0)) continue;
    const double ratio = gt_matched_count[g] / gt_id_count[g];
    if (ratio > 0.8) {
      ++res.mostly_tracked;
    } else if (ratio >= 0.2) {
      ++res.partially_tracked;
    }
  }
  res.mostly_lost = ids.num_gt_ids - res.mostly_tracked - res.partially_tracked;
  for (const std::int64_t c : gt_frag_count) {
    if (c > 0) res.fragmentations += c - 1;
  }
  res.frames = static_cast<std::int64_t>(sequence.frames.size());
  compute_final_fields(res);
  return res;
}

ClearMetrics combine_clear(const std::vector<ClearMetrics>& per_sequence) {
  ClearMetrics res;
  for (const ClearMetrics& s : per_sequence) {
    res.tp += s.tp;
    res.fn += s.fn;
    res.fp += s.fp;
    res.id_switches += s.id_switches;
    res.mostly_tracked += s.mostly_tracked;
    res.partially_tracked += s.partially_tracked;
    res.mostly_lost += s.mostly_lost;
    res.fragmentations += s.fragmentations;
    res.frames += s.frames;
    res.motp_sum += s.motp_sum;
  }
  compute_final_fields(res);
  return res;
}

}  // namespace moth
