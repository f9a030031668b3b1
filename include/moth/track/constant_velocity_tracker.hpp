#pragma once
/// \file
/// `ConstantVelocityTracker<Dim, Associator>`: the tracker most moth users start from — a
/// constant-velocity Kalman filter per track on `Dim` position coordinates, a Mahalanobis cost
/// with a χ² gate plus a distance gate, an associator, and tentative → confirmed tracks. Built
/// by `make_constant_velocity_tracker<Dim>(params)` without naming any policy.
///
/// `GroundPlaneTracker` is the HMD study's tracker (Bösing, Puljiz & Hein, "MOTH: Moving Object
/// Tracking via Head-Mounted Displays", VAM-HRI 2023, section 5, after Azim & Aycard, IV 2012):
/// x, y of a z-up world frame with global-nearest-neighbour association; the default tracker
/// of `VoxelMotionPipeline`. With `Dim` = 3 and `HungarianAssociator` this is the UAV study's
/// 6-state constant-velocity filter with Hungarian assignment.

#include "moth/associate/cost.hpp"
#include "moth/associate/distance_cost.hpp"
#include "moth/associate/gnn.hpp"
#include "moth/associate/hungarian.hpp"
#include "moth/core/detection.hpp"
#include "moth/core/error.hpp"
#include "moth/filter/constant_velocity.hpp"
#include "moth/filter/kalman_filter.hpp"
#include "moth/track/lifecycle.hpp"
#include "moth/track/multi_object_tracker.hpp"
#include "moth/track/tracker.hpp"

namespace moth {

/// The tracker type of `make_constant_velocity_tracker` (see the file comment).
template <int Dim, class A = HungarianAssociator>
using ConstantVelocityTracker =
    Tracker<KalmanFilter<ConstantVelocity<Dim>>, SumCost<MahalanobisCost, EuclideanCost>, A,
            HitWindowLifecycle, PositionMeasurer, Detection<Dim>>;

/// The HMD study's tracker: ground plane (x, y), GNN association.
using GroundPlaneTracker = ConstantVelocityTracker<2, GnnAssociator>;

static_assert(MultiObjectTracker<GroundPlaneTracker>);
static_assert(MultiObjectTracker<ConstantVelocityTracker<3>>);

/// Parameters of `make_constant_velocity_tracker`.
struct ConstantVelocityTrackerParams {
  double acceleration_psd = 1.0;    ///< White-noise acceleration PSD, m²/s³, in [0, 1e4].
  double gate_probability = 0.999;  ///< χ² gate of the Mahalanobis cost, in (0, 1).
  double max_distance = 0.8;        ///< Distance gate, m, > 0.
  /// Price pairs by `yᵀ S⁻¹ y + ln det S` (`MahalanobisCost::Params::add_log_det`: the negative
  /// log-likelihood of the detection under the track's prediction, up to a constant) instead of
  /// `yᵀ S⁻¹ y` alone. Without the log-determinant a track whose prediction is uncertain (a
  /// tentative track with its unknown initial velocity, one coasting through misses) prices
  /// every detection in its wide gate low, so the assignment hands it detections that a
  /// well-predicted track explains better; with it the pair costs are comparable across tracks
  /// (the generalised statistical distance of global-nearest-neighbour assignment, Blackman &
  /// Popoli, "Design and Analysis of Modern Tracking Systems", 1999). Off by
  /// default (the HMD and UAV studies' cost). The gates are unchanged: χ² on `yᵀ S⁻¹ y`, and the
  /// tracker's pair threshold stays the χ² quantile.
  bool add_log_det = false;
  /// Tentative → confirmed after 2 hits in 3 frames; deleted after 15 misses (the HMD study's
  /// staleness), tentative tracks after two misses in a row.
  HitWindowLifecycle::Params lifecycle{.confirm_hits = 2,
                                       .confirm_window = 3,
                                       .max_misses = 15,
                                       .max_tentative_misses = 1,
                                       .report_coasting = false};
  int label_window = 25;  ///< Majority vote over the last 25 labels (the HMD study's), ≥ 1.
  /// Associate per class label (`TrackerParams::per_label`: pairs only within a class, the UAV
  /// study's rule). Off by default (the HMD study's tracker pairs across classes).
  bool per_label = false;

  void validate() const {
    require_in_range("ConstantVelocityTrackerParams.acceleration_psd", acceleration_psd, 0.0, 1e4);
    if (!(gate_probability > 0.0 && gate_probability < 1.0)) {
      raise_invalid("ConstantVelocityTrackerParams.gate_probability = ", gate_probability,
                    " must be in (0, 1)");
    }
    require_positive("ConstantVelocityTrackerParams.max_distance", max_distance);
    lifecycle.validate();
    require_in_range("ConstantVelocityTrackerParams.label_window", label_window, 1, 1 << 20);
  }
};

/// The parameters of `GroundPlaneTracker` (the same fields).
using GroundPlaneTrackerParams = ConstantVelocityTrackerParams;

/// A `ConstantVelocityTracker<Dim, A>` with `params` (validated; throws `InvalidArgument`). The
/// pair threshold is the χ² gate (the cost's own: the distance gate has weight 0 and only gates).
template <int Dim, class A = HungarianAssociator>
[[nodiscard]] ConstantVelocityTracker<Dim, A> make_constant_velocity_tracker(
    const ConstantVelocityTrackerParams& params = {}, A associator = {}) {
  params.validate();
  typename ConstantVelocity<Dim>::Params cv;
  cv.acceleration_psd.setConstant(params.acceleration_psd);
  TrackerParams tp;
  tp.label_window = params.label_window;
  tp.per_label = params.per_label;
  const SumCost<MahalanobisCost, EuclideanCost> cost(
      {1.0, 0.0},
      MahalanobisCost(
          {.gate_probability = params.gate_probability, .add_log_det = params.add_log_det}),
      EuclideanCost(params.max_distance));
  return ConstantVelocityTracker<Dim, A>(ConstantVelocity<Dim>(cv), cost, tp, std::move(associator),
                                         HitWindowLifecycle(params.lifecycle));
}

/// The HMD study's tracker with `params`.
[[nodiscard]] inline GroundPlaneTracker make_ground_plane_tracker(
    const GroundPlaneTrackerParams& params = {}) {
  return make_constant_velocity_tracker<2, GnnAssociator>(params);
}

/// Where a constant-velocity track (state `[position; velocity]`, `Dim` axes, as
/// `ConstantVelocity<Dim>` keeps it) is at `t`: `position + velocity · (t − track.stamp)`, the
/// filter's predicted mean (prediction leaves the velocity unchanged). Latency compensation: a
/// result used at `t` (capture time + transport + compute) then says where the object is when
/// it is used, not where it was at capture. `t` may precede `stamp` (back-prediction).
template <int Dim, int StateDim>
[[nodiscard]] Eigen::Matrix<double, Dim, 1> predicted_position(const Track<StateDim>& track, Timestamp t) {
  static_assert(StateDim == 2 * Dim, "predicted_position: the state must be [position; velocity] of Dim axes");
  const double dt = (t - track.stamp).seconds();
  return track.state.template head<Dim>() + dt * track.state.template tail<Dim>();
}

}  // namespace moth
