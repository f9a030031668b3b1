// Identity metrics: hand-computed cases and a brute-force check of the global id matching.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "eval_cases.hpp"
#include "moth/eval/identity.hpp"

namespace {

using moth::test::frame;
using moth::test::single_pair;

TEST(Identity, PerfectTracker) {
  moth::EvalSequence s;
  for (int f = 0; f < 4; ++f) s.frames.push_back(frame({1, 2}, {10, 20}, {1, 0, 0, 1}));
  const moth::IdentityMetrics m = moth::evaluate_identity(s);
  EXPECT_EQ(m.idtp, 8);
  EXPECT_EQ(m.idfn, 0);
  EXPECT_EQ(m.idfp, 0);
  EXPECT_DOUBLE_EQ(m.idf1, 1.0);
  EXPECT_DOUBLE_EQ(m.idp, 1.0);
  EXPECT_DOUBLE_EQ(m.idr, 1.0);
}

TEST(Identity, OneIdSwitch) {
  // Object 1 (4 detections) is 10 in frames 0-1 and 11 in frames 2-3. Matching 1 <-> 10
  // explains 2 detections: IDTP = 2, IDFN = 4 - 2 = 2, IDFP = (2 - 2) + 2 (track 11) = 2.
  // IDF1 = 2 / (2 + 1 + 1) = 0.5, IDP = 2 / 4, IDR = 2 / 4.
  const moth::IdentityMetrics m = moth::evaluate_identity(single_pair(1, {10, 10, 11, 11}, {1, 1, 1, 1}));
  EXPECT_EQ(m.idtp, 2);
  EXPECT_EQ(m.idfn, 2);
  EXPECT_EQ(m.idfp, 2);
  EXPECT_DOUBLE_EQ(m.idf1, 0.5);
  EXPECT_DOUBLE_EQ(m.idp, 0.5);
  EXPECT_DOUBLE_EQ(m.idr, 0.5);
}

TEST(Identity, FalsePositivesAndMisses) {
  // Perfect track 10 over 2 frames plus ghost 99: IDTP = 2, IDFN = 0, IDFP = 2.
  // IDF1 = 2 / (2 + 1 + 0) = 2/3.
  moth::EvalSequence s;
  s.frames = {frame({1}, {10, 99}, {1, 0}), frame({1}, {10, 99}, {1, 0})};
  const moth::IdentityMetrics m = moth::evaluate_identity(s);
  EXPECT_EQ(m.idfp, 2);
  EXPECT_DOUBLE_EQ(m.idf1, 2.0 / 3.0);
  // No tracker output: IDFN = all gt detections.
  moth::EvalSequence misses;
  misses.frames = {frame({1, 2}, {}), frame({1}, {})};
  const moth::IdentityMetrics n = moth::evaluate_identity(misses);
  EXPECT_EQ(n.idfn, 3);
  EXPECT_EQ(n.idtp, 0);
  // The threshold has no epsilon: exactly 0.5 co-occurs, just below does not.
  EXPECT_EQ(moth::evaluate_identity(single_pair(1, {10}, {0.5})).idtp, 1);
  EXPECT_EQ(moth::evaluate_identity(single_pair(1, {10}, {0.5 - 1e-12})).idtp, 0);
}

TEST(Identity, GlobalMatchingBeatsPerFrameGreed) {
  // Ids: gt A (frames 0-2), gt B (frames 1-3): 6 gt detections. Track x covers A in 0 and B
  // in 1-3; track y covers A in 1-2. Per frame, A starts with x, but the best id matching is
  // A<->y (2), B<->x (3) -> IDTP = 5, IDFN = 6 - 5 = 1.
  moth::EvalSequence s;
  s.frames = {frame({1}, {10}, {1}), frame({1, 2}, {10, 20}, {0, 1, 1, 0}),
              frame({1, 2}, {10, 20}, {0, 1, 1, 0}), frame({2}, {10}, {1})};
  const moth::IdentityMetrics m = moth::evaluate_identity(s);
  EXPECT_EQ(m.idtp, 5);
  EXPECT_EQ(m.idfn, 1);
  // Tracker detections: x 4, y 2 -> IDFP = (4 - 3) + (2 - 2) = 1.
  EXPECT_EQ(m.idfp, 1);
}

TEST(Identity, RandomAgreesWithBruteForceIdMatching) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    // Random similarities (not forced): co-occurrence is similarity >= 0.5.
    moth::EvalSequence s;
    const int ng = 1 + trial % 4, nt = 1 + (trial / 4) % 4;
    for (int f = 0; f < 6; ++f) {
      moth::EvalFrame fr;
      for (int g = 0; g < ng; ++g)
        if (u01(rng) < 0.8) fr.gt_ids.push_back(g);
      for (int t = 0; t < nt; ++t)
        if (u01(rng) < 0.8) fr.tracker_ids.push_back(50 + t);
      fr.similarity.resize(static_cast<Eigen::Index>(fr.gt_ids.size()),
                           static_cast<Eigen::Index>(fr.tracker_ids.size()));
      for (Eigen::Index i = 0; i < fr.similarity.size(); ++i) fr.similarity.data()[i] = u01(rng);
      s.frames.push_back(fr);
    }
    // Co-occurrence counts and detection totals.
    std::map<std::pair<std::int64_t, std::int64_t>, int> co;
    std::int64_t total_gt = 0, total_tr = 0;
    for (const auto& fr : s.frames) {
      total_gt += static_cast<std::int64_t>(fr.gt_ids.size());
      total_tr += static_cast<std::int64_t>(fr.tracker_ids.size());
      for (std::size_t i = 0; i < fr.gt_ids.size(); ++i)
        for (std::size_t j = 0; j < fr.tracker_ids.size(); ++j)
          if (fr.similarity(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) >= 0.5)
            ++co[{fr.gt_ids[i], fr.tracker_ids[j]}];
    }
    // Brute force: every partial injective map gt id -> tracker id (or none).
    int best = 0;
    std::vector<int> choice(static_cast<std::size_t>(ng), -1);
    const auto recurse = [&](auto&& self, int g, std::vector<bool>& used, int sum) -> void {
      if (g == ng) {
        best = std::max(best, sum);
        return;
      }
      self(self, g + 1, used, sum);
      for (int t = 0; t < nt; ++t) {
        if (used[static_cast<std::size_t>(t)]) continue;
        used[static_cast<std::size_t>(t)] = true;
        const auto it = co.find({g, 50 + t});
        self(self, g + 1, used, sum + (it == co.end() ? 0 : it->second));
        used[static_cast<std::size_t>(t)] = false;
      }
    };
    std::vector<bool> used(static_cast<std::size_t>(nt), false);
    recurse(recurse, 0, used, 0);
    const moth::IdentityMetrics m = moth::evaluate_identity(s);
    if (total_gt == 0 || total_tr == 0) continue;
    EXPECT_EQ(m.idtp, best);
    EXPECT_EQ(m.idfn, total_gt - best);
    EXPECT_EQ(m.idfp, total_tr - best);
  }
}

TEST(Identity, CombineSumsCounts) {
  const auto a = moth::evaluate_identity(single_pair(1, {10, 10, 11, 11}, {1, 1, 1, 1}));
  const auto b = moth::evaluate_identity(single_pair(1, {10, 10}, {1, 1}));
  const auto c = moth::combine_identity({a, b});
  // IDTP = 2 + 2, IDFN = 2 + 0, IDFP = 2 + 0: IDF1 = 4 / (4 + 1 + 1) = 2/3.
  EXPECT_EQ(c.idtp, 4);
  EXPECT_DOUBLE_EQ(c.idf1, 2.0 / 3.0);
}

}  // namespace
