// moth-rgbd's lift pipeline (see moth/tools/rgbd_recording.hpp): people boxes on the colour
// images, mapped into the depth images, lifted by YOLO-MAD and tracked in 3D.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "drawing.hpp"
#include "rgbd_common.hpp"
#include "track_output.hpp"
#include "moth/appearance.hpp"
#include "moth/associate/appearance_cost.hpp"
#include "moth/core/error.hpp"
#include "moth/io/boxes_2d.hpp"
#include "moth/io/class_names.hpp"
#include "moth/opencv/ground_hog_people_detector.hpp"
#include "moth/opencv/hog_descriptor.hpp"
#include "moth/opencv/hog_people_detector.hpp"
#include "moth/opencv/image_view.hpp"
#include "moth/opencv/yolo_detector.hpp"
#include "moth/pipeline/box_lift_pipeline.hpp"
#include "moth/sensor/mad_lifter.hpp"
#include "moth/sensor/recorded_detector.hpp"
#include "moth/track/appearance_measurer.hpp"

namespace moth::rgbd_detail {
namespace {

/// One frame as the colour detectors see it.
struct RgbdImages {
  const cv::Mat* colour = nullptr;  ///< BGR, colour camera; may be empty
  const cv::Mat* depth = nullptr;   ///< CV_16UC1, depth camera
};

/// Maps a colour-image box into the depth image. A pixel's position in the other camera depends
/// on its depth (rgbd-lab's cameras are 2.6 cm apart: about 15 px of parallax at 1 m, 5 px at
/// 3 m), so the box is mapped at the depth of the person in it: first at `kNominalDepth`, then
/// again at the median valid depth of the central part of that first depth box (the middle third
/// of its width, 20–60 % of its height: the torso of an upright person, little background). The
/// box's corners are back-projected at that depth in the colour camera, moved into the depth
/// camera (p_depth = T_color_depth⁻¹ p_colour) and projected; the depth box is their bounding box.
class ColourToDepth {
 public:
  /// `width_fraction`: the part of the box's width, about its centre, that is mapped (and so
  /// lifted), in (0, 1].
  ColourToDepth(const io::RgbdCalibration& c, const Rigid3d& T_color_depth, double width_fraction = 1.0)
      : depth_K_(intrinsic_matrix(c.depth)), color_K_(intrinsic_matrix(c.color)), Kc_inv_(color_K_.inverse()),
        T_color_depth_(T_color_depth), T_depth_color_(T_color_depth.inverse()), unit_(c.depth_unit_m),
        width_fraction_(width_fraction) {}

  [[nodiscard]] Box2 map(const Box2& colour_box, const cv::Mat& depth) const {
    const double cx = 0.5 * (colour_box.min.x() + colour_box.max.x());
    const double hw = 0.5 * width_fraction_ * (colour_box.max.x() - colour_box.min.x());
    const Box2 body = Box2::from_corners(cx - hw, colour_box.min.y(), cx + hw, colour_box.max.y());
    Box2 box = map_at(body, kNominalDepth);
    if (const std::optional<double> z = torso_depth(box, depth)) box = map_at(body, *z);
    return box;
  }

  /// A depth-camera point (m) in colour pixels, or nullopt behind the colour camera.
  [[nodiscard]] std::optional<cv::Point2f> to_colour(const Eigen::Vector3d& p_depth) const {
    const Eigen::Vector3d p = T_color_depth_ * p_depth;
    if (!(p.z() > 0.05)) return std::nullopt;
    const Eigen::Vector3d q = color_K_ * (p / p.z());
    return cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y()));
  }

  [[nodiscard]] const Eigen::Matrix3d& depth_K() const noexcept { return depth_K_; }
  [[nodiscard]] double depth_unit() const noexcept { return unit_; }

 private:
  static constexpr double kNominalDepth = 2.5;  // m, mid-range of an indoor RGB-D camera

  Box2 map_at(const Box2& b, double z) const {
    double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d pix((i & 1) ? b.max.x() : b.min.x(), (i & 2) ? b.max.y() : b.min.y(), 1.0);
      const Eigen::Vector3d p_depth = T_depth_color_ * (z * (Kc_inv_ * pix));
      const Eigen::Vector3d q = depth_K_ * (p_depth / p_depth.z());
      u0 = std::min(u0, q.x()), u1 = std::max(u1, q.x());
      v0 = std::min(v0, q.y()), v1 = std::max(v1, q.y());
    }
    return Box2::from_corners(u0, v0, u1, v1);
  }

  std::optional<double> torso_depth(const Box2& b, const cv::Mat& depth) const {
    const double w = b.max.x() - b.min.x(), h = b.max.y() - b.min.y();
    const PixelRect r = clip_box(
        Box2::from_corners(b.min.x() + w / 3.0, b.min.y() + 0.2 * h, b.max.x() - w / 3.0, b.min.y() + 0.6 * h),
        depth.cols, depth.rows);
    std::vector<float> z;
    for (int v = r.v0; v <= r.v1; ++v) {
      const auto* row = depth.ptr<std::uint16_t>(v);
      for (int u = r.u0; u <= r.u1; ++u) {
        if (row[u] != 0) z.push_back(static_cast<float>(row[u] * unit_));
      }
    }
    if (z.size() < 10) return std::nullopt;
    std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
    return z[z.size() / 2];
  }

  Eigen::Matrix3d depth_K_, color_K_, Kc_inv_;
  Rigid3d T_color_depth_, T_depth_color_;
  double unit_ = 0.001;
  double width_fraction_ = 1.0;
};

/// The colour detector chosen at run time (`RgbdLiftDetector`): colour-image boxes.
class ColourDetector {
 public:
  ColourDetector(const RgbdLiftOptions& o, const ColourToDepth& mapper) : mapper_(mapper) {
    switch (o.detector) {
      case RgbdLiftDetector::kBoxes:
        recorded_.emplace(io::read_boxes_2d(o.boxes));
        break;
      case RgbdLiftDetector::kHog: {
        HogPeopleParams hp;
        hp.upscale = o.hog_upscale;
        hog_.emplace(hp);
        break;
      }
      case RgbdLiftDetector::kYolo: {
        YoloDetectorParams yp;
        yp.input_width = yp.input_height = o.yolo_input;
        yp.decode.keep_classes = {0};  // COCO person, = moth::classes::kPerson
        yolo_.emplace(o.model.string(), yp);
        break;
      }
      case RgbdLiftDetector::kRgbd: {
        GroundHogPeopleParams gp;
        gp.min_score = o.rgbd_min_score;
        ground_hog_.emplace(gp);
        break;
      }
    }
  }

  std::vector<Detection2D> detect(const RgbdImages& f, std::int64_t frame) {
    if (recorded_) return recorded_->detect(*f.colour, frame);
    if (f.colour->empty()) return {};  // no (decodable) colour image: nothing to detect on
    if (hog_) return hog_->detect(*f.colour, frame);
    if (yolo_) return yolo_->detect(*f.colour, frame);
    // The ground-based RGB-D detector: the depth image back-projected with the depth
    // intrinsics (depth camera frame), candidate windows projected into the colour image.
    const Eigen::Matrix3d& K = mapper_.depth_K();
    cloud_.clear();
    for (int v = 0; v < f.depth->rows; ++v) {
      const auto* row = f.depth->ptr<std::uint16_t>(v);
      for (int u = 0; u < f.depth->cols; ++u) {
        if (row[u] == 0) continue;
        const double z = row[u] * mapper_.depth_unit();
        cloud_.emplace_back(static_cast<float>((u - K(0, 2)) / K(0, 0) * z),
                            static_cast<float>((v - K(1, 2)) / K(1, 1) * z), static_cast<float>(z));
      }
    }
    const RgbdPeopleInput in{f.colour, &cloud_, [this](const Eigen::Vector3f& p) -> std::optional<Eigen::Vector2d> {
                               const auto px = mapper_.to_colour(p.cast<double>());
                               if (!px) return std::nullopt;
                               return Eigen::Vector2d(px->x, px->y);
                             }};
    std::vector<Detection2D> out = ground_hog_->detect(in, frame);
    candidates_ += static_cast<std::int64_t>(ground_hog_->last_candidates().candidates.size());
    return out;
  }

  /// Depth-stage candidates of the RGB-D detector so far (before its HOG check).
  [[nodiscard]] std::int64_t candidates() const noexcept { return candidates_; }

 private:
  ColourToDepth mapper_;
  std::optional<RecordedDetector> recorded_;
  std::optional<HogPeopleDetector> hog_;
  std::optional<YoloDetector> yolo_;
  std::optional<GroundHogPeopleDetector> ground_hog_;
  Cloud3f cloud_;
  std::int64_t candidates_ = 0;
};

/// A `Detector2D` over `RgbdImages`: the colour detector's boxes mapped into the depth image
/// (the pipeline lifts those); keeps the colour boxes of the last frame (drawing, MOT output)
/// and, with a describer, each colour box's HOG descriptor (BoxLiftPipeline puts it on the
/// box's detection through `appearance`).
class ColourBoxesInDepth {
 public:
  ColourBoxesInDepth(ColourDetector detector, ColourToDepth mapper, std::optional<HogAppearance> describer)
      : detector_(std::move(detector)), mapper_(std::move(mapper)), describer_(std::move(describer)) {}

  std::vector<Detection2D> detect(const RgbdImages& f, std::int64_t frame) {
    const auto start = std::chrono::steady_clock::now();
    colour_boxes_ = detector_.detect(f, frame);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    descriptors_.clear();
    if (describer_ && !f.colour->empty()) {
      const auto hog_start = std::chrono::steady_clock::now();
      for (const Detection2D& d : colour_boxes_) descriptors_.push_back(describer_->describe(*f.colour, d.box));
      appearance_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - hog_start).count();
    }
    std::vector<Detection2D> out = colour_boxes_;
    for (Detection2D& d : out) d.box = mapper_.map(d.box, *f.depth);
    return out;
  }

  [[nodiscard]] ImageAppearance appearance(std::size_t b) const {
    ImageAppearance a;
    if (b < descriptors_.size()) a.descriptor = descriptors_[b];
    return a;
  }
  [[nodiscard]] const std::vector<Detection2D>& colour_boxes() const noexcept { return colour_boxes_; }
  [[nodiscard]] const ColourToDepth& mapper() const noexcept { return mapper_; }
  [[nodiscard]] const ColourDetector& colour_detector() const noexcept { return detector_; }
  [[nodiscard]] double detector_seconds() const noexcept { return seconds_; }
  [[nodiscard]] double appearance_seconds() const noexcept { return appearance_seconds_; }

 private:
  ColourDetector detector_;
  ColourToDepth mapper_;
  std::optional<HogAppearance> describer_;
  std::vector<Detection2D> colour_boxes_;
  std::vector<HistogramDescriptor> descriptors_;
  double seconds_ = 0.0, appearance_seconds_ = 0.0;
};

// The tracker with appearance: make_box_lift_tracker()'s filter, gates, lifecycle and label
// rule, plus weight × the Hellinger distance of HOG descriptors in the cost (the humanoid
// study's affinity, eqs. 3–4).
using AppearanceDetection = Detection<3, ImageAppearance>;
using AppearanceCostSum = SumCost<MahalanobisCost, EuclideanCost, AppearanceCost<>>;
using AppearanceTracker = Tracker<KalmanFilter<ConstantVelocity<3>>, AppearanceCostSum, HungarianAssociator,
                                  HitWindowLifecycle, AppearanceMeasurer<>, AppearanceDetection>;

AppearanceTracker make_appearance_tracker(const RgbdToolOptions& o, const ConstantVelocityTrackerParams& params) {
  ConstantVelocity<3>::Params cv;
  cv.acceleration_psd.setConstant(params.acceleration_psd);
  TrackerParams tp;
  tp.label_window = params.label_window;
  tp.per_label = true;
  const AppearanceCostSum cost(
      {1.0, 0.0, o.appearance_weight},
      MahalanobisCost({.gate_probability = params.gate_probability, .add_log_det = params.add_log_det}),
      EuclideanCost(params.max_distance), AppearanceCost<>({.max_distance = o.appearance_max, .missing_distance = 0.5}));
  const AppearanceUpdateRule rule = o.lift.appearance_update == RgbdAppearanceUpdate::kLast ? AppearanceUpdateRule::kLast
                                    : o.lift.appearance_update == RgbdAppearanceUpdate::kMean
                                        ? AppearanceUpdateRule::kMean
                                        : AppearanceUpdateRule::kEma;
  return AppearanceTracker(ConstantVelocity<3>(cv), cost, tp, {}, HitWindowLifecycle(params.lifecycle),
                           AppearanceMeasurer<>({.rule = rule, .ema_alpha = 0.5}));
}

cv::Rect to_rect(const Box2& b) {
  return {cvRound(b.min.x()), cvRound(b.min.y()), cvRound(b.max.x() - b.min.x()) + 1, cvRound(b.max.y() - b.min.y()) + 1};
}

// The lifted points' 3D box (camera frame) projected into the colour image, thin.
void draw_box3(cv::Mat& img, const Box3& box, const ColourToDepth& mapper, const cv::Scalar& colour) {
  std::vector<cv::Point2f> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    if (const auto px = mapper.to_colour(box.centre + s.cwiseProduct(box.size))) corners.push_back(*px);
  }
  if (corners.size() < 8) return;
  std::vector<cv::Point2f> hull;
  cv::convexHull(corners, hull);
  std::vector<cv::Point> poly;
  for (const auto& p : hull) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::polylines(img, poly, true, colour, 1);
}

// `detections_sensor.csv` (see moth/tools/rgbd_recording.hpp): one row per colour box.
constexpr std::string_view kDetectionCsvHeader =
    "frame,time,box,score,x1,y1,x2,y2,lifted,x,y,z,track_id,track_status\n";

template <class Frame, class TrackT>
std::string detection_rows(std::int64_t frame, double time, const Frame& out, const std::vector<Detection2D>& colour_boxes,
                           const std::vector<TrackT>& live) {
  std::string rows;
  char line[320];
  for (std::size_t b = 0; b < colour_boxes.size(); ++b) {
    const Box2& box = colour_boxes[b].box;
    const int di = b < out.box_detection.size() ? out.box_detection[b] : -1;
    Eigen::Vector3d p = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    long long id = -1;
    std::string_view status = "none";
    if (di >= 0) {
      p = out.lifts[static_cast<std::size_t>(di)].position;
      for (const TrackT& t : live) {
        if (t.detection_index == di) id = static_cast<long long>(t.id), status = to_string(t.status);
      }
    }
    std::snprintf(line, sizeof line, "%lld,%.6f,%zu,%.4f,%.1f,%.1f,%.1f,%.1f,%d,%.4f,%.4f,%.4f,%lld,%.*s\n",
                  static_cast<long long>(frame), time, b, colour_boxes[b].score, box.min.x(), box.min.y(), box.max.x(),
                  box.max.y(), di >= 0 ? 1 : 0, p.x(), p.y(), p.z(), id, static_cast<int>(status.size()), status.data());
    rows += line;
  }
  return rows;
}

template <class Pipeline>
RgbdToolReport track(Pipeline pipeline, FrameReader& frames, const RgbdToolOptions& o, RgbdToolReport& report,
                     const std::function<void(const RgbdProgress&)>& progress) {
  const io::RgbdRecording& rec = frames.recording();
  output::create_directories(o.out_dir);
  CsvTableWriter world_csv(o.out_dir / "tracks.csv"), sensor_csv(o.out_dir / "tracks_sensor.csv");
  CsvTableWriter mot(o.out_dir / kMotTableName, "");
  CsvTableWriter detection_csv(o.out_dir / "detections_sensor.csv", kDetectionCsvHeader);
  report.files.push_back(o.out_dir / "tracks.csv");
  report.files.push_back(o.out_dir / "tracks_sensor.csv");
  report.files.push_back(o.out_dir / kMotTableName);
  report.files.push_back(o.out_dir / "detections_sensor.csv");
  Pictures pictures(o, frames.rate());
  const double max_depth_units = o.max_depth / rec.calibration.depth_unit_m;
  std::map<TrackId, RgbdTrackSummary> summaries;
  std::map<TrackId, Eigen::Vector2d> starts;
  const Eigen::Matrix3d& K = pipeline.detector().mapper().depth_K();
  const auto in_view = [&](const Eigen::Vector3d& p) {
    if (!(p.z() > o.min_depth)) return false;
    const Eigen::Vector3d q = K * (p / p.z());
    return q.x() >= 0.0 && q.y() >= 0.0 && q.x() < rec.calibration.depth.width && q.y() < rec.calibration.depth.height;
  };
  // Coasting frames a track stays reported: the coast time at the frame rate (rounded down).
  const int coast_misses = static_cast<int>(std::floor(o.lift.coast_seconds * frames.rate() + 1e-9));

  for (std::int64_t k = 0; k < frames.limit(); ++k) {
    const std::optional<LoadedFrame> loaded = frames.read(k);
    if (!loaded) {
      frames.progress(k, progress);
      continue;
    }
    const std::int64_t index = loaded->entry->index;
    const RgbdImages images{&loaded->colour, &loaded->depth};
    const auto range = DepthOrDisparity::depth(image_view<std::uint16_t>(loaded->depth), rec.calibration.depth_unit_m);
    const auto s0 = std::chrono::steady_clock::now();
    const auto& out = pipeline.step(images, range, loaded->T_world_camera, Timestamp::from_seconds(loaded->t), index);
    report.pipeline_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    if (report.frames_processed == 0) report.first_frame = index;
    report.last_frame = index;
    ++report.frames_processed;
    report.boxes += static_cast<std::int64_t>(out.boxes.size());
    report.lifted += static_cast<std::int64_t>(out.detections.size());
    const std::vector<Detection2D>& colour_boxes = pipeline.detector().colour_boxes();

    // Detection → its box, for the MOT rows and the drawing.
    std::vector<int> detection_box(out.detections.size(), -1);
    for (std::size_t b = 0; b < out.box_detection.size(); ++b) {
      if (out.box_detection[b] >= 0) detection_box[static_cast<std::size_t>(out.box_detection[b])] = static_cast<int>(b);
    }
    cv::Mat img;
    if (pictures.wanted()) {
      img = loaded->colour.empty() ? draw::colourise_depth(loaded->depth, max_depth_units) : loaded->colour.clone();
      for (const Detection2D& d : colour_boxes) cv::rectangle(img, to_rect(d.box), cv::Scalar(160, 160, 160), 1);
    }
    std::string world_rows, sensor_rows, mot_rows;
    int confirmed = 0;
    for (const auto& trk : out.tracks) {
      // A confirmed track hit this frame is reported at its lift; one coasting for at most
      // `coast_misses` frames at its filter's predicted position (no box, no MOT row).
      const bool hit = trk.status == TrackStatus::kConfirmed && trk.detection_index >= 0;
      const bool coast = trk.status == TrackStatus::kCoasting && trk.misses <= coast_misses;
      if (!hit && !coast) continue;
      const auto di = static_cast<std::size_t>(std::max(0, trk.detection_index));
      const Eigen::Vector3d p_world = hit ? Eigen::Vector3d(loaded->T_world_camera * out.lifts[di].position)
                                          : Eigen::Vector3d(trk.state.template head<3>());
      const Eigen::Vector3d p_sensor = hit ? out.lifts[di].position : Eigen::Vector3d(loaded->T_world_camera.inverse() * p_world);
      // A coasting track is reported only while its predicted position is in the depth
      // camera's view (a person walking out of the image is gone, not missed).
      if (!hit && !in_view(p_sensor)) continue;
      const std::string_view label = io::class_name(trk.label);
      world_rows += track_csv_row(index, loaded->csv_time, trk.id, label, p_world);
      sensor_rows += track_csv_row(index, loaded->csv_time, trk.id, label, p_sensor);
      ++report.csv_rows, ++confirmed;
      const int b = hit ? detection_box[di] : -1;
      if (b >= 0 && static_cast<std::size_t>(b) < colour_boxes.size()) {
        const Detection2D& box = colour_boxes[static_cast<std::size_t>(b)];
        mot_rows += mot_csv_row(index, trk.id, box.box, box.score);
      }
      auto [it, fresh] = summaries.try_emplace(trk.id);
      RgbdTrackSummary& s = it->second;
      if (fresh) {
        s.id = trk.id;
        s.first_frame = index;
        starts[trk.id] = p_world.head<2>();
      }
      s.label = std::string(label);
      s.last_frame = index;
      ++s.reported;
      s.moved = std::max(s.moved, (p_world.head<2>() - starts[trk.id]).norm());
      pictures.bev.tracks[trk.id].push_back({loaded->t, p_world.head<2>()});
      if (!img.empty()) {
        const cv::Scalar colour = draw::track_colour(trk.id);
        if (hit && !loaded->colour.empty()) draw_box3(img, out.lifts[di].box, pipeline.detector().mapper(), colour);
        if (b >= 0 && static_cast<std::size_t>(b) < colour_boxes.size()) {
          const cv::Rect r = to_rect(colour_boxes[static_cast<std::size_t>(b)].box);
          cv::rectangle(img, r, colour, 2);
          char text[64];
          std::snprintf(text, sizeof text, "#%lld z=%.2f", static_cast<long long>(trk.id), p_sensor.z());
          cv::putText(img, text, cv::Point(r.x + 2, std::max(34, r.y - 4)), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1,
                      cv::LINE_AA);
        }
      }
    }
    world_csv.write(world_rows);
    sensor_csv.write(sensor_rows);
    mot.write(mot_rows);
    detection_csv.write(detection_rows(index, loaded->csv_time, out, colour_boxes, pipeline.tracker().tracks()));
    pictures.bev.sensor_path.push_back(loaded->T_world_camera.translation().head<2>());
    pictures.bev.sensor_heading = (loaded->T_world_camera.linear() * Eigen::Vector3d::UnitZ()).head<2>();
    if (!img.empty()) {
      char status[200];
      std::snprintf(status, sizeof status, "frame %lld  t %.2f s  boxes %zu  lifted %zu  confirmed tracks %d",
                    static_cast<long long>(index), loaded->t, out.boxes.size(), out.detections.size(), confirmed);
      draw::draw_status(img, status);
      pictures.add(img, index, report.frames_processed, report);
    }
    frames.progress(k, progress);
  }
  if (report.frames_processed == 0) {
    raise_invalid(o.data_dir.string(), ": no frame could be processed (", report.skipped.size(), " skipped)");
  }
  report.detector_seconds = pipeline.detector().detector_seconds();
  report.appearance_seconds = pipeline.detector().appearance_seconds();
  report.detector_candidates = pipeline.detector().colour_detector().candidates();
  char title[200];
  std::snprintf(title, sizeof title, "%s: %lld frames, %zu tracks, lift pipeline (world: floor z = 0, camera at origin)",
                o.data_dir.filename().string().c_str(), static_cast<long long>(report.frames_processed),
                summaries.size());
  pictures.finish(report, title);
  for (auto& [id, s] : summaries) report.tracks.push_back(s);
  report.total_seconds = frames.seconds();
  return report;
}

}  // namespace

RgbdToolReport run_rgbd_lift(const RgbdToolOptions& o, const std::function<void(const RgbdProgress&)>& progress) {
  RgbdToolReport report;
  report.pipeline = RgbdPipeline::kLift;
  FrameReader frames(o, report);
  const io::RgbdCalibration& calib = frames.recording().calibration;
  const ColourToDepth mapper(calib, colour_from_depth(o, calib), o.lift.lift_width_fraction);
  const PinholeCamera depth_camera(calib.depth);
  BoxLiftParams lift_params;
  lift_params.tracked_labels = {classes::kPerson};
  lift_params.min_score = o.lift.min_score;
  ConstantVelocityTrackerParams tracker;  // make_box_lift_tracker()'s, the gates from the options
  tracker.gate_probability = o.lift.gate_probability;
  tracker.max_distance = o.lift.max_distance;
  tracker.lifecycle.report_coasting = o.lift.coast_seconds > 0.0;
  tracker.add_log_det = o.lift.log_det_cost;
  lift_params.min_separation = o.lift.min_separation;  // the world frame is z-up (floor z = 0)
  MadLifterParams mad;
  mad.near_surface = o.lift.near_surface;
  if (!o.appearance) {
    return track(BoxLiftPipeline<PinholeCamera, ColourBoxesInDepth>(
                     depth_camera, ColourBoxesInDepth(ColourDetector(o.lift, mapper), mapper, std::nullopt),
                     MadLifter(mad), make_box_lift_tracker(tracker), lift_params),
                 frames, o, report, progress);
  }
  HogAppearanceParams hog;
  hog.window_width = o.lift.hog_window;
  hog.window_height = 2 * o.lift.hog_window;
  return track(BoxLiftPipeline<PinholeCamera, ColourBoxesInDepth, MadLifter, AppearanceTracker>(
                   depth_camera, ColourBoxesInDepth(ColourDetector(o.lift, mapper), mapper, HogAppearance(hog)),
                   MadLifter(mad), make_appearance_tracker(o, tracker), lift_params),
               frames, o, report, progress);
}

}  // namespace moth::rgbd_detail
