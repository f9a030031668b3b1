#pragma once
/// \file
/// The engine of `moth-rgbd`: one of two depth pipelines over a whole RGB-D recording in the
/// rgbd-lab or TUM RGB-D layout (moth/io/rgbd_layouts.hpp), with any number of frames:
/// - `RgbdPipeline::kVoxel` (default): the HMD study's voxel pipeline (`VoxelMotionPipeline`
///   with the `presets::rgbd_z_depth` preset; Bösing, Puljiz & Hein, "MOTH: Moving Object
///   Tracking via Head-Mounted Displays", VAM-HRI 2023);
/// - `RgbdPipeline::kLift`: the UAV study's lifting pipeline (`BoxLiftPipeline`; "Vision Based
///   Object Detection for UAV Applications", its text names no authors and no year, sections
///   2.3–2.4) on an RGB-D camera: people boxes on the colour image (`RgbdLiftDetector`), each
///   mapped into the depth image through the calibration's extrinsics at the depth of the
///   person in it (first at 2.5 m, then at the median depth of the box's torso region: the
///   middle third of its width, 20–60 % of its height), lifted by YOLO-MAD (eqs. 1–2, n = 15) on
///   the depth image, one detection kept of people lifted closer than `min_separation` on the
///   floor, tracked in 3D in the world frame (constant-velocity Kalman filter, Hungarian
///   assignment per label, χ² and distance gates, pairs priced by the negative log-likelihood:
///   `make_box_lift_tracker`), with the
///   humanoid study's HOG + Hellinger appearance when `appearance` is on. Rows are written for
///   confirmed tracks updated in that frame, at the lift's position (per-axis median of the
///   kept points); `tracks_mot.txt` holds their colour-image boxes (MOTChallenge 2D format,
///   moth/tools/recording_output.hpp).
///
/// World frame (z up, as the pipeline needs). The floor is estimated in the first frame that
/// decodes: its points within `floor_max_depth` in the camera's optical frame, a RANSAC plane
/// (`RansacGroundPlane`) whose normal lies within `floor_max_tilt_deg` of the camera's "up" (−y)
/// and at least 0.2 m below the camera; while many points lie clearly below the winner (a desk
/// top won), it is refitted on them, so the lowest large horizontal plane wins. A person in that
/// frame does not matter (the floor is still the largest plane; the map learns the room as the
/// person leaves). Then world z = the floor normal, world x = the optical axis projected onto the
/// floor, y = z × x, origin on the floor below the camera, so the floor is z = 0 and the camera
/// sits at (0, 0, h). Without poses the camera is taken to be static. With TUM poses
/// (`groundtruth.txt`), frame i's pose is T_world_floor · T_mocap_cam0⁻¹ · T_mocap_cam_i: the
/// same floor frame at the first camera, moved as the poses say (the mocap frame's own axes
/// need not be z-up).
///
/// Outputs under `out_dir` (created): `tracks.csv` and `tracks_sensor.csv`
/// (`frame,time,track_id,label,x,y,z`; world frame, and the depth camera's optical frame: x
/// right, y down, z forward; metres; time in seconds: the recording's own timestamps (TUM), or
/// frame / rate; z is the centre of the track's box, the floor (0) when it has none), written and
/// flushed frame by frame so that what was written before an error stays valid; `overlay/%06d.png`
/// (colour image, or the colourised depth when there is none, with dynamic voxels and track boxes);
/// `montage.png`; `bev.png` (bird's-eye view: axes in metres, a 1 m scale bar, legend, the sensor's
/// position and path); `overlay.mp4` through `cv::VideoWriter` when OpenCV has a video backend (the
/// report says when not); the voxel pipeline also writes `clusters_sensor.csv`, the lift pipeline
/// `tracks_mot.txt` and `detections_sensor.csv`
/// (`frame,time,box,score,x1,y1,x2,y2,lifted,x,y,z,track_id,track_status`: every colour box of the
/// frame, its colour pixels, lifted = 1 when it became a detection (0: not lifted, or dropped by
/// `min_separation`), then its lift in the depth camera frame, m (NaN when none), and the live
/// track it went to with its status after the frame, or −1 and `none`) (and its overlays show the
/// detector's colour boxes, grey, and the tracks' boxes with ids). Part of the OpenCV build of
/// `moth::tools` (`moth_tools_opencv`).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "moth/core/track.hpp"
#include "moth/io/rgbd_layouts.hpp"
#include "moth/tools/recording_output.hpp"  // OutputError, BadFramePolicy

namespace moth {

/// The depth pipeline `run_rgbd_tool` runs (see the file comment).
enum class RgbdPipeline {
  kVoxel,  ///< the HMD study's voxel pipeline
  kLift,   ///< people boxes on colour, lifted by YOLO-MAD on depth, tracked in 3D
};

/// The people detector of the lift pipeline.
enum class RgbdLiftDetector {
  /// The ground-based RGB-D detector of Munaro & Menegatti (Autonomous Robots 2014;
  /// `GroundHogPeopleDetector`): clusters of person height on the depth cloud, one HOG window
  /// each on the colour image.
  kRgbd,
  kHog,    ///< OpenCV's HOG + linear SVM on the colour image alone (Dalal & Triggs 2005)
  kYolo,   ///< a user's YOLOv5/v8 ONNX model through OpenCV DNN (COCO persons; moth ships none)
  kBoxes,  ///< colour-image boxes from a file (moth/io/boxes_2d.hpp; frame = the frame number)
};

/// How a track's appearance descriptor follows its detections (`AppearanceUpdateRule`).
enum class RgbdAppearanceUpdate { kLast, kMean, kEma };

/// The lift pipeline's options (`[lift]` in the config).
struct RgbdLiftOptions {
  RgbdLiftDetector detector = RgbdLiftDetector::kRgbd;
  std::filesystem::path boxes;      ///< the boxes file of `kBoxes`
  std::filesystem::path model;      ///< the ONNX file of `kYolo`
  int yolo_input = 640;             ///< the model's square input, px, in [32, 4096]
  double hog_upscale = 1.0;         ///< `kHog`: image magnification, in [1, 4] (2 finds 64 px people)
  /// `kRgbd`: SVM margin a window needs, finite. −1, not the SVM's own boundary 0: each window
  /// is one the depth already holds a person-height object standing on the floor in, at the
  /// scale and place the depth gives (not one of the ~10⁴ windows of a sliding search), so the
  /// prior odds of a person are far higher and the decision threshold lower. On rgbd-lab 0
  /// passed 88 of the 258 candidates on people; −1 passes 177 of them and 7 of 1688 others
  /// (both halves of the recording chose −1 among 0, −0.5, −0.75, −1, −1.25 with no false
  /// track); PCL's five_people.pcd's two non-person candidates score −1.7 and −2.1.
  double rgbd_min_score = -1.0;
  /// Boxes scoring below this are not lifted (the detector's own scale); −∞: all.
  double min_score = -std::numeric_limits<double>::infinity();
  double gate_probability = 0.999;  ///< χ² gate of the position cost, in (0, 1) (library default)
  /// Distance gate, m, > 0. 1.2, not the library's 0.8: the lift's detector misses a person in
  /// about a third of the frames they are in view, so a track often waits two or three frames
  /// for its next detection, and a walking person (rgbd-lab: about 0.2 m a frame at the assumed
  /// 10 Hz) plus the lift's 0.1 m error is then past 0.8 m (of 0.8, 1.0, 1.2 and 1.5 only 1.2
  /// gave no false track on either half of rgbd-lab).
  double max_distance = 1.2;
  /// Price track–detection pairs by the negative log-likelihood, `yᵀ S⁻¹ y + ln det S`
  /// (`ConstantVelocityTrackerParams::add_log_det`), not `yᵀ S⁻¹ y` alone. true: a tentative
  /// track (its velocity unknown) or one coasting through misses has a wide prediction and took
  /// detections from the well-predicted track of the person they were on (rgbd-lab, with
  /// `min_separation`: identity switches 9 → 6 on the full run; each half alone, false gives 0 /
  /// 10, true 0 / 6, no false track either way).
  bool log_det_cost = true;
  /// Lifted people closer than this on the floor, m, in [0, 100], are one person: only the
  /// higher-scoring box's detection is kept (`BoxLiftParams::min_separation`; 0: off). 0.4: two
  /// adults side by side stand about a shoulder breadth apart (bideltoid breadth ≈ 0.40–0.46 m
  /// in anthropometric surveys), PCL's people detector merges clusters whose centres are closer
  /// than 0.4 m on the floor (`HeadBasedSubclustering::mergeClustersCloseInFloorCoordinates`),
  /// while the RGB-D detector's head-based sub-clustering often boxes one person twice (head and
  /// shoulder, their lifts 0.03–0.4 m apart on rgbd-lab; two people's lifts were never closer
  /// than 0.56 m there). Not chosen on the recording; there each half alone gives no false
  /// track, 22 → 0 unmatched track rows and 21 → 9 switches on the full run (with
  /// `log_det_cost`: 6).
  double min_separation = 0.4;
  /// A confirmed track missed by the detector stays reported this long, s, in [0, 10], at its
  /// filter's predicted position (0: only frames with a detection).
  double coast_seconds = 0.0;
  /// The part of each colour box's width, about its centre, mapped into the depth image and
  /// lifted, in (0, 1]. 0.5: the RGB-D and HOG detectors' boxes are half the person's height
  /// wide (the HOG window's 1 : 2), a standing adult's shoulders about a quarter of the height
  /// (biacromial breadth ≈ 0.23 × stature in anthropometric surveys), so the middle half is the
  /// body and the outer quarters mostly the floor and wall beside it, which MAD's band keeps
  /// once they are near half the box (the median then lands on them). A tight YOLO box's
  /// middle half is the body too.
  double lift_width_fraction = 0.5;
  /// Drop each box's depths beyond its near surface before the MAD lift
  /// (`MadLifterParams::near_surface`).
  bool near_surface = false;
  /// With `appearance`: the track descriptor's update (EMA with α = 0.5 by default) and the
  /// HOG window width, px (32 or 64, height twice that).
  RgbdAppearanceUpdate appearance_update = RgbdAppearanceUpdate::kEma;
  int hog_window = 32;
};

/// Everything `run_rgbd_tool` does; each field is one key of the TOML config (see
/// `rgbd_config_toml`), where each default's source is stated.
struct RgbdToolOptions {
  std::filesystem::path data_dir;  ///< the recording
  std::filesystem::path out_dir = "moth-rgbd-out";

  // [input]
  io::RgbdListingOptions listing;  ///< TUM camera, calibration file, tolerance, gaps
  /// Frame rate, Hz, > 0: time = frame / rate. Needed when the recording has no timestamps and
  /// its calibration states no rate (rgbd-lab); a TUM recording's timestamps win when unset.
  std::optional<double> rate_hz;
  BadFramePolicy on_bad_frame = BadFramePolicy::kError;
  std::int64_t max_frames = 0;  ///< process at most this many frames (0: all), ≥ 0

  // [world]
  double floor_max_depth = 5.0;  ///< m: floor points within this depth (z-depth noise grows as z²)
  double floor_tolerance = 0.03;  ///< m: plane inlier band (structured-light noise at 2–4 m: 1–3 cm)
  double floor_max_tilt_deg = 35.0;  ///< the floor normal's largest angle from the camera's up

  // [pipeline] (the rest: presets::rgbd_z_depth)
  RgbdPipeline pipeline = RgbdPipeline::kVoxel;
  float min_depth = 0.4f;      ///< m (preset: below structured-light working range)
  float max_depth = 8.0f;      ///< m (preset)
  float map_max_range = 6.0f;  ///< m: farther endpoints only clear their beams (preset)
  bool map_updates = true;     ///< commit each frame into the map (see VoxelMotionPipeline)
  /// A person cluster's top must reach this height above the floor, m; unset: the library's
  /// `indoor_hri_classes()` (0.9 m).
  std::optional<float> person_min_top;
  /// Split clusters that hold several people side by side at their floor-plane modes
  /// (`FloorSplitClusterer`, moth/segment/floor_split_clusterer.hpp).
  bool split_people = true;
  /// Also split clusters that hold the predicted positions of two or more tracks between them
  /// (`VoxelMotionParams::split_by_tracks`).
  bool split_by_tracks = false;
  /// Clusters cut off by the image border are classified with `indoor_hri_border_classes()`
  /// first (people entering the view; see moth/classify/size_ratio_classifier.hpp).
  bool border_persons = true;
  /// s, ≥ 0: frames taken within this time of the first only build the map; tracks start after
  /// it. In the first frames the map has seen each voxel free once or twice, so flickering
  /// pixels (a structured-light sensor's outermost valid columns) look like motion.
  double warmup_s = 0.25;
  /// Price (track, detection) pairs by the Mahalanobis distance to the track's prediction
  /// (true, the library's tracker), or by plain distance to it (false: for comparison).
  bool motion_gating = true;
  /// Add the Hellinger distance between HOG descriptors of the colour image (each detection's
  /// points projected into it; the humanoid study's affinity) to the association cost, with
  /// this weight (χ² units per unit of distance, ≥ 0) and gate (in (0, 1]). Needs colour images.
  bool appearance = false;
  double appearance_weight = 10.0;
  double appearance_max = 0.9;

  // [lift]
  RgbdLiftOptions lift;

  // [output]
  bool overlays = true;      ///< overlay/%06d.png per frame
  int montage_every = 9;     ///< montage tile every this many processed frames, ≥ 1
  bool video = true;         ///< overlay.mp4 (when a backend exists)
  /// rgbd-lab's published t_x has the wrong sign (data README: colour silhouettes land 7–15 px
  /// left of the depth ones); true flips it. The voxel pipeline uses the extrinsics for drawing
  /// and appearance only, the lift pipeline also to map its colour boxes into the depth image.
  bool flip_color_tx = false;

  /// Throws `InvalidArgument` naming the first bad field.
  void validate() const;
};

/// Progress of a run, reported after every frame.
struct RgbdProgress {
  std::int64_t done = 0;   ///< frames handled (processed or skipped)
  std::int64_t total = 0;  ///< frames listed
  double seconds = 0.0;    ///< wall time so far
};

/// One confirmed track over the whole run.
struct RgbdTrackSummary {
  TrackId id = kNoTrack;
  std::string label;
  std::int64_t first_frame = 0, last_frame = 0;
  std::int64_t reported = 0;  ///< frames in which it was reported
  double moved = 0.0;         ///< largest distance from its first position, m (ground plane)
};

/// A frame left out (listing or decoding) and why.
struct RgbdSkip {
  std::int64_t frame = 0;
  std::string file;
  std::string reason;
};

/// What a run did.
struct RgbdToolReport {
  io::RgbdLayout layout = io::RgbdLayout::kRgbdLab;
  std::int64_t frames_listed = 0;     ///< frames in the recording (after listing skips)
  std::int64_t frames_processed = 0;  ///< frames through the pipeline
  std::vector<RgbdSkip> skipped;      ///< listing and decoding skips
  std::int64_t csv_rows = 0;          ///< rows of tracks.csv (= rows of tracks_sensor.csv)
  std::int64_t floor_frame = 0;       ///< frame the floor came from
  std::int64_t first_frame = 0;       ///< frame number of the first frame processed
  std::int64_t last_frame = -1;       ///< ... and of the last (-1: none)
  double camera_height = 0.0;         ///< m above the floor, at the floor frame
  double camera_pitch_deg = 0.0;      ///< optical axis below the horizontal, degrees
  double time_source_rate = 0.0;      ///< Hz used for time = frame / rate (0: timestamps)
  std::vector<RgbdTrackSummary> tracks;
  RgbdPipeline pipeline = RgbdPipeline::kVoxel;
  std::int64_t boxes = 0;              ///< lift: the detector's colour boxes, all frames
  std::int64_t lifted = 0;             ///< lift: of those, lifted to 3D
  std::int64_t detector_candidates = 0;  ///< lift, RGB-D detector: depth candidates before HOG
  double detector_seconds = 0.0;       ///< lift: the colour detector's share of `pipeline_seconds`
  double appearance_seconds = 0.0;     ///< HOG descriptors' share of `pipeline_seconds` (lift)
  double pipeline_seconds = 0.0;  ///< summed `step` time
  double total_seconds = 0.0;     ///< wall time, I/O and drawing included
  bool video_written = false;
  std::string video_note;         ///< why no video, when none
  std::vector<std::filesystem::path> files;  ///< outputs written
};

/// The config and command-line name of `p` ("voxel", "lift"), and of `d` ("rgbd", "hog",
/// "yolo", "boxes").
[[nodiscard]] std::string_view rgbd_pipeline_name(RgbdPipeline p) noexcept;
[[nodiscard]] std::string_view rgbd_lift_detector_name(RgbdLiftDetector d) noexcept;

/// Runs the pipeline over the recording (see the file comment). Throws `InvalidArgument` for
/// invalid options or a bad recording (naming the file and the reason), `OutputError` when an
/// output cannot be written. `progress`, when set, is called after every frame.
RgbdToolReport run_rgbd_tool(const RgbdToolOptions& options,
                             const std::function<void(const RgbdProgress&)>& progress = {});

/// A complete, commented TOML config holding `options` (every key, with its meaning, unit and
/// the source of its default). `data_dir` and `out_dir` are left out: they come from the
/// command line.
[[nodiscard]] std::string rgbd_config_toml(const RgbdToolOptions& options = {});

/// `options` with the keys of the TOML text `toml` applied (`source` names it in errors).
/// Throws `InvalidArgument` "<source>: <reason>" for a TOML syntax error, an unknown table or
/// key, a value of the wrong type, or a value out of range (after `validate`).
[[nodiscard]] RgbdToolOptions apply_rgbd_config(RgbdToolOptions options, std::string_view toml,
                                                const std::string& source);

}  // namespace moth
