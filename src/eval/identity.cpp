// Identity metrics (IDF1, IDP, IDR), following TrackEval's trackeval/metrics/identity.py.
#include "moth/eval/identity.hpp"

#include <algorithm>

#include "id_index.hpp"
#include "moth/associate/linear_assignment.hpp"
#include "moth/core/error.hpp"

namespace moth {

namespace {

void compute_final_fields(IdentityMetrics& r) {
  const auto f = [](std::int64_t x) { return static_cast<double>(x); };
  r.idr = f(r.idtp) / std::max(1.0, f(r.idtp + r.idfn));
  r.idp = f(r.idtp) / std::max(1.0, f(r.idtp + r.idfp));
  r.idf1 = f(r.idtp) / std::max(1.0, f(r.idtp) + 0.5 * f(r.idfp) + 0.5 * f(r.idfn));
}

}  // namespace

void IdentityParams::validate() const {
  require_in_range("IdentityParams::threshold", threshold, 0.0, 1.0);
}

IdentityMetrics evaluate_identity(const EvalSequence& sequence, const IdentityParams& params) {
  params.validate();
  validate(sequence);
  const detail::IdIndex ids = detail::index_ids(sequence);
  IdentityMetrics res;
  if (ids.num_tracker_dets == 0) {
    res.idfn = ids.num_gt_dets;
    return res;
  }
  if (ids.num_gt_dets == 0) {
    res.idfp = ids.num_tracker_dets;
    return res;
  }

  const int ng = ids.num_gt_ids, nt = ids.num_tracker_ids;
  // potential(g, t): frames in which g and t co-occur with similarity >= threshold.
  Eigen::MatrixXd potential = Eigen::MatrixXd::Zero(ng, nt);
  Eigen::MatrixXd storage;
  for (std::size_t t = 0; t < sequence.frames.size(); ++t) {
    const Eigen::MatrixXd& sim = detail::frame_similarity(sequence.frames[t], storage);
    for (Eigen::Index j = 0; j < sim.cols(); ++j) {
      for (Eigen::Index i = 0; i < sim.rows(); ++i) {
        if (sim(i, j) >= params.threshold) {
          potential(ids.gt[t][static_cast<std::size_t>(i)],
                    ids.tracker[t][static_cast<std::size_t>(j)]) += 1.0;
        }
      }
    }
  }

  // The (ng + nt)² cost of TrackEval: gt ids and tracker ids against tracker ids and one
  // private "unmatched" partner per gt id; 1e10 forbids the other partners.
  constexpr double kBig = 1e10;
  const int n = ng + nt;
  Eigen::MatrixXd fn_mat = Eigen::MatrixXd::Zero(n, n), fp_mat = Eigen::MatrixXd::Zero(n, n);
  fp_mat.block(ng, 0, nt, nt).setConstant(kBig);
  fn_mat.block(0, nt, ng, ng).setConstant(kBig);
  for (int g = 0; g < ng; ++g) {
    const double c = ids.gt_count[static_cast<std::size_t>(g)];
    fn_mat.block(g, 0, 1, nt).setConstant(c);
    fn_mat(g, nt + g) = c;
  }
  for (int t = 0; t < nt; ++t) {
    const double c = ids.tracker_count[static_cast<std::size_t>(t)];
    fp_mat.block(0, t, ng, 1).setConstant(c);
    fp_mat(ng + t, t) = c;
  }
  fn_mat.block(0, 0, ng, nt) -= potential;
  fp_mat.block(0, 0, ng, nt) -= potential;

  const Eigen::MatrixXd cost = fn_mat + fp_mat;
  const LinearAssignment a = solve_linear_assignment(cost);
  MOTH_ASSERT(a.ok(), "identity assignment is always feasible");
  double idfn = 0.0, idfp = 0.0;
  for (const auto& [r, c] : a.pairs()) {
    idfn += fn_mat(r, c);
    idfp += fp_mat(r, c);
  }
  double total_gt = 0.0;
  for (const double c : ids.gt_count) total_gt += c;
  res.idfn = static_cast<std::int64_t>(idfn);
  res.idfp = static_cast<std::int64_t>(idfp);
  res.idtp = static_cast<std::int64_t>(total_gt - static_cast<double>(res.idfn));
  compute_final_fields(res);
  return res;
}

IdentityMetrics combine_identity(const std::vector<IdentityMetrics>& per_sequence) {
  IdentityMetrics res;
  for (const IdentityMetrics& s : per_sequence) {
    res.idtp += s.idtp;
    res.idfn += s.idfn;
    res.idfp += s.idfp;
  }
  compute_final_fields(res);
  return res;
}

}  // namespace moth
