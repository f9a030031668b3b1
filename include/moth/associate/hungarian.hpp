#pragma once
/// \file
/// `HungarianAssociator`: the exact minimum-cost assignment (Jonker–Volgenant shortest augmenting
/// path, `moth/associate/linear_assignment.hpp`), as SORT, AB3DMOT and the UAV study use it.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "moth/associate/association.hpp"
#include "moth/associate/associator.hpp"
#include "moth/associate/linear_assignment.hpp"

namespace moth {

/// How the Hungarian associator applies its cost threshold.
enum class ThresholdMode {
  /// The optimal assignment among the pairs within the threshold, where leaving a track or a
  /// detection unmatched costs `threshold` (exact; never trades a good pair for a gated one).
  kOptimalWithinThreshold,
  /// SORT/AB3DMOT style: the optimal assignment of the whole matrix (gated pairs as a large
  /// finite cost), then pairs over the threshold are dropped.
  kRejectAfter,
};

/// Exact minimum-cost association (see `Associator`). Keeps its solver's buffers between
/// frames, so steady-state use does not allocate for the solve. Not thread-safe.
class HungarianAssociator {
 public:
  struct Params {
    ThresholdMode mode = ThresholdMode::kOptimalWithinThreshold;
  };

  HungarianAssociator() = default;
  explicit HungarianAssociator(const Params& params) : params_(params) {}

  [[nodiscard]] const Params& params() const noexcept { return params_; }

  /// Pairs tracks (rows) with detections (columns); no pair costs more than `threshold`.
  template <class Derived>
  [[nodiscard]] Association assign(const Eigen::MatrixBase<Derived>& cost, double threshold) {
    detail::require_valid_cost_matrix("HungarianAssociator::assign", cost, threshold);
    if (cost.rows() == 0 || cost.cols() == 0) {
      return detail::association_from_maps(std::vector<int>(cost.rows(), -1),
                                           std::vector<int>(cost.cols(), -1));
    }
    LinearAssignment la;
    if (params_.mode == ThresholdMode::kOptimalWithinThreshold) {
      la = solver_.solve(cost, threshold);
    } else {
      // Gated pairs become one cost larger than any real one, so the full problem is feasible.
      double worst = threshold;
      for (Eigen::Index j = 0; j < cost.cols(); ++j)
        for (Eigen::Index i = 0; i < cost.rows(); ++i)
          if (std::isfinite(cost(i, j))) worst = std::max(worst, static_cast<double>(cost(i, j)));
      const double big = worst + 1.0 + std::abs(worst);
      work_ = cost.template cast<double>().unaryExpr(
          [big](double c) { return std::isfinite(c) ? c : big; });
      la = solver_.solve(work_);
    }
    Association out;
    for (int i = 0; i < static_cast<int>(la.row_to_col.size()); ++i) {
      const int j = la.row_to_col[i];
      if (j >= 0 && !(static_cast<double>(cost(i, j)) <= threshold)) {
        la.row_to_col[i] = -1;
        la.col_to_row[j] = -1;
      }
    }
    return detail::association_from_maps(la.row_to_col, la.col_to_row);
  }

 private:
  Params params_{};
  LinearAssignmentSolver solver_;
  Eigen::MatrixXd work_;
};

static_assert(Associator<HungarianAssociator>);

}  // namespace moth
