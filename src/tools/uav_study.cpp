// The UAV study's experiments on simulated stereo (moth/tools/uav_study.hpp).
#include "moth/tools/uav_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/geometry/box3.hpp"
#include "moth/pipeline/box_lift_pipeline.hpp"
#include "moth/sensor/lifter.hpp"
#include "moth/sensor/near_surface.hpp"
#include "moth/sensor/pinhole_camera.hpp"
#include "moth/sim/uav_scenes.hpp"

namespace moth {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Hands the pipeline this frame's simulated boxes (it owns its detector; the boxes change per
// frame).
struct GivenBoxes {
  const std::vector<Detection2D>* boxes = nullptr;
  [[nodiscard]] std::vector<Detection2D> detect(int /*image*/, std::int64_t /*frame*/) const {
    return *boxes;
  }
};

// The world-axis-aligned box of camera-frame points.
Box3 world_box(const std::vector<Eigen::Vector3f>& points, const Rigid3d& T_world_camera) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = T_world_camera * p.cast<double>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (points.empty()) return Box3{};
  return Box3{0.5 * (lo + hi), hi - lo, 0.0};
}

// Ground contact (UavStudyOptions::mad_ground_contact): a world box whose bottom lies in
// (0, reach] above the floor (world z = 0) is extended down to the floor.
void reach_floor(std::vector<Box3>& boxes, double reach) {
  for (Box3& b : boxes) {
    const double bottom = b.centre.z() - 0.5 * b.size.z();
    const double top = bottom + b.size.z();
    if (bottom > 0.0 && bottom <= reach) {
      b.centre.z() = 0.5 * top;
      b.size.z() = top;
    }
  }
}

struct Accumulator {
  double sum = 0.0, sum_sq = 0.0, ms = 0.0;
  int n = 0, found = 0;
  void add(double iou, double t_ms) {
    sum += iou;
    sum_sq += iou * iou;
    ms += t_ms;
    ++n;
    if (iou > 0.0) ++found;
  }
  [[nodiscard]] UavIouRow row(UavMethod m, double mad_n = 0.0) const {
    UavIouRow r;
    r.method = m;
    r.n = mad_n;
    r.frames = n;
    if (n == 0) return r;
    r.mean_iou = sum / n;
    const double var = n > 1 ? std::max(0.0, (sum_sq - n * r.mean_iou * r.mean_iou) / (n - 1)) : 0.0;
    r.ci95 = 1.96 * std::sqrt(var / n);
    r.ms_per_frame = ms / n;
    r.found = static_cast<double>(found) / n;
    return r;
  }
};

struct ErrorSum {
  double sx = 0.0, sy = 0.0, sz = 0.0;
  int n = 0, frames = 0;
  void add(const Eigen::Vector3d& e) {
    sx += e.x() * e.x();
    sy += e.y() * e.y();
    sz += e.z() * e.z();
    ++n;
  }
  void merge(const ErrorSum& o) {
    sx += o.sx, sy += o.sy, sz += o.sz, n += o.n, frames += o.frames;
  }
  [[nodiscard]] UavRmseRow row(int experiment, UavMethod m, int target) const {
    UavRmseRow r;
    r.experiment = experiment;
    r.method = m;
    r.target = target;
    r.samples = n;
    r.coverage = frames > 0 ? static_cast<double>(n) / frames : 0.0;
    if (n == 0) return r;
    r.rmse_x = std::sqrt(sx / n);
    r.rmse_y = std::sqrt(sy / n);
    r.rmse_z = std::sqrt(sz / n);
    r.rmse_xy = std::sqrt((sx + sy) / n);
    return r;
  }
};

PinholeCamera camera_of(const sim::StereoParams& s) {
  PinholeIntrinsics k;
  k.width = s.width, k.height = s.height, k.fx = s.fx, k.fy = s.fy, k.cx = s.cx, k.cy = s.cy;
  return PinholeCamera(k);
}

StereoRig rig_of(const sim::StereoParams& s) { return StereoRig{s.baseline, s.fx}; }

// The frame times of a scene: 15 Hz from its start for duration · scale.
std::vector<Timestamp> frame_times(const sim::UavScene& scene, double scale) {
  std::vector<Timestamp> out;
  const double span = scene.duration * scale;
  const int n = std::max(1, static_cast<int>(std::floor(span * sim::kUavStudyRateHz)));
  for (int k = 0; k < n; ++k) out.push_back(Timestamp::from_seconds(scene.start + k / sim::kUavStudyRateHz));
  return out;
}

// Cluster: the study's point-cloud baseline (see the header).
std::vector<Box3> cluster_boxes(const Image<float>& disparity, const sim::StereoParams& s,
                                const PinholeCamera& camera, const Rigid3d& T,
                                const UavStudyOptions& o, const EuclideanClusterer& clusterer,
                                Cloud3f& cloud) {
  cloud.clear();
  const double fb = s.fx * s.baseline;
  const int k = std::max(1, static_cast<int>(std::lround(o.cluster_pixel_stride * o.image_scale)));
  for (int v = 0; v < s.height; v += k) {
    for (int u = 0; u < s.width; u += k) {
      const float d = disparity(u, v);
      if (!(d > 0.0f)) continue;
      const Eigen::Vector3f ray = camera.ray(u, v);
      if (!(ray.z() > 0.0f)) continue;
      const Eigen::Vector3d p = T * (ray * static_cast<float>(fb / d / ray.z())).cast<double>();
      if (p.z() <= o.cluster_floor_height) continue;
      cloud.push_back(p.cast<float>());
    }
  }
  const PointClusters clusters = clusterer.cluster(cloud, {});
  std::vector<Box3> out;
  for (const auto& c : clusters.clusters) {
    Eigen::Vector3f lo = cloud[c.front()], hi = lo;
    for (std::uint32_t i : c) lo = lo.cwiseMin(cloud[i]), hi = hi.cwiseMax(cloud[i]);
    const Eigen::Vector3d l = lo.cast<double>(), h = hi.cast<double>();
    out.push_back(Box3{0.5 * (l + h), h - l, 0.0});
  }
  return out;
}

// The floor cut of the YOLO-MAD floor-cut rows: a disparity image equal to the input inside the
// given boxes except where a pixel's point lies at most `height` above the floor (world z = 0),
// and 0 (no measurement) elsewhere, so that the lifter reads the box without the floor. Only
// the boxes' pixels are written (and cleared again on the next call), so the cost is the
// boxes' area, not the image's.
class FloorCut {
 public:
  const Image<float>& apply(const Image<float>& disparity, const std::vector<Detection2D>& boxes,
                            const PinholeCamera& camera, const Rigid3d& T_world_camera,
                            double fb, double height) {
    const int w = disparity.width(), h = disparity.height();
    if (out_.width() != w || out_.height() != h) {
      out_ = Image<float>(w, h, 0.0f);
      written_.clear();
    }
    for (const PixelRect& r : written_) {
      for (int v = r.v0; v <= r.v1; ++v) std::fill(&out_(r.u0, v), &out_(r.u1, v) + 1, 0.0f);
    }
    written_.clear();
    // World height of the point at depth z along pixel (u, v)'s ray: t_z + R_z · ray · z / ray_z.
    const Eigen::RowVector3d rz = T_world_camera.linear().row(2);
    const double tz = T_world_camera.translation().z();
    for (const Detection2D& b : boxes) {
      const PixelRect r = clip_box(b.box, w, h);
      if (r.empty()) continue;
      written_.push_back(r);
      for (int v = r.v0; v <= r.v1; ++v) {
        const float* in = &disparity(0, v);
        float* o = &out_(0, v);
        for (int u = r.u0; u <= r.u1; ++u) {
          const float d = in[u];
          if (!(d > 0.0f)) continue;
          const Eigen::Vector3f ray = camera.ray(u, v);
          if (!(ray.z() > 0.0f)) continue;
          const double z = fb / d;
          if (tz + rz.dot(ray.cast<double>()) * (z / ray.z()) <= height) continue;
          o[u] = d;
        }
      }
    }
    return out_;
  }

 private:
  Image<float> out_;
  std::vector<PixelRect> written_;
};

double best_iou(const std::vector<Box3>& boxes, const Box3& truth) {
  double best = 0.0;
  for (const Box3& b : boxes) best = std::max(best, iou(b, truth));
  return best;
}

std::vector<UavIouRow> run_experiment_1(const UavStudyOptions& o, const sim::StereoParams& stereo) {
  Accumulator acc[7];
  FloorCut floor_cut;
  const double fb = stereo.fx * stereo.baseline;
  const PinholeCamera camera = camera_of(stereo);
  const sim::ImageGeometry geometry = sim::image_geometry(stereo);
  const sim::SimulatedBoxDetector detector(o.detector);
  const EuclideanClusterer clusterer(o.cluster);
  UDisparityLifter u_alone(o.u_disparity), u_box(o.u_disparity);
  MadLifter mad(o.mad);
  MadLifterParams np = o.mad;  // the floor-cut row's lifter: with the near-surface cut
  np.near_surface = o.mad_near_surface;
  MadLifter near_mad(np);
  MadLifterParams vp = o.mad;
  vp.n = o.variant_n > 0.0 ? o.variant_n : o.mad.n;
  MadLifter variant(vp);
  Cloud3f cloud;
  std::vector<Eigen::Vector3f> own;
  for (int si = 0; si < o.seeds; ++si) {
    const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(si);
    const sim::UavScene scene = sim::uav_scene(sim::UavExperiment::kSinglePerson, seed, stereo);
    sim::Rng rng_stereo(seed * 3 + 1), rng_detect(seed * 3 + 2);
    const std::vector<Timestamp> times = frame_times(scene, o.duration_scale);
    for (std::size_t f = 0; f < times.size(); f += static_cast<std::size_t>(o.iou_frame_stride)) {
      const Timestamp t = times[f];
      const sim::Scene snap = scene.world.snapshot(t);
      const Rigid3d T = scene.rig.pose(t);
      const UavStereoImages images = o.disparity(snap, T, stereo, rng_stereo);
      const Image<float>& disparity = images.disparity;
      if (disparity.width() != stereo.width || disparity.height() != stereo.height) {
        raise_invalid("run_uav_study: the disparity source gave ", disparity.width(), "x",
                      disparity.height(), " pixels for a ", stereo.width, "x", stereo.height,
                      " camera");
      }
      const auto boxes = detector.detect(snap, T, geometry, rng_detect);
      const Box3 truth = sim::actor_cuboid(scene.world, scene.targets.front(), t);
      const DepthOrDisparity range = DepthOrDisparity::disparity(disparity.view(), rig_of(stereo));

      auto t0 = Clock::now();
      const std::vector<Box3> clusters = cluster_boxes(disparity, stereo, camera, T, o, clusterer, cloud);
      acc[0].add(best_iou(clusters, truth), ms_since(t0));

      t0 = Clock::now();
      std::vector<Box3> found;
      for (const LiftResult& seg : u_alone.obstacles(range, camera)) found.push_back(world_box(seg.points, T));
      acc[1].add(best_iou(found, truth), ms_since(t0));

      t0 = Clock::now();
      found.clear();
      for (const auto& b : boxes) {
        if (b.detection.label != classes::kPerson) continue;
        if (auto lift = u_box.lift(b.detection.box, range, camera)) found.push_back(world_box(lift->points, T));
      }
      acc[2].add(best_iou(found, truth), ms_since(t0));

      t0 = Clock::now();
      found.clear();
      for (const auto& b : boxes) {
        if (b.detection.label != classes::kPerson) continue;
        if (auto lift = mad.lift(b.detection.box, range, camera)) found.push_back(world_box(lift->points, T));
      }
      acc[3].add(best_iou(found, truth), ms_since(t0));

      // The floor cut (its own time counted: the masking pass over the boxes).
      std::vector<Detection2D> people;
      for (const auto& b : boxes) {
        if (b.detection.label == classes::kPerson) people.push_back(b.detection);
      }
      double cut_ms = 0.0;
      DepthOrDisparity cut_range = range;
      if (o.mad_floor_cut) {
        t0 = Clock::now();
        const Image<float>& cut = floor_cut.apply(disparity, people, camera, T, fb, o.mad_floor_height);
        cut_range = DepthOrDisparity::disparity(cut.view(), rig_of(stereo));
        cut_ms = ms_since(t0);
        t0 = Clock::now();
        found.clear();
        for (const auto& b : people) {
          if (auto lift = near_mad.lift(b.box, cut_range, camera))
            found.push_back(world_box(lift->points, T));
        }
        if (o.mad_ground_contact) reach_floor(found, o.ground_contact_reach());
        acc[4].add(best_iou(found, truth), cut_ms + ms_since(t0));
      }

      // The sensitivity row reads the floor cut alone (eqs. 1-2 with another n, nothing else).
      if (o.variant_n > 0.0) {
        t0 = Clock::now();
        found.clear();
        for (const auto& b : people) {
          if (auto lift = variant.lift(b.box, cut_range, camera)) found.push_back(world_box(lift->points, T));
        }
        if (o.mad_floor_cut && o.mad_ground_contact) reach_floor(found, o.ground_contact_reach());
        acc[5].add(best_iou(found, truth), cut_ms + ms_since(t0));
      }

      if (images.labels.width() == stereo.width && images.labels.height() == stereo.height) {
        // The visible-surface bound: the person's own pixels, wherever they are.
        t0 = Clock::now();
        own.clear();
        for (int v = 0; v < stereo.height; ++v) {
          for (int u = 0; u < stereo.width; ++u) {
            const float d = disparity(u, v);
            if (images.labels(u, v) != scene.targets.front() || !(d > 0.0f)) continue;
            const Eigen::Vector3f ray = camera.ray(u, v);
            own.push_back(ray * static_cast<float>(fb / d / ray.z()));
          }
        }
        found.assign(1, world_box(own, T));
        acc[6].add(own.empty() ? 0.0 : best_iou(found, truth), ms_since(t0));
      }
    }
  }
  std::vector<UavIouRow> rows{acc[0].row(UavMethod::kCluster), acc[1].row(UavMethod::kUDisparity),
                              acc[2].row(UavMethod::kYoloUDisparity),
                              acc[3].row(UavMethod::kYoloMad, o.mad.n)};
  if (acc[4].n > 0) rows.push_back(acc[4].row(UavMethod::kYoloMadFloorCut, o.mad.n));
  if (acc[5].n > 0) rows.push_back(acc[5].row(UavMethod::kYoloMadVariant, vp.n));
  if (acc[6].n > 0) rows.push_back(acc[6].row(UavMethod::kVisibleSurface));
  return rows;
}

// Exp. 2–4: the lifting pipeline with `methods`' lifters on the same frames; per method and
// target an error sum.
template <class Pipeline>
void score_tracks(const Pipeline& p, const sim::UavScene& scene, Timestamp t, ClassId label,
                  double gate, std::vector<ErrorSum>& sums) {
  for (std::size_t i = 0; i < scene.targets.size(); ++i) {
    ++sums[i].frames;
    const Eigen::Vector3d truth = sim::actor_cuboid(scene.world, scene.targets[i], t).centre;
    double best = gate;
    std::optional<Eigen::Vector3d> error;
    for (const auto& track : p.last_frame().tracks) {
      const bool active = track.status == TrackStatus::kConfirmed || track.status == TrackStatus::kCoasting;
      if (!active || track.label != label) continue;
      const Eigen::Vector3d e = track.state.template head<3>() - truth;
      const double d = e.head<2>().norm();
      if (d < best) best = d, error = e;
    }
    if (error) sums[i].add(*error);
  }
}

std::vector<UavRmseRow> run_tracking(const UavStudyOptions& o, const sim::StereoParams& stereo,
                                     sim::UavExperiment experiment, bool with_yolo_u) {
  const PinholeCamera camera = camera_of(stereo);
  const sim::ImageGeometry geometry = sim::image_geometry(stereo);
  const sim::SimulatedBoxDetector detector(o.detector);
  const ClassId label =
      experiment == sim::UavExperiment::kDroneSquare ? classes::kDrone : classes::kPerson;
  BoxLiftParams bp;
  bp.tracked_labels = {label};
  std::vector<ErrorSum> mad_sum, cut_sum, u_sum, var_sum;
  const double fb = stereo.fx * stereo.baseline;
  FloorCut floor_cut;
  MadLifterParams vp = o.mad;
  vp.n = o.variant_n > 0.0 ? o.variant_n : o.mad.n;
  for (int si = 0; si < o.seeds; ++si) {
    const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(si);
    const sim::UavScene scene = sim::uav_scene(experiment, seed, stereo);
    sim::Rng rng_stereo(seed * 3 + 1), rng_detect(seed * 3 + 2);
    std::vector<Detection2D> boxes;
    BoxLiftPipeline<PinholeCamera, GivenBoxes, MadLifter> mad_pipe(
        camera, GivenBoxes{&boxes}, MadLifter(o.mad), make_box_lift_tracker(o.tracker), bp);
    MadLifterParams np = o.mad;  // the floor-cut pipeline's lifter: with the near-surface cut
    np.near_surface = o.mad_near_surface;
    BoxLiftPipeline<PinholeCamera, GivenBoxes, MadLifter> cut_pipe(
        camera, GivenBoxes{&boxes}, MadLifter(np), make_box_lift_tracker(o.tracker), bp);
    BoxLiftPipeline<PinholeCamera, GivenBoxes, UDisparityLifter> u_pipe(
        camera, GivenBoxes{&boxes}, UDisparityLifter(o.u_disparity), make_box_lift_tracker(o.tracker), bp);
    BoxLiftPipeline<PinholeCamera, GivenBoxes, MadLifter> var_pipe(
        camera, GivenBoxes{&boxes}, MadLifter(vp), make_box_lift_tracker(o.tracker), bp);
    const std::size_t nt = scene.targets.size();
    std::vector<ErrorSum> ms(nt), cs(nt), us(nt), vs(nt);
    for (const Timestamp t : frame_times(scene, o.duration_scale)) {
      const sim::Scene snap = scene.world.snapshot(t);
      const Rigid3d T = scene.rig.pose(t);
      const UavStereoImages images = o.disparity(snap, T, stereo, rng_stereo);
      const Image<float>& disparity = images.disparity;
      if (disparity.width() != stereo.width || disparity.height() != stereo.height) {
        raise_invalid("run_uav_study: the disparity source gave ", disparity.width(), "x",
                      disparity.height(), " pixels for a ", stereo.width, "x", stereo.height,
                      " camera");
      }
      boxes = sim::SimulatedBoxDetector::boxes(detector.detect(snap, T, geometry, rng_detect));
      const DepthOrDisparity range = DepthOrDisparity::disparity(disparity.view(), rig_of(stereo));
      (void)mad_pipe.step(0, range, T, t);
      score_tracks(mad_pipe, scene, t, label, o.rmse_gate, ms);
      DepthOrDisparity cut_range = range;
      if (o.mad_floor_cut) {
        const Image<float>& cut = floor_cut.apply(disparity, boxes, camera, T, fb, o.mad_floor_height);
        cut_range = DepthOrDisparity::disparity(cut.view(), rig_of(stereo));
        (void)cut_pipe.step(0, cut_range, T, t);
        score_tracks(cut_pipe, scene, t, label, o.rmse_gate, cs);
      }
      if (o.variant_n > 0.0) {  // the floor cut alone, as in Exp. 1
        (void)var_pipe.step(0, cut_range, T, t);
        score_tracks(var_pipe, scene, t, label, o.rmse_gate, vs);
      }
      if (with_yolo_u) {
        (void)u_pipe.step(0, range, T, t);
        score_tracks(u_pipe, scene, t, label, o.rmse_gate, us);
      }
    }
    if (mad_sum.empty()) mad_sum.resize(nt), cut_sum.resize(nt), u_sum.resize(nt), var_sum.resize(nt);
    for (std::size_t i = 0; i < nt; ++i) {
      mad_sum[i].merge(ms[i]), cut_sum[i].merge(cs[i]), u_sum[i].merge(us[i]), var_sum[i].merge(vs[i]);
    }
  }
  std::vector<UavRmseRow> out;
  const int e = static_cast<int>(experiment);
  const auto add = [&](const std::vector<ErrorSum>& sums, UavMethod m) {
    ErrorSum all;
    for (std::size_t i = 0; i < sums.size(); ++i) {
      all.merge(sums[i]);
      if (sums.size() > 1) out.push_back(sums[i].row(e, m, static_cast<int>(i) + 1));
    }
    out.push_back(all.row(e, m, 0));
  };
  add(mad_sum, UavMethod::kYoloMad);
  if (o.mad_floor_cut) add(cut_sum, UavMethod::kYoloMadFloorCut);
  if (with_yolo_u) add(u_sum, UavMethod::kYoloUDisparity);
  if (o.variant_n > 0.0) add(var_sum, UavMethod::kYoloMadVariant);
  return out;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// A row's name in the Markdown tables.
std::string row_name(UavMethod m, double n, bool floor_cut, bool near_surface) {
  switch (m) {
    case UavMethod::kYoloMad: return fmt("YOLO-MAD (n = %g), eqs. 1-2 as published", n);
    case UavMethod::kYoloMadFloorCut:
      return fmt("YOLO-MAD (n = %g), floor cut", n) + (near_surface ? " + near surface" : "") + " (moth)";
    case UavMethod::kYoloMadVariant:
      return fmt("YOLO-MAD (n = %g)", n) + (floor_cut ? ", floor cut" : "") + ", moth sensitivity row";
    case UavMethod::kVisibleSurface: return "visible-surface bound (labels; not a method)";
    default: return uav_method_name(m);
  }
}

}  // namespace

UavDisparitySource noisy_ground_truth_disparity() {
  return [](const sim::Scene& scene, const Rigid3d& T_world_left, const sim::StereoParams& stereo,
            sim::Rng& rng) {
    sim::StereoFrame f = sim::StereoCamera(stereo).render(scene, T_world_left, rng);
    return UavStereoImages{std::move(f.disparity), std::move(f.labels)};
  };
}

const char* uav_method_name(UavMethod m) {
  switch (m) {
    case UavMethod::kCluster: return "Cluster";
    case UavMethod::kUDisparity: return "U-disparity";
    case UavMethod::kYoloUDisparity: return "YOLO & U-disparity";
    case UavMethod::kYoloMad: return "YOLO-MAD";
    case UavMethod::kYoloMadFloorCut: return "YOLO-MAD, floor cut";
    case UavMethod::kYoloMadVariant: return "YOLO-MAD (other n)";
    case UavMethod::kVisibleSurface: return "visible-surface bound";
  }
  return "?";
}

UDisparityParams UavStudyOptions::default_u_disparity() {
  UDisparityParams p;
  p.bin_width = 0.5;
  p.max_disparity = 128.0;
  p.min_height = 0.3;
  p.min_pixels = 50;
  p.ground.min_camera_height = 0.5;
  p.ground.max_camera_height = 3.0;
  return p;
}

ConstantVelocityTrackerParams UavStudyOptions::default_tracker() {
  ConstantVelocityTrackerParams p;
  p.lifecycle.report_coasting = true;
  return p;
}

void UavStudyOptions::validate() const {
  require_in_range("UavStudyOptions.seeds", seeds, 1, 1000);
  if (!(image_scale > 0.0 && image_scale <= 1.0)) {
    raise_invalid("UavStudyOptions.image_scale = ", image_scale, " must be in (0, 1]");
  }
  if (!(duration_scale > 0.0 && duration_scale <= 1.0)) {
    raise_invalid("UavStudyOptions.duration_scale = ", duration_scale, " must be in (0, 1]");
  }
  require_in_range("UavStudyOptions.iou_frame_stride", iou_frame_stride, 1, 100);
  if (!disparity) raise_invalid("UavStudyOptions.disparity must be set");
  detector.validate();
  mad.validate();
  u_disparity.validate();
  cluster.validate();
  require_in_range("UavStudyOptions.cluster_pixel_stride", cluster_pixel_stride, 1, 64);
  require_in_range("UavStudyOptions.variant_n", variant_n, 0.0, 1e6);
  require_finite("UavStudyOptions.cluster_floor_height", cluster_floor_height);
  require_finite("UavStudyOptions.mad_floor_height", mad_floor_height);
  tracker.validate();
  require_positive("UavStudyOptions.rmse_gate", rmse_gate);
}

UavStudyReport run_uav_study(const UavStudyOptions& options) {
  options.validate();
  const auto t0 = Clock::now();
  const sim::StereoParams stereo = sim::zed2i_like_stereo(options.image_scale);
  UavStudyReport r;
  r.seeds = options.seeds;
  r.image_scale = options.image_scale;
  r.width = stereo.width;
  r.height = stereo.height;
  r.duration_scale = options.duration_scale;
  r.disparity_name = options.disparity_name;
  r.variant_n = options.variant_n;
  r.mad_n = options.mad.n;
  r.mad_floor_cut = options.mad_floor_cut;
  r.mad_floor_height = options.mad_floor_height;
  r.mad_ground_contact = options.mad_ground_contact;
  r.ground_contact_reach = options.ground_contact_reach();
  r.mad_near_surface = options.mad_near_surface;
  r.table1 = run_experiment_1(options, stereo);
  for (const auto& [e, both] : {std::pair{sim::UavExperiment::kSquareLoop, true},
                                std::pair{sim::UavExperiment::kTwoPeople, false},
                                std::pair{sim::UavExperiment::kDroneSquare, false}}) {
    if (!options.tracking) break;
    const auto rows = run_tracking(options, stereo, e, both);
    r.rmse.insert(r.rmse.end(), rows.begin(), rows.end());
  }
  r.seconds = ms_since(t0) / 1000.0;
  return r;
}

std::string uav_study_markdown(const UavStudyReport& r) {
  std::ostringstream s;
  s << "Conditions: simulated (moth::sim UAV scenes, " << r.width << "x" << r.height
    << " ZED-2i-like stereo, 12 cm baseline, 15 Hz, hovering drone), " << r.disparity_name
    << ", simulated YOLOv8 boxes (moth/sim/detector_2d_model.hpp figures), " << r.seeds
    << " seed(s), " << fmt("%.2f", r.duration_scale)
    << " of each experiment's duration. Floor cut: the box's pixels at most "
    << fmt("%.2f m", r.mad_floor_height) << " above the floor dropped before eqs. 1-2"
    << (r.mad_near_surface ? "; then, within each box, the pixels beyond the near surface (Otsu split, eq. 2's n) dropped (not for the sensitivity row)" : std::string())
    << (r.mad_ground_contact ? "; Exp. 1's floor-cut boxes ending at most " + fmt("%.2f", r.ground_contact_reach) + " m above the floor reach down to it (ground contact)" : std::string())
    << ". moth's times: one core of this machine, the method "
       "alone (no rendering, no detector); the study's: Python on a Jetson, YOLOv8 included.\n\n";
  s << "Table 1 (Exp. 1, one person standing and walking; 3D IoU vs the full-extent cuboid; "
       "misses count 0):\n\n";
  s << "| Method | moth mean IoU | moth CI 95 % | moth ms/frame | frames | found | study mean IoU "
       "| study CI 95 % | study ms/frame |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r.table1) {
    const UavStudyPaperRow* paper = nullptr;
    for (const auto& p : kUavStudyTable1) {
      if (p.method == row.method) paper = &p;
    }
    const std::string name = row_name(row.method, row.n, r.mad_floor_cut, r.mad_near_surface);
    s << "| " << name << " | " << fmt("%.3f", row.mean_iou) << " | " << fmt("%.3f", row.ci95)
      << " | " << fmt("%.2f", row.ms_per_frame) << " | " << row.frames << " | "
      << fmt("%.2f", row.found) << " | ";
    if (paper != nullptr) {
      s << fmt("%.3f", paper->mean_iou) << " | " << fmt("%.3f", paper->ci95) << " | "
        << fmt("%.1f", paper->ms_per_frame) << " |\n";
    } else {
      s << "- | - | - |\n";
    }
  }
  s << "\nTracking RMSE (confirmed tracks vs the cuboid centre; x = depth from the drone, y = "
       "lateral):\n\n";
  s << "| Exp. | Method | target | moth RMSE xy m | moth x m | moth y m | coverage | study |\n"
       "|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r.rmse) {
    std::string study = "-";
    if (row.target == 0) {
      if (row.experiment == 2) {
        study = fmt("%.2f m", row.method == UavMethod::kYoloUDisparity ? kUavStudyPersonRmseYoloU
                                                                        : kUavStudyPersonRmseMad);
      } else if (row.experiment == 3) {
        study = fmt("x %.4f m", kUavStudyTwoPeopleRmseX) + fmt(", y %.4f m", kUavStudyTwoPeopleRmseY);
      } else if (row.experiment == 4) {
        study = fmt("%.2f m", kUavStudyDroneRmse);
      }
    }
    const std::string target = row.target == 0 ? std::string("all") : std::to_string(row.target);
    const double n = row.method == UavMethod::kYoloMadVariant ? r.variant_n : r.mad_n;
    const std::string name = row_name(row.method, n, r.mad_floor_cut, r.mad_near_surface);
    if (row.method == UavMethod::kYoloMadVariant) study = "-";
    s << "| " << row.experiment << " | " << name << " | " << target << " | "
      << fmt("%.3f", row.rmse_xy) << " | " << fmt("%.3f", row.rmse_x) << " | "
      << fmt("%.3f", row.rmse_y) << " | " << fmt("%.2f", row.coverage) << " | " << study << " |\n";
  }
  s << "\nTargets (simulated, beside the study, not a comparison with real data): YOLO-MAD IoU "
       ">= 0.60, person RMSE <= 0.15 m, drone RMSE <= 0.25 m. Run time " << fmt("%.1f s", r.seconds) << ".\n";
  return s.str();
}

}  // namespace moth
