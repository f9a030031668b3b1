// moth-rgbd: a depth pipeline over an RGB-D recording in the rgbd-lab or TUM RGB-D layout:
// --pipeline voxel (default; the HMD study's voxel pipeline) or --pipeline lift (people boxes on
// colour lifted by YOLO-MAD on depth, the UAV study's pipeline); writes tracks (CSV, world and
// camera frame; lift: also MOTChallenge 2D), overlays, a montage, a bird's-eye view and a video.
// The engine is moth::run_rgbd_tool (moth/tools/rgbd_recording.hpp).
//
// Exit codes: 0 done; 1 bad recording (missing or malformed file; the message names it);
// 2 bad command line or config file; 3 an output could not be written; 4 another error.

#include <cstdio>

#ifdef MOTH_HAVE_OPENCV

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "moth/core/error.hpp"
#include "moth/tools/floor_annotation.hpp"
#include "moth/tools/rgbd_recording.hpp"

namespace {

constexpr int kExitBadInput = 1, kExitUsage = 2, kExitOutput = 3, kExitOther = 4;

const char* kFooter =
    "Layouts: rgbd-lab (depth/%06d.png, color/%06d.jpg, calibration.json) and TUM RGB-D\n"
    "(depth.txt, rgb.txt, optional groundtruth.txt; give --tum-camera or --calibration).\n"
    "Pipelines: voxel (default: moving voxels -> clusters -> tracks) and lift (people boxes on\n"
    "colour -> mapped to depth -> YOLO-MAD lift -> 3D Kalman tracker; --detector rgbd|hog|yolo|boxes).\n"
    "Outputs under --out: tracks.csv, tracks_sensor.csv (frame,time,track_id,label,x,y,z),\n"
    "overlay/%06d.png, montage.png, bev.png, overlay.mp4 (when OpenCV has a video backend);\n"
    "voxel: clusters_sensor.csv; lift: tracks_mot.txt (MOTChallenge 2D: frame from 1,id,\n"
    "bb_left,bb_top,bb_width,bb_height,conf,-1,-1,-1; colour-image boxes).\n"
    "Exit codes: 0 done, 1 bad recording, 2 bad command line or config, 3 cannot write output,\n"
    "4 other error.";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw moth::InvalidArgument(path + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return std::move(s).str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"moth-rgbd: tracks moving people in an RGB-D recording (voxel or lift pipeline)"};
  app.footer(kFooter);
  std::string data_dir, out_dir = "moth-rgbd-out", config_file, tum_camera, calibration, bad_frame, annotation;
  double rate = 0.0;
  long long max_frames = -1;
  bool print_config = false, quiet = false, allow_gaps = false, no_overlays = false, no_video = false;
  bool flip_tx = false;
  app.add_option("DATA_DIR", data_dir, "recording folder (rgbd-lab or TUM layout)");
  app.add_option("-o,--out", out_dir, "output folder")->capture_default_str();
  app.add_option("-c,--config", config_file, "TOML config (see --print-config)")->check(CLI::ExistingFile);
  app.add_flag("--print-config", print_config, "write a complete, commented config to stdout and exit");
  app.add_option("--tum-camera", tum_camera, "TUM intrinsics: fr1, fr2, fr3 or ros")
      ->check(CLI::IsMember({"fr1", "fr2", "fr3", "ros"}));
  app.add_option("--calibration", calibration, "calibration file (rgbd-lab JSON format)")->check(CLI::ExistingFile);
  app.add_option("--rate", rate, "frame rate, Hz: time = frame / rate (needed for rgbd-lab)")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-frames", max_frames, "process at most this many frames (0 = all)")->check(CLI::NonNegativeNumber);
  app.add_flag("--allow-gaps", allow_gaps, "skip missing rgbd-lab frame numbers (and report them)");
  app.add_option("--on-bad-frame", bad_frame, "error (default) or skip")->check(CLI::IsMember({"error", "skip"}));
  app.add_flag("--no-overlays", no_overlays, "do not write overlay/%06d.png");
  app.add_flag("--no-video", no_video, "do not write overlay.mp4");
  app.add_flag("--flip-color-tx", flip_tx, "flip the depth->colour t_x sign for drawing (rgbd-lab)");
  app.add_flag("-q,--quiet", quiet, "no progress line");
  bool appearance = false;
  app.add_flag("--appearance", appearance, "HOG + Hellinger appearance of the colour image in the association");
  std::string pipeline, detector, boxes, model, update;
  double hog_upscale = 0.0, rgbd_min_score = NAN, gate = 0.0, max_distance = 0.0, appearance_weight = -1.0;
  double appearance_max = 0.0, coast_seconds = -1.0, lift_width = 0.0, min_separation = -1.0;
  int yolo_input = 0, hog_window = 0;
  app.add_option("--pipeline", pipeline, "voxel (default) or lift")->check(CLI::IsMember({"voxel", "lift"}));
  app.add_option("--detector", detector,
                 "lift: rgbd (ground-based RGB-D people detector, default), hog (OpenCV HOG on colour), "
                 "yolo (--model ONNX on colour) or boxes (--boxes FILE)")
      ->check(CLI::IsMember({"rgbd", "hog", "yolo", "boxes"}));
  app.add_option("--boxes", boxes, "lift: colour-image boxes file (frame label score x1 y1 x2 y2)")
      ->check(CLI::ExistingFile);
  app.add_option("--model", model, "lift: YOLOv5/v8 ONNX model (COCO classes) for --detector yolo")
      ->check(CLI::ExistingFile);
  app.add_option("--yolo-input", yolo_input, "lift: the model's square input, px")->check(CLI::Range(32, 4096));
  app.add_option("--hog-upscale", hog_upscale, "lift, hog: image magnification (2 finds people 64 px tall)")
      ->check(CLI::Range(1.0, 4.0));
  app.add_option("--rgbd-min-score", rgbd_min_score, "lift, rgbd: SVM margin a window needs (0: decision boundary)");
  app.add_option("--gate-probability", gate, "lift: chi-square gate of the position cost")
      ->check(CLI::Range(0.5, 0.9999999));
  app.add_option("--max-distance", max_distance, "lift: distance gate, m")->check(CLI::Range(0.05, 10.0));
  app.add_option("--coast-seconds", coast_seconds, "lift: a missed confirmed track stays reported this long, s")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--min-separation", min_separation,
                 "lift: lifted people closer than this on the floor, m, are one (0: off)")
      ->check(CLI::Range(0.0, 10.0));
  bool no_log_det = false;
  app.add_flag("--no-log-det", no_log_det,
               "lift: price pairs by the Mahalanobis distance alone (no ln det S)");
  bool near_surface = false;
  app.add_flag("--near-surface", near_surface, "lift: drop each box's depths beyond its near surface first");
  app.add_option("--lift-width", lift_width, "lift: middle part of each box's width that is lifted, in (0, 1]")
      ->check(CLI::Range(0.01, 1.0));
  app.add_option("--appearance-weight", appearance_weight, "weight of the Hellinger distance (chi-square units)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--appearance-max", appearance_max, "Hellinger gate, in (0, 1]")->check(CLI::Range(0.01, 1.0));
  app.add_option("--appearance-update", update, "lift: track descriptor: last, mean or ema (alpha 0.5)")
      ->check(CLI::IsMember({"last", "mean", "ema"}));
  app.add_option("--hog-window", hog_window, "lift: HOG window width, px (height 2x): 32 or 64")
      ->check(CLI::IsMember({32, 64}));
  app.add_option("--annotation", annotation,
                 "score tracks_sensor.csv against a floor-position annotation (format: moth/tools/floor_annotation.hpp)")
      ->check(CLI::ExistingFile);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }

  moth::RgbdToolOptions o;
  try {
    if (!config_file.empty()) o = moth::apply_rgbd_config(o, slurp(config_file), config_file);
  } catch (const moth::InvalidArgument& e) {
    std::fprintf(stderr, "moth-rgbd: config: %s\n", e.what());
    return kExitUsage;
  }
  if (!tum_camera.empty()) o.listing.tum_camera = tum_camera;
  if (!calibration.empty()) o.listing.calibration = calibration;
  if (rate > 0.0) o.rate_hz = rate;
  if (max_frames >= 0) o.max_frames = max_frames;
  if (allow_gaps) o.listing.allow_gaps = true;
  if (!bad_frame.empty()) o.on_bad_frame = bad_frame == "skip" ? moth::BadFramePolicy::kSkip : moth::BadFramePolicy::kError;
  if (no_overlays) o.overlays = false;
  if (no_video) o.video = false;
  if (flip_tx) o.flip_color_tx = true;
  if (appearance) o.appearance = true;
  if (!pipeline.empty()) o.pipeline = pipeline == "lift" ? moth::RgbdPipeline::kLift : moth::RgbdPipeline::kVoxel;
  if (!detector.empty()) {
    o.lift.detector = detector == "hog"     ? moth::RgbdLiftDetector::kHog
                      : detector == "yolo"  ? moth::RgbdLiftDetector::kYolo
                      : detector == "boxes" ? moth::RgbdLiftDetector::kBoxes
                                            : moth::RgbdLiftDetector::kRgbd;
  }
  if (!boxes.empty()) o.lift.boxes = boxes;
  if (!model.empty()) o.lift.model = model;
  if (yolo_input > 0) o.lift.yolo_input = yolo_input;
  if (hog_upscale > 0.0) o.lift.hog_upscale = hog_upscale;
  if (!std::isnan(rgbd_min_score)) o.lift.rgbd_min_score = rgbd_min_score;
  if (gate > 0.0) o.lift.gate_probability = gate;
  if (max_distance > 0.0) o.lift.max_distance = max_distance;
  if (coast_seconds >= 0.0) o.lift.coast_seconds = coast_seconds;
  if (lift_width > 0.0) o.lift.lift_width_fraction = lift_width;
  if (near_surface) o.lift.near_surface = true;
  if (min_separation >= 0.0) o.lift.min_separation = min_separation;
  if (no_log_det) o.lift.log_det_cost = false;
  if (appearance_weight >= 0.0) o.appearance_weight = appearance_weight;
  if (appearance_max > 0.0) o.appearance_max = appearance_max;
  if (!update.empty()) {
    o.lift.appearance_update = update == "last"   ? moth::RgbdAppearanceUpdate::kLast
                               : update == "mean" ? moth::RgbdAppearanceUpdate::kMean
                                                  : moth::RgbdAppearanceUpdate::kEma;
  }
  if (hog_window > 0) o.lift.hog_window = hog_window;
  if (print_config) {
    std::fputs(moth::rgbd_config_toml(o).c_str(), stdout);
    return 0;
  }
  if (data_dir.empty()) {
    std::fprintf(stderr, "moth-rgbd: DATA_DIR is required\n%s", app.help().c_str());
    return kExitUsage;
  }
  o.data_dir = data_dir;
  o.out_dir = out_dir;

  const bool show_progress = !quiet && isatty(fileno(stderr)) != 0;
  auto progress = [&](const moth::RgbdProgress& p) {
    if (!show_progress) return;
    const double fps = p.seconds > 0.0 ? static_cast<double>(p.done) / p.seconds : 0.0;
    const double eta = fps > 0.0 ? static_cast<double>(p.total - p.done) / fps : 0.0;
    std::fprintf(stderr, "\r  frame %lld/%lld  %.1f frames/s  ETA %.0f s   ", static_cast<long long>(p.done),
                 static_cast<long long>(p.total), fps, eta);
    if (p.done == p.total) std::fputc('\n', stderr);
  };
  try {
    const moth::RgbdToolReport r = moth::run_rgbd_tool(o, progress);
    std::printf("moth-rgbd: %s pipeline, %s layout, %lld frames listed, %lld processed, %zu skipped\n",
                std::string(moth::rgbd_pipeline_name(r.pipeline)).c_str(),
                std::string(moth::io::layout_name(r.layout)).c_str(), static_cast<long long>(r.frames_listed),
                static_cast<long long>(r.frames_processed), r.skipped.size());
    for (const auto& s : r.skipped) {
      std::printf("  skipped frame %lld: %s: %s\n", static_cast<long long>(s.frame), s.file.c_str(), s.reason.c_str());
    }
    std::printf("floor (frame %lld): camera %.2f m above it, optical axis %.1f deg below horizontal\n",
                static_cast<long long>(r.floor_frame), r.camera_height, r.camera_pitch_deg);
    if (r.time_source_rate > 0.0) {
      std::printf("time: frame / %.3g Hz\n", r.time_source_rate);
    } else {
      std::printf("time: the recording's timestamps (from the first frame)\n");
    }
    std::printf("%zu confirmed tracks, %lld rows in tracks.csv:\n", r.tracks.size(), static_cast<long long>(r.csv_rows));
    for (const auto& t : r.tracks) {
      std::printf("  track %lld (%s): frames %lld-%lld, reported %lld, moved %.2f m from its start\n",
                  static_cast<long long>(t.id), t.label.c_str(), static_cast<long long>(t.first_frame),
                  static_cast<long long>(t.last_frame), static_cast<long long>(t.reported), t.moved);
    }
    const double n = static_cast<double>(r.frames_processed);
    std::printf("time per frame: pipeline %.1f ms, with I/O and drawing %.1f ms\n", 1e3 * r.pipeline_seconds / n,
                1e3 * r.total_seconds / n);
    if (r.pipeline == moth::RgbdPipeline::kLift) {
      std::printf("lift (%s detector): %lld boxes, %lld lifted; per frame: detector %.1f ms, box mapping + lift + "
                  "tracking %.2f ms",
                  std::string(moth::rgbd_lift_detector_name(o.lift.detector)).c_str(), static_cast<long long>(r.boxes),
                  static_cast<long long>(r.lifted), 1e3 * r.detector_seconds / n,
                  1e3 * (r.pipeline_seconds - r.detector_seconds - r.appearance_seconds) / n);
      if (o.appearance) std::printf(", HOG descriptors %.2f ms", 1e3 * r.appearance_seconds / n);
      std::printf("\n");
      if (o.lift.detector == moth::RgbdLiftDetector::kRgbd) {
        std::printf("RGB-D detector: %lld depth candidates, %lld passed the HOG check\n",
                    static_cast<long long>(r.detector_candidates), static_cast<long long>(r.boxes));
      }
    }
    if (!r.video_written) std::printf("video: %s\n", r.video_note.c_str());
    std::printf("outputs:");
    for (const auto& f : r.files) std::printf(" %s", f.string().c_str());
    std::printf("\n");
    if (!annotation.empty()) {
      const auto a = moth::tools::read_floor_annotation(annotation);
      const auto t = moth::tools::read_camera_tracks_csv(std::filesystem::path(o.out_dir) / "tracks_sensor.csv");
      moth::tools::FloorScoreParams sp;  // the frames this run processed
      sp.first_frame = r.first_frame;
      sp.last_frame = r.last_frame;
      std::printf("against %s (frames %lld-%lld):\n%s", annotation.c_str(), static_cast<long long>(sp.first_frame),
                  static_cast<long long>(sp.last_frame), moth::tools::format_floor_score(moth::tools::score_floor_tracks(a, t, sp)).c_str());
    }
    return 0;
  } catch (const moth::InvalidArgument& e) {
    std::fprintf(stderr, "\nmoth-rgbd: %s\n", e.what());
    return kExitBadInput;
  } catch (const moth::OutputError& e) {
    std::fprintf(stderr, "\nmoth-rgbd: %s\n", e.what());
    return kExitOutput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nmoth-rgbd: %s\n", e.what());
    return kExitOther;
  }
}

#else  // MOTH_HAVE_OPENCV

int main() {
  std::fprintf(stderr, "moth-rgbd needs OpenCV (moth was built without it)\n");
  return 4;
}

#endif  // MOTH_HAVE_OPENCV
