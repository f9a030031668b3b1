#pragma once
/// \file
/// `GnnAssociator`: global nearest neighbour association (Blackman & Popoli, "Design and
/// Analysis of Modern Tracking Systems", §6.4), as Azim & Aycard's tracker and the HMD study use:
/// among the pairs inside the gate (cost ≤ threshold), the assignment with the most pairs, and
/// among those the one of least total cost.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "moth/associate/association.hpp"
#include "moth/associate/associator.hpp"
#include "moth/associate/linear_assignment.hpp"

namespace moth {

/// Global nearest neighbour association (see the file comment and `Associator`).
class GnnAssociator {
 public:
  /// Pairs tracks (rows) with detections (columns) inside the gate `threshold`.
  template <class Derived>
  [[nodiscard]] Association assign(const Eigen::MatrixBase<Derived>& cost, double threshold) {
    detail::require_valid_cost_matrix("GnnAssociator::assign", cost, threshold);
    const Eigen::Index n = cost.rows(), m = cost.cols();
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double c = cost(i, j);
        if (c <= threshold) {
          lo = std::min(lo, c);
          hi = std::max(hi, c);
        }
      }
    }
    if (!(lo <= hi)) {  // nothing inside the gate
      return detail::association_from_maps(std::vector<int>(n, -1), std::vector<int>(m, -1));
    }
    // Shift every allowed cost below -K, with K larger than the spread of any assignment's
    // total: then one more pair always beats any saving in cost (lexicographic objective), and
    // the thresholded solver with threshold 0 makes every pair it can.
    const double spread = hi - lo;
    const double k = (static_cast<double>(std::min(n, m)) + 1.0) * (spread + 1.0);
    work_.resize(n, m);
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double c = cost(i, j);
        work_(i, j) = c <= threshold ? (c - lo) - k : std::numeric_limits<double>::infinity();
      }
    }
    const LinearAssignment la = solver_.solve(work_, 0.0);
    return detail::association_from_maps(la.row_to_col, la.col_to_row);
  }

 private:
  LinearAssignmentSolver solver_;
  Eigen::MatrixXd work_;
};

static_assert(Associator<GnnAssociator>);

}  // namespace moth
