#pragma once
/// \file
/// The `Associator` concept: a policy that pairs tracks with detections from a cost matrix.
///
/// Contract every policy follows:
/// - `assign(cost, threshold)` takes a tracks × detections matrix of costs (lower is better);
///   `+inf` marks a pair that was gated out and is never made. NaN or `-inf` entries throw
///   `InvalidArgument`; `threshold` must be finite.
/// - No pair with a cost above `threshold` is ever made — including a pair the policy's
///   optimisation would choose (an optimal pair over the threshold is rejected).
/// - The result is an `Association` (see its invariants); ties are broken deterministically.
/// Policies shipped: `HungarianAssociator` (exact minimum total cost), `GnnAssociator` (global
/// nearest neighbour: the most pairs, then minimum total cost), `GreedyAssociator` (cheapest pair
/// first). `assign_per_label` runs any of them block-wise so that pairs only form within a class.

#include <Eigen/Core>
#include <concepts>

#include "moth/associate/association.hpp"
#include "moth/core/error.hpp"

namespace moth {

/// A data-association policy (see the file comment).
template <class A>
concept Associator = requires(A& a, const Eigen::MatrixXd& cost, double threshold) {
  { a.assign(cost, threshold) } -> std::same_as<Association>;
};

namespace detail {

/// Throws unless every entry is finite or `+inf` and `threshold` is finite.
template <class Derived>
void require_valid_cost_matrix(const char* who, const Eigen::MatrixBase<Derived>& cost,
                               double threshold) {
  if (!std::isfinite(threshold)) raise_invalid(who, ": threshold = ", threshold, " must be finite");
  for (Eigen::Index j = 0; j < cost.cols(); ++j) {
    for (Eigen::Index i = 0; i < cost.rows(); ++i) {
      const double c = cost(i, j);
      if (std::isnan(c) || c == -std::numeric_limits<double>::infinity()) {
        raise_invalid(who, ": cost(", i, ", ", j, ") = ", c,
                      " is invalid; entries must be finite or +inf (gated out)");
      }
    }
  }
}

}  // namespace detail
}  // namespace moth
