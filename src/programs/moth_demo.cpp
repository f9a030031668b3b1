// moth-demo: moth's main job on built-in data, four perception pipelines on the simulator, each
// scored against ground truth next to its study's real-data numbers:
// - voxel: people walk in a simulated room seen by a static and a head-mounted rig; the rigs'
//   simulated HoloLens 2 long-throw depth frames go through the voxel pipeline
//   (moth/tools/sim_voxel_demo.hpp); pictures: a montage of overlay frames and a bird's-eye view
//   per rig;
// - cluster: the HMD study's protocol (head-mounted rig, one person, pose error and latency)
//   through the cluster pipeline (moth/tools/cluster_study.hpp), shortened;
// - lift: the UAV study's experiments on simulated stereo (moth/tools/uav_study.hpp: 2D boxes
//   lifted by YOLO-MAD and tracked), at a quarter of the image size and shortened;
// - humanoid: the humanoid study's track-and-follow (moth/tools/humanoid_demo.hpp: OS0-128 scan
//   labelled through camera masks -> person instance clouds -> threaded tracker -> follow goals
//   -> a simulated robot), one figure-eight lap at half the study's scan columns.
// With --tracker-only, a simulated detector (noise, misses, clutter) feeds the ground-plane
// tracker instead (moth/tools/sim_tracking.hpp).
//
//   moth-demo [--pipelines voxel,cluster,lift,humanoid] [--tracker-only] [--seed N] [--people N]
//             [--duration S] [--rate HZ] [--out DIR] ...
// Exit codes: 0 done, 1 error while running, 2 bad command line.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <string>
#include <string_view>
#include <vector>

#include "moth/eval/hota.hpp"
#include "moth/tools/cluster_study.hpp"
#include "moth/tools/humanoid_demo.hpp"
#include "moth/tools/uav_study.hpp"
#include "moth/tools/sim_tracking.hpp"
#include "moth/tools/sim_voxel_demo.hpp"
#include "moth/tools/voxel_study.hpp"

#ifdef MOTH_HAVE_OPENCV
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "moth/tools/sim_voxel_pictures.hpp"
#endif

namespace fs = std::filesystem;

namespace {

#ifdef MOTH_HAVE_OPENCV
cv::Scalar colour(std::int64_t id) {
  static const cv::Scalar kPalette[] = {{230, 25, 75},  {60, 180, 75},  {0, 130, 200}, {245, 130, 48},
                                        {145, 30, 180}, {70, 240, 240}, {240, 50, 230}, {128, 128, 0},
                                        {0, 128, 128},  {170, 110, 40}};
  const auto& c = kPalette[static_cast<std::size_t>(id) % 10];
  return {c[2], c[1], c[0]};  // RGB → BGR
}

/// Bird's-eye view: ground truth thin and light, tracks thick, the rig's path dashed grey.
void draw_bev(const moth::SimRigReport& rep, const Eigen::Vector2d& room, const fs::path& path) {
  const int ppm = 80, margin = 40;  // pixels per metre
  const int w = static_cast<int>(room.x() * ppm) + 2 * margin, h = static_cast<int>(room.y() * ppm) + 2 * margin + 40;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](const Eigen::Vector2d& p) {  // world x right, y up
    return cv::Point(margin + static_cast<int>(std::lround(p.x() * ppm)),
                     h - 40 - margin - static_cast<int>(std::lround(p.y() * ppm)));
  };
  for (int x = 0; x <= static_cast<int>(room.x()); ++x)
    cv::line(img, px({x, 0}), px({x, room.y()}), cv::Scalar(235, 235, 235), 1);
  for (int y = 0; y <= static_cast<int>(room.y()); ++y)
    cv::line(img, px({0, y}), px({room.x(), y}), cv::Scalar(235, 235, 235), 1);
  cv::rectangle(img, px({0, 0}), px({room.x(), room.y()}), cv::Scalar(0, 0, 0), 2);
  for (std::size_t i = 1; i < rep.rig_path.size(); i += 2)
    cv::line(img, px(rep.rig_path[i - 1]), px(rep.rig_path[i]), cv::Scalar(150, 150, 150), 1);
  if (!rep.rig_path.empty()) cv::circle(img, px(rep.rig_path.back()), 6, cv::Scalar(80, 80, 80), cv::FILLED);
  for (const auto& [id, pts] : rep.truth) {
    cv::Scalar c = colour(id) * 0.35 + cv::Scalar(255, 255, 255) * 0.65;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (pts[i].time - pts[i - 1].time > 0.5) continue;  // out of view in between
      cv::line(img, px(pts[i - 1].position), px(pts[i].position), c, 6, cv::LINE_AA);
    }
  }
  for (const auto& [id, pts] : rep.tracks) {
    const cv::Scalar c = colour(id);
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (pts[i].time - pts[i - 1].time > 0.5) continue;
      cv::line(img, px(pts[i - 1].position), px(pts[i].position), c, 2, cv::LINE_AA);
    }
    if (!pts.empty()) {
      cv::circle(img, px(pts.back().position), 4, c, cv::FILLED);
      cv::putText(img, std::to_string(id), px(pts.back().position) + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, c, 1);
    }
  }
  char caption[256];
  std::snprintf(caption, sizeof caption, "rig '%s': ground truth (wide, light) vs tracks (thin, id)   HOTA %.1f  MOTA %.1f  IDF1 %.1f",
                rep.rig.c_str(), 100 * moth::mean_over_alphas(rep.hota.hota), 100 * rep.clear.mota,
                100 * rep.identity.idf1);
  cv::putText(img, caption, cv::Point(margin, h - 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(path.string(), img)) throw std::runtime_error("cannot write " + path.string());
}
#endif

}  // namespace

int tracker_only(const moth::SimTrackingOptions& options, const fs::path& out) {
  try {
    std::printf("moth-demo: %d people walking for %.0f s in a 10 x 8 m room, %.1f Hz, seed %llu\n", options.people,
                options.duration, options.rate_hz, static_cast<unsigned long long>(options.seed));
    std::printf("  detector: simulated (range-dependent noise, misses when partly hidden, clutter)\n");
    std::printf("  tracker:  2D constant-velocity KF, Mahalanobis chi2 gate, GNN, 3-of-5 confirmation\n\n");
    const moth::SimTrackingReport report = moth::run_sim_tracking(options);
    std::printf("%-7s %6s %6s %6s %6s %6s %5s %6s %7s | %-25s %-25s %-25s %6s\n", "rig", "HOTA", "DetA", "AssA",
                "MOTA", "IDF1", "IDSW", "frags", "tracks", "error total mean/max (n)", "stationary mean/max (n)",
                "moving mean/max (n)", "time");
    for (const auto& r : report.rigs) {
      const auto& p = r.position;
      char tot[64], sta[64], mov[64];
      std::snprintf(tot, sizeof tot, "%.3f / %.3f m (%lld)", p.total.mean, p.total.max, static_cast<long long>(p.total.count));
      std::snprintf(sta, sizeof sta, "%.3f / %.3f m (%lld)", p.stationary.mean, p.stationary.max,
                    static_cast<long long>(p.stationary.count));
      std::snprintf(mov, sizeof mov, "%.3f / %.3f m (%lld)", p.moving.mean, p.moving.max, static_cast<long long>(p.moving.count));
      std::printf("%-7s %6.1f %6.1f %6.1f %6.1f %6.1f %5lld %6lld %7zu | %-25s %-25s %-25s %5.2fs\n", r.rig.c_str(),
                  100 * moth::mean_over_alphas(r.hota.hota), 100 * moth::mean_over_alphas(r.hota.det_a),
                  100 * moth::mean_over_alphas(r.hota.ass_a), 100 * r.clear.mota, 100 * r.identity.idf1,
                  static_cast<long long>(r.clear.id_switches), static_cast<long long>(r.clear.fragmentations),
                  r.tracks.size(), tot, sta, mov, r.seconds);
    }
    std::printf("\n(HOTA/CLEAR/IDF1 with similarity 1 - d/2 m; position errors planar, pairs within 1 m;\n"
                " ground truth = people at least 10%% visible from the rig, by ray casting)\n");
#ifdef MOTH_HAVE_OPENCV
    fs::create_directories(out);
    for (const auto& r : report.rigs) {
      const fs::path png = out / ("bev_" + r.rig + ".png");
      draw_bev(r, report.room_size, png);
      std::printf("wrote %s\n", png.string().c_str());
    }
#else
    std::printf("(built without OpenCV: no bird's-eye-view PNG)\n");
#endif
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moth-demo: error: %s\n", e.what());
    return 1;
  }
}

namespace {

// One row of the accuracy and speed table.
void print_voxel_row(const char* name, const moth::SimVoxelRigReport& r) {
  const auto& s = r.scores;
  const auto& p = s.position;
  std::printf("%-22s %5.1f %5.1f %5.1f %6.1f %5.1f %5lld %6zu | %5.3f/%5.3f %5.3f/%5.3f %5.3f/%5.3f %6lld | %5.1f ms\n", name,
              100 * moth::mean_over_alphas(s.hota.hota), 100 * moth::mean_over_alphas(s.hota.det_a),
              100 * moth::mean_over_alphas(s.hota.ass_a), 100 * s.clear.mota, 100 * s.identity.idf1,
              static_cast<long long>(s.clear.id_switches), s.tracks.size(), p.total.mean, p.total.max,
              p.stationary.mean, p.stationary.max, p.moving.mean, p.moving.max,
              static_cast<long long>(p.total.count), r.pipeline_ms_per_frame);
}

int voxel_demo(const moth::SimVoxelDemoOptions& o, const fs::path& out) {
#ifdef MOTH_HAVE_OPENCV
  std::printf("moth-demo: pictures -> %s/montage_static.png, %s/montage_hmd.png (overlay frames),\n"
              "                       %s/bev_static.png, %s/bev_hmd.png (bird's-eye views)\n",
              out.string().c_str(), out.string().c_str(), out.string().c_str(), out.string().c_str());
#else
  std::printf("moth-demo: built without OpenCV: no pictures (montage, bird's-eye view)\n");
  (void)out;
#endif
  std::printf("scene:    %d people walking %.0f s in the simulated 10 x 8 m room (seed %llu); nobody maps the room\n"
              "          first: people are in view from the first frame\n",
              o.people, o.duration, static_cast<unsigned long long>(o.seed));
  std::printf("sensor:   simulated HoloLens 2 long-throw depth, 320x288 range image, %.1f Hz, exact poses; rigs\n"
              "          'static' (corner, 2.2 m high) and 'hmd' (worn, walking the room)\n", o.rate_hz);
  std::printf("pipeline: VoxelMotionPipeline, presets::hololens2_long_throw (10 cm voxels, map updates on),\n"
              "          centre_offset 0.1 m (moth-voxel-study's setting for this simulator's ground truth)\n\n");
  const moth::SimVoxelDemoReport report = moth::run_sim_voxel_demo(o);
  std::printf("%-22s %5s %5s %5s %6s %5s %5s %6s | %-11s %-11s %-11s %6s | %s\n", "", "HOTA", "DetA", "AssA", "MOTA",
              "IDF1", "IDSW", "tracks", "total m", "stationary", "moving", "pairs", "pipeline");
  std::printf("%-22s %5s %5s %5s %6s %5s %5s %6s | %-11s %-11s %-11s %6s | %s\n", "", "", "", "", "", "", "", "",
              "mean/max", "mean/max", "mean/max", "", "per frame");
  for (const auto& r : report.rigs) {
    const std::string name = "moth, sim rig " + r.scores.rig;
    print_voxel_row(name.c_str(), r);
  }
  const moth::StudyTableColumn& s = moth::kStudyVoxelWithUpdates;
  std::printf("%-22s %5s %5s %5s %6s %5s %5s %6s | %5.3f/%5.3f %5.3f/%5.3f %5.3f/%5.3f %6lld | %s\n",
              "HMD study, real data", "-", "-", "-", "-", "-", "-", "-", s.total_mean, s.total_max, s.stationary_mean,
              s.stationary_max, s.moving_mean, s.moving_max, static_cast<long long>(s.total_n), "not reported");
  std::printf("\nConditions. moth rows: simulated frames, %d people, exact sensor pose, no latency; ground truth =\n"
              "people at least %.0f%% visible from the rig (ray casting), position = centre of the body's box;\n"
              "HOTA/CLEAR/IDF1 with similarity 1 - d/2 m; position errors planar, pairs within 1 m. Pipeline time:\n"
              "VoxelMotionPipeline::step on this machine, one thread (rendering excluded: %.1f / %.1f ms per frame).\n"
              "HMD study row: Bosing, Puljiz & Hein, VAM-HRI 2023, Table 1, voxel grid with map updates: one person\n"
              "carrying a marker, a real HoloLens 2 on a table, its own pose estimate and network delay, %lld\n"
              "positions in 97 s; no multi-object scores. A simulated result beside a real-data one, not a ranking.\n",
              o.people, 100 * o.min_visible_fraction, report.rigs.empty() ? 0.0 : report.rigs[0].render_ms_per_frame,
              report.rigs.size() < 2 ? 0.0 : report.rigs[1].render_ms_per_frame, static_cast<long long>(s.total_n));
#ifdef MOTH_HAVE_OPENCV
  for (const auto& f : moth::write_sim_voxel_pictures(report, out)) std::printf("wrote %s\n", f.string().c_str());
#endif
  return 0;
}

// The cluster pipeline on the HMD study's protocol (matched conditions), shortened to
// `mapping` + `tracking` seconds; one table beside the study's clustering column.
void cluster_demo(std::uint64_t seed, double mapping, double tracking) {
  moth::ClusterStudyOptions o;
  o.protocol.seed = seed;
  o.protocol.mapping_duration = mapping;
  o.protocol.tracking_duration = tracking;
  std::printf("\n== cluster pipeline (HMD study's clustering method) ==\n");
  std::printf("scene:    the HMD study's protocol, simulated: a head-mounted HoloLens 2 long-throw camera (5 Hz) maps\n"
              "          the room for %.0f s, then one person walks for %.0f s (the study: 97 s); head-pose error and\n"
              "          latency as the study's conditions (moth-cluster-study's matched protocol), seed %llu\n",
              mapping, tracking, static_cast<unsigned long long>(seed));
  std::printf("pipeline: DepthToCloud -> RANSAC ground -> adaptive clusterer (Yan, Duckett & Bellotto 2020) -> person\n"
              "          box and size classifier -> ground-plane tracker (ClusterPipeline)\n\n");
  const moth::ClusterStudyReport r = moth::run_cluster_study(o);
  const moth::StudyTableColumn& s = moth::kStudyClustering;
  std::printf("%-26s | %-19s %-19s %-19s | %9s | %s\n", "", "total mean/max (n)", "stationary", "moving",
              "frames", "pipeline per frame");
  auto row = [](const char* name, const moth::PositionErrorReport& p) {
    std::printf("%-26s | %5.3f/%5.3f (%4lld) %5.3f/%5.3f (%4lld) %5.3f/%5.3f (%4lld) |", name, p.total.mean,
                p.total.max, static_cast<long long>(p.total.count), p.stationary.mean, p.stationary.max,
                static_cast<long long>(p.stationary.count), p.moving.mean, p.moving.max,
                static_cast<long long>(p.moving.count));
  };
  row("moth, detection centroids", r.run.raw);
  std::printf(" %4d/%4d | %.1f ms mean, %.1f ms max\n", r.frames_processed, r.frames_given,
              1e3 * r.run.seconds_per_frame, 1e3 * r.max_seconds_per_frame);
  row("moth, track output", r.run.position);
  std::printf(" %9s |\n", "");
  std::printf("%-26s | %5.3f/%5.3f (%4lld) %5.3f/%5.3f (%4lld) %5.3f/%5.3f (%4lld) | %9s | %s\n",
              "HMD study, real data", s.total_mean, s.total_max, static_cast<long long>(s.total_n),
              s.stationary_mean, s.stationary_max, static_cast<long long>(s.stationary_n), s.moving_mean, s.moving_max,
              static_cast<long long>(s.moving_n), "-", "kept up at 5 Hz");
  std::printf("\nConditions. moth rows: simulated frames, one person, planar error of the head marker's floor point\n"
              "(registered as the study does), %.0f s walk, one seed; pipeline time: depth -> cloud -> tracks on this\n"
              "machine, one thread, rendering excluded. Study row: Bosing, Puljiz & Hein, VAM-HRI 2023, Table 1,\n"
              "clustering column: a real HoloLens 2, 97 s. %lld false tracks while tracking. moth-cluster-study\n"
              "--seeds 10 gives the full-length numbers (README).\n",
              tracking, static_cast<long long>(r.run.false_tracks));
}

// The lifting pipeline on the UAV study's experiments, simulated at `scale` of the image size and
// `duration` of the experiments' length; one table beside the study's Table 1 and RMSE.
moth::UavStudyOptions lift_options(std::uint64_t seed, double scale, double duration) {
  moth::UavStudyOptions o;
  o.seeds = 1;
  o.first_seed = seed;
  o.image_scale = scale;
  o.duration_scale = duration;
  o.iou_frame_stride = 2;
  o.variant_n = 0.0;
  return o;
}

// `report`: run_uav_study(o), run by the caller (possibly on another thread).
void lift_demo(const moth::UavStudyOptions& o, std::future<moth::UavStudyReport>& report) {
  const std::uint64_t seed = o.first_seed;
  const double scale = o.image_scale, duration = o.duration_scale;
  std::printf("\n== lift pipeline (UAV study's YOLO-MAD) ==\n");
  std::printf("scene:    the UAV study's four experiments, simulated: a hovering drone's stereo camera (ZED-2i-like,\n"
              "          12 cm baseline, 15 Hz) at %.0f%% of 1280 x 720, %.0f%% of each experiment's length, seed %llu;\n"
              "          2D boxes from a simulated YOLOv8 (sim::SimulatedBoxDetector), %s\n",
              100 * scale, 100 * duration, static_cast<unsigned long long>(seed), o.disparity_name.c_str());
  std::printf("pipeline: boxes -> MadLifter (n = 15) on the disparity -> 3D constant-velocity KF, Hungarian per label\n"
              "          (BoxLiftPipeline)\n\n");
  const moth::UavStudyReport r = report.get();
  std::printf("%-24s | %-16s %-8s | %-24s\n", "exp. 1 (3D IoU)", "moth IoU +- CI", "ms/frame",
              "UAV study IoU +- CI, ms");
  for (const moth::UavIouRow& row : r.table1) {
    if (row.method == moth::UavMethod::kYoloMadVariant) continue;
    std::string paper = "-";
    for (const auto& pr : moth::kUavStudyTable1) {
      if (pr.method == row.method) {
        char b[64];
        std::snprintf(b, sizeof b, "%.3f +- %.3f, %.1f", pr.mean_iou, pr.ci95, pr.ms_per_frame);
        paper = b;
      }
    }
    std::printf("%-24s | %5.3f +- %5.3f  %8.2f | %-24s\n", moth::uav_method_name(row.method), row.mean_iou, row.ci95,
                row.ms_per_frame, paper.c_str());
  }
  std::printf("%-24s | %-16s %-8s | %-24s\n", "exp. 2-4 (track RMSE)", "moth xy m (cov.)", "", "UAV study, m");
  for (const moth::UavRmseRow& row : r.rmse) {
    if (row.method != moth::UavMethod::kYoloMad || row.target != 0) continue;
    const double paper = row.experiment == 2 ? moth::kUavStudyPersonRmseMad
                         : row.experiment == 4 ? moth::kUavStudyDroneRmse
                                               : std::hypot(moth::kUavStudyTwoPeopleRmseX, moth::kUavStudyTwoPeopleRmseY);
    char name[40];
    std::snprintf(name, sizeof name, "exp. %d, YOLO-MAD", row.experiment);
    if (row.samples == 0) {
      std::printf("%-24s | %-16s %8s | %.2f\n", name, "no track yet", "", paper);
    } else {
      std::printf("%-24s | %5.3f (%3.0f%%)     %8s | %.2f\n", name, row.rmse_xy, 100 * row.coverage, "", paper);
    }
  }
  std::printf("\nConditions. moth rows: simulated stereo at %d x %d, one seed, the study's experiments shortened\n"
              "(coverage: share of frames with a matched confirmed track; 'no track yet': none in the shortened run);\n"
              "IoU of world-axis boxes against the person's full-extent cuboid; time: each method's own work per\n"
              "frame on this machine, one thread, without rendering and without the 2D detector (the study's\n"
              "times include YOLOv8 on a Jetson). Study: \"Vision Based Object Detection for UAV Applications\"\n"
              "(no authors or year in its text), Table 1 and RMSE figures, real ZED 2i data (exp. 3: the\n"
              "horizontal RMSE from its x and y). moth-uav-study --seeds 3 gives the full-size numbers (README).\n",
              r.width, r.height);
}

// The humanoid perception engine's track-and-follow loop; one table beside the study's Table II.
// `report`: run_humanoid_demo(o), run by the caller (possibly on another thread).
void humanoid_demo(const moth::HumanoidDemoOptions& o, std::future<moth::HumanoidDemoReport>& report) {
  std::printf("\n== humanoid pipeline (humanoid study's track-and-follow) ==\n");
  std::printf("scene:    the humanoid study's scene (a), simulated: a person walks %d figure-eight lap(s) of two 4 m\n"
              "          loops at 0.8 m/s; a robot head (OS0-128 LiDAR, 128 x %d at 10 Hz, and a colour camera\n"
              "          seen through simulated segmentation masks with mask noise) follows on a first-order robot,\n"
              "          seed %llu\n",
              o.laps, o.columns, static_cast<unsigned long long>(o.seed));
  std::printf("pipeline: scan labelled through the mask (eq. 1%s) -> person instance clouds -> centroids -> 3D\n"
              "          constant-velocity tracker on its own thread (births at once, U = 20) -> FollowTarget (2 m\n"
              "          standoff on the line to the robot, 2 Hz goals) (run_humanoid_follow)\n\n",
              o.z_buffer ? ", z-buffer" : "");
  const moth::HumanoidDemoReport r = report.get();
  std::printf("%-28s | %-15s | %-22s | %-20s\n", "", "X / Y ADE, m", "along / across / dist.", "perception per frame");
  auto row = [](const char* name, const moth::FollowErrorReport& e) {
    std::printf("%-28s | %6.3f / %6.3f | %5.3f / %5.3f / %5.3f  |", name, e.ade.x(), e.ade.y(), e.ade_along,
                e.ade_across, e.mean_distance);
  };
  char name[64];
  std::snprintf(name, sizeof name, "moth, walk (%lld)", static_cast<long long>(r.walk.count));
  row(name, r.walk);
  std::printf(" %.1f ms mean, %.1f ms max\n", r.perception_ms_per_frame, r.perception_ms_max);
  std::snprintf(name, sizeof name, "moth, after 5 s (%lld)", static_cast<long long>(r.settled.count));
  row(name, r.settled);
  std::printf("\n");
  for (const moth::HumanoidStudyTrial& t : moth::kHumanoidStudyTable2) {
    std::snprintf(name, sizeof name, "humanoid study, trial %d", t.trial);
    std::printf("%-28s | %6.3f / %6.3f | %-22s | %s\n", name, t.ade_x, t.ade_y, "-",
                t.trial == 1 ? "8-10 Hz, with segmentation" : "");
  }
  std::printf("\nConditions. moth rows: simulated, one seed, %zu frames (%.1f s), following in %zu; camera %d x %d\n"
              "(the study's 1280 x 720 scaled), masks from the simulator's labels (no segmentation network);\n"
              "%.2f %% of the %zu scan points labelled person lie off the person. ADE (eq. 5) per world axis, the\n"
              "walk from its start to 2 s before its end; along/across the person's travel, distance planar.\n"
              "Perception time on this machine: labelling, instance clouds, tracker (threaded, waited for) and\n"
              "follow, rendering excluded (%.1f ms per frame). Study rows: Mishra, Griffin, Sathyanarayana et al.,\n"
              "ICRA 2022, Table II: Atlas following a person on a figure-eight (trials 1-2 flat ground, 3 rough\n"
              "terrain), motion capture; its engine ran at 8-10 Hz including RefineNet segmentation (i7-8th gen,\n"
              "GTX 1050 Ti). The world-axis split depends on how the path lies (the study's lab is long in X);\n"
              "examples/humanoid_follow gives the study's full rig (README). Simulated beside real, not a ranking.\n",
              r.frames, r.simulated_seconds, r.following_frames, r.camera_width, r.camera_height,
              r.person_points ? 100.0 * static_cast<double>(r.wrong_person_points) / static_cast<double>(r.person_points) : 0.0,
              r.person_points, r.render_ms_per_frame);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"moth-demo: moth's main job on the built-in simulator"};
  app.footer("Default: four pipelines on the simulator, each scored against ground truth beside its study:\n"
             "voxel (HoloLens 2 depth -> moving voxels -> tracks; pictures), cluster (HMD protocol -> clusters\n"
             "-> tracks), lift (stereo boxes -> YOLO-MAD -> tracks), humanoid (LiDAR scan x camera masks ->\n"
             "person tracks -> track-and-follow).\n"
             "--tracker-only: a simulated detector feeds the tracker (no perception).\n"
             "Exit codes: 0 done, 1 error while running, 2 bad command line.");
  bool tracker = false, serial = false;
  std::uint64_t seed = 20240611;
  int people = 4, pictures = 12;
  double duration = 40.0, rate = 5.0, q = 1.0, gate = 0.999;
  std::string out = "moth-demo-out";
  std::vector<std::string> pipelines{"voxel", "cluster", "lift", "humanoid"};
  // 50 s: the cluster protocol registers the truth on four stops of the person; a 30 s walk has
  // three (seed 20240611), and the run stops with that error.
  double cluster_seconds = 50.0, lift_scale = 0.5, lift_duration = 0.2;
  moth::HumanoidDemoOptions humanoid_options;
  app.add_flag("--tracker-only", tracker, "the tracker on a simulated detector instead of the pipelines");
  app.add_flag("--serial", serial,
               "one pipeline at a time (by default lift and humanoid run on a second thread beside voxel and cluster)");
  app.add_option("--pipelines", pipelines, "comma-separated: voxel, cluster, lift, humanoid")
      ->delimiter(',')
      ->check(CLI::IsMember({"voxel", "cluster", "lift", "humanoid"}))
      ->capture_default_str();
  app.add_option("--cluster-seconds", cluster_seconds, "cluster: the person's walk, s (the study: 97)")
      ->check(CLI::Range(10.0, 600.0))->capture_default_str();
  app.add_option("--lift-scale", lift_scale, "lift: image scale of the 1280 x 720 stereo camera")
      ->check(CLI::Range(0.1, 1.0))->capture_default_str();
  app.add_option("--lift-duration", lift_duration, "lift: share of each experiment simulated")
      ->check(CLI::Range(0.05, 1.0))->capture_default_str();
  app.add_option("--humanoid-columns", humanoid_options.columns, "humanoid: OS0-128 columns (the study: 2048)")
      ->check(CLI::IsMember({1024, 2048}))->capture_default_str();
  app.add_option("--humanoid-camera-scale", humanoid_options.camera_scale,
                 "humanoid: colour camera size as a share of 1280 x 720 (the study: 1)")
      ->check(CLI::Range(0.1, 1.0))->capture_default_str();
  app.add_option("--seed", seed, "scene and noise seed")->capture_default_str();
  app.add_option("--people", people, "people walking")->check(CLI::Range(1, 32))->capture_default_str();
  app.add_option("--duration", duration, "seconds simulated")->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  app.add_option("--rate", rate, "frames per second (HoloLens 2 long throw: 5)")
      ->check(CLI::Range(0.1, 60.0))->capture_default_str();
  app.add_option("--out", out, "folder for the pictures")->capture_default_str();
  app.add_option("--pictures", pictures, "frames per rig in the montage (voxel pipeline)")
      ->check(CLI::Range(0, 64))->capture_default_str();
  app.add_option("--q", q, "tracker-only: acceleration spectral density, m^2/s^3")->capture_default_str();
  app.add_option("--gate", gate, "tracker-only: chi-square gate probability")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    if (tracker) {
      moth::SimTrackingOptions options;
      options.seed = seed;
      options.people = people;
      options.duration = duration;
      options.rate_hz = rate;
      options.acceleration_psd = q;
      options.gate_probability = gate;
      return tracker_only(options, out);
    }
    const auto wanted = [&](std::string_view name) {
      return std::find(pipelines.begin(), pipelines.end(), name) != pipelines.end();
    };
    const bool voxel = wanted("voxel"), cluster = wanted("cluster"), lift = wanted("lift"),
               humanoid = wanted("humanoid");
    if (!voxel) {
      std::printf("moth-demo: no pictures (they come from the voxel pipeline; add voxel to --pipelines)\n");
    }
    // Two pipelines at a time (the build machine has two cores): lift and humanoid run on a
    // second thread while voxel and cluster run here; the tables print in order.
    if (humanoid && app.count("--seed") > 0) humanoid_options.seed = seed;  // else seed 1, the README's
    const moth::UavStudyOptions uav_options = lift_options(20250601, lift_scale, lift_duration);
    std::promise<moth::UavStudyReport> lift_promise;
    std::promise<moth::HumanoidDemoReport> humanoid_promise;
    std::future<moth::UavStudyReport> lift_report = lift_promise.get_future();
    std::future<moth::HumanoidDemoReport> humanoid_report = humanoid_promise.get_future();
    auto second = [&] {
      if (lift) {
        try {
          lift_promise.set_value(moth::run_uav_study(uav_options));
        } catch (...) {
          lift_promise.set_exception(std::current_exception());
        }
      }
      if (humanoid) {
        try {
          humanoid_promise.set_value(moth::run_humanoid_demo(humanoid_options));
        } catch (...) {
          humanoid_promise.set_exception(std::current_exception());
        }
      }
    };
    std::future<void> second_done;
    if (serial) {
      second_done = std::async(std::launch::deferred, second);
    } else {
      second_done = std::async(std::launch::async, second);
    }
    if (voxel) {
      moth::SimVoxelDemoOptions o;
      o.seed = seed;
      o.people = people;
      o.duration = duration;
      o.rate_hz = rate;
      o.pictures = pictures;
      if (const int rc = voxel_demo(o, out); rc != 0) return rc;
    }
    if (cluster) cluster_demo(seed, 10.0, cluster_seconds);
    second_done.get();  // with --serial: runs lift and humanoid now
    if (!serial && (lift || humanoid) && (voxel || cluster)) {
      std::printf("\n(lift and humanoid ran on a second thread beside voxel and cluster, --serial: one at a time;\n"
                  " each pipeline's time per frame is measured in its own thread)\n");
    }
    if (lift) lift_demo(uav_options, lift_report);
    if (humanoid) humanoid_demo(humanoid_options, humanoid_report);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moth-demo: error: %s\n", e.what());
    return 1;
  }
}
