// TrackEval-style per-frame matchings.
#include "moth/eval/matching.hpp"

#include <cmath>

#include "moth/associate/linear_assignment.hpp"
#include "moth/core/error.hpp"

namespace moth {

std::vector<MatchPair> match_positive(const Eigen::MatrixXd& score) {
  std::vector<MatchPair> out;
  if (score.size() == 0) return out;
  if (!score.allFinite()) raise_invalid("match_positive: score must be finite");
  const LinearAssignment a = solve_linear_assignment(score, AssignmentSense::kMaximise);
  for (const auto& [g, t] : a.pairs()) {
    if (score(g, t) > 0.0 + kTrackEvalEps) out.emplace_back(g, t);
  }
  return out;
}

std::vector<MatchPair> match_above_threshold(const Eigen::MatrixXd& score, double threshold) {
  require_finite("match_above_threshold: threshold", threshold);
  Eigen::MatrixXd gated = score;
  for (Eigen::Index j = 0; j < gated.cols(); ++j) {
    for (Eigen::Index i = 0; i < gated.rows(); ++i) {
      if (gated(i, j) < threshold - kTrackEvalEps) gated(i, j) = 0.0;
    }
  }
  return match_positive(gated);
}

}  // namespace moth
