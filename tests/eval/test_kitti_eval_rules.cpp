// The KITTI protocols' rules on small hand-made scenes (TrackEval's 2D-box preprocessing and
// AB3DMOT's 3D evaluator), and invariance / cross-protocol properties on random scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/eval/kitti.hpp"
#include "moth/eval/kitti_ab3dmot.hpp"
#include "moth/io/kitti.hpp"

namespace {

using moth::Box2;
using moth::KittiClass;
using moth::KittiSequenceData;
using moth::io::KittiBox3;
using moth::io::KittiObject;

// A car-sized 3D box at camera (x, z), on the ground (y = 1.6, bottom centre).
KittiBox3 box3(double x, double z, double l = 4.0) { return KittiBox3{1.5, 1.6, l, x, 1.6, z, 0.0}; }

KittiObject obj(int frame, moth::TrackId id, const std::string& type, const Box2& box,
                KittiBox3 b3 = box3(0, 10), int truncated = 0, int occluded = 0,
                std::optional<double> score = std::nullopt) {
  KittiObject o;
  o.frame = frame;
  o.track_id = id;
  o.type = type;
  o.class_id = moth::io::kitti_class_from_type(type);
  o.truncated = truncated;
  o.occluded = occluded;
  o.box2d = box;
  o.box3d = b3;
  o.score = score;
  return o;
}

KittiObject dontcare(int frame, const Box2& box) {
  return obj(frame, -1, "DontCare", box, KittiBox3{-1000, -1000, -1000, -10, -1, -1, -1}, -1, -1);
}

KittiSequenceData sequence(int frames, std::vector<KittiObject> gt, std::vector<KittiObject> tracker) {
  KittiSequenceData d;
  d.entry = {"0000", 0, frames};
  d.gt = std::move(gt);
  d.tracker = std::move(tracker);
  return d;
}

Box2 box(double x1, double y1, double x2, double y2) { return Box2::from_corners(x1, y1, x2, y2); }

const Box2 kA = box(100, 100, 200, 200);

// ---------------------------------------------------------------- TrackEval KITTI 2D box

TEST(TrackEvalKittiRules, DontCareRegionRemovesUnmatchedTrackerBoxes) {
  const Box2 region = box(500, 100, 700, 300);
  const auto d = sequence(1, {obj(0, 0, "Car", kA), dontcare(0, region)},
                          {obj(0, 1, "Car", kA),                         // matched: kept
                           obj(0, 2, "Car", box(520, 120, 620, 220)),     // inside: removed
                           obj(0, 3, "Car", box(650, 150, 850, 250)),     // 25 % inside: kept
                           obj(0, 4, "Car", box(600, 150, 800, 250))});   // exactly 50 %: kept
  const auto p = moth::trackeval_kitti_preprocess(d, KittiClass::kCar);
  ASSERT_EQ(p.sequence.frames.size(), 1u);
  EXPECT_EQ(p.sequence.frames[0].tracker_ids, (std::vector<std::int64_t>{1, 3, 4}));
  EXPECT_EQ(p.sequence.frames[0].gt_ids, (std::vector<std::int64_t>{0}));
  const auto r = moth::evaluate_trackeval_kitti(std::span(&d, 1), KittiClass::kCar);
  EXPECT_EQ(r.clear.tp, 1);
  EXPECT_EQ(r.clear.fp, 2);
  EXPECT_EQ(r.clear.fn, 0);
}

TEST(TrackEvalKittiRules, BoxOnDistractorIsNotAFalsePositive) {
  const Box2 van = box(300, 100, 420, 200);
  const Box2 far = box(800, 100, 900, 200);
  // Car: a tracker car on a Van is removed; a tracker "Van" is not a car output at all.
  const auto car = sequence(2, {obj(0, 5, "Van", van), obj(1, 5, "Van", van)},
                            {obj(0, 1, "Car", van), obj(1, 1, "Car", box(300, 100, 420, 190)),
                             obj(1, 2, "Van", far)});
  const auto rc = moth::evaluate_trackeval_kitti(std::span(&car, 1), KittiClass::kCar);
  EXPECT_EQ(rc.clear.fp, 0);
  EXPECT_EQ(rc.clear.tp, 0);
  EXPECT_EQ(rc.num_gt_dets, 0);
  EXPECT_EQ(rc.num_tracker_dets, 0);
  // The same boxes as unmatched cars are false positives (the rule, not the geometry, acts).
  const auto car2 = sequence(1, {}, {obj(0, 1, "Car", van)});
  EXPECT_EQ(moth::evaluate_trackeval_kitti(std::span(&car2, 1), KittiClass::kCar).clear.fp, 1);
  // Pedestrian: KITTI's sitting people ("Person", "Person_sitting") are distractors.
  const auto ped = sequence(1, {obj(0, 7, "Person", kA), obj(0, 8, "Person_sitting", van)},
                            {obj(0, 1, "Pedestrian", kA), obj(0, 2, "Pedestrian", van),
                             obj(0, 3, "Cyclist", far)});
  const auto rp = moth::evaluate_trackeval_kitti(std::span(&ped, 1), KittiClass::kPedestrian);
  EXPECT_EQ(rp.clear.fp, 0);
  EXPECT_EQ(rp.num_tracker_dets, 0);
  // A van is not a distractor for pedestrians: a pedestrian box on it is a false positive.
  const auto ped2 = sequence(1, {obj(0, 5, "Van", van)}, {obj(0, 1, "Pedestrian", van)});
  EXPECT_EQ(moth::evaluate_trackeval_kitti(std::span(&ped2, 1), KittiClass::kPedestrian).clear.fp, 1);
}

TEST(TrackEvalKittiRules, OccludedOrTruncatedGroundTruthIsIgnored) {
  const Box2 b = box(300, 100, 420, 200);
  const auto d = sequence(1,
                          {obj(0, 0, "Car", kA, box3(0, 10), 0, 3),   // occlusion 3: ignored
                           obj(0, 1, "Car", b, box3(0, 10), 1, 0),    // truncation 1: ignored
                           obj(0, 2, "Car", box(600, 100, 700, 200), box3(0, 10), 0, 2)},
                          {obj(0, 10, "Car", kA), obj(0, 11, "Car", b)});
  const auto p = moth::trackeval_kitti_preprocess(d, KittiClass::kCar);
  EXPECT_EQ(p.sequence.frames[0].gt_ids, (std::vector<std::int64_t>{2}));
  EXPECT_TRUE(p.sequence.frames[0].tracker_ids.empty());
  const auto r = moth::evaluate_trackeval_kitti(std::span(&d, 1), KittiClass::kCar);
  EXPECT_EQ(r.clear.tp, 0);
  EXPECT_EQ(r.clear.fp, 0);
  EXPECT_EQ(r.clear.fn, 1);
  // Matching needs IoU >= 0.5: a box overlapping the occluded car less is an ordinary FP.
  const auto d2 = sequence(1, {obj(0, 0, "Car", kA, box3(0, 10), 0, 3)},
                           {obj(0, 10, "Car", box(140, 100, 240, 200))});  // IoU 60/140
  EXPECT_EQ(moth::evaluate_trackeval_kitti(std::span(&d2, 1), KittiClass::kCar).clear.fp, 1);
}

TEST(TrackEvalKittiRules, MinimumHeightAppliesToUnmatchedBoxesOnly) {
  const Box2 small = box(100, 100, 130, 120);  // 20 px tall
  const auto d = sequence(1, {obj(0, 0, "Car", small)},
                          {obj(0, 1, "Car", small),                    // matched: kept although small
                           obj(0, 2, "Car", box(400, 100, 450, 125)),  // 25 px: removed
                           obj(0, 3, "Car", box(600, 100, 650, 125.5))});  // 25.5 px: kept
  const auto p = moth::trackeval_kitti_preprocess(d, KittiClass::kCar);
  EXPECT_EQ(p.sequence.frames[0].tracker_ids, (std::vector<std::int64_t>{1, 3}));
}

TEST(TrackEvalKittiRules, RejectsBadInput) {
  const auto ok = sequence(2, {obj(0, 0, "Car", kA)}, {obj(1, 1, "Car", kA)});
  EXPECT_THROW((void)moth::trackeval_kitti_preprocess(ok, KittiClass::kCyclist), moth::InvalidArgument);
  const auto late = sequence(2, {obj(2, 0, "Car", kA)}, {});
  EXPECT_THROW((void)moth::trackeval_kitti_preprocess(late, KittiClass::kCar), moth::InvalidArgument);
  const auto dup = sequence(1, {}, {obj(0, 1, "Car", kA), obj(0, 1, "Car", box(500, 100, 600, 200))});
  EXPECT_THROW((void)moth::trackeval_kitti_preprocess(dup, KittiClass::kCar), moth::InvalidArgument);
  moth::TrackEvalKittiParams bad;
  bad.match_threshold = 1.5;
  EXPECT_THROW((void)moth::trackeval_kitti_preprocess(ok, KittiClass::kCar, bad), moth::InvalidArgument);
}

// A random scene in the left part of the image (x < 1000), with some distractors, occluded and
// truncated ground truth, small boxes, and DontCare regions; tracks follow ground truth with noise.
KittiSequenceData random_scene(std::mt19937& rng, int frames, const std::string& gt_type,
                               const std::string& trk_type) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  KittiSequenceData d = sequence(frames, {}, {});
  const int objects = 6;
  std::vector<Eigen::Vector2d> pos(objects);
  for (auto& p : pos) p = {50 + 800 * u(rng), 50 + 200 * u(rng)};
  moth::TrackId next_track = 100;
  std::vector<moth::TrackId> track(objects);
  for (auto& t : track) t = next_track++;
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < objects; ++k) {
      pos[static_cast<std::size_t>(k)] += Eigen::Vector2d(10 * (u(rng) - 0.5), 4 * (u(rng) - 0.5));
      const Eigen::Vector2d p = pos[static_cast<std::size_t>(k)];
      const double h = k == 0 ? 22 : 40 + 10 * k;
      const Box2 g = Box2::from_corners(p.x(), p.y(), p.x() + 1.2 * h, p.y() + h);
      const double r = u(rng);
      const std::string type = r < 0.15 ? (gt_type == "Car" ? "Van" : "Person") : gt_type;
      const int occ = u(rng) < 0.1 ? 3 : static_cast<int>(3 * u(rng)) % 3;
      const int trunc = u(rng) < 0.1 ? 1 : 0;
      if (u(rng) < 0.85) d.gt.push_back(obj(f, k, type, g, box3(0, 10), trunc, occ));
      if (u(rng) < 0.8) {
        if (u(rng) < 0.05) track[static_cast<std::size_t>(k)] = next_track++;
        const Eigen::Vector2d n(8 * (u(rng) - 0.5), 8 * (u(rng) - 0.5));
        d.tracker.push_back(obj(f, track[static_cast<std::size_t>(k)], trk_type,
                                Box2{g.min + n, g.max + n}, box3(0, 10), 0, 0, u(rng)));
      }
    }
    if (u(rng) < 0.5) d.gt.push_back(dontcare(f, box(800 * u(rng), 100, 800 * u(rng) + 150, 250)));
    if (u(rng) < 0.5) {
      const double x = 900 * u(rng);
      d.tracker.push_back(obj(f, 900 + f, trk_type, box(x, 150, x + 60, 150 + 60 * u(rng))));
    }
  }
  return d;
}

// Property: what the rules remove leaves no trace. Adding, in an image region without other
// boxes (x > 2000), ground truth of other classes, tracker outputs of other classes, DontCare
// regions with tracker boxes inside, distractors with tracker boxes on them, and small tracker
// boxes, leaves the preprocessed sequence unchanged.
TEST(TrackEvalKittiRules, FilteredObjectsLeaveNoTrace) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::int64_t removed_in_base = 0, removed_in_more = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const bool car = trial % 2 == 0;
    const std::string type = car ? "Car" : "Pedestrian";
    const KittiClass cls = car ? KittiClass::kCar : KittiClass::kPedestrian;
    const KittiSequenceData base = random_scene(rng, 12, type, type);
    KittiSequenceData more = base;
    for (int f = 0; f < 12; ++f) {
      const double x = 2000 + 3000 * u(rng);
      more.gt.push_back(obj(f, 500 + f, "Truck", box(x, 100, x + 80, 180)));
      more.gt.push_back(obj(f, 600 + f, "Cyclist", box(x + 100, 100, x + 150, 180)));
      more.tracker.push_back(obj(f, 700 + f, car ? "Pedestrian" : "Car", box(x + 100, 100, x + 150, 180)));
      more.gt.push_back(dontcare(f, box(x + 200, 100, x + 400, 300)));
      more.tracker.push_back(obj(f, 800 + f, type, box(x + 220, 120, x + 330, 260)));
      const Box2 distractor = box(x + 500, 100, x + 560, 180);
      more.gt.push_back(obj(f, 900 + f, car ? "Van" : "Person_sitting", distractor));
      more.tracker.push_back(obj(f, 1000 + f, type, Box2{distractor.min, distractor.max + Eigen::Vector2d(0, 4)}));
      more.gt.push_back(obj(f, 1100 + f, type, box(x + 700, 100, x + 760, 180), box3(0, 10), 0, 3));
      more.tracker.push_back(obj(f, 1200 + f, type, box(x + 702, 100, x + 760, 181)));
      more.tracker.push_back(obj(f, 1300 + f, type, box(x + 900, 100, x + 960, 100 + 25 * u(rng))));
    }
    const auto a = moth::trackeval_kitti_preprocess(base, cls);
    const auto b = moth::trackeval_kitti_preprocess(more, cls);
    ASSERT_EQ(a.sequence.frames.size(), b.sequence.frames.size());
    for (std::size_t f = 0; f < a.sequence.frames.size(); ++f) {
      const auto& fa = a.sequence.frames[f];
      const auto& fb = b.sequence.frames[f];
      EXPECT_EQ(fa.gt_ids, fb.gt_ids) << "trial " << trial << " frame " << f;
      EXPECT_EQ(fa.tracker_ids, fb.tracker_ids) << "trial " << trial << " frame " << f;
      const bool same_size = fa.similarity.rows() == fb.similarity.rows() &&
                             fa.similarity.cols() == fb.similarity.cols();
      EXPECT_TRUE(same_size && fa.similarity == fb.similarity) << "trial " << trial << " frame " << f;
    }
    removed_in_base += static_cast<std::int64_t>(base.tracker.size()) - a.num_tracker_dets;
    removed_in_more += static_cast<std::int64_t>(more.tracker.size()) - b.num_tracker_dets;
  }
  // The rules did act: the base scenes lost boxes to them, and every added box was removed.
  EXPECT_GT(removed_in_base, 0);
  EXPECT_EQ(removed_in_more - removed_in_base, 30 * 12 * 5);
}

// ---------------------------------------------------------------- AB3DMOT KITTI 3D

TEST(Ab3dmotKittiRules, PerfectTrackSweepsAllReachedRecallPoints) {
  std::vector<KittiObject> gt, tr;
  for (int f = 0; f < 40; ++f) {
    gt.push_back(obj(f, 0, "Car", kA, box3(1.0, 12.0)));
    tr.push_back(obj(f, 3, "Car", kA, box3(1.0, 12.0), 0, 0, 1.0));
  }
  const auto d = sequence(40, gt, tr);
  const auto r = moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kCar);
  // 40 TPs with score 1 give recall points 0, 1/40, ..., 39/40; the one at 0 is dropped.
  ASSERT_EQ(r.recall_points.size(), 39u);
  EXPECT_NEAR(r.recall_points.front().recall_threshold, 0.025, 1e-12);
  EXPECT_NEAR(r.recall_points.back().recall_threshold, 0.975, 1e-12);
  EXPECT_NEAR(r.samota, 39.0 / 40.0, 1e-12);  // sMOTA clamps to 1; the 40th point counts 0
  EXPECT_NEAR(r.amota, 39.0 / 40.0, 1e-12);
  EXPECT_NEAR(r.amotp, 39.0 / 40.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.best_threshold, 1.0);
  EXPECT_EQ(r.best.tp, 40);
  EXPECT_EQ(r.best.fp, 0);
  EXPECT_EQ(r.best.fn, 0);
  EXPECT_EQ(r.best.id_switches, 0);
  EXPECT_EQ(r.best.fragmentations, 0);
  EXPECT_DOUBLE_EQ(r.best.mota, 1.0);
  EXPECT_NEAR(r.best.motp, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.best.mt, 1.0);
  EXPECT_EQ(r.best.num_gt_trajectories, 1);
  EXPECT_EQ(r.best.num_tracker_trajectories, 1);
  // The frame-slot count is end+1 - start + 1 = 41 (the devkit's): FAR and MODP use it.
  EXPECT_NEAR(r.best.modp, 41.0 / 41.0, 1e-9);
}

TEST(Ab3dmotKittiRules, IgnoredGroundTruthAndTrackerBoxes) {
  const Box2 v = box(300, 100, 420, 200), o = box(500, 100, 600, 200);
  const Box2 region = box(700, 100, 900, 300);
  const auto d = sequence(1,
                          {obj(0, 0, "Car", kA, box3(0, 10)),                // counted
                           obj(0, 1, "Van", v, box3(5, 10)),                 // neighbouring class
                           obj(0, 2, "Car", o, box3(10, 10), 0, 3),          // occluded
                           dontcare(0, region)},
                          {obj(0, 10, "Car", kA, box3(0, 10), 0, 0, 1.0),   // TP
                           obj(0, 11, "Car", v, box3(5, 10), 0, 0, 1.0),    // TP on the van (ignored)
                           obj(0, 12, "Car", o, box3(10, 10), 0, 0, 1.0),   // TP on occluded (ignored)
                           obj(0, 13, "Car", box(720, 120, 820, 220), box3(20, 10), 0, 0, 1.0),  // DontCare
                           obj(0, 14, "Car", box(950, 100, 1000, 120), box3(25, 10), 0, 0, 1.0),  // small
                           obj(0, 15, "Car", box(950, 200, 1000, 260), box3(30, 10), 0, 0, 1.0)});  // FP
  const auto r = moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kCar);
  const auto& m = r.all;
  EXPECT_EQ(m.tp, 3);  // the devkit's TP includes ignored matches
  EXPECT_EQ(m.ignored_tp, 2);
  EXPECT_EQ(m.num_gt, 1);
  EXPECT_EQ(m.num_ignored_gt, 2);
  EXPECT_EQ(m.num_ignored_tracker, 2);
  EXPECT_EQ(m.fp, 1);
  EXPECT_EQ(m.fn, 0);
  EXPECT_DOUBLE_EQ(m.mota, 0.0);
  EXPECT_EQ(m.num_gt_trajectories, 3);  // the van's trajectory counts, then is ignored
  EXPECT_EQ(m.num_ignored_trajectories, 2);
  // Pedestrian evaluation loads neither cars nor vans.
  const auto p = moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kPedestrian);
  EXPECT_FALSE(p.has_tracker_output);
  EXPECT_EQ(p.all.tp + p.all.fp + p.all.fn, 0);
}

TEST(Ab3dmotKittiRules, ThreeDimensionalIouThreshold) {
  // Aligned equal boxes shifted along their length l = 4 by s: IoU = (4 - s) / (4 + s).
  for (const double s : {2.3, 2.5}) {
    const auto d = sequence(1, {obj(0, 0, "Car", kA, box3(0, 10))},
                            {obj(0, 1, "Car", kA, box3(s, 10), 0, 0, 1.0)});
    const auto r = moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kCar);
    const bool match = (4 - s) / (4 + s) >= 0.25;
    EXPECT_EQ(r.all.tp, match ? 1 : 0) << s;
    EXPECT_EQ(r.all.fn, match ? 0 : 1) << s;
    EXPECT_EQ(r.all.fp, match ? 0 : 1) << s;
    if (match) {
      EXPECT_NEAR(r.all.motp, (4 - s) / (4 + s), 1e-9);
    }
  }
}

// One ground truth over frames, followed by the given tracker ids (-1: none); `occluded` marks
// frames where the ground truth is occluded (ignored).
moth::Ab3dmotClearMetrics trajectory(const std::vector<moth::TrackId>& ids,
                                     const std::vector<int>& occluded = {}) {
  std::vector<KittiObject> gt, tr;
  for (int f = 0; f < static_cast<int>(ids.size()); ++f) {
    const bool occ = std::find(occluded.begin(), occluded.end(), f) != occluded.end();
    gt.push_back(obj(f, 0, "Car", kA, box3(0, 10), 0, occ ? 3 : 0));
    if (ids[static_cast<std::size_t>(f)] >= 0) {
      tr.push_back(obj(f, ids[static_cast<std::size_t>(f)], "Car", kA, box3(0, 10), 0, 0, 1.0));
    }
  }
  const auto d = sequence(static_cast<int>(ids.size()), gt, tr);
  return moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kCar).all;
}

TEST(Ab3dmotKittiRules, IdSwitchesFragmentationsAndCoverage) {
  const auto sw = trajectory({1, 1, 1, 2, 2, 2});
  EXPECT_EQ(sw.id_switches, 1);
  EXPECT_EQ(sw.fragmentations, 1);
  EXPECT_EQ(sw.mostly_tracked, 1);
  EXPECT_DOUBLE_EQ(sw.mota, 1.0 - 1.0 / 6.0);
  const auto gap = trajectory({1, 1, -1, 1, 1});
  EXPECT_EQ(gap.id_switches, 0);
  EXPECT_EQ(gap.fragmentations, 1);
  EXPECT_EQ(gap.partially_tracked, 1);  // 4 / 5 = 0.8 is not "> 0.8"
  EXPECT_EQ(gap.fn, 1);
  // A switch across a gap is not an ID switch in the devkit (the previous frame is untracked).
  const auto across = trajectory({1, 1, -1, 2, 2});
  EXPECT_EQ(across.id_switches, 0);
  EXPECT_EQ(across.fragmentations, 1);
  // An ignored (occluded) frame interrupts the trajectory: no switch, but a fragmentation at the
  // last frame.
  const auto ignored = trajectory({1, 1, 2}, {1});
  EXPECT_EQ(ignored.id_switches, 0);
  EXPECT_EQ(ignored.fragmentations, 1);
  EXPECT_EQ(ignored.num_gt, 2);
  const auto lost = trajectory({-1, -1, -1, -1, -1, 1});
  EXPECT_EQ(lost.mostly_lost, 1);  // 1 / 6 < 0.2
}

TEST(Ab3dmotKittiRules, ScoreThresholdDropsWholeTracks) {
  // Two tracks on two cars: one with mean score 2 (scores 1 and 3), one with mean 0.5.
  std::vector<KittiObject> gt, tr;
  for (int f = 0; f < 2; ++f) {
    gt.push_back(obj(f, 0, "Car", kA, box3(0, 10)));
    gt.push_back(obj(f, 1, "Car", box(500, 100, 600, 200), box3(10, 10)));
    tr.push_back(obj(f, 5, "Car", kA, box3(0, 10), 0, 0, f == 0 ? 1.0 : 3.0));
    tr.push_back(obj(f, 6, "Car", box(500, 100, 600, 200), box3(10, 10), 0, 0, 0.5));
  }
  const auto d = sequence(2, gt, tr);
  const auto r = moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kCar);
  EXPECT_EQ(r.all.tp, 4);
  // TP scores (track means) 2, 2, 0.5, 0.5 over 4 ground truths give recall points 0.025 ...
  ASSERT_FALSE(r.recall_points.empty());
  bool saw_high = false;
  for (const auto& m : r.recall_points) {
    if (m.score_threshold == 2.0) {
      saw_high = true;
      EXPECT_EQ(m.tp, 2);  // the track of mean score 0.5 is dropped in both frames
      EXPECT_EQ(m.fn, 2);
      EXPECT_EQ(m.num_tracker, 2);
    } else {
      EXPECT_EQ(m.score_threshold, 0.5);
      EXPECT_EQ(m.tp, 4);
    }
  }
  EXPECT_TRUE(saw_high);
  EXPECT_DOUBLE_EQ(r.best.mota, 1.0);
  EXPECT_DOUBLE_EQ(r.best_threshold, 0.5);
}

// The reference replaces every score by its track's mean in each pass, so the mean is taken
// again of the previous means: for ten scores of 1.04 the first mean is 1.0399999999999998 (the
// threshold of every recall point) and the next ones 1.0399999999999996, ... which fall below it,
// so the track is dropped at its own threshold. (Without this, sAMOTA on the reference data
// would be 67.43 instead of 57.30 for pedestrians.) With scores of 1 the means stay exact.
TEST(Ab3dmotKittiRules, RepeatedScoreAveragingDropsTrackAtItsOwnThreshold) {
  for (const double score : {1.0, 1.04}) {
    std::vector<KittiObject> gt, tr;
    for (int f = 0; f < 10; ++f) {
      gt.push_back(obj(f, 0, "Car", kA, box3(0, 10)));
      tr.push_back(obj(f, 1, "Car", kA, box3(0, 10), 0, 0, score));
    }
    const auto d = sequence(10, gt, tr);
    const auto r = moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kCar);
    ASSERT_EQ(r.recall_points.size(), 9u) << score;  // recall 0.025 .. 0.225
    EXPECT_EQ(r.best.tp, 10) << score;
    if (score == 1.0) {
      for (const auto& m : r.recall_points) EXPECT_EQ(m.tp, 10);
      EXPECT_NEAR(r.samota, 9.0 / 40.0, 1e-12);
      EXPECT_DOUBLE_EQ(r.best_threshold, 1.0);
    } else {
      for (const auto& m : r.recall_points) EXPECT_EQ(m.tp, 0);
      EXPECT_NEAR(r.samota, 0.0, 1e-12);  // each sMOTA is 0 up to rounding
      EXPECT_DOUBLE_EQ(r.amota, 0.0);
      EXPECT_DOUBLE_EQ(r.best_threshold, -10000.0);  // no pass had MOTA > 0
      EXPECT_FALSE(r.best_recall.has_value());
    }
  }
}

TEST(Ab3dmotKittiRules, RejectsBadInput) {
  const auto dup = sequence(1, {}, {obj(0, 1, "Car", kA, box3(0, 10), 0, 0, 1.0),
                                    obj(0, 1, "Car", kA, box3(5, 10), 0, 0, 1.0)});
  EXPECT_THROW((void)moth::evaluate_ab3dmot_kitti(std::span(&dup, 1), KittiClass::kCar),
               moth::InvalidArgument);
  moth::Ab3dmotKittiParams p;
  p.min_overlap = 0.0;
  const auto ok = sequence(1, {}, {});
  EXPECT_THROW((void)moth::evaluate_ab3dmot_kitti(std::span(&ok, 1), KittiClass::kCar, p),
               moth::InvalidArgument);
  p = {};
  p.num_sample_points = 1;
  EXPECT_THROW((void)moth::evaluate_ab3dmot_kitti(std::span(&ok, 1), KittiClass::kCar, p),
               moth::InvalidArgument);
}

// Cross-protocol property: on scenes where nothing is ignored and every match is forced (each
// box overlaps at most one box of the other side, IoU far from 0.5), AB3DMOT's 2D mode at IoU 0.5
// and TrackEval's CLEAR agree on TP, FN, FP and MOTP.
TEST(Ab3dmotKittiRules, AgreesWithTrackEvalClearOnForcedMatches) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  moth::Ab3dmotKittiParams p2;
  p2.overlap = moth::Ab3dmotOverlap::kIou2d;
  p2.min_overlap = 0.5;
  for (int trial = 0; trial < 20; ++trial) {
    KittiSequenceData d = sequence(15, {}, {});
    for (int f = 0; f < 15; ++f) {
      for (int k = 0; k < 5; ++k) {
        const double x = 200.0 * k + 10.0 * u(rng);  // 60 px wide boxes, 200 px apart
        const Box2 g = box(x, 100, x + 60, 160);
        if (u(rng) < 0.8) d.gt.push_back(obj(f, k, "Car", g));
        if (u(rng) < 0.8) {
          // Shift 0..6 px (IoU > 0.8) or 35..45 px (IoU < 0.3).
          const double s = u(rng) < 0.7 ? 6 * u(rng) : 35 + 10 * u(rng);
          const moth::TrackId id = 10 * k + (u(rng) < 0.1 ? 1 : 0);
          d.tracker.push_back(obj(f, id, "Car", box(x + s, 100, x + s + 60, 160), box3(0, 10), 0, 0, u(rng)));
        }
      }
    }
    const auto a = moth::evaluate_ab3dmot_kitti(std::span(&d, 1), KittiClass::kCar, p2).all;
    const auto t = moth::evaluate_trackeval_kitti(std::span(&d, 1), KittiClass::kCar).clear;
    EXPECT_EQ(a.tp, t.tp) << trial;
    EXPECT_EQ(a.fn, t.fn) << trial;
    EXPECT_EQ(a.fp, t.fp) << trial;
    EXPECT_NEAR(a.motp, t.motp, 1e-12) << trial;
    EXPECT_EQ(a.ignored_tp + a.ignored_fn + a.num_ignored_tracker, 0) << trial;
  }
}

}  // namespace
