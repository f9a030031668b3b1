#pragma once
/// \file
/// The UAV study's four experiments on simulated stereo ("Vision Based Object Detection for UAV
/// Applications"; its text names no authors and no year; its latest cited access date is June
/// 2025; section 3, Table 1 and the RMSE figures), with moth's implementation of each of its
/// methods:
/// - Cluster: a point cloud from the disparity (every `cluster_pixel_stride`-th pixel), the
///   floor dropped by height (world z ≤ `cluster_floor_height`: the drone knows its altitude),
///   Euclidean clustering, one axis-aligned box per cluster;
/// - U-disparity: `UDisparityLifter::obstacles` on the whole disparity image;
/// - YOLO & U-disparity: `UDisparityLifter::lift` restricted to each simulated 2D box;
/// - YOLO-MAD: `MadLifter` (eqs. 1–2, n = 15) on each simulated 2D box, the 3D box the
///   axis-aligned extent of the pixels in S_MAD. That is all the study says of the box: the band
///   "indicate[s] the object's thickness" and its pixels "belong to the object"; it extends
///   nothing in depth by a class prior, so neither does this row.
/// Rows that are not the study's:
/// - YOLO-MAD with a floor cut (`mad_floor_cut`, on by default): before eqs. 1–2 the box's
///   pixels whose point lies at most `floor_height` above the floor (world z = 0; the drone
///   knows its height and attitude) are dropped, the same rule as the Cluster baseline's. Why:
///   eqs. 1–2 rest on the study's hypothesis that more than half of the box's pixels are the
///   object. In a tight box of a walking person the floor between and beside the legs (and the
///   far wall) is 20–60 % of the valid pixels, and the floor is a depth ramp from the feet to
///   the back wall, so it inflates the MAD, and the 15-MAD band (metres wide) keeps the floor
///   behind the person: the box grows by metres in depth (IoU 0.17 at n = 15). Without the floor
///   the hypothesis holds again on most frames. With `mad_ground_contact` (on by default) the
///   row's boxes then reach down to the floor when they end just above it: the cut took the
///   feet with the floor.
///   With `mad_near_surface` (on by default) the row then drops, within each box, the pixels
///   beyond the near surface (`near_surface_limit`, moth/sensor/near_surface.hpp: an Otsu split
///   of the box's depths that counts only when the far class lies beyond the near class's
///   median + n · MAD). Why: where the background between the legs and beside the arms is
///   about half of the box, the MAD spans the gap to the wall and the 15-MAD band keeps the
///   wall (on 8 % of the detected frames of seeds 20250601–03 the box reached the wall 5 m
///   behind the person: IoU below 0.06).
/// - YOLO-MAD with another n (`variant_n`, a sensitivity check; with the floor cut when that is
///   on), and the visible-surface bound (the box of the person's own pixels, from the label
///   image: what any method that boxes the seen surface can reach against a full-extent cuboid).
/// The 2D boxes come from `sim::SimulatedBoxDetector` (YOLOv8 figures, cited there); the
/// disparity from a `UavDisparitySource` (default: `sim::StereoCamera`'s noisy ground truth).
///
/// Exp. 1 (Table 1): per frame, each method's estimates (world-axis-aligned boxes of the points
/// it keeps) are compared with the person's ground-truth cuboid (full extent); the frame's IoU is
/// the best estimate's (the unlabelled methods give many boxes: the best one is taken, which
/// favours them), 0 when the method gives none. Mean over frames and seeds, 95 % CI half-width
/// 1.96 · s / √n over the frames (frames are correlated, so this understates the spread across
/// runs; the study does not say how its interval was formed). Time: each method's own work per
/// frame on this machine (one thread), without rendering and without the detector (the study's
/// times include YOLOv8 on a Jetson).
///
/// Exp. 2–4 (RMSE): the `BoxLiftPipeline` (lift + `KalmanFilter<ConstantVelocity<3>>` +
/// Hungarian per label) runs on every frame at 15 Hz; per frame and target, the nearest
/// confirmed track of the target's class within `rmse_gate` (horizontal distance), updated in
/// the frame or coasting on its prediction (the study scores "the predicted trajectory" of its
/// Kalman filter, whose tracks stay active between detections until deactivated), is compared
/// with the centre of the target's ground-truth cuboid; RMSE along world x (depth from the
/// drone), y (lateral) and in the horizontal plane, over the frames with such a track
/// (coverage: their share).
/// Part of `moth::tools`; the engine behind `moth-uav-study`.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "moth/core/image_view.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/segment/euclidean_clusterer.hpp"
#include "moth/sensor/mad_lifter.hpp"
#include "moth/sensor/u_disparity.hpp"
#include "moth/sim/detector_2d_model.hpp"
#include "moth/sim/random.hpp"
#include "moth/sim/stereo.hpp"
#include "moth/sim/world.hpp"
#include "moth/track/constant_velocity_tracker.hpp"

namespace moth {

/// What a disparity source gives per frame (left camera, `stereo`'s size).
struct UavStereoImages {
  Image<float> disparity;       ///< pixels, 0 = no measurement
  /// The actor id seen per pixel (`sim::StereoFrame::labels`); may be empty, which drops the
  /// visible-surface bound row of Table 1.
  Image<std::int32_t> labels;
};

/// A disparity source: the images of `scene` seen from `T_world_left` through `stereo`,
/// drawing noise from `rng`. The textured-stereo renderer with SGBM plugs in here.
using UavDisparitySource = std::function<UavStereoImages(
    const sim::Scene& scene, const Rigid3d& T_world_left, const sim::StereoParams& stereo,
    sim::Rng& rng)>;

/// `sim::StereoCamera`'s noisy ground-truth disparity (σ = `stereo.disparity_noise`).
[[nodiscard]] UavDisparitySource noisy_ground_truth_disparity();

/// The study's methods, in Table 1's order.
/// `kYoloMadFloorCut` is YOLO-MAD on the box's pixels above the floor (see the file comment),
/// `kYoloMadVariant` is YOLO-MAD with another n (`UavStudyOptions::variant_n`), and
/// `kVisibleSurface` the bound of any method that boxes the visible surface: the box of the
/// person's own pixels (from the labels), not a method of the study.
enum class UavMethod : std::uint8_t {
  kCluster,
  kUDisparity,
  kYoloUDisparity,
  kYoloMad,
  kYoloMadFloorCut,
  kYoloMadVariant,
  kVisibleSurface,
};

/// Table 1's name of `m`.
[[nodiscard]] const char* uav_method_name(UavMethod m);

/// What to run.
struct UavStudyOptions {
  int seeds = 3;                        ///< Runs of each experiment, in [1, 1000].
  std::uint64_t first_seed = 20250601;  ///< Seeds first_seed, first_seed + 1, ...
  /// Image scale of the ZED-2i-like camera (1 = 1280 × 720), in (0, 1].
  double image_scale = 1.0;
  /// Share of each experiment's duration simulated (from its start), in (0, 1].
  double duration_scale = 1.0;
  /// Exp. 1 evaluates every k-th frame, in [1, 100].
  int iou_frame_stride = 1;
  UavDisparitySource disparity = noisy_ground_truth_disparity();
  /// Named in the report's conditions.
  std::string disparity_name = "noisy ground-truth disparity (sim::StereoCamera, sigma 0.1 px)";
  sim::BoxDetectorModelParams detector;  ///< YOLOv8 figures (moth/sim/detector_2d_model.hpp).
  MadLifterParams mad;                   ///< n = 15 (the study's).
  UDisparityParams u_disparity = default_u_disparity();
  EuclideanClusterParams cluster{.tolerance = 0.15f, .min_points = 30, .max_points = 2200000};
  /// Point cloud from every k-th pixel at 1280 × 720 (scaled with `image_scale`, at least 1),
  /// in [1, 64].
  int cluster_pixel_stride = 4;
  /// n of the extra YOLO-MAD row (a sensitivity check, not the study's method); 0 = none.
  double variant_n = 3.0;
  double cluster_floor_height = 0.1;     ///< Points at most this high are floor, m.
  /// The YOLO-MAD floor-cut row (and its tracking rows; the variant row uses it too).
  bool mad_floor_cut = true;
  double mad_floor_height = 0.1;         ///< Floor cut of YOLO-MAD, m (the Cluster's value).
  /// Ground contact of the floor-cut rows' boxes (not the study's): a box whose lowest kept
  /// point is at most 2 · `mad_floor_height` above the floor reaches down to the floor (world
  /// z = 0). The cut dropped the person's lowest `mad_floor_height` together with the floor, and
  /// a person in these scenes stands on it, so the box gets back the height the cut took. A
  /// person seated or on stairs keeps the box of the seen points (its bottom is higher).
  bool mad_ground_contact = true;
  /// The near-surface cut of the floor-cut rows (not the study's; see the file comment).
  bool mad_near_surface = true;
  /// Height above the floor (m) up to which a floor-cut box's bottom counts as standing on it:
  /// 2 · `mad_floor_height`.
  [[nodiscard]] double ground_contact_reach() const noexcept { return 2.0 * mad_floor_height; }
  /// The tracker (per label is forced on). Coasting confirmed tracks are reported (the study's
  /// active tracks between detections); deletion after 15 misses (1 s at 15 Hz) as the default.
  ConstantVelocityTrackerParams tracker = default_tracker();
  double rmse_gate = 1.0;                ///< Track-to-truth gate, m, > 0.
  bool tracking = true;                  ///< Run Exp. 2–4 (false: Table 1 only).

  /// Throws `InvalidArgument` naming the first field out of range.
  void validate() const;
  /// The U-disparity parameters used: 0.5 px bins up to 128 px, obstacle cells of 0.3 m, the
  /// V-disparity floor line for a camera 0.5–3 m high.
  [[nodiscard]] static UDisparityParams default_u_disparity();
  /// `ConstantVelocityTrackerParams{}` with coasting confirmed tracks reported.
  [[nodiscard]] static ConstantVelocityTrackerParams default_tracker();
};

/// One row of Table 1.
struct UavIouRow {
  UavMethod method = UavMethod::kYoloMad;
  double n = 0.0;             ///< The MAD band of YOLO-MAD rows.
  double mean_iou = 0.0;
  double ci95 = 0.0;          ///< Half-width, 1.96 · s / √n.
  double ms_per_frame = 0.0;  ///< Mean of the method's own time, ms.
  int frames = 0;             ///< Frames evaluated.
  double found = 0.0;         ///< Share of frames with an estimate overlapping the truth.
};

/// One RMSE row.
struct UavRmseRow {
  int experiment = 2;      ///< 2, 3 or 4.
  UavMethod method = UavMethod::kYoloMad;
  int target = 0;          ///< 1-based target (person 1/2); 0 = all targets pooled.
  double rmse_x = 0.0;     ///< m, world x (depth from the drone).
  double rmse_y = 0.0;     ///< m, world y (lateral).
  double rmse_xy = 0.0;    ///< m, horizontal.
  double rmse_z = 0.0;     ///< m, height (not in the study).
  int samples = 0;
  double coverage = 0.0;   ///< Share of frames with a matched confirmed track.
};

/// The whole run.
struct UavStudyReport {
  double mad_n = 15.0;
  double variant_n = 0.0;
  bool mad_floor_cut = true;
  double mad_floor_height = 0.1;  ///< m
  bool mad_ground_contact = true;
  double ground_contact_reach = 0.2;  ///< m, `UavStudyOptions::ground_contact_reach()`
  bool mad_near_surface = true;
  std::vector<UavIouRow> table1;
  std::vector<UavRmseRow> rmse;
  int seeds = 0;
  double image_scale = 1.0;
  int width = 0, height = 0;
  double duration_scale = 1.0;
  std::string disparity_name;
  double seconds = 0.0;  ///< Wall time of the run, s.
};

/// Runs the four experiments (see the file comment). Throws `InvalidArgument` for invalid
/// options.
[[nodiscard]] UavStudyReport run_uav_study(const UavStudyOptions& options);

/// The report as Markdown: Table 1 and the RMSE rows beside the study's, with the conditions.
[[nodiscard]] std::string uav_study_markdown(const UavStudyReport& report);

/// The study's Table 1 and RMSE figures.
struct UavStudyPaperRow {
  UavMethod method;
  double mean_iou, ci95, ms_per_frame;
};
inline constexpr UavStudyPaperRow kUavStudyTable1[] = {
    {UavMethod::kCluster, 0.421, 0.018, 29.2},
    {UavMethod::kUDisparity, 0.249, 0.012, 5.0},
    {UavMethod::kYoloUDisparity, 0.390, 0.016, 39.0},
    {UavMethod::kYoloMad, 0.498, 0.005, 43.4},
};
inline constexpr double kUavStudyPersonRmseMad = 0.21;       ///< Exp. 2, YOLO-MAD, m.
inline constexpr double kUavStudyPersonRmseYoloU = 0.26;     ///< Exp. 2, YOLO & U-disparity, m.
inline constexpr double kUavStudyTwoPeopleRmseX = 0.2183;    ///< Exp. 3, along x, m.
inline constexpr double kUavStudyTwoPeopleRmseY = 0.1917;    ///< Exp. 3, along y, m.
inline constexpr double kUavStudyDroneRmse = 0.37;           ///< Exp. 4, YOLO-MAD, m.

}  // namespace moth
