// HOTA, following TrackEval's trackeval/metrics/hota.py step by step.
#include "moth/eval/hota.hpp"

#include <algorithm>
#include <cmath>

#include "id_index.hpp"
#include "moth/associate/linear_assignment.hpp"
#include "moth/eval/matching.hpp"

namespace moth {

namespace {

// TrackEval's HOTA._compute_final_fields.
void compute_final_fields(HotaMetrics& r) {
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    const double tp = r.tp[a], fn = r.fn[a], fp = r.fp[a];
    r.det_re[a] = tp / std::max(1.0, tp + fn);
    r.det_pr[a] = tp / std::max(1.0, tp + fp);
    r.det_a[a] = tp / std::max(1.0, tp + fn + fp);
    r.hota[a] = std::sqrt(r.det_a[a] * r.ass_a[a]);
    r.rhota[a] = std::sqrt(r.det_re[a] * r.ass_a[a]);
  }
  r.hota_0 = r.hota[0];
  r.loc_a_0 = r.loc_a[0];
  r.hota_loc_a_0 = r.hota_0 * r.loc_a_0;
}

}  // namespace

HotaArray hota_alphas() {
  // NumPy's arange(0.05, 0.99, 0.05) fills start + k * delta with delta = (start + step) - start.
  const double start = 0.05;
  const double delta = (start + 0.05) - start;
  HotaArray alphas{};
  for (int k = 0; k < kHotaAlphaCount; ++k) alphas[k] = start + static_cast<double>(k) * delta;
  return alphas;
}

double mean_over_alphas(const HotaArray& values) {
  // np.mean's pairwise summation for 8 <= n <= 128: eight running sums over blocks of eight,
  // combined as a tree, then the remainder added in order (so the result agrees bitwise).
  static_assert(kHotaAlphaCount >= 8 && kHotaAlphaCount <= 128);
  std::array<double, 8> r{};
  for (int k = 0; k < 8; ++k) r[k] = values[k];
  int i = 8;
  for (; i < kHotaAlphaCount - kHotaAlphaCount % 8; i += 8) {
    for (int k = 0; k < 8; ++k) r[k] += values[i + k];
  }
  double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
  for (; i < kHotaAlphaCount; ++i) s += values[i];
  return s / static_cast<double>(kHotaAlphaCount);
}

HotaMetrics evaluate_hota(const EvalSequence& sequence) {
  validate(sequence);
  const detail::IdIndex ids = detail::index_ids(sequence);
  HotaMetrics res;
  if (ids.num_tracker_dets == 0 || ids.num_gt_dets == 0) {
    res.fn.fill(static_cast<double>(ids.num_tracker_dets == 0 ? ids.num_gt_dets : 0));
    res.fp.fill(static_cast<double>(ids.num_tracker_dets == 0 ? 0 : ids.num_tracker_dets));
    res.loc_a.fill(1.0);
    res.loc_a_0 = 1.0;
    return res;
  }
  const HotaArray alphas = hota_alphas();
  const int ng = ids.num_gt_ids, nt = ids.num_tracker_ids;
  Eigen::MatrixXd storage;

  // 1. Global alignment between ids, from similarity normalised per frame like an IoU.
  Eigen::MatrixXd potential = Eigen::MatrixXd::Zero(ng, nt);
  for (std::size_t t = 0; t < sequence.frames.size(); ++t) {
    const Eigen::MatrixXd& sim = detail::frame_similarity(sequence.frames[t], storage);
    if (sim.size() == 0) continue;
    const Eigen::VectorXd row_sum = sim.rowwise().sum();
    const Eigen::RowVectorXd col_sum = sim.colwise().sum();
    for (Eigen::Index j = 0; j < sim.cols(); ++j) {
      for (Eigen::Index i = 0; i < sim.rows(); ++i) {
        const double denom = col_sum(j) + row_sum(i) - sim(i, j);
        const double sim_iou = denom > 0.0 + kTrackEvalEps ? sim(i, j) / denom : 0.0;
        potential(ids.gt[t][static_cast<std::size_t>(i)],
                  ids.tracker[t][static_cast<std::size_t>(j)]) += sim_iou;
      }
    }
  }
  Eigen::MatrixXd global_alignment(ng, nt);
  for (int j = 0; j < nt; ++j) {
    for (int i = 0; i < ng; ++i) {
      global_alignment(i, j) =
          potential(i, j) / (ids.gt_count[static_cast<std::size_t>(i)] +
                             ids.tracker_count[static_cast<std::size_t>(j)] - potential(i, j));
    }
  }

  // 2. Per frame: one optimal matching on alignment × similarity, gated per alpha.
  std::vector<Eigen::MatrixXd> matches_count(kHotaAlphaCount, Eigen::MatrixXd::Zero(ng, nt));
  LinearAssignmentSolver solver;
  Eigen::MatrixXd score;
  for (std::size_t t = 0; t < sequence.frames.size(); ++t) {
    const std::vector<int>& gt_t = ids.gt[t];
    const std::vector<int>& tr_t = ids.tracker[t];
    if (gt_t.empty()) {
      for (double& fp : res.fp) fp += static_cast<double>(tr_t.size());
      continue;
    }
    if (tr_t.empty()) {
      for (double& fn : res.fn) fn += static_cast<double>(gt_t.size());
      continue;
    }
    const Eigen::MatrixXd& sim = detail::frame_similarity(sequence.frames[t], storage);
    score.resize(sim.rows(), sim.cols());
    for (Eigen::Index j = 0; j < sim.cols(); ++j) {
      for (Eigen::Index i = 0; i < sim.rows(); ++i) {
        score(i, j) = global_alignment(gt_t[static_cast<std::size_t>(i)],
                                       tr_t[static_cast<std::size_t>(j)]) *
                      sim(i, j);
      }
    }
    const LinearAssignment assignment = solver.solve(score, AssignmentSense::kMaximise);
    const std::vector<std::pair<int, int>> pairs = assignment.pairs();
    for (int a = 0; a < kHotaAlphaCount; ++a) {
      double num_matches = 0.0, loc_sum = 0.0;
      for (const auto& [i, j] : pairs) {
        if (!(sim(i, j) >= alphas[a] - kTrackEvalEps)) continue;
        num_matches += 1.0;
        loc_sum += sim(i, j);
        matches_count[a](gt_t[static_cast<std::size_t>(i)], tr_t[static_cast<std::size_t>(j)]) +=
            1.0;
      }
      res.tp[a] += num_matches;
      res.fn[a] += static_cast<double>(gt_t.size()) - num_matches;
      res.fp[a] += static_cast<double>(tr_t.size()) - num_matches;
      if (num_matches > 0.0) res.loc_a[a] += loc_sum;
    }
  }

  // 3. Association scores per alpha, averaged over the TPs.
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    const Eigen::MatrixXd& mc = matches_count[a];
    double ass_a = 0.0, ass_re = 0.0, ass_pr = 0.0;
    for (int j = 0; j < nt; ++j) {
      for (int i = 0; i < ng; ++i) {
        const double m = mc(i, j);
        if (m == 0.0) continue;  // contributes m * (...) = 0
        const double gc = ids.gt_count[static_cast<std::size_t>(i)];
        const double tc = ids.tracker_count[static_cast<std::size_t>(j)];
        ass_a += m * (m / std::max(1.0, gc + tc - m));
        ass_re += m * (m / std::max(1.0, gc));
        ass_pr += m * (m / std::max(1.0, tc));
      }
    }
    const double denom = std::max(1.0, res.tp[a]);
    res.ass_a[a] = ass_a / denom;
    res.ass_re[a] = ass_re / denom;
    res.ass_pr[a] = ass_pr / denom;
    res.loc_a[a] = std::max(1e-10, res.loc_a[a]) / std::max(1e-10, res.tp[a]);
  }
  compute_final_fields(res);
  return res;
}

HotaMetrics combine_hota(const std::vector<HotaMetrics>& per_sequence) {
  HotaMetrics res;
  HotaArray ass_a{}, ass_re{}, ass_pr{}, loc{};
  for (const HotaMetrics& s : per_sequence) {
    for (int a = 0; a < kHotaAlphaCount; ++a) {
      res.tp[a] += s.tp[a];
      res.fn[a] += s.fn[a];
      res.fp[a] += s.fp[a];
      ass_a[a] += s.ass_a[a] * s.tp[a];
      ass_re[a] += s.ass_re[a] * s.tp[a];
      ass_pr[a] += s.ass_pr[a] * s.tp[a];
      loc[a] += s.loc_a[a] * s.tp[a];
    }
  }
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    res.ass_a[a] = ass_a[a] / std::max(1.0, res.tp[a]);
    res.ass_re[a] = ass_re[a] / std::max(1.0, res.tp[a]);
    res.ass_pr[a] = ass_pr[a] / std::max(1.0, res.tp[a]);
    res.loc_a[a] = std::max(1e-10, loc[a]) / std::max(1e-10, res.tp[a]);
  }
  compute_final_fields(res);
  return res;
}

}  // namespace moth
