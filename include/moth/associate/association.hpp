#pragma once
/// \file
/// The result of associating tracks (rows) with detections (columns).

#include <utility>
#include <vector>

namespace moth {

/// Pairs of (track row, detection column) plus what was left unmatched.
///
/// Invariants: every row index in `[0, rows)` appears exactly once, in `pairs` or in
/// `unmatched_tracks`; likewise every column in `pairs` or `unmatched_detections`. `pairs` is
/// sorted by row; the unmatched lists are increasing.
struct Association {
  std::vector<std::pair<int, int>> pairs;  ///< (track row, detection column)
  std::vector<int> unmatched_tracks;       ///< Rows with no detection.
  std::vector<int> unmatched_detections;   ///< Columns with no track.
};

namespace detail {

/// Fills `unmatched_*` from `row_to_col` / `col_to_row` (-1 = unmatched) and builds the pairs.
inline Association association_from_maps(const std::vector<int>& row_to_col,
                                         const std::vector<int>& col_to_row) {
  Association out;
  for (int i = 0; i < static_cast<int>(row_to_col.size()); ++i) {
    if (row_to_col[i] >= 0) {
      out.pairs.emplace_back(i, row_to_col[i]);
    } else {
      out.unmatched_tracks.push_back(i);
    }
  }
  for (int j = 0; j < static_cast<int>(col_to_row.size()); ++j) {
    if (col_to_row[j] < 0) out.unmatched_detections.push_back(j);
  }
  return out;
}

}  // namespace detail
}  // namespace moth
