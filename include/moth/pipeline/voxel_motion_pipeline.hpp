#pragma once
/// \file
/// `VoxelMotionPipeline`: the HMD study's best moving-object tracker (paper 000 section 5,
/// after Azim & Aycard, IV 2012) as one composed stage, per frame:
///
///   depth image + T_world_sensor + time
///     → DepthToCloud (Algorithm 1: image-space clustering, range limits, rays, downsampling,
///       camera → world)
///     → OccupancyMap::observe (beam model, free-border rule, optional artificial endpoints)
///     → MotionDifferencer (six transitions, staleness, floor) → OccupancyMap::commit (when map
///       updates are on)
///     → grow_regions (26-neighbourhood) → ClusterClassifier (size/ratio) → ground-plane
///       detections (cluster centroid, from the points in its voxels)
///     → Tracker (constant-velocity Kalman filter on x, y; Mahalanobis + distance gate; GNN;
///       tentative → confirmed)
///     → confirmed tracks, detections, clusters, dynamic voxels; the static map via `map()`.
///
/// Policies: the camera model (`CameraModel`), the map backend (`OccupancyMap`), the classifier
/// (`ClusterClassifier`). The study evaluated the pipeline with and without map updates while
/// tracking; `set_map_updates(false)` freezes the map (typically after a mapping phase).
///
/// Not thread-safe: one pipeline per sensor thread.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "moth/associate/chi_square.hpp"
#include "moth/associate/cost.hpp"
#include "moth/associate/distance_cost.hpp"
#include "moth/associate/gnn.hpp"
#include "moth/classify/size_ratio_classifier.hpp"
#include "moth/core/detection.hpp"
#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/filter/constant_velocity.hpp"
#include "moth/filter/kalman_filter.hpp"
#include "moth/map/hashed_occupancy_map.hpp"
#include "moth/map/motion_differencer.hpp"
#include "moth/map/occupancy_map.hpp"
#include "moth/segment/voxel_regions.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/depth_to_cloud.hpp"
#include "moth/track/lifecycle.hpp"
#include "moth/track/tracker.hpp"

namespace moth {

/// The study's tracker: ground-plane constant velocity, Mahalanobis cost with a χ² gate plus a
/// distance gate, GNN association, hit-window lifecycle.
using GroundPlaneTracker = Tracker<KalmanFilter<ConstantVelocity<2>>, SumCost<MahalanobisCost, EuclideanCost>, GnnAssociator>;

/// Parameters of `VoxelMotionPipeline` other than the map's own.
struct VoxelMotionParams {
  DepthToCloudParams cloud;             ///< Depth → cloud (downsample_voxel ≈ half the map's voxel).
  MotionDifferencerParams differencer;  ///< Six transitions, staleness, floor.
  RegionGrowingParams regions{26, 4};   ///< Clustering of dynamic voxels.
  /// Labels that become detections; empty: every cluster, labelled or not.
  std::vector<ClassId> tracked_labels{classes::kPerson};
  /// A depth sensor sees an object's near side: the detection is moved this far (m) away from the
  /// sensor in the ground plane, towards the object's centre. 0 = raw centroid.
  double centre_offset = 0.0;
  double measurement_sigma = 0.08;   ///< Detection position σ, m, > 0.
  double acceleration_psd = 1.0;     ///< Tracker's white-noise acceleration, m²/s³, ≥ 0.
  double gate_probability = 0.999;   ///< χ² gate of the Mahalanobis cost, in (0, 1).
  double max_distance = 0.8;         ///< Distance gate, m, > 0.
  HitWindowLifecycle::Params lifecycle{2, 3, 15, 1, false};  ///< tentative → confirmed, deletion.
  bool map_updates = true;           ///< Commit each frame into the map.

  void validate() const {
    cloud.validate();
    differencer.validate();
    regions.validate();
    require_in_range("VoxelMotionParams.centre_offset", centre_offset, 0.0, 2.0);
    require_positive("VoxelMotionParams.measurement_sigma", measurement_sigma);
    require_in_range("VoxelMotionParams.acceleration_psd", acceleration_psd, 0.0, 1e4);
    if (!(gate_probability > 0.0 && gate_probability < 1.0)) {
      raise_invalid("VoxelMotionParams.gate_probability = ", gate_probability, " must be in (0, 1)");
    }
    require_positive("VoxelMotionParams.max_distance", max_distance);
    lifecycle.validate();
  }
};

/// One frame's output of `VoxelMotionPipeline`; references stay valid until the next `step`.
struct VoxelMotionFrame {
  Timestamp stamp{};
  std::vector<Track<4>> tracks;            ///< Reported (confirmed) tracks: x, y, vx, vy (world, m, m/s).
  std::vector<Detection2> detections;      ///< This frame's detections (ground plane).
  std::vector<VoxelCluster> clusters;      ///< Every dynamic-voxel cluster ...
  std::vector<ClassId> cluster_labels;     ///< ... and its class.
  std::vector<int> cluster_detection;      ///< Detection index of each cluster, or -1.
  std::vector<VoxelKey> dynamic_voxels;    ///< Reported dynamic voxels, sorted.
  std::size_t cloud_points = 0;            ///< Points integrated into the map.
  std::optional<std::int32_t> floor_level; ///< Estimated floor voxel level.
};

/// The composed pipeline (see the file comment).
template <CameraModel Camera, OccupancyMap Map = HashedOccupancyMap, ClusterClassifier Classifier = SizeRatioClassifier>
class VoxelMotionPipeline {
 public:
  /// Validates everything (throws `InvalidArgument`).
  VoxelMotionPipeline(Camera camera, Map map, VoxelMotionParams params = {}, Classifier classifier = {})
      : p_((params.validate(), std::move(params))),
        to_cloud_(std::move(camera), p_.cloud),
        map_(std::move(map)),
        differencer_(p_.differencer),
        classifier_(std::move(classifier)),
        tracker_(make_tracker(p_)) {}

  /// Processes one depth frame (`uint16_t` or `float` pixels, see `DepthToCloud`) taken at `t`
  /// from `T_world_sensor`. Throws `InvalidArgument`, with the pipeline unchanged, for a wrong
  /// image size, a non-finite or non-rigid pose, a depth-unit mismatch, or `t` earlier than the
  /// previous frame.
  template <DepthPixel T>
  const VoxelMotionFrame& step(ImageView<const T> depth, const Rigid3d& T_world_sensor, Timestamp t) {
    if (started_ && t < last_) {
      raise_invalid("VoxelMotionPipeline::step: time ", t.seconds(), " s is before the previous frame's ",
                    last_.seconds(), " s");
    }
    to_cloud_.convert(depth, T_world_sensor, cloud_);  // validates size, pose and units first
    started_ = true;
    last_ = t;
    out_.stamp = t;
    out_.cloud_points = cloud_.points.size();

    map_.observe(cloud_.points, cloud_.origin, std::span<const Eigen::Vector3f>(cloud_.no_return_directions));
    differencer_.update(map_);
    if (p_.map_updates) {
      // Candidates the differencer holds stay out of the map (a person who stops stays dynamic).
      map_.commit([this](const VoxelKey& k, Occupancy o) { return o != Occupancy::kOccupied || !differencer_.holds(k); });
    }
    out_.dynamic_voxels = differencer_.dynamic_voxels();
    out_.floor_level = differencer_.floor_level();

    const float res = static_cast<float>(map_.resolution());
    out_.clusters = grow_regions(out_.dynamic_voxels, res, p_.regions);
    refine_centroids(res);
    const float floor_z = out_.floor_level ? static_cast<float>(*out_.floor_level + 1) * res : 0.0f;
    out_.cluster_labels.clear();
    out_.cluster_detection.clear();
    out_.detections.clear();
    for (const VoxelCluster& c : out_.clusters) {
      const ClassId label = classifier_.classify(c, floor_z);
      out_.cluster_labels.push_back(label);
      const bool wanted = p_.tracked_labels.empty() ||
                          std::find(p_.tracked_labels.begin(), p_.tracked_labels.end(), label) != p_.tracked_labels.end();
      out_.cluster_detection.push_back(wanted ? static_cast<int>(out_.detections.size()) : -1);
      if (wanted) out_.detections.push_back(detection_of(c, label, t));
    }
    const auto& tracks = tracker_.step(std::span<const Detection2>(out_.detections), t);
    out_.tracks.assign(tracks.begin(), tracks.end());
    return out_;
  }

  /// Turns map updates on or off (the study's two configurations).
  void set_map_updates(bool on) noexcept { p_.map_updates = on; }
  [[nodiscard]] bool map_updates() const noexcept { return p_.map_updates; }
  /// The map of the static environment.
  [[nodiscard]] const Map& map() const noexcept { return map_; }
  [[nodiscard]] const MotionDifferencer& differencer() const noexcept { return differencer_; }
  [[nodiscard]] const GroundPlaneTracker& tracker() const noexcept { return tracker_; }
  /// The last frame's cloud (world frame).
  [[nodiscard]] const DepthCloud& cloud() const noexcept { return cloud_; }
  [[nodiscard]] const VoxelMotionParams& params() const noexcept { return p_; }
  [[nodiscard]] const VoxelMotionFrame& last_frame() const noexcept { return out_; }

 private:
  static GroundPlaneTracker make_tracker(const VoxelMotionParams& p) {
    ConstantVelocity<2>::Params cv;
    cv.acceleration_psd.setConstant(p.acceleration_psd);
    TrackerParams tp;
    tp.max_cost = chi_square_quantile(2, p.gate_probability);
    const SumCost<MahalanobisCost, EuclideanCost> cost({1.0, 0.0}, MahalanobisCost({p.gate_probability, false}),
                                                       EuclideanCost(p.max_distance));
    return GroundPlaneTracker(ConstantVelocity<2>(cv), cost, tp, GnnAssociator{}, HitWindowLifecycle(p.lifecycle));
  }

  // Cluster centroids from the cloud points inside their voxels (sub-voxel accurate), falling
  // back to voxel centres for clusters whose voxels hold no point this frame.
  void refine_centroids(float res) {
    if (out_.clusters.empty()) return;
    owner_.clear();
    for (std::size_t c = 0; c < out_.clusters.size(); ++c) {
      for (const VoxelKey& k : out_.clusters[c].voxels) owner_.emplace(k, static_cast<int>(c));
    }
    sums_.assign(out_.clusters.size(), Eigen::Vector4d::Zero());
    for (const Eigen::Vector3f& q : cloud_.points) {
      const auto it = owner_.find(voxel_of(q, res));
      if (it != owner_.end()) sums_[static_cast<std::size_t>(it->second)] += Eigen::Vector4d(q.x(), q.y(), q.z(), 1.0);
    }
    for (std::size_t c = 0; c < out_.clusters.size(); ++c) {
      if (sums_[c].w() > 0.0) out_.clusters[c].centroid = (sums_[c].head<3>() / sums_[c].w()).cast<float>();
    }
  }

  Detection2 detection_of(const VoxelCluster& c, ClassId label, Timestamp t) const {
    Detection2 d;
    Eigen::Vector2d pos = c.centroid.head<2>().cast<double>();
    if (p_.centre_offset > 0.0) {
      const Eigen::Vector2d away = pos - cloud_.origin.head<2>().cast<double>();
      if (away.norm() > 1e-6) pos += away.normalized() * p_.centre_offset;
    }
    d.position = pos;
    d.covariance = Eigen::Matrix2d::Identity() * (p_.measurement_sigma * p_.measurement_sigma);
    const Eigen::Vector3d lo = c.min.cast<double>(), hi = c.max.cast<double>();
    d.box = Box3{(lo + hi) / 2.0, hi - lo, 0.0};
    d.label = label;
    d.score = 1.0;
    d.stamp = t;
    return d;
  }

  VoxelMotionParams p_;
  DepthToCloud<Camera> to_cloud_;
  Map map_;
  MotionDifferencer differencer_;
  Classifier classifier_;
  GroundPlaneTracker tracker_;
  DepthCloud cloud_;
  VoxelMotionFrame out_;
  std::unordered_map<VoxelKey, int, VoxelKeyHash> owner_;
  std::vector<Eigen::Vector4d> sums_;
  bool started_ = false;
  Timestamp last_{};
};

}  // namespace moth
