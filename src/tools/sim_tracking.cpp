#include "moth/tools/sim_tracking.hpp"

#include <chrono>

#include "moth/associate/chi_square.hpp"
#include "moth/associate/distance_cost.hpp"
#include "moth/associate/gnn.hpp"
#include "moth/eval/similarity.hpp"
#include "moth/filter/constant_velocity.hpp"
#include "moth/filter/kalman_filter.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/detector_model.hpp"
#include "moth/sim/ground_truth.hpp"
#include "moth/sim/scenarios.hpp"
#include "moth/sim/sensor.hpp"
#include "moth/track/constant_velocity_tracker.hpp"
#include "moth/track/tracker.hpp"

namespace moth {

void SimTrackingOptions::validate() const {
  require_in_range("SimTrackingOptions.people", people, 1, 32);
  require_in_range("SimTrackingOptions.duration", duration, 1.0, 3600.0);
  require_in_range("SimTrackingOptions.rate_hz", rate_hz, 1e-3, 100.0);
  require_in_range("SimTrackingOptions.min_visible_fraction", min_visible_fraction, 0.0, 1.0);
  require_in_range("SimTrackingOptions.acceleration_psd", acceleration_psd, 0.0, 1e4);
  require_positive("SimTrackingOptions.max_distance", max_distance);
  if (!(gate_probability > 0.0 && gate_probability < 1.0)) {
    raise_invalid("SimTrackingOptions.gate_probability = ", gate_probability, " must be in (0, 1)");
  }
  // The tracker's own fields are checked above under their option names; what remains of
  // its parameters is the lifecycle.
  tracker_params().lifecycle.validate();
}

// The tracker: Mahalanobis cost, also gated by distance (a coasting track's covariance grows,
// and with it its χ² gate, until it would grab anybody who walks into view nearby).
GroundPlaneTrackerParams SimTrackingOptions::tracker_params() const {
  GroundPlaneTrackerParams p;
  p.acceleration_psd = acceleration_psd;
  p.gate_probability = gate_probability;
  p.max_distance = max_distance;
  p.lifecycle = {.confirm_hits = confirm_hits,
                 .confirm_window = confirm_window,
                 .max_misses = max_misses,
                 .max_tentative_misses = 1,
                 .report_coasting = false};
  return p;
}

SimTrackingReport run_sim_tracking(const SimTrackingOptions& o) {
  o.validate();
  sim::MultiPersonParams scene_params;
  scene_params.seed = o.seed;
  scene_params.people = o.people;
  scene_params.duration = o.duration;
  const sim::Scenario scenario = sim::multi_person_room(scene_params);
  const sim::DepthCamera camera(scenario.camera);

  SimTrackingReport report;
  report.room_size = Eigen::Vector2d(10.0, 8.0);  // multi_person_room's room
  sim::DetectorModelParams det_params;
  det_params.clutter_region = Box3{Eigen::Vector3d(5.0, 4.0, 0.9), Eigen::Vector3d(9.0, 7.0, 1.8), 0.0};
  det_params.labels = {classes::kPerson};
  det_params.label_confusion = 0.0;
  const sim::SimulatedDetector detector(det_params);

  const int frames = static_cast<int>(o.duration * o.rate_hz);
  for (std::size_t r = 0; r < scenario.rigs.size(); ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const sim::NamedRig& rig = scenario.rigs[r];
    SimRigReport rep;
    rep.rig = rig.name;
    rep.frames = frames;
    sim::Rng rng = sim::Rng(o.seed).fork(1000 + r);

    GroundPlaneTracker tracker = make_ground_plane_tracker(o.tracker_params());

    EvalSequence eval;
    std::vector<PositionFrame> positions;
    for (int f = 0; f < frames; ++f) {
      const Timestamp t = scenario.begin + Duration::from_seconds(f / o.rate_hz);
      const Rigid3d T_world_sensor = rig.rig.pose(t);
      const sim::Scene scene = scenario.world.snapshot(t);
      const std::vector<sim::ActorTruth> truth = sim::ground_truth(scenario.world, t);
      std::vector<double> visible(truth.size());
      for (std::size_t i = 0; i < truth.size(); ++i) {
        visible[i] = sim::visibility(scene, truth[i].id, camera, T_world_sensor).fraction();
      }
      const auto simulated = detector.detect(truth, visible, T_world_sensor, t, rng);
      std::vector<Detection2> dets;
      dets.reserve(simulated.size());
      for (const auto& s : simulated) {
        Detection2 d;
        d.position = s.detection.position.head<2>();
        d.covariance = s.detection.covariance.topLeftCorner<2, 2>();
        d.box = s.detection.box;
        d.label = s.detection.label;
        d.score = s.detection.score;
        d.stamp = t;
        dets.push_back(d);
        rep.false_detections += s.actor == 0 ? 1 : 0;
      }
      rep.detections += static_cast<std::int64_t>(dets.size());
      const auto& tracks = tracker.step(dets, t);

      EvalFrame ef;
      PositionFrame pf;
      pf.time = t.seconds();
      std::vector<Eigen::Vector3d> gt_pos, trk_pos;
      for (std::size_t i = 0; i < truth.size(); ++i) {
        if (visible[i] < o.min_visible_fraction) continue;
        const Eigen::Vector3d p(truth[i].centre.x(), truth[i].centre.y(), 0.0);
        ef.gt_ids.push_back(truth[i].id);
        gt_pos.push_back(p);
        pf.gt_ids.push_back(truth[i].id);
        pf.gt_positions.push_back(p);
        rep.truth[truth[i].id].push_back({t.seconds(), p.head<2>()});
      }
      for (const auto& trk : tracks) {
        const Eigen::Vector3d p(trk.state(0), trk.state(1), 0.0);
        ef.tracker_ids.push_back(trk.id);
        trk_pos.push_back(p);
        pf.estimate_ids.push_back(trk.id);
        pf.estimate_positions.push_back(p);
        rep.tracks[trk.id].push_back({t.seconds(), p.head<2>()});
      }
      // Similarity 1 − d / 2 m: the 0.5 threshold of CLEAR and IDF1 means "within 1 m".
      ef.similarity = euclidean_similarity(gt_pos, trk_pos, 2.0);
      eval.frames.push_back(std::move(ef));
      positions.push_back(std::move(pf));
      rep.rig_path.push_back(T_world_sensor.translation().head<2>());
    }
    rep.hota = evaluate_hota(eval);
    rep.clear = evaluate_clear(eval);
    rep.identity = evaluate_identity(eval);
    PositionErrorParams pp;
    pp.gate = 1.0;
    pp.planar = true;
    rep.position = evaluate_position_error(positions, pp);
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.rigs.push_back(std::move(rep));
  }
  return report;
}

}  // namespace moth
