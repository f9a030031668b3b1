// Linear assignment: optimality against brute-force enumeration on random small matrices
// (square, wide, tall, forbidden entries, thresholds, ties, integers), SciPy's tie-breaking
// against a plain transcription of Crouse's pseudocode with SciPy's "remaining" list, and the
// error/edge cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "moth/associate/linear_assignment.hpp"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Minimum over all assignments of min(n, m) pairs that avoid +inf; +inf when none exists.
double brute_force_full(const Eigen::MatrixXd& c) {
  const bool t = c.rows() > c.cols();
  const Eigen::MatrixXd a = t ? Eigen::MatrixXd(c.transpose()) : c;
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
  std::vector<int> cols(static_cast<std::size_t>(m));
  std::iota(cols.begin(), cols.end(), 0);
  double best = kInf;
  // Every permutation of the columns; its first n entries give an injective row -> col map.
  do {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += a(i, cols[static_cast<std::size_t>(i)]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

// Minimum of sum(c - tau) over all partial matchings using entries <= tau (recursive).
double brute_force_threshold(const Eigen::MatrixXd& c, double tau, int row,
                             std::vector<bool>& used) {
  if (row == c.rows()) return 0.0;
  double best = brute_force_threshold(c, tau, row + 1, used);  // leave `row` unmatched
  for (int j = 0; j < c.cols(); ++j) {
    if (used[static_cast<std::size_t>(j)] || !(c(row, j) <= tau)) continue;
    used[static_cast<std::size_t>(j)] = true;
    best = std::min(best, (c(row, j) - tau) + brute_force_threshold(c, tau, row + 1, used));
    used[static_cast<std::size_t>(j)] = false;
  }
  return best;
}

// Structural checks shared by every result.
void expect_consistent(const moth::LinearAssignment& a, const Eigen::MatrixXd& c) {
  ASSERT_EQ(a.row_to_col.size(), static_cast<std::size_t>(c.rows()));
  ASSERT_EQ(a.col_to_row.size(), static_cast<std::size_t>(c.cols()));
  double total = 0.0;
  for (int i = 0; i < c.rows(); ++i) {
    const int j = a.row_to_col[static_cast<std::size_t>(i)];
    if (j < 0) continue;
    ASSERT_LT(j, c.cols());
    EXPECT_EQ(a.col_to_row[static_cast<std::size_t>(j)], i);
    total += c(i, j);
  }
  for (int j = 0; j < c.cols(); ++j) {
    const int i = a.col_to_row[static_cast<std::size_t>(j)];
    if (i >= 0) {
      EXPECT_EQ(a.row_to_col[static_cast<std::size_t>(i)], j);
    }
  }
  EXPECT_DOUBLE_EQ(a.total_cost, total);
}

Eigen::MatrixXd random_matrix(std::mt19937& rng, int n, int m, bool integers, double p_inf) {
  std::uniform_real_distribution<double> real(-5.0, 10.0);
  std::uniform_int_distribution<int> small(0, 3);
  std::bernoulli_distribution forbid(p_inf);
  Eigen::MatrixXd c(n, m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      c(i, j) = forbid(rng) ? kInf : (integers ? small(rng) : real(rng));
    }
  }
  return c;
}

// Crouse's shortest augmenting path written plainly, scanning SciPy's "remaining" list in its
// order (reversed start, swap-removal) and choosing among equal values as SciPy does. Used only
// to check that the fast solver makes exactly the same choices on ties.
std::vector<int> reference_crouse(const Eigen::MatrixXd& input) {
  const bool t = input.rows() > input.cols();
  const Eigen::MatrixXd c = t ? Eigen::MatrixXd(input.transpose()) : input;
  const int nr = static_cast<int>(c.rows()), nc = static_cast<int>(c.cols());
  std::vector<double> u(nr, 0.0), v(nc, 0.0), d(nc);
  std::vector<int> path(nc, -1), col4row(nr, -1), row4col(nc, -1);
  for (int cur = 0; cur < nr; ++cur) {
    std::vector<int> rem;
    for (int k = 0; k < nc; ++k) rem.push_back(nc - 1 - k);
    std::vector<bool> sr(nr, false), sc(nc, false);
    std::fill(d.begin(), d.end(), kInf);
    double min_val = 0.0;
    int i = cur, sink = -1;
    while (sink < 0) {
      sr[i] = true;
      int idx = -1;
      double low = kInf;
      for (int k = 0; k < static_cast<int>(rem.size()); ++k) {
        const int j = rem[k];
        const double r = min_val + c(i, j) - u[i] - v[j];
        if (r < d[j]) {
          path[j] = i;
          d[j] = r;
        }
        if (d[j] < low || (d[j] == low && row4col[j] == -1)) {
          low = d[j];
          idx = k;
        }
      }
      if (low == kInf) return {};
      min_val = low;
      const int j = rem[idx];
      if (row4col[j] == -1) {
        sink = j;
      } else {
        i = row4col[j];
      }
      sc[j] = true;
      rem[idx] = rem.back();
      rem.pop_back();
    }
    u[cur] += min_val;
    for (int r = 0; r < nr; ++r) {
      if (sr[r] && r != cur) u[r] += min_val - d[col4row[r]];
    }
    for (int j = 0; j < nc; ++j) {
      if (sc[j]) v[j] -= min_val - d[j];
    }
    int j = sink;
    while (true) {
      const int r = path[j];
      row4col[j] = r;
      std::swap(col4row[r], j);
      if (r == cur) break;
    }
  }
  std::vector<int> row_to_col(input.rows(), -1);
  for (int r = 0; r < nr; ++r) {
    if (t) {
      row_to_col[col4row[r]] = r;
    } else {
      row_to_col[r] = col4row[r];
    }
  }
  return row_to_col;
}

TEST(LinearAssignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(12345);
  int infeasible = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + trial % 6, m = 1 + (trial / 6) % 6;
    const bool integers = trial % 3 == 0;
    const double p_inf = (trial % 4 == 0) ? 0.4 : 0.0;
    const Eigen::MatrixXd c = random_matrix(rng, n, m, integers, p_inf);
    const double expected = brute_force_full(c);
    const moth::LinearAssignment a = moth::solve_linear_assignment(c);
    if (expected == kInf) {
      ++infeasible;
      EXPECT_EQ(a.status, moth::Status::kInfeasible);
      EXPECT_EQ(a.num_assigned(), 0);
      continue;
    }
    ASSERT_TRUE(a.ok()) << c;
    EXPECT_EQ(a.num_assigned(), std::min(n, m));
    expect_consistent(a, c);
    EXPECT_NEAR(a.total_cost, expected, 1e-9) << c;
  }
  EXPECT_GT(infeasible, 20);  // the forbidden-entry cases really exercised infeasibility
}

TEST(LinearAssignment, MaximiseEqualsMinimiseOfNegation) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 1 + trial % 5, m = 1 + (trial / 5) % 5;
    Eigen::MatrixXd s = random_matrix(rng, n, m, trial % 2 == 0, 0.0);
    const moth::LinearAssignment a =
        moth::solve_linear_assignment(s, moth::AssignmentSense::kMaximise);
    ASSERT_TRUE(a.ok());
    expect_consistent(a, s);
    EXPECT_NEAR(a.total_cost, -brute_force_full(-s), 1e-9);
    // Same pairs as minimising the negation (SciPy negates too), so ties break identically.
    const moth::LinearAssignment b = moth::solve_linear_assignment(Eigen::MatrixXd(-s));
    EXPECT_EQ(a.row_to_col, b.row_to_col);
  }
  // -inf is the forbidden score when maximising.
  Eigen::MatrixXd s(2, 2);
  s << 5.0, -kInf, 1.0, 1.0;
  const auto a = moth::solve_linear_assignment(s, moth::AssignmentSense::kMaximise);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.row_to_col, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(a.total_cost, 6.0);
}

TEST(LinearAssignment, ThresholdedMatchesBruteForce) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> tau_dist(-3.0, 8.0);
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = trial % 6, m = (trial / 6) % 6;  // includes 0 x m and n x 0
    const bool integers = trial % 3 == 0;
    const Eigen::MatrixXd c = random_matrix(rng, n, m, integers, trial % 4 == 0 ? 0.3 : 0.0);
    const double tau = integers ? static_cast<double>(trial % 4) : tau_dist(rng);
    std::vector<bool> used(static_cast<std::size_t>(m), false);
    const double expected = brute_force_threshold(c, tau, 0, used);
    const moth::LinearAssignment a = moth::solve_linear_assignment(c, tau);
    ASSERT_TRUE(a.ok());
    expect_consistent(a, c);
    double objective = 0.0;
    for (const auto& [i, j] : a.pairs()) {
      EXPECT_LE(c(i, j), tau) << "pair beyond the threshold";
      objective += c(i, j) - tau;
    }
    EXPECT_NEAR(objective, expected, 1e-9) << "tau " << tau << "\n" << c;
  }
}

TEST(LinearAssignment, ThresholdedMaximise) {
  // Similarities; pairs below 0.5 are never made, even though (0,1)+(1,0) = 0.9+0.45 would
  // beat (0,0) = 0.8 without the gate.
  Eigen::MatrixXd s(2, 2);
  s << 0.8, 0.9, 0.45, 0.1;
  const auto a = moth::solve_linear_assignment(s, 0.5, moth::AssignmentSense::kMaximise);
  EXPECT_EQ(a.row_to_col, (std::vector<int>{1, -1}));
  EXPECT_DOUBLE_EQ(a.total_cost, 0.9);
}

TEST(LinearAssignment, SameChoicesAsScipyOnTies) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + trial % 7, m = 1 + (trial / 7) % 7;
    // Small integers: many exact ties, where only the tie-breaking rule decides.
    const Eigen::MatrixXd c = random_matrix(rng, n, m, true, trial % 5 == 0 ? 0.3 : 0.0);
    const std::vector<int> ref = reference_crouse(c);
    const moth::LinearAssignment a = moth::solve_linear_assignment(c);
    if (ref.empty()) {
      EXPECT_FALSE(a.ok());
    } else {
      EXPECT_EQ(a.row_to_col, ref) << c;
    }
  }
  // Also on a larger real-valued matrix with equal rows.
  Eigen::MatrixXd big = random_matrix(rng, 40, 60, false, 0.0);
  big.row(3) = big.row(7);
  EXPECT_EQ(moth::solve_linear_assignment(big).row_to_col, reference_crouse(big));
}

TEST(LinearAssignment, KnownScipyResults) {
  // SciPy's documented example: rows 0,1,2 -> columns 1,0,2, cost 5.
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3, 2, 0, 5, 3, 2, 2;
  const auto a = moth::solve_linear_assignment(c);
  EXPECT_EQ(a.row_to_col, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(a.total_cost, 5.0);
  // A constant matrix gives the identity (SciPy issue #11602), also when rectangular.
  EXPECT_EQ(moth::solve_linear_assignment(Eigen::MatrixXd::Ones(4, 4)).row_to_col,
            (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(moth::solve_linear_assignment(Eigen::MatrixXd::Ones(2, 4)).row_to_col,
            (std::vector<int>{0, 1}));
  EXPECT_EQ(moth::solve_linear_assignment(Eigen::MatrixXd::Ones(4, 2)).row_to_col,
            (std::vector<int>{0, 1, -1, -1}));
}

TEST(LinearAssignment, EmptyMatrices) {
  for (const auto& [n, m] : {std::pair{0, 0}, std::pair{0, 3}, std::pair{3, 0}}) {
    const Eigen::MatrixXd c(n, m);
    const auto a = moth::solve_linear_assignment(c);
    EXPECT_TRUE(a.ok());
    EXPECT_EQ(a.row_to_col, std::vector<int>(static_cast<std::size_t>(n), -1));
    EXPECT_EQ(a.col_to_row, std::vector<int>(static_cast<std::size_t>(m), -1));
    EXPECT_EQ(a.total_cost, 0.0);
    const auto b = moth::solve_linear_assignment(c, 1.0);
    EXPECT_TRUE(b.ok());
    EXPECT_EQ(b.num_assigned(), 0);
  }
}

TEST(LinearAssignment, InfeasibleCases) {
  Eigen::MatrixXd c(2, 2);
  c << 1.0, kInf, 2.0, kInf;  // column 1 is unusable: no 2-pair assignment
  EXPECT_EQ(moth::solve_linear_assignment(c).status, moth::Status::kInfeasible);
  // The thresholded solver still returns the best partial assignment: (1,0) at cost 2 saves
  // less than (0,0) at cost 1 against tau = 3.
  const auto a = moth::solve_linear_assignment(c, 3.0);
  EXPECT_TRUE(a.ok());
  EXPECT_EQ(a.row_to_col, (std::vector<int>{0, -1}));
  EXPECT_EQ(moth::solve_linear_assignment(Eigen::MatrixXd::Constant(3, 2, kInf)).status,
            moth::Status::kInfeasible);
}

TEST(LinearAssignment, RejectsInvalidEntries) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Ones(3, 3);
  c(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)moth::solve_linear_assignment(c), moth::InvalidArgument);
  EXPECT_THROW((void)moth::solve_linear_assignment(c, 1.0), moth::InvalidArgument);
  try {
    (void)moth::solve_linear_assignment(c);
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("cost(1, 2)"), std::string::npos) << e.what();
  }
  c(1, 2) = -kInf;
  EXPECT_THROW((void)moth::solve_linear_assignment(c), moth::InvalidArgument);
  c(1, 2) = kInf;
  EXPECT_THROW((void)moth::solve_linear_assignment(c, moth::AssignmentSense::kMaximise),
               moth::InvalidArgument);
  EXPECT_THROW((void)moth::solve_linear_assignment(Eigen::MatrixXd::Ones(2, 2), kInf),
               moth::InvalidArgument);
}

TEST(LinearAssignment, SolverReuseAndFloatInput) {
  moth::LinearAssignmentSolver solver;
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::MatrixXd c = random_matrix(rng, 1 + trial % 9, 1 + trial % 4, false, 0.0);
    const auto a = solver.solve(c);
    const auto b = moth::solve_linear_assignment(c);
    EXPECT_EQ(a.row_to_col, b.row_to_col);
    // A float expression is accepted as well.
    const Eigen::MatrixXf f = c.cast<float>();
    EXPECT_TRUE(solver.solve(f * 2.0f).ok());
  }
}

// An optimality certificate for an assignment of every row of a wide cost matrix (n <= m, all
// entries finite), independent of the solver: dual potentials u (rows), v (columns) of the LP
//   min sum c_ij x_ij   s.t.  sum_j x_ij = 1,  sum_i x_ij <= 1,  x >= 0,
// that are feasible (u_i + v_j <= c_ij, v_j <= 0), tight on the pairs made (u_i + v_j = c_ij)
// and zero on the free columns. Then the dual objective sum u + sum v equals the assignment's
// cost, and by weak duality no assignment costs less.
//
// The potentials come from shortest paths (Bellman-Ford from a virtual source at 0) in the
// residual graph of the assignment, rows contracted into their columns: an arc j(i) -> j of
// weight c_ij - c_i,j(i) (row i leaves its column j(i) for j), an arc free column -> sink and
// sink -> assigned column, both 0. They exist iff that graph has no negative cycle, i.e. iff
// no exchange along alternating paths or cycles lowers the cost. With d the distances,
// v_j = min(0, d_j - d_sink) and u_i = c_i,j(i) - v_j(i). Whatever the search returns, the
// certificate is only accepted after the explicit checks on the original matrix.
::testing::AssertionResult has_dual_certificate(const Eigen::MatrixXd& c,
                                                const std::vector<int>& row_to_col,
                                                double tol = 1e-9) {
  const int n = static_cast<int>(c.rows()), m = static_cast<int>(c.cols());
  if (n > m) return ::testing::AssertionFailure() << "tall matrix: transpose it first";
  std::vector<int> col_to_row(static_cast<std::size_t>(m), -1);
  double primal = 0.0;
  for (int i = 0; i < n; ++i) {
    const int j = row_to_col[static_cast<std::size_t>(i)];
    if (j < 0 || j >= m || col_to_row[static_cast<std::size_t>(j)] >= 0) {
      return ::testing::AssertionFailure()
             << "row " << i << " is not assigned to a column of its own";
    }
    col_to_row[static_cast<std::size_t>(j)] = i;
    primal += c(i, j);
  }
  // Bellman-Ford over the m columns and the sink (index m); improvements below 1e-12 are
  // rounding, not a negative cycle.
  std::vector<double> d(static_cast<std::size_t>(m) + 1, 0.0);
  bool converged = false;
  for (int pass = 0; pass <= m + 1 && !converged; ++pass) {
    converged = true;
    auto relax = [&](int from, int to, double w) {
      if (d[static_cast<std::size_t>(from)] + w < d[static_cast<std::size_t>(to)] - 1e-12) {
        d[static_cast<std::size_t>(to)] = d[static_cast<std::size_t>(from)] + w;
        converged = false;
      }
    };
    for (int i = 0; i < n; ++i) {
      const int ji = row_to_col[static_cast<std::size_t>(i)];
      for (int j = 0; j < m; ++j) {
        if (j != ji) relax(ji, j, c(i, j) - c(i, ji));
      }
    }
    for (int j = 0; j < m; ++j) {
      if (col_to_row[static_cast<std::size_t>(j)] < 0) {
        relax(j, m, 0.0);
      } else {
        relax(m, j, 0.0);
      }
    }
  }
  if (!converged) {
    return ::testing::AssertionFailure()
           << "the residual graph has a negative cycle: a cheaper assignment exists";
  }
  std::vector<double> u(static_cast<std::size_t>(n)), v(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j)
    v[static_cast<std::size_t>(j)] =
        std::min(0.0, d[static_cast<std::size_t>(j)] - d[static_cast<std::size_t>(m)]);
  for (int i = 0; i < n; ++i) {
    const int j = row_to_col[static_cast<std::size_t>(i)];
    u[static_cast<std::size_t>(i)] = c(i, j) - v[static_cast<std::size_t>(j)];
  }
  // The certificate itself, checked on the input only.
  double dual = 0.0;
  for (int j = 0; j < m; ++j) {
    const double vj = v[static_cast<std::size_t>(j)];
    if (vj > 0.0 || (col_to_row[static_cast<std::size_t>(j)] < 0 && vj != 0.0)) {
      return ::testing::AssertionFailure() << "v_" << j << " = " << vj;
    }
    dual += vj;
  }
  for (int i = 0; i < n; ++i) {
    dual += u[static_cast<std::size_t>(i)];
    for (int j = 0; j < m; ++j) {
      const double slack =
          c(i, j) - u[static_cast<std::size_t>(i)] - v[static_cast<std::size_t>(j)];
      if (slack < -tol)
        return ::testing::AssertionFailure()
               << "dual infeasible at (" << i << ", " << j << "): " << slack;
    }
  }
  if (std::abs(dual - primal) > tol * (1.0 + std::abs(primal))) {
    return ::testing::AssertionFailure() << "dual " << dual << " != primal " << primal;
  }
  return ::testing::AssertionSuccess();
}

TEST(LinearAssignment, DualCertificateAgreesWithBruteForce) {
  // The certificate is a test of its own: on small matrices it holds exactly for the
  // assignments brute force calls optimal.
  std::mt19937 rng(31);
  int optimal = 0, suboptimal = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 4, m = n + (trial / 4) % 3;
    const Eigen::MatrixXd c = random_matrix(rng, n, m, trial % 2 == 0, 0.0);
    const double best = brute_force_full(c);
    std::vector<int> cols(static_cast<std::size_t>(m));
    std::iota(cols.begin(), cols.end(), 0);
    do {  // every injective row -> column map (repeated when m > n; harmless)
      const std::vector<int> r2c(cols.begin(), cols.begin() + n);
      double cost = 0.0;
      for (int i = 0; i < n; ++i) cost += c(i, r2c[static_cast<std::size_t>(i)]);
      const bool is_optimal = cost <= best + 1e-9;
      (is_optimal ? optimal : suboptimal) += 1;
      EXPECT_EQ(static_cast<bool>(has_dual_certificate(c, r2c)), is_optimal)
          << "cost " << cost << " best " << best << "\n"
          << c;
    } while (std::next_permutation(cols.begin(), cols.end()));
  }
  EXPECT_GT(optimal, 400);
  EXPECT_GT(suboptimal, 1000);
}

TEST(LinearAssignment, LargeRandomIsOptimalByDuality) {
  // 200 x 300: no brute force. Optimal by a dual certificate (see has_dual_certificate), which
  // fails for an assignment one exchange away; also the same cost as the transposed problem,
  // never worse than greedy, and the same pairs as the plain Crouse transcription.
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Eigen::MatrixXd c(200, 300);
  for (int i = 0; i < c.rows(); ++i)
    for (int j = 0; j < c.cols(); ++j) c(i, j) = u01(rng);
  const auto a = moth::solve_linear_assignment(c);
  const auto b = moth::solve_linear_assignment(Eigen::MatrixXd(c.transpose()));
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(has_dual_certificate(c, a.row_to_col));
  // One exchange away from the optimum, the certificate fails: two rows swap their columns, or
  // a row moves to a free column.
  std::vector<int> swapped = a.row_to_col;
  std::swap(swapped[0], swapped[1]);
  EXPECT_FALSE(has_dual_certificate(c, swapped));
  std::vector<int> moved = a.row_to_col;
  moved[0] = static_cast<int>(std::find(a.col_to_row.begin(), a.col_to_row.end(), -1) -
                              a.col_to_row.begin());
  EXPECT_FALSE(has_dual_certificate(c, moved));
  EXPECT_NEAR(a.total_cost, b.total_cost, 1e-9);
  double greedy = 0.0;
  std::vector<bool> used(300, false);
  for (int i = 0; i < 200; ++i) {
    int best = -1;
    for (int j = 0; j < 300; ++j)
      if (!used[j] && (best < 0 || c(i, j) < c(i, best))) best = j;
    used[best] = true;
    greedy += c(i, best);
  }
  EXPECT_LE(a.total_cost, greedy + 1e-12);
  EXPECT_EQ(a.row_to_col, reference_crouse(c));
}

}  // namespace
