// moth-rgbd's options (see moth/tools/rgbd_recording.hpp): their validation, writing a complete
// commented TOML config, and applying one. toml++ parses; this layer checks tables, keys, types
// and ranges. Needs neither OpenCV nor the pipeline (the config fuzz target builds it alone).

#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <set>
#include <sstream>
#include <string>

#include <toml++/toml.h>

#include "toml_config.hpp"

#include "moth/core/error.hpp"
#include "moth/tools/rgbd_recording.hpp"

namespace moth {

using toml_config::num;
using toml_config::quoted;

std::string_view rgbd_pipeline_name(RgbdPipeline p) noexcept { return p == RgbdPipeline::kLift ? "lift" : "voxel"; }

std::string_view rgbd_lift_detector_name(RgbdLiftDetector d) noexcept {
  switch (d) {
    case RgbdLiftDetector::kHog: return "hog";
    case RgbdLiftDetector::kYolo: return "yolo";
    case RgbdLiftDetector::kBoxes: return "boxes";
    case RgbdLiftDetector::kRgbd: break;
  }
  return "rgbd";
}

namespace {

std::string_view update_name(RgbdAppearanceUpdate u) {
  return u == RgbdAppearanceUpdate::kLast ? "last" : u == RgbdAppearanceUpdate::kMean ? "mean" : "ema";
}

}  // namespace

void RgbdToolOptions::validate() const {
  listing.validate();
  if (rate_hz) require_in_range("RgbdToolOptions.rate_hz", *rate_hz, 1e-3, 1e4);
  if (max_frames < 0) raise_invalid("RgbdToolOptions.max_frames = ", max_frames, " must be >= 0");
  require_in_range("RgbdToolOptions.floor_max_depth", floor_max_depth, 0.5, 20.0);
  require_in_range("RgbdToolOptions.floor_tolerance", floor_tolerance, 0.001, 0.5);
  require_in_range("RgbdToolOptions.floor_max_tilt_deg", floor_max_tilt_deg, 1.0, 80.0);
  require_in_range("RgbdToolOptions.min_depth", min_depth, 0.0f, 100.0f);
  require_in_range("RgbdToolOptions.max_depth", max_depth, min_depth, 100.0f);
  require_in_range("RgbdToolOptions.map_max_range", map_max_range, 0.1f, 100.0f);
  if (person_min_top) require_in_range("RgbdToolOptions.person_min_top", *person_min_top, 0.0f, 3.0f);
  require_in_range("RgbdToolOptions.montage_every", montage_every, 1, 1000000);
  require_in_range("RgbdToolOptions.warmup_s", warmup_s, 0.0, 1e6);
  require_in_range("RgbdToolOptions.appearance_weight", appearance_weight, 0.0, 1e6);
  require_in_range("RgbdToolOptions.appearance_max", appearance_max, 0.01, 1.0);
  if (pipeline == RgbdPipeline::kLift) {
    if (lift.detector == RgbdLiftDetector::kBoxes && lift.boxes.empty()) {
      raise_invalid("RgbdToolOptions.lift.boxes: the boxes detector needs a boxes file (--boxes FILE)");
    }
    if (lift.detector == RgbdLiftDetector::kYolo && lift.model.empty()) {
      raise_invalid("RgbdToolOptions.lift.model: the yolo detector needs an ONNX model (--model FILE)");
    }
  }
  require_in_range("RgbdToolOptions.lift.yolo_input", lift.yolo_input, 32, 4096);
  require_in_range("RgbdToolOptions.lift.hog_upscale", lift.hog_upscale, 1.0, 4.0);
  if (!std::isfinite(lift.rgbd_min_score)) raise_invalid("RgbdToolOptions.lift.rgbd_min_score must be finite");
  if (std::isnan(lift.min_score)) raise_invalid("RgbdToolOptions.lift.min_score is NaN");
  if (!(lift.gate_probability > 0.0 && lift.gate_probability < 1.0)) {
    raise_invalid("RgbdToolOptions.lift.gate_probability = ", lift.gate_probability, " must be in (0, 1)");
  }
  require_in_range("RgbdToolOptions.lift.max_distance", lift.max_distance, 1e-3, 100.0);
  require_in_range("RgbdToolOptions.lift.min_separation", lift.min_separation, 0.0, 100.0);
  require_in_range("RgbdToolOptions.lift.coast_seconds", lift.coast_seconds, 0.0, 10.0);
  if (!(lift.lift_width_fraction > 0.0 && lift.lift_width_fraction <= 1.0)) {
    raise_invalid("RgbdToolOptions.lift.lift_width_fraction = ", lift.lift_width_fraction, " must be in (0, 1]");
  }
  if (lift.hog_window != 32 && lift.hog_window != 64) {
    raise_invalid("RgbdToolOptions.lift.hog_window = ", lift.hog_window, " must be 32 or 64");
  }
}

std::string rgbd_config_toml(const RgbdToolOptions& o) {
  std::ostringstream s;
  s << "# moth-rgbd configuration. Every key is optional; command-line options override it.\n"
       "# Units: metres, seconds, degrees where stated.\n\n"
       "[input]\n"
       "# TUM RGB-D intrinsics: \"fr1\", \"fr2\", \"fr3\" (the benchmark's published Kinect values)\n"
       "# or \"ros\" (525, 525, 319.5, 239.5); \"\" = none (rgbd-lab: its calibration.json).\n"
    << "tum_camera = " << quoted(o.listing.tum_camera.value_or("")) << "\n"
    << "# A calibration file in the rgbd-lab JSON format, used instead; \"\" = none.\n"
    << "calibration = " << quoted(o.listing.calibration ? o.listing.calibration->string() : "") << "\n"
    << "# Frame rate, Hz (time = frame / rate); 0 = the recording's timestamps (TUM) or the\n"
       "# calibration's frame_rate_hz_approx. rgbd-lab states none: give it.\n"
    << "rate_hz = " << num(o.rate_hz.value_or(0.0)) << "\n"
    << "# Colour/pose association tolerance, s (TUM associate.py's default 0.02).\n"
    << "max_difference = " << num(o.listing.max_difference) << "\n"
    << "# rgbd-lab frame numbers with gaps: false = error naming the first missing file; true =\n"
       "# skip the missing numbers and report them.\n"
    << "allow_gaps = " << (o.listing.allow_gaps ? "true" : "false") << "\n"
    << "# A frame that cannot be decoded (truncated, wrong type or size): \"error\" stops with the\n"
       "# file and the reason; \"skip\" leaves it out, counts and reports it.\n"
    << "on_bad_frame = " << (o.on_bad_frame == BadFramePolicy::kSkip ? "\"skip\"" : "\"error\"") << "\n"
    << "# Process at most this many frames (0 = all).\n"
    << "max_frames = " << o.max_frames << "\n\n"
    << "[world]\n"
       "# Floor estimate in the first frame (a RANSAC plane in the camera frame):\n"
       "# points within this depth, m (z-depth noise grows with the square of the distance).\n"
    << "floor_max_depth = " << num(o.floor_max_depth) << "\n"
    << "# Plane inlier band, m (structured-light noise at 2-4 m is 1-3 cm).\n"
    << "floor_tolerance = " << num(o.floor_tolerance) << "\n"
    << "# Largest angle between the floor normal and the camera's up (-y), degrees: a camera\n"
       "# tilted down by up to this much.\n"
    << "floor_max_tilt_deg = " << num(o.floor_max_tilt_deg) << "\n\n"
    << "[pipeline]\n"
       "# \"voxel\": the HMD study's voxel pipeline on the depth images; \"lift\": people boxes on\n"
       "# the colour images lifted to 3D on the depth images (YOLO-MAD) and tracked (see [lift]).\n"
    << "pipeline = " << quoted(std::string(rgbd_pipeline_name(o.pipeline))) << "\n"
    << "# The voxel pipeline's keys: presets::rgbd_z_depth (moth/pipeline/voxel_motion_presets.hpp) gives these defaults.\n"
       "# Depth kept, m: 0.4 (structured-light working range) to 8 (beams to far walls clear\n"
       "# the space in front of them).\n"
    << "min_depth = " << num(o.min_depth) << "\n"
    << "max_depth = " << num(o.max_depth) << "\n"
    << "# Endpoints beyond this, m, only clear their beams (z-depth noise reaches half a voxel).\n"
    << "map_max_range = " << num(o.map_max_range) << "\n"
    << "# Commit each frame into the map (false: the map never learns after the first frame).\n"
    << "map_updates = " << (o.map_updates ? "true" : "false") << "\n"
    << "# A person cluster's top must reach this height above the floor, m; a negative value =\n"
       "# the library's indoor_hri_classes() (0.9 m).\n"
    << "person_min_top = " << num(o.person_min_top ? static_cast<double>(*o.person_min_top) : -1.0) << "\n"
    << "# Split clusters holding several people side by side at their floor-plane density modes.\n"
    << "split_people = " << (o.split_people ? "true" : "false") << "\n"
    << "# Split clusters that hold two or more tracks' predicted positions between those tracks.\n"
    << "split_by_tracks = " << (o.split_by_tracks ? "true" : "false") << "\n"
    << "# Clusters cut off by the image border may be persons from a smaller box (people entering).\n"
    << "border_persons = " << (o.border_persons ? "true" : "false") << "\n"
    << "# s: frames within this time of the first only build the map (tracks start after it).\n"
    << "warmup_s = " << num(o.warmup_s) << "\n"
    << "# Pair tracks and detections by Mahalanobis distance to the prediction (false: plain distance).\n"
    << "motion_gating = " << (o.motion_gating ? "true" : "false") << "\n"
    << "# Add weight x the Hellinger distance of the colour image's HOG descriptors to the pair cost\n"
    << "# (gated beyond appearance_max); needs colour images.\n"
    << "appearance = " << (o.appearance ? "true" : "false") << "\n"
    << "appearance_weight = " << num(o.appearance_weight) << "\n"
    << "appearance_max = " << num(o.appearance_max) << "\n\n"
    << "[lift]\n"
       "# The lift pipeline's people detector: \"rgbd\" (Munaro & Menegatti's ground-based RGB-D\n"
       "# detector: person-height clusters on depth, HOG on colour), \"hog\" (OpenCV's HOG on colour\n"
       "# alone), \"yolo\" (the ONNX model below, COCO persons), \"boxes\" (the boxes file below:\n"
       "# 'frame label score x1 y1 x2 y2' in colour pixels, frame = the recording's frame number).\n"
    << "detector = " << quoted(std::string(rgbd_lift_detector_name(o.lift.detector))) << "\n"
    << "boxes = " << quoted(o.lift.boxes.string()) << "\n"
    << "model = " << quoted(o.lift.model.string()) << "\n"
    << "# The YOLO model's square input, px.\n"
    << "yolo_input = " << o.lift.yolo_input << "\n"
    << "# hog: image magnification in [1, 4] (2 finds people 64 px tall).\n"
    << "hog_upscale = " << num(o.lift.hog_upscale) << "\n"
    << "# rgbd: SVM margin a window needs (0 = the SVM's decision boundary; -1: each window is one\n"
       "# the depth holds a person-height object in, so the prior of a person is high).\n"
    << "rgbd_min_score = " << num(o.lift.rgbd_min_score) << "\n"
    << "# Boxes scoring below this are not lifted (the detector's scale); -inf = all.\n"
    << "min_score = " << num(o.lift.min_score) << "\n"
    << "# Tracker gates: chi-square gate probability of the position cost (library default), and\n"
       "# distance, m (1.2: a track often waits 2-3 frames for its next detection).\n"
    << "gate_probability = " << num(o.lift.gate_probability) << "\n"
    << "max_distance = " << num(o.lift.max_distance) << "\n"
    << "# Price pairs by the negative log-likelihood (Mahalanobis + ln det S), so that tracks with\n"
       "# a wide prediction (tentative, coasting) do not take other tracks' detections.\n"
    << "log_det_cost = " << (o.lift.log_det_cost ? "true" : "false") << "\n"
    << "# Lifted people closer than this on the floor, m, are one person (the higher-scoring box\n"
       "# is kept; 0 = off). 0.4: about one shoulder breadth, PCL's cluster-merge distance.\n"
    << "min_separation = " << num(o.lift.min_separation) << "\n"
    << "# A confirmed track the detector misses stays reported this long, s, at its predicted\n"
       "# position (0: only frames with a detection).\n"
    << "coast_seconds = " << num(o.lift.coast_seconds) << "\n"
    << "# The middle part of each colour box's width that is lifted, in (0, 1]: 0.5, a person's\n"
       "# shoulders are about a quarter of their height, the boxes half of it.\n"
    << "lift_width_fraction = " << num(o.lift.lift_width_fraction) << "\n"
    << "# Drop each box's depths beyond its near surface before the MAD lift (Otsu split).\n"
    << "near_surface = " << (o.lift.near_surface ? "true" : "false") << "\n"
    << "# With [pipeline] appearance = true: the track descriptor's update (\"last\", \"mean\" or\n"
       "# \"ema\", alpha 0.5) and the HOG window width, px (32 or 64; height twice that).\n"
    << "appearance_update = " << quoted(std::string(update_name(o.lift.appearance_update))) << "\n"
    << "hog_window = " << o.lift.hog_window << "\n\n"
    << "[output]\n"
       "# overlay/%06d.png per frame.\n"
    << "overlays = " << (o.overlays ? "true" : "false") << "\n"
    << "# montage.png takes every n-th processed frame (at most 64 tiles).\n"
    << "montage_every = " << o.montage_every << "\n"
    << "# overlay.mp4 through OpenCV's VideoWriter, when a video backend exists.\n"
    << "video = " << (o.video ? "true" : "false") << "\n"
    << "# Flip the sign of the depth->colour t_x for drawing (rgbd-lab's published sign is wrong:\n"
       "# its data README).\n"
    << "flip_color_tx = " << (o.flip_color_tx ? "true" : "false") << "\n";
  return s.str();
}

RgbdToolOptions apply_rgbd_config(RgbdToolOptions o, std::string_view text, const std::string& source) {
  const toml::table root = toml_config::parse(text, source);
  toml_config::Applier a(root, source, {"input", "world", "pipeline", "lift", "output"});
  std::string tum = o.listing.tum_camera.value_or(""), calib = o.listing.calibration ? o.listing.calibration->string() : "";
  a.string("input", "tum_camera", tum);
  o.listing.tum_camera = tum.empty() ? std::nullopt : std::optional<std::string>(tum);
  a.string("input", "calibration", calib);
  o.listing.calibration = calib.empty() ? std::nullopt : std::optional<std::filesystem::path>(calib);
  double rate = o.rate_hz.value_or(0.0);
  a.number("input", "rate_hz", rate);
  if (rate < 0.0 || !std::isfinite(rate)) a.fail("input.rate_hz", "must be >= 0 (0 = from the recording)");
  o.rate_hz = rate > 0.0 ? std::optional<double>(rate) : std::nullopt;
  a.number("input", "max_difference", o.listing.max_difference);
  a.boolean("input", "allow_gaps", o.listing.allow_gaps);
  std::string policy = o.on_bad_frame == BadFramePolicy::kSkip ? "skip" : "error";
  a.string("input", "on_bad_frame", policy);
  if (policy == "skip") {
    o.on_bad_frame = BadFramePolicy::kSkip;
  } else if (policy == "error") {
    o.on_bad_frame = BadFramePolicy::kError;
  } else {
    a.fail("input.on_bad_frame", "'" + policy + "'; expected \"error\" or \"skip\"");
  }
  a.number("input", "max_frames", o.max_frames);
  a.number("world", "floor_max_depth", o.floor_max_depth);
  a.number("world", "floor_tolerance", o.floor_tolerance);
  a.number("world", "floor_max_tilt_deg", o.floor_max_tilt_deg);
  a.number("pipeline", "min_depth", o.min_depth);
  a.number("pipeline", "max_depth", o.max_depth);
  a.number("pipeline", "map_max_range", o.map_max_range);
  std::string pipeline(rgbd_pipeline_name(o.pipeline));
  a.string("pipeline", "pipeline", pipeline);
  if (pipeline == "voxel") {
    o.pipeline = RgbdPipeline::kVoxel;
  } else if (pipeline == "lift") {
    o.pipeline = RgbdPipeline::kLift;
  } else {
    a.fail("pipeline.pipeline", "'" + pipeline + "'; expected \"voxel\" or \"lift\"");
  }
  a.boolean("pipeline", "map_updates", o.map_updates);
  double top = o.person_min_top ? static_cast<double>(*o.person_min_top) : -1.0;
  a.number("pipeline", "person_min_top", top);
  o.person_min_top = top >= 0.0 ? std::optional<float>(static_cast<float>(top)) : std::nullopt;
  a.boolean("pipeline", "split_people", o.split_people);
  a.boolean("pipeline", "split_by_tracks", o.split_by_tracks);
  a.boolean("pipeline", "border_persons", o.border_persons);
  a.number("pipeline", "warmup_s", o.warmup_s);
  a.boolean("pipeline", "motion_gating", o.motion_gating);
  a.boolean("pipeline", "appearance", o.appearance);
  a.number("pipeline", "appearance_weight", o.appearance_weight);
  a.number("pipeline", "appearance_max", o.appearance_max);
  std::string detector(rgbd_lift_detector_name(o.lift.detector));
  a.string("lift", "detector", detector);
  if (detector == "rgbd") {
    o.lift.detector = RgbdLiftDetector::kRgbd;
  } else if (detector == "hog") {
    o.lift.detector = RgbdLiftDetector::kHog;
  } else if (detector == "yolo") {
    o.lift.detector = RgbdLiftDetector::kYolo;
  } else if (detector == "boxes") {
    o.lift.detector = RgbdLiftDetector::kBoxes;
  } else {
    a.fail("lift.detector", "'" + detector + "'; expected \"rgbd\", \"hog\", \"yolo\" or \"boxes\"");
  }
  std::string boxes = o.lift.boxes.string(), model = o.lift.model.string();
  a.string("lift", "boxes", boxes);
  a.string("lift", "model", model);
  o.lift.boxes = boxes, o.lift.model = model;
  a.number("lift", "yolo_input", o.lift.yolo_input);
  a.number("lift", "hog_upscale", o.lift.hog_upscale);
  a.number("lift", "rgbd_min_score", o.lift.rgbd_min_score);
  a.number("lift", "min_score", o.lift.min_score);
  a.number("lift", "gate_probability", o.lift.gate_probability);
  a.number("lift", "max_distance", o.lift.max_distance);
  a.boolean("lift", "log_det_cost", o.lift.log_det_cost);
  a.number("lift", "min_separation", o.lift.min_separation);
  a.number("lift", "coast_seconds", o.lift.coast_seconds);
  a.number("lift", "lift_width_fraction", o.lift.lift_width_fraction);
  a.boolean("lift", "near_surface", o.lift.near_surface);
  std::string update(update_name(o.lift.appearance_update));
  a.string("lift", "appearance_update", update);
  if (update == "last") {
    o.lift.appearance_update = RgbdAppearanceUpdate::kLast;
  } else if (update == "mean") {
    o.lift.appearance_update = RgbdAppearanceUpdate::kMean;
  } else if (update == "ema") {
    o.lift.appearance_update = RgbdAppearanceUpdate::kEma;
  } else {
    a.fail("lift.appearance_update", "'" + update + "'; expected \"last\", \"mean\" or \"ema\"");
  }
  a.number("lift", "hog_window", o.lift.hog_window);
  a.boolean("output", "overlays", o.overlays);
  a.number("output", "montage_every", o.montage_every);
  a.boolean("output", "video", o.video);
  a.boolean("output", "flip_color_tx", o.flip_color_tx);
  a.check_unknown();
  try {
    o.validate();
  } catch (const InvalidArgument& e) {
    raise_invalid(source, ": ", e.what());
  }
  return o;
}

}  // namespace moth
