#pragma once
/// \file
/// `GreedyAssociator`: repeatedly take the cheapest remaining pair whose track and detection are
/// both free (AB3DMOT's "greedy" for pedestrians; CenterPoint-style trackers). O(nm log nm).

#include <Eigen/Core>
#include <algorithm>
#include <tuple>
#include <vector>

#include "moth/associate/association.hpp"
#include "moth/associate/associator.hpp"

namespace moth {

/// Greedy cheapest-first association (see `Associator`). Ties are taken in (row, column) order.
class GreedyAssociator {
 public:
  /// Pairs tracks (rows) with detections (columns); no pair costs more than `threshold`.
  template <class Derived>
  [[nodiscard]] Association assign(const Eigen::MatrixBase<Derived>& cost, double threshold) {
    detail::require_valid_cost_matrix("GreedyAssociator::assign", cost, threshold);
    const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
    candidates_.clear();
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < n; ++i)
        if (static_cast<double>(cost(i, j)) <= threshold) candidates_.emplace_back(cost(i, j), i, j);
    std::sort(candidates_.begin(), candidates_.end());
    std::vector<int> row_to_col(n, -1), col_to_row(m, -1);
    for (const auto& [c, i, j] : candidates_) {
      if (row_to_col[i] < 0 && col_to_row[j] < 0) {
        row_to_col[i] = j;
        col_to_row[j] = i;
      }
    }
    return detail::association_from_maps(row_to_col, col_to_row);
  }

 private:
  std::vector<std::tuple<double, int, int>> candidates_;
};

static_assert(Associator<GreedyAssociator>);

}  // namespace moth
