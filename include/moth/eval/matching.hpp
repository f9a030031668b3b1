#pragma once
/// \file
/// Matching building blocks shared by the evaluators (and reusable by benchmark protocols such
/// as KITTI's or AB3DMOT's): the optimal one-to-one matching of ground truth and tracker outputs
/// of one frame, with TrackEval's thresholds and epsilons.

#include <Eigen/Core>

#include <limits>
#include <utility>
#include <vector>

namespace moth {

/// The epsilon TrackEval adds to or subtracts from its thresholds: `np.finfo('float').eps`,
/// i.e. the float64 machine epsilon 2^-52 ≈ 2.22e-16.
inline constexpr double kTrackEvalEps = std::numeric_limits<double>::epsilon();

/// A matched (ground truth row, tracker column) pair of one frame.
using MatchPair = std::pair<int, int>;

/// The pairs of the optimal assignment maximising the summed `score`, restricted to pairs with
/// `score > kTrackEvalEps`, in increasing row order. All of TrackEval's matchings have this
/// form: CLEAR and KITTI preprocessing first zero the scores below `threshold - eps`, then run
/// `linear_sum_assignment(-score)` and keep the pairs scoring `> 0 + eps`. Ties break as in
/// SciPy (see `moth/associate/linear_assignment.hpp`). Scores must be finite.
[[nodiscard]] std::vector<MatchPair> match_positive(const Eigen::MatrixXd& score);

/// TrackEval's thresholded matching: scores below `threshold - kTrackEvalEps` are set to 0,
/// then `match_positive`. This is KITTI's preprocessing match (similarity, threshold 0.5) and
/// CLEAR's matching without its continuity bonus.
[[nodiscard]] std::vector<MatchPair> match_above_threshold(const Eigen::MatrixXd& score,
                                                           double threshold);

}  // namespace moth
