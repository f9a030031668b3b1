// moth-uav-study: the UAV study's four experiments on simulated stereo ("Vision Based Object
// Detection for UAV Applications", section 3) with moth's Cluster, U-disparity, YOLO &
// U-disparity and YOLO-MAD, printed as Markdown: every row of Table 1 (mean 3D IoU, 95 % CI
// half-width, time per frame) and the tracking RMSE rows beside the study's, with the
// conditions (simulated; the disparity source; simulated YOLOv8 boxes).
//
//   moth-uav-study [--seeds N] [--first-seed S] [--scale F] [--duration-scale F] [--iou-stride K]
//                  [--disparity noisy-gt|sgbm] [--sgbm-disparities N] [--sgbm-block B]
//                  [--no-floor-cut] [--no-ground-contact] [--variant-n N] [--table1-only]
//
// `--disparity sgbm` (built with OpenCV only) renders textured pairs (sim::StereoPairRenderer)
// and matches them with OpenCV's StereoSGBM; the default is sim::StereoCamera's noisy ground
// truth. Exit codes: 0 success, 1 a run failed (message on stderr), 2 bad arguments.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "moth/tools/uav_study.hpp"
#ifdef MOTH_HAVE_OPENCV
#include "moth/tools/uav_stereo_source.hpp"
#endif

int main(int argc, char** argv) {
  moth::UavStudyOptions o;
  std::string disparity = "noisy-gt";
  int sgbm_disparities = 64, sgbm_block = 5;
  bool no_floor_cut = false, no_ground_contact = false, no_near_surface = false, table1_only = false;
  CLI::App app{"The UAV study's experiments on simulated stereo, Table 1 and RMSE beside the study's"};
  app.add_option("--seeds", o.seeds, "runs of each experiment (default 3)")->check(CLI::Range(1, 1000));
  app.add_option("--first-seed", o.first_seed, "first seed (default 20250601)");
  app.add_option("--scale", o.image_scale, "image scale of the 1280x720 camera, (0, 1] (default 1)")
      ->check(CLI::Range(1e-3, 1.0));
  app.add_option("--duration-scale", o.duration_scale, "share of each experiment simulated, (0, 1]")
      ->check(CLI::Range(1e-3, 1.0));
  app.add_option("--iou-stride", o.iou_frame_stride, "Exp. 1 evaluates every k-th frame (default 1)")
      ->check(CLI::Range(1, 100));
  app.add_option("--disparity", disparity,
                 "noisy-gt (sim::StereoCamera, default) or sgbm (textured pair + OpenCV StereoSGBM)")
      ->check(CLI::IsMember({"noisy-gt", "sgbm"}));
  app.add_option("--sgbm-disparities", sgbm_disparities, "SGBM disparities at 1280x720 (default 64)");
  app.add_option("--sgbm-block", sgbm_block, "SGBM block size, odd (default 5)");
  app.add_flag("--no-floor-cut", no_floor_cut, "leave out the YOLO-MAD floor-cut rows");
  app.add_flag("--no-ground-contact", no_ground_contact,
               "floor-cut boxes keep the bottom of their points (default: ending just above the floor, they reach it)");
  app.add_flag("--no-near-surface", no_near_surface,
               "floor-cut rows keep the pixels behind the near surface (default: dropped, see moth/sensor/near_surface.hpp)");
  app.add_option("--variant-n", o.variant_n, "n of the YOLO-MAD sensitivity row, 0 = none (default 3)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--table1-only", table1_only, "run Exp. 1 only (no tracking RMSE)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  o.mad_floor_cut = !no_floor_cut;
  o.mad_ground_contact = !no_ground_contact;
  o.mad_near_surface = !no_near_surface;
  o.tracking = !table1_only;
  try {
    if (disparity == "sgbm") {
#ifdef MOTH_HAVE_OPENCV
      moth::UavSgbmSourceParams sp;
      sp.num_disparities = sgbm_disparities;
      sp.block_size = sgbm_block;
      o.disparity = moth::sgbm_stereo_disparity(sp);
      o.disparity_name = "SGBM disparity of rendered textured pairs (sim::StereoPairRenderer + OpenCV StereoSGBM, " +
                         std::to_string(sgbm_disparities) + " disparities at 1280x720, block " +
                         std::to_string(sgbm_block) + ")";
#else
      std::fprintf(stderr, "moth-uav-study: --disparity sgbm needs the OpenCV build\n");
      return 2;
#endif
    }
    const moth::UavStudyReport r = moth::run_uav_study(o);
    std::fputs(moth::uav_study_markdown(r).c_str(), stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moth-uav-study: %s\n", e.what());
    return 1;
  }
  return 0;
}
