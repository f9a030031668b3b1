#pragma once
/// \file
/// Ground-plane waypoint paths with stops and smooth turns, followed by walking people and the
/// head-mounted rig.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/geometry/transform.hpp"

namespace moth::sim {

/// One waypoint: a floor position (world x, y, metres) and how long to stand there on arrival
/// (seconds; 0 = walk straight through, turning smoothly).
struct Waypoint {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double pause = 0.0;
};

/// Parameters of a `WaypointPath`.
struct PathParams {
  std::vector<Waypoint> waypoints;  ///< At least two; consecutive ones at least 1 mm apart.
  double speed = 1.2;               ///< Walking speed between waypoints, m/s (0.05–5).
  double start_time = 0.0;          ///< Time (s) the walk starts at the first waypoint.
  double turn_time = 0.8;           ///< Time (s) a walk-through corner turn takes (0–5).

  /// Throws `InvalidArgument` naming the offending field.
  void validate() const {
    if (waypoints.size() < 2) raise_invalid("PathParams.waypoints: size ", waypoints.size(), " must be >= 2");
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      if (!waypoints[i].position.allFinite()) raise_invalid("PathParams.waypoints[", i, "].position must be finite");
      if (!(waypoints[i].pause >= 0.0 && std::isfinite(waypoints[i].pause))) {
        raise_invalid("PathParams.waypoints[", i, "].pause = ", waypoints[i].pause, " must be finite and >= 0");
      }
      if (i > 0 && (waypoints[i].position - waypoints[i - 1].position).norm() < 1e-3) {
        raise_invalid("PathParams.waypoints[", i, "] is within 1 mm of waypoints[", i - 1, "]");
      }
    }
    require_in_range("PathParams.speed", speed, 0.05, 5.0);
    require_finite("PathParams.start_time", start_time);
    require_in_range("PathParams.turn_time", turn_time, 0.0, 5.0);
  }
};

/// A walk along a polyline at constant speed, standing still for each waypoint's pause and
/// turning the heading smoothly (smoothstep) through corners and during pauses. Before
/// `start_time()` the walker stands at the first waypoint, after `end_time()` at the last.
/// Time in seconds, positions in world metres, heading in radians about +z.
class WaypointPath {
 public:
  /// The walker's kinematic state at one instant.
  struct State {
    Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< Floor position, m.
    double heading = 0.0;   ///< Facing direction, rad (about +z, 0 = +x).
    double speed = 0.0;     ///< Current speed, m/s.
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< Floor velocity, m/s.
    double distance = 0.0;  ///< Distance walked since the start, m (drives the gait phase).
  };

  explicit WaypointPath(PathParams params) : p_(std::move(params)) {
    p_.validate();
    const std::size_t n = p_.waypoints.size();
    arrive_.resize(n);
    depart_.resize(n);
    cum_.assign(n, 0.0);
    seg_heading_.resize(n - 1);
    double t = p_.start_time;
    for (std::size_t i = 0; i < n; ++i) {
      arrive_[i] = t;
      depart_[i] = t + p_.waypoints[i].pause;
      if (i + 1 < n) {
        const Eigen::Vector2d d = p_.waypoints[i + 1].position - p_.waypoints[i].position;
        seg_heading_[i] = std::atan2(d.y(), d.x());
        cum_[i + 1] = cum_[i] + d.norm();
        t = depart_[i] + d.norm() / p_.speed;
      }
    }
  }

  [[nodiscard]] const PathParams& params() const noexcept { return p_; }
  /// Time the walk starts, s.
  [[nodiscard]] double start_time() const noexcept { return p_.start_time; }
  /// Time the walker arrives at the last waypoint, s.
  [[nodiscard]] double end_time() const noexcept { return arrive_.back(); }
  /// Total path length, m.
  [[nodiscard]] double length() const noexcept { return cum_.back(); }

  /// State at time `t` (seconds).
  [[nodiscard]] State at(double t) const {
    const std::size_t n = p_.waypoints.size();
    State s;
    if (t <= depart_[0]) {
      s.position = p_.waypoints[0].position;
      s.heading = seg_heading_[0];
      return s;
    }
    if (t >= arrive_[n - 1]) {
      s.position = p_.waypoints[n - 1].position;
      s.heading = seg_heading_[n - 2];
      s.distance = cum_[n - 1];
      return s;
    }
    // Last waypoint whose arrival is at or before t.
    const std::size_t i = static_cast<std::size_t>(
        std::upper_bound(arrive_.begin(), arrive_.end(), t) - arrive_.begin() - 1);
    if (t < depart_[i]) {  // standing at waypoint i, turning towards the next segment
      s.position = p_.waypoints[i].position;
      s.distance = cum_[i];
      const double f = smoothstep((t - arrive_[i]) / (depart_[i] - arrive_[i]));
      s.heading = blend(seg_heading_[i - 1], seg_heading_[i], f);
      return s;
    }
    const double along = (t - depart_[i]) * p_.speed;
    const Eigen::Vector2d d = p_.waypoints[i + 1].position - p_.waypoints[i].position;
    const double len = d.norm();
    s.position = p_.waypoints[i].position + d * (along / len);
    s.speed = p_.speed;
    s.velocity = d * (p_.speed / len);
    s.distance = cum_[i] + along;
    s.heading = seg_heading_[i];
    // Smooth walk-through turns: blend headings in a window centred on each corner.
    const double seg_time = len / p_.speed;
    if (i > 0 && p_.waypoints[i].pause == 0.0) {
      const double w = std::min({p_.turn_time, seg_time, seg_duration(i - 1)});
      const double since = t - depart_[i];
      if (w > 0.0 && since < 0.5 * w) {
        s.heading = blend(seg_heading_[i - 1], seg_heading_[i], smoothstep(0.5 + since / w));
      }
    }
    if (i + 2 < n && p_.waypoints[i + 1].pause == 0.0) {
      const double w = std::min({p_.turn_time, seg_time, seg_duration(i + 1)});
      const double until = arrive_[i + 1] - t;
      if (w > 0.0 && until < 0.5 * w) {
        s.heading = blend(seg_heading_[i], seg_heading_[i + 1], smoothstep(0.5 - until / w));
      }
    }
    return s;
  }

 private:
  [[nodiscard]] double seg_duration(std::size_t k) const {
    return (p_.waypoints[k + 1].position - p_.waypoints[k].position).norm() / p_.speed;
  }
  [[nodiscard]] static double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  }
  [[nodiscard]] static double blend(double a, double b, double f) {
    return wrap_angle(a + f * wrap_angle(b - a));
  }

  PathParams p_;
  std::vector<double> arrive_, depart_, cum_, seg_heading_;
};

}  // namespace moth::sim
