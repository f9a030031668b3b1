#include "moth/tools/voxel_study.hpp"

#include <chrono>
#include <map>
#include <set>

#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sim/depth_camera.hpp"
#include "moth/sim/ground_truth.hpp"
#include "moth/sim/scenarios.hpp"
#include "moth/sim/sensor.hpp"

namespace moth {

double VoxelStudyOptions::mapping_seconds() const {
  if (mapping_duration) return *mapping_duration;
  return protocol == StudyProtocol::kTracking ? 30.0 : 80.0;
}

double VoxelStudyOptions::tracking_seconds() const {
  if (tracking_duration) return *tracking_duration;
  return protocol == StudyProtocol::kTracking ? kStudyTrackingSeconds : 75.0;
}

void VoxelStudyOptions::validate() const {
  require_in_range("VoxelStudyOptions.mapping_duration", mapping_seconds(), 10.0, 600.0);
  // Six entries into the view need time; a walk in the tracking area does not.
  const double min_tracking = protocol == StudyProtocol::kEntries ? 40.0 : 10.0;
  require_in_range("VoxelStudyOptions.tracking_duration", tracking_seconds(), min_tracking, 600.0);
  require_in_range("VoxelStudyOptions.rate_hz", rate_hz, 0.1, 60.0);
  require_positive("VoxelStudyOptions.gate", gate);
  pipeline.validate();
}

VoxelMotionConfig VoxelStudyOptions::default_pipeline() {
  VoxelMotionConfig c = presets::hololens2_long_throw_config();
  // A depth camera sees the near half of a person; the simulator's ground truth (the centre of
  // the box around the body parts) lies about half a torso depth (0.2–0.25 m) behind the
  // visible surface.
  c.pipeline.centre_offset = 0.1;
  return c;
}

namespace {

using Pipeline = VoxelMotionPipeline<PinholeCamera>;

struct RunState {
  explicit RunState(Pipeline pipe, bool updates) : pipeline(std::move(pipe)) { run.map_updates = updates; }
  Pipeline pipeline;
  VoxelStudyRun run;
  std::vector<PositionFrame> frames;
  std::set<TrackId> tracking_tracks, mapping_tracks, true_tracks;
  double seconds = 0.0;
};

sim::Scenario study_scene(const VoxelStudyOptions& o) {
  if (o.protocol == StudyProtocol::kEntries) {
    sim::HmdStudyParams sp;
    sp.seed = o.seed;
    sp.mapping_duration = o.mapping_seconds();
    sp.tracking_duration = o.tracking_seconds();
    return sim::hmd_study_scene(sp);
  }
  sim::HmdTrackingParams tp;
  tp.seed = o.seed;
  tp.mapping_duration = o.mapping_seconds();
  tp.tracking_duration = o.tracking_seconds();
  return sim::hmd_tracking_scene(tp);
}

}  // namespace

VoxelStudyReport run_voxel_study(const VoxelStudyOptions& o) {
  o.validate();
  const sim::Scenario scenario = study_scene(o);
  const sim::DepthCameraParams cam_params = scenario.camera;
  const sim::DepthCamera camera(cam_params);
  const sim::AnyRig& rig = scenario.rig("hmd");
  const PinholeCamera model(PinholeIntrinsics{cam_params.width, cam_params.height, cam_params.fx, cam_params.fy,
                                              cam_params.cx, cam_params.cy});
  const VoxelMotionPreset<PinholeCamera> preset{model, o.pipeline};
  RunState runs[2] = {RunState(Pipeline(preset), true), RunState(Pipeline(preset), false)};
  // Both scenes: the headset is put down at the end of mapping, and the person appears once
  // it rests on the table. The put-down already counts as tracking (map frozen, nobody there).
  const double tracking_start = o.mapping_seconds();

  VoxelStudyReport report;
  report.protocol = o.protocol;
  report.mapping_seconds = o.mapping_seconds();
  report.tracking_seconds = o.tracking_seconds();
  sim::Rng rng = sim::Rng(o.seed).fork(77);
  const double span = (scenario.end - scenario.begin).seconds();
  const int frames = static_cast<int>(span * o.rate_hz);
  bool was_visible = false;
  for (int f = 0; f < frames; ++f) {
    const Timestamp t = scenario.begin + Duration::from_seconds(f / o.rate_hz);
    const bool tracking = t.seconds() >= tracking_start;
    const Rigid3d T_world_sensor = rig.pose(t);
    const sim::Scene scene = scenario.world.snapshot(t);
    const sim::DepthFrame frame = camera.render(scene, T_world_sensor, rng);
    const std::vector<sim::ActorTruth> truth = sim::ground_truth(scenario.world, t);
    StudyFrame sf;
    sf.time = t.seconds();
    bool visible = false;
    for (const auto& g : truth) {
      const double fraction = sim::visibility(scene, g.id, camera, T_world_sensor).fraction();
      visible = visible || fraction >= 0.1;
      if (g.id == 1) {
        sf.present = true;
        sf.visible_fraction = fraction;
        sf.speed = g.velocity.head<2>().norm();
        sf.position = g.centre.head<2>();
      }
    }
    if (tracking) report.frame_list.push_back(sf);
    if (visible && !was_visible) ++report.view_entries;
    was_visible = visible;
    if (visible) report.person_in_view_s += 1.0 / o.rate_hz;
    if (visible && tracking) ++report.possible_frames;

    for (RunState& r : runs) {
      if (!r.run.map_updates) r.pipeline.set_map_updates(!tracking);
      const auto t0 = std::chrono::steady_clock::now();
      const VoxelMotionFrame& out = r.pipeline.step(frame.depth.view(), T_world_sensor, t);
      r.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const auto& trk : out.tracks) {
        bool near = false;
        for (const auto& g : truth) near = near || (g.centre.head<2>() - trk.state.head<2>()).norm() <= o.gate;
        if (!near) r.run.false_position_list.push_back({t.seconds(), trk.id, trk.state.head<2>()});
      }
      if (!tracking) {
        for (const auto& trk : out.tracks) r.mapping_tracks.insert(trk.id);
        continue;
      }
      StudyRunFrame rf;
      rf.dynamic_voxels = static_cast<std::int32_t>(out.dynamic_voxels.size());
      rf.clusters = static_cast<std::int32_t>(out.clusters.size());
      for (const ClassId c : out.cluster_labels) rf.person_clusters += c == classes::kPerson ? 1 : 0;
      rf.detections = static_cast<std::int32_t>(out.detections.size());
      rf.tracks = static_cast<std::int32_t>(out.tracks.size());
      double nearest = o.gate;
      for (const auto& trk : out.tracks) {
        const double d = (sf.position - trk.state.head<2>()).norm();
        if (sf.present && d <= nearest) {
          nearest = d;
          rf.track = trk.id;
          rf.error = d;
        }
      }
      r.run.frame_list.push_back(rf);
      PositionFrame pf;
      pf.time = t.seconds();
      for (const auto& g : truth) {
        pf.gt_ids.push_back(g.id);
        pf.gt_positions.push_back(g.centre);
      }
      for (const auto& trk : out.tracks) {
        r.tracking_tracks.insert(trk.id);
        const Eigen::Vector3d p(trk.state(0), trk.state(1), 0.0);
        pf.estimate_ids.push_back(trk.id);
        pf.estimate_positions.push_back(p);
        for (const auto& g : truth) {
          if ((g.centre.head<2>() - p.head<2>()).norm() <= o.gate) r.true_tracks.insert(trk.id);
        }
      }
      r.frames.push_back(std::move(pf));
    }
  }
  report.frames = frames;
  for (RunState& r : runs) {
    PositionErrorParams pp;
    pp.gate = o.gate;
    pp.planar = true;
    r.run.position = evaluate_position_error(r.frames, pp);
    r.run.detections_per_second = static_cast<double>(r.run.position.total.count) / report.tracking_seconds;
    r.run.tracks = static_cast<std::int64_t>(r.tracking_tracks.size());
    std::int64_t false_tracks = 0;
    for (const TrackId id : r.tracking_tracks) false_tracks += r.true_tracks.count(id) ? 0 : 1;
    r.run.false_tracks = false_tracks;
    r.run.false_positions = r.run.position.unmatched_estimates;
    r.run.mapping_false_tracks = static_cast<std::int64_t>(r.mapping_tracks.size());
    r.run.seconds_per_frame = r.seconds / frames;
  }
  report.with_updates = runs[0].run;
  report.without_updates = runs[1].run;
  return report;
}

}  // namespace moth
