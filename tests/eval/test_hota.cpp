// HOTA: hand-computed cases from the definitions of Luiten et al. (IJCV 2020) with TrackEval's
// matching, and a randomized check against a direct recomputation from the definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "eval_cases.hpp"
#include "moth/eval/hota.hpp"

namespace {

using moth::test::frame;
using moth::test::single_pair;

TEST(Hota, Alphas) {
  const moth::HotaArray a = moth::hota_alphas();
  EXPECT_DOUBLE_EQ(a[0], 0.05);
  EXPECT_DOUBLE_EQ(a[18], 0.95);
  // NumPy's arange rounding: 0.05 + 2 * 0.05 is 0.15000000000000002, not 0.15.
  EXPECT_EQ(a[2], 0.05 + 2.0 * 0.05);
  EXPECT_NE(a[2], 0.15);
  moth::HotaArray ones;
  ones.fill(1.0);
  EXPECT_DOUBLE_EQ(moth::mean_over_alphas(ones), 1.0);
  moth::HotaArray ramp;
  for (int k = 0; k < moth::kHotaAlphaCount; ++k) ramp[k] = k;
  EXPECT_DOUBLE_EQ(moth::mean_over_alphas(ramp), 9.0);  // (0 + ... + 18) / 19
}

TEST(Hota, PerfectTracker) {
  moth::EvalSequence s;
  for (int f = 0; f < 4; ++f) s.frames.push_back(frame({1, 2}, {10, 20}, {1, 0, 0, 1}));
  const moth::HotaMetrics m = moth::evaluate_hota(s);
  for (int a = 0; a < moth::kHotaAlphaCount; ++a) {
    EXPECT_DOUBLE_EQ(m.hota[a], 1.0);
    EXPECT_DOUBLE_EQ(m.det_a[a], 1.0);
    EXPECT_DOUBLE_EQ(m.ass_a[a], 1.0);
    EXPECT_DOUBLE_EQ(m.loc_a[a], 1.0);
    EXPECT_EQ(m.tp[a], 8.0);
  }
  EXPECT_DOUBLE_EQ(m.hota_loc_a_0, 1.0);
}

TEST(Hota, OneIdSwitch) {
  // Object 1 is 10 in frames 0-1, 11 in frames 2-3, similarity 1: every frame is a TP at every
  // alpha, DetA = 4 / 4 = 1. For c = (1, 10): TPA = 2, FNA = 4 - 2 = 2, FPA = 2 - 2 = 0, so
  // A(c) = 2 / 4 = 0.5; likewise for (1, 11). AssA = (2 * 0.5 + 2 * 0.5) / 4 = 0.5,
  // HOTA = sqrt(1 * 0.5) = 0.7071. AssRe = 0.5 (TPA / 4), AssPr = 1 (TPA / 2).
  const moth::HotaMetrics m = moth::evaluate_hota(single_pair(1, {10, 10, 11, 11}, {1, 1, 1, 1}));
  for (int a = 0; a < moth::kHotaAlphaCount; ++a) {
    EXPECT_DOUBLE_EQ(m.det_a[a], 1.0);
    EXPECT_DOUBLE_EQ(m.ass_a[a], 0.5);
    EXPECT_DOUBLE_EQ(m.hota[a], std::sqrt(0.5));
    EXPECT_DOUBLE_EQ(m.ass_re[a], 0.5);
    EXPECT_DOUBLE_EQ(m.ass_pr[a], 1.0);
  }
  EXPECT_DOUBLE_EQ(moth::mean_over_alphas(m.hota), std::sqrt(0.5));
}

TEST(Hota, PartialSimilarities) {
  // One object, one track, two frames with similarity 0.5 and 0.8.
  // alpha <= 0.5 (10 values): TP = 2, DetA = 1; TPA = 2, A = 2 / (2 + 2 - 2) = 1; HOTA = 1;
  //   LocA = (0.5 + 0.8) / 2 = 0.65.
  // 0.55 <= alpha <= 0.8 (6 values): TP = 1, FN = 1, FP = 1, DetA = 1/3; TPA = 1,
  //   A = 1 / (2 + 2 - 1) = 1/3, AssA = 1/3; HOTA = sqrt(1/9) = 1/3; LocA = 0.8.
  // alpha >= 0.85 (3 values): TP = 0, HOTA = 0, LocA = 1 (TrackEval's 1e-10 / 1e-10).
  // Mean HOTA = (10 * 1 + 6 * 1/3 + 0) / 19 = 12/19.
  const moth::HotaMetrics m = moth::evaluate_hota(single_pair(1, {10, 10}, {0.5, 0.8}));
  for (int a = 0; a < moth::kHotaAlphaCount; ++a) {
    if (a <= 9) {
      EXPECT_DOUBLE_EQ(m.hota[a], 1.0) << a;
      EXPECT_DOUBLE_EQ(m.loc_a[a], 0.65) << a;
      EXPECT_DOUBLE_EQ(m.det_re[a], 1.0) << a;
    } else if (a <= 15) {
      EXPECT_DOUBLE_EQ(m.det_a[a], 1.0 / 3.0) << a;
      EXPECT_DOUBLE_EQ(m.ass_a[a], 1.0 / 3.0) << a;
      EXPECT_DOUBLE_EQ(m.hota[a], 1.0 / 3.0) << a;
      EXPECT_DOUBLE_EQ(m.loc_a[a], 0.8) << a;
      EXPECT_DOUBLE_EQ(m.det_re[a], 0.5) << a;
      EXPECT_DOUBLE_EQ(m.ass_re[a], 0.5) << a;
    } else {
      EXPECT_EQ(m.hota[a], 0.0) << a;
      EXPECT_DOUBLE_EQ(m.loc_a[a], 1.0) << a;
    }
  }
  EXPECT_NEAR(moth::mean_over_alphas(m.hota), 12.0 / 19.0, 1e-15);
  EXPECT_DOUBLE_EQ(m.hota_0, 1.0);
  EXPECT_DOUBLE_EQ(m.loc_a_0, 0.65);
  EXPECT_DOUBLE_EQ(m.hota_loc_a_0, 0.65);
}

TEST(Hota, GlobalAlignmentDecidesTheMatch) {
  // One object g over 4 frames; track a in frames 0-1, track b in frames 1-3:
  //   f0: a 0.9 | f1: a 0.7, b 0.65 | f2: b 0.9 | f3: b 0.9.
  // Per-frame normalised similarity s' = s / (row sum + col sum - s): f0 a: 1; f1: a 0.7/1.35,
  // b 0.65/1.35; f2, f3 b: 1. Potential: a = 1 + 14/27 = 41/27, b = 2 + 13/27 = 67/27.
  // Counts g 4, a 2, b 3: S(g,a) = (41/27) / (4 + 2 - 41/27) = 41/121 = 0.339,
  // S(g,b) = (67/27) / (4 + 3 - 67/27) = 67/122 = 0.549. In f1, S·s is 0.237 for a but 0.357
  // for b: b is matched although its similarity is lower.
  // alpha <= 0.65 (13 values): TP = 4, FN = 0, FP = 1 (a in f1): DetA = 4/5.
  //   A(g,a) = 1 / (4 + 2 - 1) = 1/5, A(g,b) = 3 / (4 + 3 - 3) = 3/4;
  //   AssA = (1 * 1/5 + 3 * 3/4) / 4 = 0.6125; HOTA = sqrt(0.8 * 0.6125) = sqrt(0.49) = 0.7.
  //   AssRe = (1 * 1/4 + 3 * 3/4) / 4 = 0.625; AssPr = (1 * 1/2 + 3 * 3/3) / 4 = 0.875;
  //   LocA = (0.9 + 0.65 + 0.9 + 0.9) / 4 = 0.8375.
  // 0.7 <= alpha <= 0.9 (5 values): f1's match fails: TP = 3, FN = 1, FP = 2: DetA = 1/2.
  //   A(g,a) = 1/5, A(g,b) = 2 / (4 + 3 - 2) = 2/5; AssA = (1/5 + 2 * 2/5) / 3 = 1/3;
  //   HOTA = sqrt(1/6). alpha = 0.95: HOTA = 0.
  moth::EvalSequence s;
  s.frames = {frame({1}, {10}, {0.9}), frame({1}, {10, 20}, {0.7, 0.65}),
              frame({1}, {20}, {0.9}), frame({1}, {20}, {0.9})};
  const moth::HotaMetrics m = moth::evaluate_hota(s);
  for (int a = 0; a < moth::kHotaAlphaCount; ++a) {
    if (a <= 12) {
      EXPECT_DOUBLE_EQ(m.det_a[a], 0.8) << a;
      EXPECT_DOUBLE_EQ(m.ass_a[a], 0.6125) << a;
      EXPECT_NEAR(m.hota[a], 0.7, 1e-15) << a;
      EXPECT_DOUBLE_EQ(m.ass_re[a], 0.625) << a;
      EXPECT_DOUBLE_EQ(m.ass_pr[a], 0.875) << a;
      EXPECT_DOUBLE_EQ(m.det_pr[a], 0.8) << a;
      EXPECT_NEAR(m.loc_a[a], 0.8375, 1e-15) << a;
    } else if (a <= 17) {
      EXPECT_DOUBLE_EQ(m.det_a[a], 0.5) << a;
      EXPECT_DOUBLE_EQ(m.ass_a[a], 1.0 / 3.0) << a;
      EXPECT_DOUBLE_EQ(m.hota[a], std::sqrt(1.0 / 6.0)) << a;
    } else {
      EXPECT_EQ(m.hota[a], 0.0);
    }
  }
  EXPECT_NEAR(moth::mean_over_alphas(m.hota), (13 * 0.7 + 5 * std::sqrt(1.0 / 6.0)) / 19.0,
              1e-15);
}

TEST(Hota, EmptySides) {
  moth::EvalSequence misses;
  misses.frames = {frame({1, 2}, {}), frame({1}, {})};
  const moth::HotaMetrics m = moth::evaluate_hota(misses);
  EXPECT_EQ(m.fn[0], 3.0);
  EXPECT_EQ(m.hota[0], 0.0);
  EXPECT_EQ(m.loc_a[0], 1.0);
  EXPECT_EQ(m.loc_a_0, 1.0);
  moth::EvalSequence fps;
  fps.frames = {frame({}, {4}), frame({}, {4, 5})};
  const moth::HotaMetrics n = moth::evaluate_hota(fps);
  EXPECT_EQ(n.fp[5], 3.0);
  EXPECT_EQ(n.det_a[5], 0.0);
  // Ghost track beside a perfect one: DetA = 2 / (2 + 0 + 2) = 0.5, AssA = 1, HOTA = sqrt(0.5).
  moth::EvalSequence ghost;
  ghost.frames = {frame({1}, {10, 99}, {1, 0}), frame({1}, {10, 99}, {1, 0})};
  const moth::HotaMetrics g = moth::evaluate_hota(ghost);
  EXPECT_DOUBLE_EQ(g.hota[3], std::sqrt(0.5));
}

TEST(Hota, RandomForcedMatchingAgreesWithDefinitions) {
  // Similarity 1 on a random matching per frame, 0 elsewhere: every alpha sees the same TPs.
  // Recompute DetA and AssA per TP from the definitions by scanning the whole sequence.
  std::mt19937 rng(4);
  for (int trial = 0; trial < 200; ++trial) {
    const auto fs = moth::test::random_forced_sequence(rng, 10, 4, 5);
    const moth::EvalSequence& s = fs.sequence;
    std::int64_t tp = 0, fn = 0, fp = 0;
    std::map<std::int64_t, int> gt_count, tr_count;
    for (const auto& fr : s.frames) {
      for (const auto g : fr.gt_ids) ++gt_count[g];
      for (const auto t : fr.tracker_ids) ++tr_count[t];
    }
    double ass_sum = 0.0;
    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      const auto& fr = s.frames[f];
      tp += static_cast<std::int64_t>(fs.matched[f].size());
      fn += static_cast<std::int64_t>(fr.gt_ids.size() - fs.matched[f].size());
      fp += static_cast<std::int64_t>(fr.tracker_ids.size() - fs.matched[f].size());
      for (const auto& [i, j] : fs.matched[f]) {
        const auto g = fr.gt_ids[i], t = fr.tracker_ids[j];
        // TPA: frames where g is matched to t.
        int tpa = 0;
        for (std::size_t h = 0; h < s.frames.size(); ++h) {
          for (const auto& [ii, jj] : fs.matched[h]) {
            if (s.frames[h].gt_ids[ii] == g && s.frames[h].tracker_ids[jj] == t) ++tpa;
          }
        }
        const int fna = gt_count[g] - tpa, fpa = tr_count[t] - tpa;
        ass_sum += static_cast<double>(tpa) / static_cast<double>(tpa + fna + fpa);
      }
    }
    if (tp == 0) continue;
    const double det_a = static_cast<double>(tp) / static_cast<double>(tp + fn + fp);
    const double ass_a = ass_sum / static_cast<double>(tp);
    const moth::HotaMetrics m = moth::evaluate_hota(s);
    for (int a = 0; a < moth::kHotaAlphaCount; ++a) {
      EXPECT_NEAR(m.det_a[a], det_a, 1e-12);
      EXPECT_NEAR(m.ass_a[a], ass_a, 1e-12);
      EXPECT_NEAR(m.hota[a], std::sqrt(det_a * ass_a), 1e-12);
      EXPECT_DOUBLE_EQ(m.loc_a[a], 1.0);
    }
  }
}

TEST(Hota, CombineWeightsByTruePositives) {
  const auto a = moth::evaluate_hota(single_pair(1, {10, 10, 11, 11}, {1, 1, 1, 1}));  // TP 4, AssA .5
  const auto b = moth::evaluate_hota(single_pair(1, {10, 10}, {1, 1}));                // TP 2, AssA 1
  const auto c = moth::combine_hota({a, b});
  // AssA = (4 * 0.5 + 2 * 1) / 6 = 2/3; DetA = 6 / 6 = 1; HOTA = sqrt(2/3).
  EXPECT_DOUBLE_EQ(c.ass_a[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c.det_a[0], 1.0);
  EXPECT_DOUBLE_EQ(c.hota[0], std::sqrt(2.0 / 3.0));
  EXPECT_DOUBLE_EQ(c.loc_a[0], 1.0);
}

}  // namespace
