#pragma once
/// \file
/// `BoxLiftPipeline`: 2D detections lifted to 3D and tracked — the UAV study's pipeline, "Vision
/// Based Object Detection for UAV Applications" (its text names no authors and no year; its
/// latest cited access date is June 2025), sections 2.1–2.4, composed from policies, one per
/// stage. It serves stereo (disparity) and RGB-D (depth) cameras alike. Per frame:
///
///   image (+ depth or disparity of the same camera) + T_world_camera + time
///     → Detector (`Detector2D`: labelled, scored 2D boxes; the study's YOLOv8; moth ships
///                 `RecordedDetector` and the OpenCV HOG people detector)
///     → boxes of the tracked labels scoring at least `min_score`
///     → Lifter   (`Lifter`; default `MadLifter`: YOLO-MAD, eqs. 1–2) → camera-frame position,
///                 box and kept points
///     → 3D detections in the world frame: position T_world_camera · p; box the axis-aligned
///       (world axes) extent of the kept points; covariance from their spread,
///       `spread_scale · R Σ Rᵀ + min_sigma² I`; label and score of the 2D box
///     → (with `min_separation` > 0) detections of one label closer than that across `up`
///       are one object: only the highest-scoring one is kept (non-maximum suppression on the
///       ground plane)
///     → (when the tracker's detections carry an appearance and the detector describes its
///       boxes, `detector.appearance(box index)`: each detection's appearance, e.g. HOG)
///     → Tracker  (`MultiObjectTracker` over `Detection<3>`; default
///                 `make_box_lift_tracker()`: the study's 6-state constant-velocity Kalman
///                 filter, eqs. 5–6, with Hungarian assignment per class label and a cost gate)
///     → a `BasicBoxLiftFrame`: tracks, the 3D detections, the 2D boxes, each box's detection
///       and each detection's camera-frame lift.
///
/// Frames: `T_world_camera` maps the camera's optical frame (x right, y down, z forward) into
/// the world frame (any right-handed frame; the 3D boxes are axis-aligned in it). Metres,
/// seconds.
///
/// Composition: `BoxLiftPipeline(camera, detector)` builds the defaults; swap any stage with
/// `with_detector`, `with_lifter`, `with_tracker` (the tracker's state moves only with it):
///
///   auto pipeline = BoxLiftPipeline(camera, RecordedDetector(boxes))
///                       .with_lifter(UDisparityLifter(u_params));
///
/// Not thread-safe: one pipeline per camera thread.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "moth/core/box.hpp"
#include "moth/core/detection.hpp"
#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/core/track.hpp"
#include "moth/core/types.hpp"
#include "moth/geometry/transform.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/detector_2d.hpp"
#include "moth/sensor/lifter.hpp"
#include "moth/sensor/mad_lifter.hpp"
#include "moth/track/constant_velocity_tracker.hpp"
#include "moth/track/multi_object_tracker.hpp"

namespace moth {

/// The pipeline's own parameters (each stage carries its own).
struct BoxLiftParams {
  /// Labels that are lifted and tracked; empty: every label.
  std::vector<ClassId> tracked_labels;
  /// 2D detections scoring below this are not lifted (the detector's own scale).
  double min_score = -std::numeric_limits<double>::infinity();
  /// Weight of the kept points' covariance in the measurement covariance, in [0, 100]. The
  /// median moves by a fraction of the object's extent when the box jitters; 0.25 (σ = half the
  /// points' σ) is a starting value, not tuned on the study's data.
  double spread_scale = 0.25;
  /// Floor of the measurement σ, metres, finite and > 0 (keeps the covariance positive definite
  /// for flat or tiny objects).
  double min_sigma = 0.05;
  /// Two detections of one label whose world positions are closer than this across `up` (their
  /// distance in the plane perpendicular to it), metres, are one object: only the one of the
  /// higher-scoring box is kept, the other box's `box_detection` is −1 (greedy non-maximum
  /// suppression, highest score first, ties in box order). In [0, 100]; 0 (default, the UAV
  /// study's pipeline): every lifted box is a detection. Objects standing on the ground cannot
  /// share floor space, while a detector may box one object twice (a person's head and
  /// shoulder); the distance is measured across `up` because the median of what each box
  /// keeps lies at a different height on the same body. For people, about one shoulder breadth.
  double min_separation = 0.0;
  /// The world frame's up direction for `min_separation` (normalised here), finite, non-zero.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();

  /// Throws `InvalidArgument` naming the first field out of range.
  void validate() const {
    if (std::isnan(min_score)) raise_invalid("BoxLiftParams.min_score is NaN");
    require_in_range("BoxLiftParams.spread_scale", spread_scale, 0.0, 100.0);
    require_positive("BoxLiftParams.min_sigma", min_sigma);
    require_in_range("BoxLiftParams.min_separation", min_separation, 0.0, 100.0);
    if (!up.allFinite() || !(up.norm() > 0.0)) {
      raise_invalid("BoxLiftParams.up = (", up.x(), ", ", up.y(), ", ", up.z(),
                    ") must be finite and non-zero");
    }
  }
};

/// The study's tracker for lifted detections: `make_constant_velocity_tracker<3>` with
/// Hungarian assignment per class label (`params.per_label` is forced on). Throws
/// `InvalidArgument` for invalid parameters.
[[nodiscard]] inline ConstantVelocityTracker<3> make_box_lift_tracker(
    ConstantVelocityTrackerParams params = {}) {
  params.per_label = true;
  return make_constant_velocity_tracker<3>(params);
}

/// One frame's output of a `BoxLiftPipeline` whose tracker reports `TrackT` and takes `Det`;
/// valid until the next `step`.
template <class TrackT, class Det>
struct BasicBoxLiftFrame {
  Timestamp stamp{};
  std::int64_t frame = 0;          ///< The frame number given to the detector.
  std::vector<TrackT> tracks;      ///< Tracks the tracker reported (world frame).
  std::vector<Det> detections;     ///< This frame's 3D detections (world frame).
  std::vector<Detection2D> boxes;  ///< The detector's 2D boxes, all of them.
  /// Detection index of each box, or -1 (not lifted, or suppressed by `min_separation`).
  std::vector<int> box_detection;
  std::vector<LiftResult> lifts;   ///< Each detection's lift, camera frame.
};

/// The frame of the default pipeline: `Track<6>` (x, y, z, vx, vy, vz) and `Detection3`.
using BoxLiftFrame = BasicBoxLiftFrame<Track<6>, Detection3>;

/// The composed pipeline (see the file comment).
///
/// \tparam Camera   a `CameraModel` (the camera of the image and of the range image)
/// \tparam Detector a `Detector2D` over the image type given to `step`
/// \tparam LifterT  a `Lifter<Camera>`; `MadLifter` by default
/// \tparam TrackerT a `MultiObjectTracker` whose `DetectionType` is a `Detection<3, ...>`
template <CameraModel Camera, class Detector, class LifterT = MadLifter,
          class TrackerT = ConstantVelocityTracker<3>>
class BoxLiftPipeline {
  static_assert(Lifter<LifterT, Camera>,
                "BoxLiftPipeline: LifterT must model moth::Lifter<Camera>: "
                "l.lift(const Box2&, const DepthOrDisparity&, const Camera&) -> "
                "std::optional<LiftResult>");
  static_assert(MultiObjectTracker<TrackerT>,
                "BoxLiftPipeline: TrackerT must model moth::MultiObjectTracker: member types "
                "DetectionType, TrackType and t.step(std::span<const DetectionType>, Timestamp)");

  template <CameraModel, class, class, class>
  friend class BoxLiftPipeline;

 public:
  using DetectionType = typename TrackerT::DetectionType;
  using TrackType = typename TrackerT::TrackType;
  using Frame = BasicBoxLiftFrame<TrackType, DetectionType>;
  static_assert(DetectionType::kDim == 3,
                "BoxLiftPipeline: the tracker's DetectionType must be a moth::Detection<3>");

  /// The default lifter and tracker (`MadLifter()`, `make_box_lift_tracker()`); `params`
  /// validated (throws `InvalidArgument`).
  BoxLiftPipeline(Camera camera, Detector detector, BoxLiftParams params = {}) requires
      std::same_as<LifterT, MadLifter> && std::same_as<TrackerT, ConstantVelocityTracker<3>>
      : BoxLiftPipeline(std::move(camera), std::move(detector), MadLifter(),
                        make_box_lift_tracker(), std::move(params)) {}

  /// Every stage given (each already configured); `params` validated (throws `InvalidArgument`).
  BoxLiftPipeline(Camera camera, Detector detector, LifterT lifter, TrackerT tracker,
                  BoxLiftParams params)
      : p_((params.validate(), std::move(params))),
        camera_(std::move(camera)),
        detector_(std::move(detector)),
        lifter_(std::move(lifter)),
        tracker_(std::move(tracker)) {}

  /// This pipeline with `detector` instead of its detector; the other stages, the tracker's
  /// state and the frame count move over. Likewise `with_lifter`, `with_tracker` (the new
  /// tracker starts from its own state).
  template <class D>
  [[nodiscard]] auto with_detector(D detector) && {
    using Next = BoxLiftPipeline<Camera, D, LifterT, TrackerT>;
    return Next(std::move(camera_), std::move(detector), std::move(lifter_), std::move(tracker_),
                std::move(p_))
        .resume_from(*this);
  }
  template <class L>
  [[nodiscard]] auto with_lifter(L lifter) && {
    using Next = BoxLiftPipeline<Camera, Detector, L, TrackerT>;
    return Next(std::move(camera_), std::move(detector_), std::move(lifter), std::move(tracker_),
                std::move(p_))
        .resume_from(*this);
  }
  template <class T>
  [[nodiscard]] auto with_tracker(T tracker) && {
    using Next = BoxLiftPipeline<Camera, Detector, LifterT, T>;
    return Next(std::move(camera_), std::move(detector_), std::move(lifter_), std::move(tracker),
                std::move(p_))
        .resume_from(*this);
  }

  /// Processes one frame: `image` for the detector, `range` (depth or disparity of the same
  /// camera, `camera()`'s size) for the lifter, taken at `t` from `T_world_camera`. `frame` is
  /// the number given to the detector (a recorded detector's file frame); unset, the count of
  /// previous steps. Throws `InvalidArgument`, with the tracker unchanged, for a range image of
  /// the wrong size, a non-finite pose, or `t` earlier than the previous frame.
  template <class Image>
  const Frame& step(const Image& image, const DepthOrDisparity& range,
                    const Rigid3d& T_world_camera, Timestamp t,
                    std::optional<std::int64_t> frame = std::nullopt) {
    static_assert(Detector2D<Detector, Image>,
                  "BoxLiftPipeline: Detector must model moth::Detector2D<Image> for this image "
                  "type: d.detect(const Image&, std::int64_t frame) -> "
                  "std::vector<Detection2D>");
    detail::require_same_size("BoxLiftPipeline::step", range, camera_);
    if (!T_world_camera.matrix().allFinite()) {
      raise_invalid("BoxLiftPipeline::step: T_world_camera is not finite");
    }
    if (started_ && t < last_) {
      raise_invalid("BoxLiftPipeline::step: time ", t.seconds(),
                    " s is before the previous frame's ", last_.seconds(), " s");
    }
    out_.frame = frame.value_or(steps_);
    out_.stamp = t;
    out_.boxes = detector_.detect(image, out_.frame);
    out_.detections.clear();
    // Last frame's lifts become spares: a lifter with `lift_into` refills them, so their
    // vectors keep their capacity (no allocation per box in steady state).
    while (!out_.lifts.empty()) {
      spare_lifts_.push_back(std::move(out_.lifts.back()));
      out_.lifts.pop_back();
    }
    out_.box_detection.assign(out_.boxes.size(), -1);
    for (std::size_t b = 0; b < out_.boxes.size(); ++b) {
      const Detection2D& box = out_.boxes[b];
      if (!(box.score >= p_.min_score) || !tracked(box.label)) continue;
      if (spare_lifts_.empty()) spare_lifts_.emplace_back();
      LiftResult& lift = spare_lifts_.back();
      if constexpr (requires(LifterT& l) {
                      { l.lift_into(box.box, range, camera_, lift) } -> std::convertible_to<bool>;
                    }) {
        if (!lifter_.lift_into(box.box, range, camera_, lift)) continue;
      } else {
        std::optional<LiftResult> lifted = lifter_.lift(box.box, range, camera_);
        if (!lifted) continue;
        lift = std::move(*lifted);
      }
      out_.box_detection[b] = static_cast<int>(out_.detections.size());
      out_.detections.push_back(detection_of(lift, box, T_world_camera, t));
      // A detector that describes its boxes (`appearance(box index)` after `detect`, e.g. HOG
      // of the colour crop) gives each detection its appearance, for trackers that use one.
      if constexpr (!std::is_same_v<appearance_of_t<DetectionType>, NoAppearance> &&
                    requires(const Detector& dd) {
                      { dd.appearance(b) } -> std::convertible_to<appearance_of_t<DetectionType>>;
                    }) {
        out_.detections.back().appearance = detector_.appearance(b);
      }
      out_.lifts.push_back(std::move(lift));
      spare_lifts_.pop_back();
    }
    if (p_.min_separation > 0.0 && out_.detections.size() > 1) suppress_duplicates();
    const std::span<const TrackType> tracks(
        tracker_.step(std::span<const DetectionType>(out_.detections), t));
    out_.tracks.assign(tracks.begin(), tracks.end());
    started_ = true;
    last_ = t;
    ++steps_;
    return out_;
  }

  [[nodiscard]] const Camera& camera() const noexcept { return camera_; }
  [[nodiscard]] const Detector& detector() const noexcept { return detector_; }
  [[nodiscard]] const LifterT& lifter() const noexcept { return lifter_; }
  [[nodiscard]] const TrackerT& tracker() const noexcept { return tracker_; }
  [[nodiscard]] const BoxLiftParams& params() const noexcept { return p_; }
  [[nodiscard]] const Frame& last_frame() const noexcept { return out_; }

 private:
  template <class Other>
  BoxLiftPipeline&& resume_from(Other& other) && {
    started_ = other.started_;
    last_ = other.last_;
    steps_ = other.steps_;
    return std::move(*this);
  }

  // `min_separation` (see BoxLiftParams): greedy suppression over the detections by score
  // (ties by index, which is box order), then the kept ones compacted in box order.
  void suppress_duplicates() {
    const std::size_t n = out_.detections.size();
    const Eigen::Vector3d up = p_.up.normalized();
    const double min_d2 = p_.min_separation * p_.min_separation;
    order_.resize(n);
    for (std::size_t i = 0; i < n; ++i) order_[i] = static_cast<int>(i);
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) {
      return out_.detections[static_cast<std::size_t>(a)].score >
             out_.detections[static_cast<std::size_t>(b)].score;
    });
    keep_.assign(n, 1);
    for (std::size_t x = 0; x < n; ++x) {
      const auto i = static_cast<std::size_t>(order_[x]);
      if (!keep_[i]) continue;
      for (std::size_t y = x + 1; y < n; ++y) {
        const auto j = static_cast<std::size_t>(order_[y]);
        if (!keep_[j] || out_.detections[j].label != out_.detections[i].label) continue;
        const Eigen::Vector3d d = out_.detections[j].position - out_.detections[i].position;
        if ((d - d.dot(up) * up).squaredNorm() < min_d2) keep_[j] = 0;
      }
    }
    remap_.assign(n, -1);
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep_[i]) continue;
      remap_[i] = static_cast<int>(k);
      if (k != i) {
        out_.detections[k] = std::move(out_.detections[i]);
        std::swap(out_.lifts[k], out_.lifts[i]);
      }
      ++k;
    }
    out_.detections.resize(k);
    while (out_.lifts.size() > k) {
      spare_lifts_.push_back(std::move(out_.lifts.back()));
      out_.lifts.pop_back();
    }
    for (int& b : out_.box_detection) {
      if (b >= 0) b = remap_[static_cast<std::size_t>(b)];
    }
  }

  [[nodiscard]] bool tracked(ClassId label) const {
    return p_.tracked_labels.empty() ||
           std::find(p_.tracked_labels.begin(), p_.tracked_labels.end(), label) !=
               p_.tracked_labels.end();
  }

  DetectionType detection_of(const LiftResult& lift, const Detection2D& box,
                             const Rigid3d& T_world_camera, Timestamp t) const {
    DetectionType d;
    const Eigen::Matrix3d R = T_world_camera.linear();
    d.position = T_world_camera * lift.position;
    d.covariance = p_.spread_scale * (R * lift.spread * R.transpose()) +
                   p_.min_sigma * p_.min_sigma * Eigen::Matrix3d::Identity();
    d.covariance = 0.5 * (d.covariance + d.covariance.transpose()).eval();
    // The world-axis extent of the kept points, or of the camera-frame box's corners when the
    // lifter keeps no points (a looser box).
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    const auto add = [&](const Eigen::Vector3d& p_camera) {
      const Eigen::Vector3d p = T_world_camera * p_camera;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    };
    if (!lift.points.empty()) {
      // R·p per point in lanes (the loop vectorises), the translation added to the extent.
      constexpr int kL = 4;
      const Eigen::Vector3d tr = T_world_camera.translation();
      double l[3][kL], h[3][kL];
      for (int a = 0; a < 3; ++a) {
        std::fill(l[a], l[a] + kL, std::numeric_limits<double>::infinity());
        std::fill(h[a], h[a] + kL, -std::numeric_limits<double>::infinity());
      }
      const std::size_t n = lift.points.size();
      const Eigen::Vector3f* pts = lift.points.data();
      const auto take = [&](const Eigen::Vector3f& p, int j) {
        const double x = p.x(), y = p.y(), z = p.z();
        for (int a = 0; a < 3; ++a) {
          const double w = R(a, 0) * x + R(a, 1) * y + R(a, 2) * z;
          l[a][j] = std::min(l[a][j], w), h[a][j] = std::max(h[a][j], w);
        }
      };
      std::size_t i = 0;
      for (; i + kL <= n; i += kL) {
        for (int j = 0; j < kL; ++j) take(pts[i + j], j);
      }
      for (; i < n; ++i) take(pts[i], 0);
      for (int a = 0; a < 3; ++a) {
        lo[a] = *std::min_element(l[a], l[a] + kL) + tr[a];
        hi[a] = *std::max_element(h[a], h[a] + kL) + tr[a];
      }
    } else {
      const Eigen::Vector3d c = lift.box.centre, h = 0.5 * lift.box.size;
      for (int i = 0; i < 8; ++i) {
        add(c + Eigen::Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(),
                                i & 4 ? h.z() : -h.z()));
      }
    }
    d.box = Box3{0.5 * (lo + hi), hi - lo, 0.0};
    d.image_box = box.box;
    d.label = box.label;
    d.score = box.score;
    d.stamp = t;
    return d;
  }

  BoxLiftParams p_;
  Camera camera_;
  Detector detector_;
  LifterT lifter_;
  TrackerT tracker_;
  Frame out_;
  std::vector<LiftResult> spare_lifts_;  // recycled lifts (see `step`)
  std::vector<int> order_, remap_;       // suppress_duplicates scratch
  std::vector<char> keep_;
  bool started_ = false;
  Timestamp last_{};
  std::int64_t steps_ = 0;
};

/// Deduction of the default pipeline: `BoxLiftPipeline pipeline(camera, detector);`
template <CameraModel Camera, class Detector>
BoxLiftPipeline(Camera, Detector) -> BoxLiftPipeline<Camera, Detector>;
template <CameraModel Camera, class Detector>
BoxLiftPipeline(Camera, Detector, BoxLiftParams) -> BoxLiftPipeline<Camera, Detector>;

}  // namespace moth
