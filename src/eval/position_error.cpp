// Position-error statistics (HMD study, Table 1) and cloud-to-cloud distance.
#include "moth/eval/position_error.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "moth/associate/linear_assignment.hpp"
#include "moth/core/error.hpp"

namespace moth {

namespace {

double distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool planar) {
  return planar ? (a - b).head<2>().norm() : (a - b).norm();
}

// Running sums for ErrorStats.
struct Accumulator {
  std::int64_t count = 0;
  double sum = 0.0, sum_sq = 0.0, max = 0.0;
  void add(double e) {
    ++count;
    sum += e;
    sum_sq += e * e;
    max = std::max(max, e);
  }
  [[nodiscard]] ErrorStats stats() const {
    ErrorStats s;
    s.count = count;
    if (count == 0) return s;
    const auto n = static_cast<double>(count);
    s.mean = sum / n;
    s.max = max;
    s.rmse = std::sqrt(sum_sq / n);
    return s;
  }
};

void require_unique(const std::vector<std::int64_t>& ids, std::size_t frame, const char* field) {
  std::unordered_set<std::int64_t> seen;
  for (const std::int64_t id : ids) {
    if (!seen.insert(id).second) {
      raise_invalid("evaluate_position_error: frame ", frame, ": ", field, " contains id ", id,
                    " twice");
    }
  }
}

void validate_frames(const std::vector<PositionFrame>& frames) {
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const PositionFrame& fr = frames[f];
    require_finite("evaluate_position_error: frame time", fr.time);
    if (f > 0 && !(fr.time > frames[f - 1].time)) {
      raise_invalid("evaluate_position_error: frame ", f, ": time = ", fr.time,
                    " must be greater than the previous frame's ", frames[f - 1].time);
    }
    if (fr.gt_ids.size() != fr.gt_positions.size()) {
      raise_invalid("evaluate_position_error: frame ", f, ": ", fr.gt_ids.size(),
                    " gt_ids but ", fr.gt_positions.size(), " gt_positions");
    }
    if (fr.estimate_ids.size() != fr.estimate_positions.size()) {
      raise_invalid("evaluate_position_error: frame ", f, ": ", fr.estimate_ids.size(),
                    " estimate_ids but ", fr.estimate_positions.size(), " estimate_positions");
    }
    if (!fr.gt_boxes.empty() && fr.gt_boxes.size() != fr.gt_positions.size()) {
      raise_invalid("evaluate_position_error: frame ", f, ": gt_boxes has ", fr.gt_boxes.size(),
                    " entries; expected 0 or ", fr.gt_positions.size());
    }
    if (!fr.estimate_boxes.empty() && fr.estimate_boxes.size() != fr.estimate_positions.size()) {
      raise_invalid("evaluate_position_error: frame ", f, ": estimate_boxes has ",
                    fr.estimate_boxes.size(), " entries; expected 0 or ",
                    fr.estimate_positions.size());
    }
    for (const auto& p : fr.gt_positions) {
      if (!p.allFinite()) raise_invalid("evaluate_position_error: frame ", f, ": gt position not finite");
    }
    for (const auto& p : fr.estimate_positions) {
      if (!p.allFinite()) {
        raise_invalid("evaluate_position_error: frame ", f, ": estimate position not finite");
      }
    }
    require_unique(fr.gt_ids, f, "gt_ids");
    require_unique(fr.estimate_ids, f, "estimate_ids");
  }
}

// Ground-truth speed of every (frame, gt index), by central differences along each id's track.
std::vector<std::vector<double>> gt_speeds(const std::vector<PositionFrame>& frames, bool planar) {
  std::map<std::int64_t, std::vector<std::pair<std::size_t, std::size_t>>> tracks;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (std::size_t k = 0; k < frames[f].gt_ids.size(); ++k) {
      tracks[frames[f].gt_ids[k]].emplace_back(f, k);
    }
  }
  std::vector<std::vector<double>> speed(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) speed[f].assign(frames[f].gt_ids.size(), 0.0);
  for (const auto& [id, samples] : tracks) {
    if (samples.size() < 2) continue;  // seen once: speed 0
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const auto& a = samples[s == 0 ? 0 : s - 1];
      const auto& b = samples[s + 1 == samples.size() ? s : s + 1];
      const double dt = frames[b.first].time - frames[a.first].time;
      const double d = distance(frames[b.first].gt_positions[b.second],
                                frames[a.first].gt_positions[a.second], planar);
      speed[samples[s].first][samples[s].second] = d / dt;
    }
  }
  return speed;
}

}  // namespace

void PositionErrorParams::validate() const {
  if (!(std::isfinite(moving_speed_threshold) && moving_speed_threshold >= 0.0)) {
    raise_invalid("PositionErrorParams::moving_speed_threshold = ", moving_speed_threshold,
                  " must be finite and >= 0 (m/s)");
  }
  if (!(gate > 0.0)) {
    raise_invalid("PositionErrorParams::gate = ", gate, " must be > 0 (m; +inf allowed)");
  }
}

PositionErrorReport evaluate_position_error(const std::vector<PositionFrame>& frames,
                                            const PositionErrorParams& params) {
  params.validate();
  validate_frames(frames);
  const std::vector<std::vector<double>> speed = gt_speeds(frames, params.planar);

  Accumulator total, stationary, moving;
  struct Trajectory {
    double sum = 0.0;
    std::int64_t count = 0;
    double last = 0.0;
  };
  std::map<std::int64_t, Trajectory> trajectories;
  double iou_sum = 0.0;
  PositionErrorReport report;
  LinearAssignmentSolver solver;
  Eigen::MatrixXd cost;

  for (std::size_t f = 0; f < frames.size(); ++f) {
    const PositionFrame& fr = frames[f];
    const std::size_t ng = fr.gt_ids.size(), ne = fr.estimate_ids.size();
    std::vector<int> gt_to_est(ng, -1);
    if (params.association == PositionAssociation::kById) {
      std::unordered_map<std::int64_t, int> by_id;
      for (std::size_t e = 0; e < ne; ++e) by_id[fr.estimate_ids[e]] = static_cast<int>(e);
      for (std::size_t g = 0; g < ng; ++g) {
        const auto it = by_id.find(fr.gt_ids[g]);
        if (it != by_id.end()) gt_to_est[g] = it->second;
      }
    } else if (ng > 0 && ne > 0) {
      cost.resize(static_cast<Eigen::Index>(ng), static_cast<Eigen::Index>(ne));
      for (std::size_t g = 0; g < ng; ++g) {
        for (std::size_t e = 0; e < ne; ++e) {
          cost(static_cast<Eigen::Index>(g), static_cast<Eigen::Index>(e)) =
              distance(fr.gt_positions[g], fr.estimate_positions[e], params.planar);
        }
      }
      // An infinite gate means "always pair": the plain solver, min(ng, ne) pairs.
      const LinearAssignment a = std::isinf(params.gate)
                                     ? solver.solve(cost)
                                     : solver.solve(cost, params.gate);
      for (std::size_t g = 0; g < ng; ++g) gt_to_est[g] = a.row_to_col[g];
    }

    std::int64_t paired = 0;
    for (std::size_t g = 0; g < ng; ++g) {
      const int e = gt_to_est[g];
      if (e < 0) {
        ++report.unmatched_gt;
        continue;
      }
      ++paired;
      const auto ue = static_cast<std::size_t>(e);
      const double err = distance(fr.gt_positions[g], fr.estimate_positions[ue], params.planar);
      total.add(err);
      (speed[f][g] < params.moving_speed_threshold ? stationary : moving).add(err);
      Trajectory& tr = trajectories[fr.gt_ids[g]];
      tr.sum += err;
      ++tr.count;
      tr.last = err;  // frames are in time order
      if (!fr.gt_boxes.empty() && !fr.estimate_boxes.empty()) {
        iou_sum += iou(fr.gt_boxes[g], fr.estimate_boxes[ue]);
        ++report.iou_count;
      }
    }
    report.unmatched_estimates += static_cast<std::int64_t>(ne) - paired;
  }

  report.total = total.stats();
  report.stationary = stationary.stats();
  report.moving = moving.stats();
  report.trajectories = static_cast<std::int64_t>(trajectories.size());
  if (!trajectories.empty()) {
    double ade = 0.0, fde = 0.0;
    for (const auto& [id, tr] : trajectories) {
      ade += tr.sum / static_cast<double>(tr.count);
      fde += tr.last;
    }
    report.ade = ade / static_cast<double>(trajectories.size());
    report.fde = fde / static_cast<double>(trajectories.size());
  }
  if (report.iou_count > 0) report.mean_iou = iou_sum / static_cast<double>(report.iou_count);
  return report;
}

CloudDistanceStats cloud_to_cloud_distance(const std::vector<Eigen::Vector3d>& compared,
                                           const std::vector<Eigen::Vector3d>& reference,
                                           bool planar) {
  CloudDistanceStats out;
  if (compared.empty()) return out;
  if (reference.empty()) {
    raise_invalid("cloud_to_cloud_distance: reference is empty but compared has ",
                  compared.size(), " points");
  }
  for (const auto& p : reference) {
    if (!p.allFinite()) raise_invalid("cloud_to_cloud_distance: reference point not finite");
  }
  double sum = 0.0, sum_sq = 0.0;
  for (const auto& p : compared) {
    if (!p.allFinite()) raise_invalid("cloud_to_cloud_distance: compared point not finite");
    double best = std::numeric_limits<double>::infinity();
    for (const auto& q : reference) best = std::min(best, distance(p, q, planar));
    sum += best;
    sum_sq += best * best;
    out.max = std::max(out.max, best);
  }
  const auto n = static_cast<double>(compared.size());
  out.count = static_cast<std::int64_t>(compared.size());
  out.mean = sum / n;
  out.std_dev = std::sqrt(std::max(0.0, sum_sq / n - out.mean * out.mean));
  return out;
}

}  // namespace moth
