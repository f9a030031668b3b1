// One conformance suite over every Associator policy, plus brute-force property tests of each
// policy's objective on random small matrices (square, rectangular, gated, with ties).
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <moth/associate.hpp>
#include <numeric>
#include <random>
#include <set>

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::MatrixXd random_costs(std::mt19937& rng, int n, int m, double p_gated, bool integers) {
  std::uniform_real_distribution<double> u(0.0, 10.0), coin(0.0, 1.0);
  Eigen::MatrixXd c(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j)
      c(i, j) = coin(rng) < p_gated ? kInf : (integers ? std::floor(u(rng)) : u(rng));
  return c;
}

// Every partial one-to-one assignment of rows to columns (with -1 = unmatched), by recursion.
void for_each_partial_assignment(int n, int m, const std::function<void(const std::vector<int>&)>& f) {
  std::vector<int> row_to_col(n, -1);
  std::vector<bool> used(m, false);
  std::function<void(int)> rec = [&](int i) {
    if (i == n) {
      f(row_to_col);
      return;
    }
    row_to_col[i] = -1;
    rec(i + 1);
    for (int j = 0; j < m; ++j) {
      if (used[j]) continue;
      used[j] = true;
      row_to_col[i] = j;
      rec(i + 1);
      used[j] = false;
    }
    row_to_col[i] = -1;
  };
  rec(0);
}

void expect_valid(const moth::Association& a, const Eigen::MatrixXd& c, double threshold) {
  std::set<int> rows, cols;
  for (const auto& [i, j] : a.pairs) {
    EXPECT_TRUE(rows.insert(i).second) << "row " << i << " used twice";
    EXPECT_TRUE(cols.insert(j).second) << "column " << j << " used twice";
    EXPECT_LE(c(i, j), threshold) << "pair over the threshold";
  }
  for (const int i : a.unmatched_tracks) EXPECT_TRUE(rows.insert(i).second);
  for (const int j : a.unmatched_detections) EXPECT_TRUE(cols.insert(j).second);
  EXPECT_EQ(static_cast<int>(rows.size()), c.rows());
  EXPECT_EQ(static_cast<int>(cols.size()), c.cols());
  EXPECT_TRUE(std::is_sorted(a.pairs.begin(), a.pairs.end()));
}

template <class A>
class AssociatorConformance : public ::testing::Test {};
using Associators = ::testing::Types<moth::HungarianAssociator, moth::GnnAssociator, moth::GreedyAssociator>;
TYPED_TEST_SUITE(AssociatorConformance, Associators);

TYPED_TEST(AssociatorConformance, ModelsTheConcept) { static_assert(moth::Associator<TypeParam>); }

TYPED_TEST(AssociatorConformance, InvariantsOnRandomMatrices) {
  std::mt19937 rng(42);
  TypeParam a;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = static_cast<int>(rng() % 7), m = static_cast<int>(rng() % 7);
    const Eigen::MatrixXd c = random_costs(rng, n, m, 0.3, trial % 2 == 0);
    const double threshold = std::uniform_real_distribution<double>(0.0, 12.0)(rng);
    expect_valid(a.assign(c, threshold), c, threshold);
  }
}

TYPED_TEST(AssociatorConformance, OptimalPairOverThresholdIsRejected) {
  // A single pair: cheapest possible, yet above the threshold.
  TypeParam a;
  Eigen::MatrixXd c(1, 1);
  c << 5.0;
  const auto r = a.assign(c, 4.0);
  EXPECT_TRUE(r.pairs.empty());
  EXPECT_EQ(r.unmatched_tracks, std::vector<int>{0});
  EXPECT_EQ(r.unmatched_detections, std::vector<int>{0});
  const auto r2 = a.assign(c, 5.0);  // at the threshold: allowed
  EXPECT_EQ(r2.pairs.size(), 1u);
}

TYPED_TEST(AssociatorConformance, GatedPairsNeverMade) {
  TypeParam a;
  Eigen::MatrixXd c(2, 2);
  c << kInf, kInf, kInf, 1.0;
  const auto r = a.assign(c, 100.0);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(r.pairs[0], std::make_pair(1, 1));
}

TYPED_TEST(AssociatorConformance, EmptyMatrices) {
  TypeParam a;
  EXPECT_TRUE(a.assign(Eigen::MatrixXd(0, 0), 1.0).pairs.empty());
  const auto r = a.assign(Eigen::MatrixXd(0, 3), 1.0);
  EXPECT_EQ(r.unmatched_detections, (std::vector<int>{0, 1, 2}));
  const auto r2 = a.assign(Eigen::MatrixXd(2, 0), 1.0);
  EXPECT_EQ(r2.unmatched_tracks, (std::vector<int>{0, 1}));
}

TYPED_TEST(AssociatorConformance, BadInputIsRejected) {
  TypeParam a;
  Eigen::MatrixXd c = Eigen::MatrixXd::Ones(2, 2);
  c(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)a.assign(c, 1.0), moth::InvalidArgument);
  c(1, 0) = -kInf;
  EXPECT_THROW((void)a.assign(c, 1.0), moth::InvalidArgument);
  EXPECT_THROW((void)a.assign(Eigen::MatrixXd::Ones(2, 2), kInf), moth::InvalidArgument);
}

TYPED_TEST(AssociatorConformance, PerLabelNeverPairsAcrossClasses) {
  std::mt19937 rng(5);
  TypeParam a;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = static_cast<int>(rng() % 6), m = static_cast<int>(rng() % 6);
    const Eigen::MatrixXd c = random_costs(rng, n, m, 0.1, false);
    std::vector<moth::ClassId> rl(n), cl(m);
    for (auto& l : rl) l = static_cast<moth::ClassId>(rng() % 3);
    for (auto& l : cl) l = static_cast<moth::ClassId>(rng() % 3);
    const auto r = moth::assign_per_label(a, c, 8.0, rl, cl);
    expect_valid(r, c, 8.0);
    for (const auto& [i, j] : r.pairs) EXPECT_EQ(rl[i], cl[j]);
    // Equal to gating cross-class pairs by hand for the exact policies.
    if constexpr (!std::is_same_v<TypeParam, moth::GreedyAssociator>) {
      Eigen::MatrixXd gated = c;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < m; ++j)
          if (rl[i] != cl[j]) gated(i, j) = kInf;
      TypeParam b;
      const auto ref = b.assign(gated, 8.0);
      EXPECT_EQ(r.pairs.size(), ref.pairs.size());
      double s1 = 0, s2 = 0;
      for (const auto& [i, j] : r.pairs) s1 += c(i, j);
      for (const auto& [i, j] : ref.pairs) s2 += c(i, j);
      EXPECT_NEAR(s1, s2, 1e-9);
    }
  }
  EXPECT_THROW((void)moth::assign_per_label(a, Eigen::MatrixXd::Ones(2, 2), 1.0,
                                            std::vector<moth::ClassId>{0}, std::vector<moth::ClassId>{0, 1}),
               moth::InvalidArgument);
}

// ---- Each policy's objective against brute force -------------------------------------------

TEST(HungarianAssociator, OptimalWithinThresholdEqualsBruteForce) {
  std::mt19937 rng(1);
  moth::HungarianAssociator a;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 5), m = 1 + static_cast<int>(rng() % 5);
    const Eigen::MatrixXd c = random_costs(rng, n, m, 0.25, trial % 3 == 0);
    const double t = std::uniform_real_distribution<double>(1.0, 11.0)(rng);
    // Objective: minimise sum over pairs of (cost - threshold), pairs only where cost <= t.
    double best = kInf;
    for_each_partial_assignment(n, m, [&](const std::vector<int>& r2c) {
      double s = 0;
      for (int i = 0; i < n; ++i) {
        if (r2c[i] < 0) continue;
        if (!(c(i, r2c[i]) <= t)) return;
        s += c(i, r2c[i]) - t;
      }
      best = std::min(best, s);
    });
    const auto r = a.assign(c, t);
    double got = 0;
    for (const auto& [i, j] : r.pairs) got += c(i, j) - t;
    EXPECT_NEAR(got, best, 1e-9) << "trial " << trial;
  }
}

TEST(HungarianAssociator, RejectAfterEqualsFullOptimumThenFilter) {
  std::mt19937 rng(2);
  moth::HungarianAssociator a({moth::ThresholdMode::kRejectAfter});
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 5), m = 1 + static_cast<int>(rng() % 5);
    const Eigen::MatrixXd c = random_costs(rng, n, m, 0.0, false);  // distinct reals: unique optimum
    const double t = std::uniform_real_distribution<double>(2.0, 9.0)(rng);
    // Brute force: the min-cost assignment of min(n, m) pairs, then drop pairs over t.
    double best = kInf;
    std::vector<int> best_r2c;
    for_each_partial_assignment(n, m, [&](const std::vector<int>& r2c) {
      const int k = static_cast<int>(std::count_if(r2c.begin(), r2c.end(), [](int j) { return j >= 0; }));
      if (k != std::min(n, m)) return;
      double s = 0;
      for (int i = 0; i < n; ++i)
        if (r2c[i] >= 0) s += c(i, r2c[i]);
      if (s < best) {
        best = s;
        best_r2c = r2c;
      }
    });
    std::vector<std::pair<int, int>> expected;
    for (int i = 0; i < n; ++i)
      if (best_r2c[i] >= 0 && c(i, best_r2c[i]) <= t) expected.emplace_back(i, best_r2c[i]);
    EXPECT_EQ(a.assign(c, t).pairs, expected) << "trial " << trial;
  }
}

TEST(GnnAssociator, MostPairsThenLeastCostEqualsBruteForce) {
  std::mt19937 rng(3);
  moth::GnnAssociator a;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 5), m = 1 + static_cast<int>(rng() % 5);
    const Eigen::MatrixXd c = random_costs(rng, n, m, 0.3, trial % 2 == 0);
    const double t = std::uniform_real_distribution<double>(1.0, 11.0)(rng);
    int best_k = -1;
    double best_s = kInf;
    for_each_partial_assignment(n, m, [&](const std::vector<int>& r2c) {
      int k = 0;
      double s = 0;
      for (int i = 0; i < n; ++i) {
        if (r2c[i] < 0) continue;
        if (!(c(i, r2c[i]) <= t)) return;
        ++k;
        s += c(i, r2c[i]);
      }
      if (k > best_k || (k == best_k && s < best_s)) {
        best_k = k;
        best_s = s;
      }
    });
    const auto r = a.assign(c, t);
    double s = 0;
    for (const auto& [i, j] : r.pairs) s += c(i, j);
    EXPECT_EQ(static_cast<int>(r.pairs.size()), best_k) << "trial " << trial;
    EXPECT_NEAR(s, best_s, 1e-9) << "trial " << trial;
  }
}

TEST(GnnAssociator, PrefersMorePairsOverLowerCost) {
  // Hungarian-within-threshold takes the single cheap pair (0,0) (objective 0.1-5 < 2*(4.9-5)),
  // GNN takes the two pairs (0,1), (1,0).
  Eigen::MatrixXd c(2, 2);
  c << 0.1, 4.9, 4.9, kInf;
  moth::GnnAssociator gnn;
  EXPECT_EQ(gnn.assign(c, 5.0).pairs.size(), 2u);
  moth::HungarianAssociator h;
  EXPECT_EQ(h.assign(c, 5.0).pairs, (std::vector<std::pair<int, int>>{{0, 0}}));
}

TEST(GreedyAssociator, TakesCheapestFirstAndIsMaximal) {
  std::mt19937 rng(4);
  moth::GreedyAssociator a;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 6), m = 1 + static_cast<int>(rng() % 6);
    const Eigen::MatrixXd c = random_costs(rng, n, m, 0.2, false);
    const double t = 6.0;
    const auto r = a.assign(c, t);
    // Maximal: no unmatched (track, detection) pair within the threshold remains.
    for (const int i : r.unmatched_tracks)
      for (const int j : r.unmatched_detections) EXPECT_FALSE(c(i, j) <= t);
    // The globally cheapest allowed pair is always taken.
    Eigen::Index bi = 0, bj = 0;
    const double cmin = c.minCoeff(&bi, &bj);
    if (cmin <= t) {
      EXPECT_NE(std::find(r.pairs.begin(), r.pairs.end(), std::make_pair(int(bi), int(bj))), r.pairs.end());
    }
    // Greedy order: every chosen pair is the cheapest allowed pair among those whose row and
    // column were still free when it was taken, i.e. no pair (i, l) or (k, j) sharing a row or
    // column with a chosen (i, j) is cheaper unless its other end was taken by a cheaper pair.
    std::vector<int> r2c(n, -1), c2r(m, -1);
    for (const auto& [i, j] : r.pairs) r2c[i] = j, c2r[j] = i;
    for (const auto& [i, j] : r.pairs) {
      for (int l = 0; l < m; ++l) {
        if (l == j || !(c(i, l) < c(i, j))) continue;
        ASSERT_GE(c2r[l], 0) << "cheaper free column ignored";
        EXPECT_LT(c(c2r[l], l), c(i, l) + 1e-12);
      }
      for (int k = 0; k < n; ++k) {
        if (k == i || !(c(k, j) < c(i, j))) continue;
        ASSERT_GE(r2c[k], 0) << "cheaper free row ignored";
        EXPECT_LT(c(k, r2c[k]), c(k, j) + 1e-12);
      }
    }
  }
}

TEST(ChiSquare, KnownQuantiles) {
  // Standard table values.
  EXPECT_NEAR(moth::chi_square_quantile(1, 0.95), 3.841459, 1e-5);
  EXPECT_NEAR(moth::chi_square_quantile(2, 0.99), 9.210340, 1e-5);
  EXPECT_NEAR(moth::chi_square_quantile(3, 0.95), 7.814728, 1e-5);
  EXPECT_NEAR(moth::chi_square_quantile(7, 0.99), 18.475307, 1e-5);
  // dof 2 has the closed form -2 ln(1 - p).
  for (double p : {0.1, 0.5, 0.9, 0.999}) EXPECT_NEAR(moth::chi_square_quantile(2, p), -2 * std::log(1 - p), 1e-9);
  EXPECT_THROW((void)moth::chi_square_quantile(0, 0.5), moth::InvalidArgument);
  EXPECT_THROW((void)moth::chi_square_quantile(2, 1.0), moth::InvalidArgument);
}

}  // namespace
