#pragma once
/// \file
/// Exact rectangular linear assignment (the "Hungarian" problem): choose pairs (row, column), each
/// row and column used at most once, minimising (or maximising) the summed cost.
///
/// Algorithm: the shortest augmenting path method of Jonker & Volgenant in the form given by
/// D. F. Crouse, "On implementing 2D rectangular assignment algorithms", IEEE TAES 52(4), 2016
/// (pages 1685–1686), which is also what SciPy's `linear_sum_assignment` runs. One Dijkstra search
/// per row of the (wide) matrix, dual variables kept feasible, O(n² m) in the worst case.
///
/// Bitwise agreement with SciPy: the same arithmetic (`minVal + c - u - v`, in that order), the
/// same transposition rule (tall matrices are solved transposed), the same negation for
/// maximisation, and the same tie-breaking (columns are visited in the order of SciPy's
/// "remaining" list, which starts reversed and is updated by swap-removal; among columns with
/// equal reduced cost a free column is preferred, the last free one in that order, otherwise the
/// first). So on equal inputs the same pairs come out, including on ties — which matters for the
/// metrics in `moth/eval/`, whose reference (TrackEval) calls SciPy.
///
/// Speed: the inner loop runs over all columns contiguously and branch-free; scanned columns are
/// neutralised with infinities instead of being skipped through an index list, so there are no
/// gathers and no unpredictable branches. Reuse a `LinearAssignmentSolver` to avoid allocations.

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "moth/core/assert.hpp"
#include "moth/core/error.hpp"

namespace moth {

/// Whether the solver minimises total cost or maximises total score.
enum class AssignmentSense {
  kMinimise,  ///< Entries are costs; `+inf` marks a forbidden pair.
  kMaximise,  ///< Entries are scores (e.g. similarities); `-inf` marks a forbidden pair.
};

/// The result of a linear assignment.
///
/// Invariants: `row_to_col.size()` is the number of rows, `col_to_row.size()` the number of
/// columns; `row_to_col[i] == j` iff `col_to_row[j] == i`; `-1` means unassigned.
struct LinearAssignment {
  std::vector<int> row_to_col;  ///< Column assigned to each row, or -1.
  std::vector<int> col_to_row;  ///< Row assigned to each column, or -1.
  double total_cost = 0.0;      ///< Sum of the input entries over the pairs made.
  /// `kOk`, or `kInfeasible` when no assignment of min(n, m) pairs avoids forbidden entries
  /// (then no pair is made and `total_cost` is 0).
  Status status = Status::kOk;

  /// True when `status == Status::kOk`.
  [[nodiscard]] bool ok() const noexcept { return status == Status::kOk; }
  /// Number of pairs made.
  [[nodiscard]] int num_assigned() const noexcept {
    int k = 0;
    for (const int j : row_to_col) k += j >= 0 ? 1 : 0;
    return k;
  }
  /// The pairs made as (row, column), in increasing row order.
  [[nodiscard]] std::vector<std::pair<int, int>> pairs() const {
    std::vector<std::pair<int, int>> out;
    for (int i = 0; i < static_cast<int>(row_to_col.size()); ++i) {
      if (row_to_col[i] >= 0) out.emplace_back(i, row_to_col[i]);
    }
    return out;
  }
};

/// A reusable linear assignment solver: keeps its buffers between calls so that a tracker
/// solving one problem per frame does not allocate once the sizes have been seen.
/// Not thread-safe; use one per thread.
class LinearAssignmentSolver {
 public:
  /// Optimal assignment of `min(n, m)` pairs for an n×m matrix (n, m ≥ 0).
  ///
  /// Minimise: entries must be finite or `+inf` (forbidden). Maximise: finite or `-inf`
  /// (forbidden). NaN, or an infinity of the other sign, throws `InvalidArgument`. If every
  /// assignment of min(n, m) pairs uses a forbidden entry the result has status `kInfeasible`
  /// and no pairs (as SciPy raises "cost matrix is infeasible"); use the thresholded overload to
  /// get the best partial assignment instead. An empty matrix gives an empty assignment.
  template <class Derived>
  [[nodiscard]] LinearAssignment solve(const Eigen::MatrixBase<Derived>& cost,
                                       AssignmentSense sense = AssignmentSense::kMinimise);

  /// Optimal assignment in which a pair may be made only if its cost is `<= threshold`
  /// (minimise) or its score is `>= threshold` (maximise), and a row or column left unmatched
  /// costs nothing.
  ///
  /// Exact semantics: among all partial one-to-one assignments using only allowed pairs, it
  /// minimises `sum over pairs (cost - threshold)` (maximise: maximises
  /// `sum over pairs (score - threshold)`), i.e. the total cost where each row left unmatched
  /// costs `threshold` instead. It is solved exactly by appending to the smaller side one
  /// private "dummy" partner per element, at cost `threshold`. Pairs beyond the threshold are
  /// never made; a pair exactly at the threshold gains nothing and may or may not be made.
  /// `+inf` (minimise) / `-inf` (maximise) entries are forbidden as before. Always `kOk`.
  /// `threshold` must be finite.
  template <class Derived>
  [[nodiscard]] LinearAssignment solve(const Eigen::MatrixBase<Derived>& cost, double threshold,
                                       AssignmentSense sense = AssignmentSense::kMinimise);

 private:
  /// Solves the row-major `nr × nc` problem in `cost_` (nr <= nc, minimisation, no NaN/-inf),
  /// leaving the column of each row in `col4row_`.
  Status solve_wide(int nr, int nc);

  std::vector<double> cost_;  // row-major working matrix (maybe transposed / negated / padded)
  std::vector<double> u_, v_, spc_, spc_scanned_, v_live_, path_;
  std::vector<int> col4row_, row4col_, remaining_, position_, scanned_rows_, scanned_cols_;
};

/// Optimal assignment of an n×m cost (or score) matrix; see `LinearAssignmentSolver::solve`.
template <class Derived>
[[nodiscard]] LinearAssignment solve_linear_assignment(
    const Eigen::MatrixBase<Derived>& cost, AssignmentSense sense = AssignmentSense::kMinimise) {
  LinearAssignmentSolver solver;
  return solver.solve(cost, sense);
}

/// Thresholded optimal assignment: pairs beyond `threshold` are never made and leaving an
/// element unmatched costs `threshold`; see `LinearAssignmentSolver::solve(cost, threshold)`.
template <class Derived>
[[nodiscard]] LinearAssignment solve_linear_assignment(
    const Eigen::MatrixBase<Derived>& cost, double threshold,
    AssignmentSense sense = AssignmentSense::kMinimise) {
  LinearAssignmentSolver solver;
  return solver.solve(cost, threshold, sense);
}

}  // namespace moth

#include "moth/associate/impl/linear_assignment_impl.hpp"
