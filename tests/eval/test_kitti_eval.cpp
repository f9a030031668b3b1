// Acceptance: moth's KITTI evaluators reproduce, on the AB3DMOT reference output of the KITTI
// tracking train split, the scores that TrackEval (run_kitti.py) and AB3DMOT's evaluate.py print
// (kitti-tracking/reference/ab3dmot/SCORES.md, tables (a) and (b)), to the printed digits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "moth/eval/kitti.hpp"
#include "moth/eval/kitti_ab3dmot.hpp"
#include "moth/io/kitti.hpp"
#include "moth/io/seqmap.hpp"
#include "support/data_dir.hpp"

namespace {

namespace fs = std::filesystem;

// The evaluated input: per sequence, the Car, Pedestrian and Cyclist files merged as AB3DMOT's
// combine_trk_cat.py does (io::merge_ab3dmot_classes).
std::vector<moth::KittiSequenceData> load_reference(const fs::path& root, const std::string& suffix) {
  const auto seqmap = moth::io::read_seqmap(root / "evaluate_tracking.seqmap.train");
  const fs::path ref = root / "reference" / "ab3dmot";
  std::vector<std::string> missing;
  auto data = moth::read_kitti_sequences(root / "label_02", ref / ("Car" + suffix), seqmap, &missing);
  EXPECT_TRUE(missing.empty());
  for (moth::KittiSequenceData& d : data) {
    const std::string file = d.entry.name + ".txt";
    d.tracker = moth::io::merge_ab3dmot_classes(
        d.tracker, moth::io::read_kitti_objects(ref / ("Pedestrian" + suffix) / file),
        moth::io::read_kitti_objects(ref / ("Cyclist" + suffix) / file));
  }
  return data;
}

struct TrackEvalExpected {
  moth::KittiClass cls;
  double hota, det_a, ass_a, mota, motp, idf1;  // percent, printed with 3 decimals
  std::int64_t idsw, frag, tp, fn, fp, mt, ml, gt_ids, tracker_dets, tracker_ids, gt_dets;
};

void check_trackeval(const std::vector<moth::KittiSequenceData>& data, const TrackEvalExpected& e) {
  const moth::TrackEvalKittiResult r = moth::evaluate_trackeval_kitti(data, e.cls);
  ASSERT_EQ(r.sequences.size(), 10u);
  constexpr double kTol = 0.0005 + 1e-9;
  EXPECT_NEAR(100 * moth::mean_over_alphas(r.hota.hota), e.hota, kTol);
  EXPECT_NEAR(100 * moth::mean_over_alphas(r.hota.det_a), e.det_a, kTol);
  EXPECT_NEAR(100 * moth::mean_over_alphas(r.hota.ass_a), e.ass_a, kTol);
  EXPECT_NEAR(100 * r.clear.mota, e.mota, e.mota < -1000 ? 0.05 : kTol);  // printed "-1028.5"
  EXPECT_NEAR(100 * r.clear.motp, e.motp, kTol);
  EXPECT_NEAR(100 * r.identity.idf1, e.idf1, kTol);
  EXPECT_EQ(r.clear.id_switches, e.idsw);
  EXPECT_EQ(r.clear.fragmentations, e.frag);
  EXPECT_EQ(r.clear.tp, e.tp);
  EXPECT_EQ(r.clear.fn, e.fn);
  EXPECT_EQ(r.clear.fp, e.fp);
  EXPECT_EQ(r.clear.mostly_tracked, e.mt);
  EXPECT_EQ(r.clear.mostly_lost, e.ml);
  EXPECT_EQ(r.num_gt_ids, e.gt_ids);
  EXPECT_EQ(r.num_tracker_dets, e.tracker_dets);
  EXPECT_EQ(r.num_tracker_ids, e.tracker_ids);
  EXPECT_EQ(r.num_gt_dets, e.gt_dets);
}

TEST(KittiEvalReference, TrackEvalThresholded) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const auto data = load_reference(data_path, "_thresholded");
  check_trackeval(data, {moth::KittiClass::kCar, 72.143, 68.984, 75.585, 77.650, 87.757, 85.365, 30,
                         78, 13004, 2687, 790, 267, 27, 379, 13794, 430, 15691});
  check_trackeval(data, {moth::KittiClass::kPedestrian, 40.202, 36.666, 44.339, 36.082, 63.664,
                         58.114, 12, 67, 819, 503, 330, 7, 12, 25, 1149, 64, 1322});
}

TEST(KittiEvalReference, TrackEvalRaw) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const auto data = load_reference(data_path, "");
  check_trackeval(data, {moth::KittiClass::kCar, 68.965, 64.742, 73.646, 69.906, 87.232, 80.271, 94,
                         144, 13536, 2155, 2473, 280, 17, 379, 16009, 887, 15691});
  check_trackeval(data, {moth::KittiClass::kPedestrian, 13.630, 4.423, 42.157, -1028.5, 63.830,
                         9.770, 27, 83, 947, 375, 14517, 10, 6, 25, 15464, 2919, 1322});
}

struct Ab3dmotExpected {
  moth::KittiClass cls;
  double samota, amota, amotp, mota, motp;  // percent, printed with 2 decimals
  std::int64_t ids, frag, tp, fp, fn;
  double mt, ml, recall, precision;  // percent
  double best_threshold, best_recall, highest_recall;
  std::int64_t gt_objects, ignored_gt, gt_tracks;
};

void check_ab3dmot(const std::vector<moth::KittiSequenceData>& data, const Ab3dmotExpected& e) {
  const moth::Ab3dmotKittiResult r = moth::evaluate_ab3dmot_kitti(data, e.cls);
  constexpr double kTol = 0.005 + 1e-9;
  const moth::Ab3dmotClearMetrics& b = r.best;
  EXPECT_TRUE(r.has_tracker_output);
  EXPECT_NEAR(100 * r.samota, e.samota, kTol);
  EXPECT_NEAR(100 * r.amota, e.amota, kTol);
  EXPECT_NEAR(100 * r.amotp, e.amotp, kTol);
  EXPECT_NEAR(100 * b.mota, e.mota, kTol);
  EXPECT_NEAR(100 * b.motp, e.motp, kTol);
  EXPECT_EQ(b.id_switches, e.ids);
  EXPECT_EQ(b.fragmentations, e.frag);
  EXPECT_EQ(b.tp, e.tp);
  EXPECT_EQ(b.fp, e.fp);
  EXPECT_EQ(b.fn, e.fn);
  EXPECT_NEAR(100 * b.mt, e.mt, kTol);
  EXPECT_NEAR(100 * b.ml, e.ml, kTol);
  EXPECT_NEAR(100 * b.recall, e.recall, kTol);
  EXPECT_NEAR(100 * b.precision, e.precision, kTol);
  EXPECT_NEAR(r.best_threshold, e.best_threshold, 5e-7);  // printed with 6 decimals
  ASSERT_TRUE(r.best_recall.has_value());
  EXPECT_NEAR(*r.best_recall, e.best_recall, 1e-9);
  ASSERT_FALSE(r.recall_points.empty());
  EXPECT_NEAR(r.recall_points.back().recall_threshold, e.highest_recall, 1e-9);
  EXPECT_EQ(b.num_gt + b.num_ignored_gt, e.gt_objects);
  EXPECT_EQ(b.num_ignored_gt, e.ignored_gt);
  EXPECT_EQ(b.num_gt_trajectories, e.gt_tracks);
}

TEST(KittiEvalReference, Ab3dmot3dRaw) {
  MOTH_REQUIRE_DATA("kitti-tracking");
  const auto data = load_reference(data_path, "");
  check_ab3dmot(data, {moth::KittiClass::kCar, 87.75, 40.39, 73.69, 78.33, 79.00, 0, 33, 15952, 747,
                       2654, 70.98, 7.12, 85.74, 95.53, 3.116750, 0.850, 0.900, 19751, 4060, 426});
  check_ab3dmot(data, {moth::KittiClass::kPedestrian, 57.30, -18.43, 43.59, 59.61, 56.46, 1, 6, 878,
                       78, 455, 40.00, 52.00, 65.87, 91.84, 3.633330, 0.625, 0.850, 1346, 24, 25});
  check_ab3dmot(data, {moth::KittiClass::kCyclist, 53.10, 19.77, 50.97, 34.83, 68.83, 0, 0, 199, 17,
                       316, 44.44, 55.56, 38.64, 92.13, 3.712273, 0.375, 0.750, 529, 18, 9});
}

}  // namespace
