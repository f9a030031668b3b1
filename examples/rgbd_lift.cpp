// People detected on the colour images of a real RGB-D recording, lifted to 3D with YOLO-MAD on
// the depth images and tracked — the UAV study's lifting pipeline ("Vision Based Object Detection
// for UAV Applications"; its text names no authors and no year; sections 2.3–2.4) on an RGB-D
// camera. A thin caller of moth-rgbd's engine with `--pipeline lift`
// (`moth::run_rgbd_tool`, moth/tools/rgbd_recording.hpp, which documents the stages):
//
//   colour image (+ depth) --people detector--> colour boxes: by default the ground-based RGB-D
//       detector of Munaro & Menegatti (Autonomous Robots 2014); --detector hog: OpenCV's HOG +
//       linear SVM on the colour image alone (Dalal & Triggs 2005); --detector yolo --model FILE:
//       a user's YOLOv5/v8 ONNX model through OpenCV DNN (COCO persons; moth ships no weights)
//     -> mapped to the depth image with the calibration's extrinsics
//     -> MadLifter (eqs. 1–2, n = 15) on the depth PNG with the depth intrinsics
//     -> 3D constant-velocity Kalman filter, Hungarian assignment per label, χ² and distance gates
//     -> with --appearance: HOG descriptors of the colour boxes and the Hellinger distance in the
//        cost (the humanoid study's affinity, eqs. 3–4)
//
// Input: DATA_DIR in the rgbd-lab layout (../shared/data/README.md). Its published t_x of
// t_depth_to_color_m has the wrong sign (data README); a negative t_x is flipped. Frames are
// taken 1 / --rate-hz apart (10 Hz by default: calibration.json gives no rate).
//
// Output under OUT_DIR: tracks.csv (world frame: floor z = 0), tracks_sensor.csv (depth camera
// frame), tracks_mot.txt (MOTChallenge 2D), overlay/%06d.png, montage.png, bev.png; on stdout a
// summary, the mean time of the detector and of the rest of a frame, one line per confirmed
// track, and with --annotation FILE (tests/data/rgbd-lab/annotation.csv) the score of
// tracks_sensor.csv against it (moth/tools/floor_annotation.hpp).
//
// Usage: rgbd_lift DATA_DIR OUT_DIR [--detector rgbd|hog|yolo] [--model FILE.onnx]
//            [--yolo-input 640] [--rate-hz 10] [--hog-upscale 1]
//            [--rgbd-min-score -1] [--gate-probability 0.999] [--max-distance 1.2]
//            [--coast-seconds 0] [--lift-width 0.5] [--near-surface] [--min-separation 0.4]
//            [--no-log-det]
//            [--appearance [--appearance-weight 10] [--appearance-max 0.9]
//             [--appearance-update last|mean|ema] [--hog-window 32]] [--annotation FILE] [--quiet]
// Exit codes: 0 ok, 1 bad calibration, input or output, 2 missing data.

#include <cstdio>

#ifdef MOTH_HAVE_OPENCV

#include <CLI/CLI.hpp>
#include <filesystem>
#include <moth/core/error.hpp>
#include <moth/io/rgbd_layouts.hpp>
#include <moth/opencv/hog_descriptor.hpp>
#include <moth/tools/floor_annotation.hpp>
#include <moth/tools/rgbd_recording.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

int run(int argc, char** argv) {
  CLI::App app("People on a real RGB-D recording: colour detector, YOLO-MAD lift on depth, 3D tracking");
  std::string data_arg, out_arg, detector = "rgbd", update = "ema", annotation, model;
  moth::RgbdToolOptions o;
  o.pipeline = moth::RgbdPipeline::kLift;
  o.video = false;
  double rate_hz = 10.0;
  bool quiet = false;
  app.add_option("DATA_DIR", data_arg, "recording in the rgbd-lab layout")->required();
  app.add_option("OUT_DIR", out_arg, "output directory (created)")->required();
  app.add_option("--rate-hz", rate_hz, "assumed frame rate (the recording gives none)")->check(CLI::Range(0.1, 1000.0));
  app.add_option("--hog-upscale", o.lift.hog_upscale, "HOG image magnification (2 finds people 64 px tall)")
      ->check(CLI::Range(1.0, 4.0));
  app.add_option("--detector", detector,
                 "rgbd: ground-based RGB-D people detector (default); hog: OpenCV HOG on colour alone; "
                 "yolo: the --model ONNX file on colour alone")
      ->check(CLI::IsMember({"rgbd", "hog", "yolo"}));
  app.add_option("--model", model, "YOLOv5/v8 ONNX model (COCO classes) for --detector yolo")->check(CLI::ExistingFile);
  app.add_option("--yolo-input", o.lift.yolo_input, "the model's square input size, px")->check(CLI::Range(32, 4096));
  app.add_option("--rgbd-min-score", o.lift.rgbd_min_score,
                 "SVM margin the RGB-D detector's windows need (0: the SVM's decision boundary)");
  app.add_flag("--quiet", quiet, "no progress line");
  app.add_flag("--appearance", o.appearance, "HOG + Hellinger appearance in the association (humanoid study)");
  app.add_option("--appearance-weight", o.appearance_weight, "weight of the Hellinger distance against the χ² distance")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--appearance-max", o.appearance_max, "Hellinger gate, in (0, 1]")->check(CLI::Range(0.01, 1.0));
  app.add_option("--appearance-update", update, "track descriptor: last, mean or ema (α = 0.5)")
      ->check(CLI::IsMember({"last", "mean", "ema"}));
  app.add_option("--hog-window", o.lift.hog_window,
                 "HOG window width, px (height 2x): 32 (default) or 64 (OpenCV's people window)")
      ->check(CLI::IsMember({32, 64}));
  app.add_option("--annotation", annotation, "score tracks_sensor.csv against this floor annotation")
      ->check(CLI::ExistingFile);
  app.add_option("--gate-probability", o.lift.gate_probability, "χ² gate of the position cost")
      ->check(CLI::Range(0.5, 0.9999999))->capture_default_str();
  app.add_option("--max-distance", o.lift.max_distance, "distance gate, m")
      ->check(CLI::Range(0.05, 10.0))->capture_default_str();
  app.add_option("--coast-seconds", o.lift.coast_seconds, "a missed confirmed track stays reported this long, s")
      ->check(CLI::Range(0.0, 10.0))->capture_default_str();
  app.add_flag("--near-surface", o.lift.near_surface, "drop each box's depths beyond its near surface first");
  app.add_option("--lift-width", o.lift.lift_width_fraction, "middle part of each box's width that is lifted")
      ->check(CLI::Range(0.01, 1.0))->capture_default_str();
  app.add_option("--min-separation", o.lift.min_separation,
                 "lifted people closer than this on the floor, m, are one")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  bool no_log_det = false;
  app.add_flag("--no-log-det", no_log_det,
               "price pairs by the Mahalanobis distance alone (no ln det S)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  const fs::path data_dir(data_arg);
  if (!fs::is_directory(data_dir)) {
    std::fprintf(stderr, "rgbd_lift: %s is not a directory\n", data_dir.string().c_str());
    return 2;
  }
  o.data_dir = data_dir;
  o.out_dir = out_arg;
  o.rate_hz = rate_hz;
  o.lift.detector = detector == "hog" ? moth::RgbdLiftDetector::kHog
                    : detector == "yolo" ? moth::RgbdLiftDetector::kYolo
                                         : moth::RgbdLiftDetector::kRgbd;
  o.lift.model = model;
  if (no_log_det) o.lift.log_det_cost = false;
  o.lift.appearance_update = update == "last"   ? moth::RgbdAppearanceUpdate::kLast
                             : update == "mean" ? moth::RgbdAppearanceUpdate::kMean
                                                : moth::RgbdAppearanceUpdate::kEma;
  // The data README's sign note: a negative published t_x is flipped.
  const moth::io::RgbdCalibration calib = moth::io::read_rgbd_lab_calibration(data_dir / "calibration.json");
  o.flip_color_tx = calib.T_color_depth.translation().x() < 0.0;

  const moth::RgbdToolReport r = moth::run_rgbd_tool(o, [quiet](const moth::RgbdProgress& p) {
    if (!quiet) std::fprintf(stderr, "\r  frame %lld/%lld", static_cast<long long>(p.done), static_cast<long long>(p.total));
    if (!quiet && p.done == p.total) std::fputc('\n', stderr);
  });
  std::printf("%lld frames, %lld boxes, %lld lifted, %lld rows in tracks_sensor.csv, %zu confirmed tracks\n",
              static_cast<long long>(r.frames_processed), static_cast<long long>(r.boxes),
              static_cast<long long>(r.lifted), static_cast<long long>(r.csv_rows), r.tracks.size());
  const double n = static_cast<double>(r.frames_processed);
  std::printf("mean wall time a frame: detector %.1f ms, box mapping + lift + tracking (+ HOG descriptors) %.2f ms\n",
              1e3 * r.detector_seconds / n, 1e3 * (r.pipeline_seconds - r.detector_seconds) / n);
  if (o.lift.detector == moth::RgbdLiftDetector::kRgbd) {
    std::printf("RGB-D detector: %lld depth candidates, %lld passed the HOG check\n",
                static_cast<long long>(r.detector_candidates), static_cast<long long>(r.boxes));
  }
  if (o.appearance) {
    const moth::HogAppearanceParams hog{.window_width = o.lift.hog_window, .window_height = 2 * o.lift.hog_window};
    std::printf("appearance: HOG %dx%d (%d values), Hellinger weight %.3g, gate %.3g; descriptors %.2f ms a frame\n",
                hog.window_width, hog.window_height, hog.length(), o.appearance_weight, o.appearance_max,
                1e3 * r.appearance_seconds / n);
  }
  for (const auto& t : r.tracks) {
    std::printf("  track %lld: frames %lld-%lld, %lld rows\n", static_cast<long long>(t.id),
                static_cast<long long>(t.first_frame), static_cast<long long>(t.last_frame),
                static_cast<long long>(t.reported));
  }
  if (!annotation.empty()) {
    const auto a = moth::tools::read_floor_annotation(annotation);
    const auto t = moth::tools::read_camera_tracks_csv(fs::path(out_arg) / "tracks_sensor.csv");
    std::printf("against %s:\n%s", annotation.c_str(),
                moth::tools::format_floor_score(moth::tools::score_floor_tracks(a, t)).c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rgbd_lift: %s\n", e.what());
    return 1;
  }
}

#else

int main() {
  std::fprintf(stderr, "rgbd_lift needs moth built with OpenCV\n");
  return 2;
}

#endif
