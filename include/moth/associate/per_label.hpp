#pragma once
/// \file
/// Per-class association: pairs form only between a track and a detection of the same class, as
/// the UAV study requires ("pairing is only performed between tracks that share the same object
/// label"). Each class is solved as its own, smaller problem, which is also faster than gating
/// the whole matrix.

#include <Eigen/Core>
#include <algorithm>
#include <map>
#include <span>
#include <vector>

#include "moth/associate/association.hpp"
#include "moth/associate/associator.hpp"
#include "moth/core/error.hpp"
#include "moth/core/types.hpp"

namespace moth {

/// Runs `associator` once per class label on the rows and columns of that label. Labels compare
/// by value (`kUnknownClass` is a class like any other). Rows or columns of a label the other
/// side lacks stay unmatched. Throws `InvalidArgument` when the label counts do not match the
/// matrix.
template <Associator A, class Derived>
[[nodiscard]] Association assign_per_label(A& associator, const Eigen::MatrixBase<Derived>& cost,
                                           double threshold, std::span<const ClassId> row_labels,
                                           std::span<const ClassId> col_labels) {
  if (static_cast<Eigen::Index>(row_labels.size()) != cost.rows() ||
      static_cast<Eigen::Index>(col_labels.size()) != cost.cols()) {
    raise_invalid("assign_per_label: ", row_labels.size(), " row labels and ", col_labels.size(),
                  " column labels for a ", cost.rows(), "x", cost.cols(), " cost matrix");
  }
  std::map<ClassId, std::pair<std::vector<int>, std::vector<int>>> blocks;
  for (int i = 0; i < static_cast<int>(row_labels.size()); ++i) blocks[row_labels[i]].first.push_back(i);
  for (int j = 0; j < static_cast<int>(col_labels.size()); ++j) blocks[col_labels[j]].second.push_back(j);

  std::vector<int> row_to_col(row_labels.size(), -1), col_to_row(col_labels.size(), -1);
  Eigen::MatrixXd sub;
  for (const auto& [label, block] : blocks) {
    const auto& [rows, cols] = block;
    if (rows.empty() || cols.empty()) continue;
    sub.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t b = 0; b < cols.size(); ++b)
      for (std::size_t a = 0; a < rows.size(); ++a)
        sub(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = cost(rows[a], cols[b]);
    const Association part = associator.assign(sub, threshold);
    for (const auto& [a, b] : part.pairs) {
      row_to_col[rows[a]] = cols[b];
      col_to_row[cols[b]] = rows[a];
    }
  }
  return detail::association_from_maps(row_to_col, col_to_row);
}

}  // namespace moth
