// The UAV study's protocol on a small, short simulation: every row present, sane levels, the
// visible-surface bound above the methods, determinism, bad options.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "moth/tools/uav_study.hpp"

namespace {

moth::UavStudyOptions small_run() {
  moth::UavStudyOptions o;
  o.seeds = 1;
  o.image_scale = 0.125;    // 160 x 90
  o.duration_scale = 0.07;  // about a second of each experiment
  o.iou_frame_stride = 2;
  // The protocol, not the detector's figures, is under test: at this image size the YOLOv8
  // figures would miss most boxes, so every box counts as large.
  for (auto& c : o.detector.classes) {
    c.min_size = 1.0;
    c.small_size = 2.0;
    c.large_size = 3.0;
  }
  return o;
}

TEST(UavStudy, SmallRunGivesEveryRowAtSaneLevelsAndRepeatsExactly) {
  const moth::UavStudyReport r = moth::run_uav_study(small_run());
  ASSERT_EQ(r.table1.size(), 7u);
  EXPECT_EQ(r.width, 160);
  double bound = 0.0;
  for (const auto& row : r.table1) {
    EXPECT_GT(row.frames, 5);
    EXPECT_GE(row.mean_iou, 0.0);
    EXPECT_LE(row.mean_iou, 1.0);
    EXPECT_GE(row.ci95, 0.0);
    EXPECT_GE(row.ms_per_frame, 0.0);
    if (row.method == moth::UavMethod::kVisibleSurface) bound = row.mean_iou;
  }
  // The person's own pixels bound every box of the seen surface.
  EXPECT_GT(bound, 0.3);
  for (const auto& row : r.table1) EXPECT_LE(row.mean_iou, bound + 0.05) << moth::uav_method_name(row.method);
  // Exp. 2 has YOLO-MAD, YOLO & U-disparity and the sensitivity row; Exp. 3 per person and
  // pooled; Exp. 4 the drone.
  int exp3 = 0, exp2_cut = 0;
  bool exp4 = false;
  for (const auto& row : r.rmse) {
    EXPECT_GE(row.rmse_xy, 0.0);
    EXPECT_LT(row.rmse_xy, 1.0);  // the gate
    EXPECT_GE(row.coverage, 0.0);
    EXPECT_LE(row.coverage, 1.0);
    if (row.experiment == 3 && row.method == moth::UavMethod::kYoloMad) ++exp3;
    if (row.experiment == 2 && row.method == moth::UavMethod::kYoloMadFloorCut) ++exp2_cut;
    if (row.experiment == 4) exp4 = true;
    if (row.experiment == 2 && row.method == moth::UavMethod::kYoloMad) {
      EXPECT_GT(row.samples, 0);
    }
  }
  EXPECT_EQ(exp3, 3);
  EXPECT_EQ(exp2_cut, 1);
  EXPECT_TRUE(exp4);
  const std::string md = moth::uav_study_markdown(r);
  for (const char* s : {"| Cluster |", "| U-disparity |", "| YOLO & U-disparity |", "YOLO-MAD (n = 15)",
                        "floor cut + near surface (moth)",
                        "0.498", "0.2183", "0.37 m", "simulated"}) {
    EXPECT_NE(md.find(s), std::string::npos) << s;
  }
  // Determinism: the same options give the same numbers (times aside).
  const moth::UavStudyReport again = moth::run_uav_study(small_run());
  ASSERT_EQ(again.table1.size(), r.table1.size());
  for (std::size_t i = 0; i < r.table1.size(); ++i) {
    EXPECT_EQ(again.table1[i].mean_iou, r.table1[i].mean_iou);
    EXPECT_EQ(again.table1[i].ci95, r.table1[i].ci95);
  }
  ASSERT_EQ(again.rmse.size(), r.rmse.size());
  for (std::size_t i = 0; i < r.rmse.size(); ++i) {
    EXPECT_EQ(again.rmse[i].rmse_xy, r.rmse[i].rmse_xy);
    EXPECT_EQ(again.rmse[i].samples, r.rmse[i].samples);
  }
}

// The floor-cut row is no worse than the published row on a small run, nor with ground contact
// or the near-surface cut than without; `tracking = false` runs
// Table 1 only; with the floor cut off its row is absent; a NaN floor height is refused.
TEST(UavStudy, FloorCutRowIsNoWorseThanThePublishedRowAndTablesOnlyRunsExpOne) {
  auto o = small_run();
  o.tracking = false;
  const moth::UavStudyReport r = moth::run_uav_study(o);
  EXPECT_TRUE(r.rmse.empty());
  double published = -1.0, cut = -1.0;
  for (const auto& row : r.table1) {
    if (row.method == moth::UavMethod::kYoloMad) published = row.mean_iou;
    if (row.method == moth::UavMethod::kYoloMadFloorCut) cut = row.mean_iou;
  }
  ASSERT_GE(published, 0.0);
  ASSERT_GE(cut, 0.0);
  EXPECT_GE(cut, published - 0.02);
  // Ground contact changes the floor-cut row (the cut boxes end just above the floor) and does
  // not make it worse.
  o.mad_ground_contact = false;
  double cut_off = -1.0;
  for (const auto& row : moth::run_uav_study(o).table1) {
    if (row.method == moth::UavMethod::kYoloMadFloorCut) cut_off = row.mean_iou;
  }
  ASSERT_GE(cut_off, 0.0);
  EXPECT_NE(cut, cut_off);
  EXPECT_GE(cut, cut_off - 0.01);
  o.mad_ground_contact = true;
  // Without the near-surface cut the row is named without it and is no better.
  o.mad_near_surface = false;
  const moth::UavStudyReport far = moth::run_uav_study(o);
  double cut_far = -1.0;
  for (const auto& row : far.table1) {
    if (row.method == moth::UavMethod::kYoloMadFloorCut) cut_far = row.mean_iou;
  }
  ASSERT_GE(cut_far, 0.0);
  EXPECT_GE(cut, cut_far - 0.01);
  EXPECT_NE(moth::uav_study_markdown(far).find("| YOLO-MAD (n = 15), floor cut (moth) |"), std::string::npos);
  o.mad_near_surface = true;
  o.mad_floor_cut = false;
  const moth::UavStudyReport none = moth::run_uav_study(o);
  for (const auto& row : none.table1) EXPECT_NE(row.method, moth::UavMethod::kYoloMadFloorCut);
  o.mad_floor_height = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)moth::run_uav_study(o), moth::InvalidArgument);
}

TEST(UavStudy, BadOptionsAndABadDisparitySourceThrow) {
  auto o = small_run();
  o.seeds = 0;
  EXPECT_THROW((void)moth::run_uav_study(o), moth::InvalidArgument);
  o = small_run();
  o.image_scale = 1.5;
  EXPECT_THROW((void)moth::run_uav_study(o), moth::InvalidArgument);
  o = small_run();
  o.disparity = nullptr;
  EXPECT_THROW((void)moth::run_uav_study(o), moth::InvalidArgument);
  o = small_run();
  o.disparity = [](const moth::sim::Scene&, const moth::Rigid3d&, const moth::sim::StereoParams&,
                   moth::sim::Rng&) { return moth::UavStereoImages{moth::Image<float>(10, 10, 1.0f), {}}; };
  EXPECT_THROW((void)moth::run_uav_study(o), moth::InvalidArgument);
}

}  // namespace
