// CLEAR MOT: hand-computed cases (arithmetic in the comments) and a randomized check against a
// direct recomputation from the definitions.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "eval_cases.hpp"
#include "moth/core/error.hpp"
#include "moth/eval/clear.hpp"

namespace {

using moth::test::frame;
using moth::test::single_pair;

TEST(Clear, PerfectTracker) {
  // Two objects over four frames, each tracked by its own id with similarity 1.
  moth::EvalSequence s;
  for (int f = 0; f < 4; ++f) s.frames.push_back(frame({1, 2}, {10, 20}, {1, 0, 0, 1}));
  const moth::ClearMetrics m = moth::evaluate_clear(s);
  // TP = 2 * 4 = 8, FN = FP = IDSW = 0: MOTA = (8 - 0 - 0) / 8 = 1, MOTP = 8 / 8 = 1.
  EXPECT_EQ(m.tp, 8);
  EXPECT_EQ(m.fn, 0);
  EXPECT_EQ(m.fp, 0);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_DOUBLE_EQ(m.motp, 1.0);
  EXPECT_DOUBLE_EQ(m.moda, 1.0);
  EXPECT_DOUBLE_EQ(m.smota, 1.0);
  EXPECT_EQ(m.mostly_tracked, 2);
  EXPECT_EQ(m.fragmentations, 0);
  EXPECT_EQ(m.frames, 4);
}

TEST(Clear, OneIdSwitch) {
  // One object over 4 frames; the tracker calls it 10 in frames 0-1 and 11 in frames 2-3.
  const moth::EvalSequence s = single_pair(1, {10, 10, 11, 11}, {1, 1, 1, 1});
  const moth::ClearMetrics m = moth::evaluate_clear(s);
  // TP = 4, FN = FP = 0, IDSW = 1 (frame 2: matched 11, last matched 10).
  // MOTA = (4 - 0 - 1) / 4 = 0.75; MODA = 4 / 4 = 1; continuously tracked: Frag = 1 - 1 = 0.
  EXPECT_EQ(m.tp, 4);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_DOUBLE_EQ(m.mota, 0.75);
  EXPECT_DOUBLE_EQ(m.moda, 1.0);
  EXPECT_EQ(m.fragmentations, 0);
  // MOTAL = (4 - 0 - log10(1)) / 4 = 1.
  EXPECT_DOUBLE_EQ(m.motal, 1.0);
}

TEST(Clear, FalsePositivesOnly) {
  // No ground truth at all: TrackEval returns counts only (MOTA left 0, MLR = 1).
  moth::EvalSequence empty_gt;
  empty_gt.frames = {frame({}, {5, 6}), frame({}, {5})};
  const moth::ClearMetrics e = moth::evaluate_clear(empty_gt);
  EXPECT_EQ(e.fp, 3);
  EXPECT_EQ(e.tp, 0);
  EXPECT_DOUBLE_EQ(e.mota, 0.0);
  EXPECT_DOUBLE_EQ(e.ml_ratio, 1.0);
  EXPECT_EQ(e.frames, 0);

  // One object tracked perfectly by 10 over 2 frames plus a ghost track 99 (similarity 0).
  moth::EvalSequence s;
  s.frames = {frame({1}, {10, 99}, {1, 0}), frame({1}, {10, 99}, {1, 0})};
  const moth::ClearMetrics m = moth::evaluate_clear(s);
  // TP = 2, FP = 2, FN = 0: MOTA = (2 - 2 - 0) / 2 = 0, precision = 2 / 4 = 0.5, recall = 1.
  EXPECT_EQ(m.fp, 2);
  EXPECT_DOUBLE_EQ(m.mota, 0.0);
  EXPECT_DOUBLE_EQ(m.precision, 0.5);
  EXPECT_DOUBLE_EQ(m.recall, 1.0);
  // FP per frame = 2 / 2 = 1; F1 = 2 / (2 + 0 + 1) = 2/3.
  EXPECT_DOUBLE_EQ(m.fp_per_frame, 1.0);
  EXPECT_DOUBLE_EQ(m.f1, 2.0 / 3.0);
}

TEST(Clear, MissesOnly) {
  // No tracker output: FN = all 5 gt detections, ML = both ids, MOTA left 0.
  moth::EvalSequence s;
  s.frames = {frame({1, 2}, {}), frame({1, 2}, {}), frame({1}, {})};
  const moth::ClearMetrics m = moth::evaluate_clear(s);
  EXPECT_EQ(m.fn, 5);
  EXPECT_EQ(m.mostly_lost, 2);
  EXPECT_DOUBLE_EQ(m.ml_ratio, 1.0);
  EXPECT_DOUBLE_EQ(m.mota, 0.0);

  // Object 1 over 4 frames, tracked only in frames 0-1: TP = 2, FN = 2.
  // MOTA = (2 - 0 - 0) / 4 = 0.5; tracked ratio 2/4 = 0.5 -> partially tracked.
  moth::EvalSequence p;
  p.frames = {frame({1}, {10}, {1}), frame({1}, {10}, {1}), frame({1}, {}), frame({1}, {})};
  const moth::ClearMetrics q = moth::evaluate_clear(p);
  EXPECT_EQ(q.tp, 2);
  EXPECT_EQ(q.fn, 2);
  EXPECT_DOUBLE_EQ(q.mota, 0.5);
  EXPECT_EQ(q.partially_tracked, 1);
}

TEST(Clear, Fragmentation) {
  // Object 1 over 7 frames with track 10; similarities 0.9 0.9 0.2 0.9 0.9 0.3 0.9.
  // Matched in frames {0,1}, {3,4}, {6}: three tracked runs -> Frag = 3 - 1 = 2.
  // The two low-similarity frames give FN = 2 and FP = 2; TP = 5, IDSW = 0 (always 10).
  // MOTA = (5 - 2 - 0) / 7 = 3/7; MOTP = 5 * 0.9 / 5 = 0.9.
  const moth::EvalSequence s =
      single_pair(1, {10, 10, 10, 10, 10, 10, 10}, {0.9, 0.9, 0.2, 0.9, 0.9, 0.3, 0.9});
  const moth::ClearMetrics m = moth::evaluate_clear(s);
  EXPECT_EQ(m.fragmentations, 2);
  EXPECT_EQ(m.tp, 5);
  EXPECT_EQ(m.fn, 2);
  EXPECT_EQ(m.fp, 2);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_DOUBLE_EQ(m.mota, 3.0 / 7.0);
  EXPECT_NEAR(m.motp, 0.9, 1e-15);
  // sMOTA = (MOTP_sum - FP - IDSW) / (TP + FN) = (4.5 - 2) / 7.
  EXPECT_NEAR(m.smota, 2.5 / 7.0, 1e-15);

  // TrackEval quirk: a frame with no tracker output at all does not break the run.
  moth::EvalSequence gap;
  gap.frames = {frame({1}, {10}, {1}), frame({1}, {}), frame({1}, {10}, {1})};
  EXPECT_EQ(moth::evaluate_clear(gap).fragmentations, 0);
  // ...while a frame whose only output misses the object does.
  moth::EvalSequence miss;
  miss.frames = {frame({1}, {10}, {1}), frame({1}, {10}, {0.1}), frame({1}, {10}, {1})};
  EXPECT_EQ(moth::evaluate_clear(miss).fragmentations, 1);
}

TEST(Clear, MostlyTrackedPartiallyTrackedMostlyLost) {
  // Four objects over 10 frames, each with its own track, matched in the first k frames:
  // A k = 9 (0.9 > 0.8: MT), B k = 8 (0.8 is not > 0.8: PT), C k = 1 (0.1 < 0.2: ML),
  // D k = 2 (0.2 >= 0.2: PT). So MT = 1, PT = 2, ML = 1.
  const int k[4] = {9, 8, 1, 2};
  moth::EvalSequence s;
  for (int f = 0; f < 10; ++f) {
    moth::EvalFrame fr;
    fr.gt_ids = {1, 2, 3, 4};
    for (int g = 0; g < 4; ++g) {
      if (f < k[g]) fr.tracker_ids.push_back(10 + g);
    }
    fr.similarity = Eigen::MatrixXd::Zero(4, static_cast<Eigen::Index>(fr.tracker_ids.size()));
    for (int c = 0; c < static_cast<int>(fr.tracker_ids.size()); ++c) {
      fr.similarity(fr.tracker_ids[c] - 10, c) = 1.0;
    }
    s.frames.push_back(fr);
  }
  const moth::ClearMetrics m = moth::evaluate_clear(s);
  EXPECT_EQ(m.mostly_tracked, 1);
  EXPECT_EQ(m.partially_tracked, 2);
  EXPECT_EQ(m.mostly_lost, 1);
  EXPECT_DOUBLE_EQ(m.mt_ratio, 0.25);
  EXPECT_DOUBLE_EQ(m.pt_ratio, 0.5);
  EXPECT_DOUBLE_EQ(m.ml_ratio, 0.25);
  // TP = 9 + 8 + 1 + 2 = 20, FN = 40 - 20 = 20.
  EXPECT_EQ(m.tp, 20);
  EXPECT_EQ(m.fn, 20);
}

TEST(Clear, ContinuityBeatsSimilarity) {
  // Frame 0: object 1 matched to 10 (0.6). Frame 1: 10 (0.6) and 11 (0.9) both overlap it.
  // The continuity bonus keeps 10: IDSW = 0, MOTP_sum = 0.6 + 0.6, FP = 1 (track 11).
  moth::EvalSequence s;
  s.frames = {frame({1}, {10}, {0.6}), frame({1}, {10, 11}, {0.6, 0.9})};
  const moth::ClearMetrics m = moth::evaluate_clear(s);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.fp, 1);
  EXPECT_NEAR(m.motp_sum, 1.2, 1e-15);
  // Without the previous frame, the better overlap wins.
  moth::EvalSequence t;
  t.frames = {frame({1}, {10, 11}, {0.6, 0.9})};
  EXPECT_NEAR(moth::evaluate_clear(t).motp_sum, 0.9, 1e-15);
  // A pair just below the threshold never matches; at the threshold (within eps) it does.
  moth::EvalSequence u = single_pair(1, {10, 10}, {0.5 - 1e-9, 0.5});
  const moth::ClearMetrics v = moth::evaluate_clear(u);
  EXPECT_EQ(v.tp, 1);
  EXPECT_EQ(v.fn, 1);
}

TEST(Clear, CombineSumsCountsAndRecomputes) {
  const moth::ClearMetrics a = moth::evaluate_clear(single_pair(1, {10, 10, 11, 11}, {1, 1, 1, 1}));
  const moth::ClearMetrics b =
      moth::evaluate_clear(single_pair(1, {10, 10, 10, 10, 10, 10, 10},
                                       {0.9, 0.9, 0.2, 0.9, 0.9, 0.3, 0.9}));
  const moth::ClearMetrics c = moth::combine_clear({a, b});
  // TP = 4 + 5, FN = 0 + 2, FP = 0 + 2, IDSW = 1: MOTA = (9 - 2 - 1) / 11 = 6/11.
  EXPECT_EQ(c.tp, 9);
  EXPECT_EQ(c.id_switches, 1);
  EXPECT_DOUBLE_EQ(c.mota, 6.0 / 11.0);
  EXPECT_EQ(c.frames, 11);
  EXPECT_EQ(c.fragmentations, 2);
}

TEST(Clear, RandomForcedMatchingAgreesWithDefinitions) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 200; ++trial) {
    const auto fs = moth::test::random_forced_sequence(rng, 12, 4, 5);
    const moth::EvalSequence& s = fs.sequence;
    // Recompute from the definitions, frame by frame.
    std::int64_t tp = 0, fn = 0, fp = 0, idsw = 0, frag = 0;
    std::map<std::int64_t, std::int64_t> last, present, matched, prev_frame;
    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      const moth::EvalFrame& fr = s.frames[f];
      for (const auto g : fr.gt_ids) ++present[g];
      if (fr.gt_ids.empty() || fr.tracker_ids.empty()) {  // TrackEval skips these frames
        fn += static_cast<std::int64_t>(fr.gt_ids.size());
        fp += static_cast<std::int64_t>(fr.tracker_ids.size());
        continue;
      }
      std::map<std::int64_t, std::int64_t> now;
      for (const auto& [i, j] : fs.matched[f]) {
        const auto g = fr.gt_ids[i], t = fr.tracker_ids[j];
        if (last.count(g) && last[g] != t) ++idsw;
        last[g] = t;
        ++matched[g];
        if (!prev_frame.count(g)) ++frag;  // a run starts
        now[g] = t;
      }
      prev_frame = now;
      tp += static_cast<std::int64_t>(fs.matched[f].size());
      fn += static_cast<std::int64_t>(fr.gt_ids.size() - fs.matched[f].size());
      fp += static_cast<std::int64_t>(fr.tracker_ids.size() - fs.matched[f].size());
    }
    std::int64_t mt = 0, pt = 0, ml = 0, runs_started_ids = 0;
    for (const auto& [g, n] : present) {
      const double r = static_cast<double>(matched[g]) / static_cast<double>(n);
      (r > 0.8 ? mt : (r >= 0.2 ? pt : ml)) += 1;
      if (matched[g] > 0) ++runs_started_ids;
    }
    const moth::ClearMetrics m = moth::evaluate_clear(s);
    if (tp + fp == 0) continue;  // (no tracker output: early-return path, covered above)
    EXPECT_EQ(m.tp, tp);
    EXPECT_EQ(m.fn, fn);
    EXPECT_EQ(m.fp, fp);
    EXPECT_EQ(m.id_switches, idsw);
    EXPECT_EQ(m.fragmentations, frag - runs_started_ids);
    EXPECT_EQ(m.mostly_tracked, mt);
    EXPECT_EQ(m.partially_tracked, pt);
    EXPECT_EQ(m.mostly_lost, ml);
    EXPECT_NEAR(m.mota, static_cast<double>(tp - fp - idsw) / std::max<double>(1.0, static_cast<double>(tp + fn)), 1e-12);
  }
}

TEST(Clear, RejectsBadInput) {
  moth::EvalSequence s;
  s.frames = {frame({1, 1}, {10}, {1, 1})};
  EXPECT_THROW((void)moth::evaluate_clear(s), moth::InvalidArgument);  // duplicate gt id
  s.frames = {frame({1}, {10}, {1.5})};
  EXPECT_THROW((void)moth::evaluate_clear(s), moth::InvalidArgument);  // similarity > 1
  s.frames = {frame({1}, {10}, {1})};
  s.frames[0].similarity.resize(2, 1);
  EXPECT_THROW((void)moth::evaluate_clear(s), moth::InvalidArgument);  // wrong shape
  s.frames = {frame({1}, {10}, {1})};
  EXPECT_THROW((void)moth::evaluate_clear(s, moth::ClearParams{1.5}), moth::InvalidArgument);
}

}  // namespace
