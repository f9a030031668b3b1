#pragma once
/// \file
/// Implementation of `moth/associate/linear_assignment.hpp` (included at its end).

#include "moth/associate/linear_assignment.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace moth {

namespace detail {

inline constexpr double kLsapInf = std::numeric_limits<double>::infinity();

/// Copies `cost` (times `sign`) into a row-major buffer of the wide orientation (rows <= cols),
/// validating entries. Returns true when the buffer holds the transpose.
template <class Derived>
bool lsap_load(const Eigen::MatrixBase<Derived>& cost, double sign, std::vector<double>& out) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  const bool transpose = n > m;
  out.resize(static_cast<std::size_t>(n * m));
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = sign * static_cast<double>(cost.coeff(i, j));
      if (std::isnan(c) || c == -kLsapInf) {
        raise_invalid("solve_linear_assignment: cost(", i, ", ", j, ") = ", cost.coeff(i, j),
                      " is not allowed; entries must be finite or ",
                      sign > 0 ? "+inf (forbidden pair) when minimising"
                               : "-inf (forbidden pair) when maximising");
      }
      const Eigen::Index k = transpose ? j * n + i : i * m + j;
      out[static_cast<std::size_t>(k)] = c;
    }
  }
  return transpose;
}

/// One relaxation step of the Dijkstra search: for every column j,
/// `r = ((min_val + row[j]) - ui) - v_live[j]` (SciPy's evaluation order, so results agree
/// bitwise), and where `r < spc[j]` sets `spc[j] = r`, `path[j] = i`. Returns `min_j spc[j]`.
/// Rows are stored as doubles in `path` so that the update is one SIMD blend.
inline double lsap_relax_row(int nc, const double* row, double min_val, double ui,
                             const double* v_live, double* spc, double* path, double i) {
  int j = 0;
  double lowest = kLsapInf;
#if defined(__SSE2__)
  const __m128d mv = _mm_set1_pd(min_val), vu = _mm_set1_pd(ui), vi = _mm_set1_pd(i);
  __m128d low = _mm_set1_pd(kLsapInf);
  for (; j + 2 <= nc; j += 2) {
    const __m128d r =
        _mm_sub_pd(_mm_sub_pd(_mm_add_pd(mv, _mm_loadu_pd(row + j)), vu), _mm_loadu_pd(v_live + j));
    __m128d s = _mm_loadu_pd(spc + j);
    const __m128d better = _mm_cmplt_pd(r, s);
    s = _mm_or_pd(_mm_and_pd(better, r), _mm_andnot_pd(better, s));
    const __m128d p = _mm_loadu_pd(path + j);
    _mm_storeu_pd(path + j, _mm_or_pd(_mm_and_pd(better, vi), _mm_andnot_pd(better, p)));
    _mm_storeu_pd(spc + j, s);
    low = _mm_min_pd(low, s);
  }
  alignas(16) double lanes[2];
  _mm_store_pd(lanes, low);
  lowest = lanes[0] < lanes[1] ? lanes[0] : lanes[1];
#endif
  for (; j < nc; ++j) {
    const double r = ((min_val + row[j]) - ui) - v_live[j];
    const bool better = r < spc[j];
    spc[j] = better ? r : spc[j];
    path[j] = better ? i : path[j];
    lowest = spc[j] < lowest ? spc[j] : lowest;
  }
  return lowest;
}

/// Index of the first `j` with `spc[j] == lowest`; `ties` gets the number of further ones.
inline int lsap_find_lowest(int nc, const double* spc, double lowest, int& ties) {
  int index = -1;
  ties = 0;
  int j = 0;
#if defined(__SSE2__)
  const __m128d low = _mm_set1_pd(lowest);
  for (; j + 2 <= nc; j += 2) {
    const int mask = _mm_movemask_pd(_mm_cmpeq_pd(_mm_loadu_pd(spc + j), low));
    if (mask == 0) continue;
    for (int k = 0; k < 2; ++k) {
      if ((mask & (1 << k)) == 0) continue;
      if (index < 0) {
        index = j + k;
      } else {
        ++ties;
      }
    }
  }
#endif
  for (; j < nc; ++j) {
    if (spc[j] != lowest) continue;
    if (index < 0) {
      index = j;
    } else {
      ++ties;
    }
  }
  return index;
}

}  // namespace detail

inline Status LinearAssignmentSolver::solve_wide(int nr, int nc) {
  constexpr double kInf = detail::kLsapInf;
  const auto unr = static_cast<std::size_t>(nr), unc = static_cast<std::size_t>(nc);
  u_.assign(unr, 0.0);
  v_.assign(unc, 0.0);
  spc_.resize(unc);
  spc_scanned_.resize(unc);
  v_live_.resize(unc);
  path_.assign(unc, -1.0);
  col4row_.assign(unr, -1);
  row4col_.assign(unc, -1);
  remaining_.resize(unc);
  position_.resize(unc);
  scanned_rows_.clear();
  scanned_cols_.clear();
  scanned_rows_.reserve(unr);
  scanned_cols_.reserve(unc);

  const double* const cost = cost_.data();
  double* const u = u_.data();
  double* const v = v_.data();
  double* const spc = spc_.data();
  double* const spc_scanned = spc_scanned_.data();
  double* const v_live = v_live_.data();
  double* const path_d = path_.data();
  int* const col4row = col4row_.data();
  int* const row4col = row4col_.data();
  int* const remaining = remaining_.data();
  int* const position = position_.data();

  for (int cur_row = 0; cur_row < nr; ++cur_row) {
    // One Dijkstra search from `cur_row` for the nearest free column (Crouse, Alg. 2).
    for (int j = 0; j < nc; ++j) {
      spc[j] = kInf;
      v_live[j] = v[j];
      // SciPy's "remaining" list starts as nc-1, ..., 0 (so a constant matrix gives the
      // identity); `position` is the inverse permutation, used only to break ties its way.
      remaining[j] = nc - 1 - j;
      position[nc - 1 - j] = j;
    }
    int num_remaining = nc;
    scanned_rows_.clear();
    scanned_cols_.clear();
    double min_val = 0.0;
    int i = cur_row;
    int sink = -1;
    while (sink == -1) {
      scanned_rows_.push_back(i);
      const double* const row = cost + static_cast<std::ptrdiff_t>(i) * nc;
      const double ui = u[i];
      // Scanned columns have v_live = -inf (so r = +inf never improves them) and spc = +inf
      // (so they are never the minimum); this keeps the loop dense and branch-free.
      const double lowest = detail::lsap_relax_row(nc, row, min_val, ui, v_live, spc, path_d,
                                                   static_cast<double>(i));
      if (lowest == kInf) return Status::kInfeasible;
      int ties = 0;
      int index = detail::lsap_find_lowest(nc, spc, lowest, ties);
      if (ties > 0) {
        // SciPy scans in "remaining" order, taking a strictly lower value, or an equal value
        // whose column is free: the result is the last free tied column in that order, else
        // the first tied column.
        int best_free = -1, best_any = -1;
        for (int j = 0; j < nc; ++j) {
          if (spc[j] != lowest) continue;
          if (row4col[j] == -1) {
            if (best_free < 0 || position[j] > position[best_free]) best_free = j;
          } else if (best_any < 0 || position[j] < position[best_any]) {
            best_any = j;
          }
        }
        index = best_free >= 0 ? best_free : best_any;
      }
      const int j = index;
      min_val = lowest;
      if (row4col[j] == -1) {
        sink = j;
      } else {
        i = row4col[j];
      }
      spc_scanned[j] = spc[j];
      spc[j] = kInf;
      v_live[j] = -kInf;
      scanned_cols_.push_back(j);
      const int p = position[j];
      const int last = remaining[--num_remaining];
      remaining[p] = last;
      position[last] = p;
    }

    // Dual update (Crouse, Alg. 1, step 2).
    u[cur_row] += min_val;
    for (const int r : scanned_rows_) {
      if (r != cur_row) u[r] += min_val - spc_scanned[col4row[r]];
    }
    for (const int c : scanned_cols_) v[c] -= min_val - spc_scanned[c];

    // Augment along the alternating path ending at `sink`.
    int j = sink;
    while (true) {
      const int r = static_cast<int>(path_d[j]);
      row4col[j] = r;
      std::swap(col4row[r], j);
      if (r == cur_row) break;
    }
  }
  return Status::kOk;
}

template <class Derived>
LinearAssignment LinearAssignmentSolver::solve(const Eigen::MatrixBase<Derived>& cost,
                                               AssignmentSense sense) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  if (n > std::numeric_limits<int>::max() / 2 || m > std::numeric_limits<int>::max() / 2) {
    raise_invalid("solve_linear_assignment: matrix size ", n, " x ", m, " is too large");
  }
  LinearAssignment out;
  out.row_to_col.assign(static_cast<std::size_t>(n), -1);
  out.col_to_row.assign(static_cast<std::size_t>(m), -1);
  const double sign = sense == AssignmentSense::kMinimise ? 1.0 : -1.0;
  const bool transpose = detail::lsap_load(cost, sign, cost_);
  if (n == 0 || m == 0) return out;
  const int nr = static_cast<int>(transpose ? m : n), nc = static_cast<int>(transpose ? n : m);
  if (solve_wide(nr, nc) != Status::kOk) {
    out.status = Status::kInfeasible;
    return out;
  }
  for (int r = 0; r < nr; ++r) {
    const int c = col4row_[static_cast<std::size_t>(r)];
    const int row = transpose ? c : r, col = transpose ? r : c;
    out.row_to_col[static_cast<std::size_t>(row)] = col;
    out.col_to_row[static_cast<std::size_t>(col)] = row;
  }
  for (Eigen::Index r = 0; r < n; ++r) {
    const int c = out.row_to_col[static_cast<std::size_t>(r)];
    if (c >= 0) out.total_cost += static_cast<double>(cost.coeff(r, c));
  }
  return out;
}

template <class Derived>
LinearAssignment LinearAssignmentSolver::solve(const Eigen::MatrixBase<Derived>& cost,
                                               double threshold, AssignmentSense sense) {
  if (!std::isfinite(threshold)) {
    raise_invalid("solve_linear_assignment: threshold = ", threshold, " must be finite");
  }
  const Eigen::Index n = cost.rows(), m = cost.cols();
  if (n > std::numeric_limits<int>::max() / 4 || m > std::numeric_limits<int>::max() / 4) {
    raise_invalid("solve_linear_assignment: matrix size ", n, " x ", m, " is too large");
  }
  LinearAssignment out;
  out.row_to_col.assign(static_cast<std::size_t>(n), -1);
  out.col_to_row.assign(static_cast<std::size_t>(m), -1);
  const double sign = sense == AssignmentSense::kMinimise ? 1.0 : -1.0;
  const double tau = sign * threshold;
  // Solve the smaller side against [allowed entries | dummy diagonal at tau]; the objective
  // sum(c - tau) over pairs is symmetric, so orienting by size changes nothing but the speed.
  const bool transpose = n > m;
  const int nr = static_cast<int>(transpose ? m : n), nreal = static_cast<int>(transpose ? n : m);
  const int nc = nreal + nr;
  cost_.assign(static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc), detail::kLsapInf);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = sign * static_cast<double>(cost.coeff(i, j));
      if (std::isnan(c) || c == -detail::kLsapInf) {
        raise_invalid("solve_linear_assignment: cost(", i, ", ", j, ") = ", cost.coeff(i, j),
                      " is not allowed; entries must be finite or ",
                      sign > 0 ? "+inf (forbidden pair) when minimising"
                               : "-inf (forbidden pair) when maximising");
      }
      const Eigen::Index r = transpose ? j : i, k = transpose ? i : j;
      if (c <= tau) cost_[static_cast<std::size_t>(r * nc + k)] = c;
    }
  }
  if (nr == 0) return out;
  for (int r = 0; r < nr; ++r) {
    cost_[static_cast<std::size_t>(r) * static_cast<std::size_t>(nc) +
          static_cast<std::size_t>(nreal + r)] = tau;
  }
  // Always feasible: every row may take its own dummy.
  const Status status = solve_wide(nr, nc);
  MOTH_ASSERT(status == Status::kOk, "thresholded assignment must be feasible");
  (void)status;
  for (int r = 0; r < nr; ++r) {
    const int c = col4row_[static_cast<std::size_t>(r)];
    if (c < 0 || c >= nreal) continue;  // matched to its dummy: unmatched
    const int row = transpose ? c : r, col = transpose ? r : c;
    out.row_to_col[static_cast<std::size_t>(row)] = col;
    out.col_to_row[static_cast<std::size_t>(col)] = row;
    out.total_cost += static_cast<double>(cost.coeff(row, col));
  }
  return out;
}

}  // namespace moth
