// moth-voxel-study: the HMD study's protocols on simulated data, Table 1 for moth's
// VoxelMotionPipeline next to the study's numbers (Bösing, Puljiz & Hein, VAM-HRI 2023, Table 1, voxel grid columns,
// from Experiment 3: 97 s of a person walking inside a tracking area).
//
//   moth-voxel-study [--protocol tracking|entries] [--seed N] [--mapping S] [--tracking S]
//                    [--rate HZ] [--offset M] [--resolution M] [--hold FRAMES] [--verbose]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "moth/tools/voxel_study.hpp"

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: moth-voxel-study [--protocol tracking|entries] [--seed N] [--mapping SECONDS]\n"
               "                        [--tracking SECONDS] [--rate HZ] [--offset METRES]\n"
               "                        [--resolution METRES] [--hold FRAMES] [--verbose]\n"
               "  tracking: Experiment 3, the source of Table 1 (30 s mapping, 97 s walk in view; default)\n"
               "  entries:  Experiment 1 (80 s mapping, 75 s with six entries into the view)\n"
               "  --hold:   frames a dynamic voxel is held out of the map with map updates (0: none)\n");
}

void row(const char* name, const moth::ErrorStats& s, double study_mean, double study_max, long long study_n) {
  std::printf("  %-18s %7.3f %7.3f %6lld   | %7.3f %7.3f %6lld\n", name, s.mean, s.max, static_cast<long long>(s.count),
              study_mean, study_max, study_n);
}

void column(const char* title, const moth::VoxelStudyRun& r, const moth::StudyTableColumn& s,
            const moth::VoxelStudyReport& report) {
  std::printf("%s\n  %-18s %7s %7s %6s   | %7s %7s %6s\n", title, "", "mean m", "max m", "n", "study", "max", "n");
  row("total error", r.position.total, s.total_mean, s.total_max, s.total_n);
  row("stationary error", r.position.stationary, s.stationary_mean, s.stationary_max, s.stationary_n);
  row("moving error", r.position.moving, s.moving_mean, s.moving_max, s.moving_n);
  const long long n = static_cast<long long>(r.position.total.count);
  std::printf("  detections/s       %7.2f (%lld / %.0f s)          | %7.2f (%lld / %.0f s)\n", r.detections_per_second, n,
              report.tracking_seconds, static_cast<double>(s.total_n) / moth::kStudyTrackingSeconds,
              static_cast<long long>(s.total_n), moth::kStudyTrackingSeconds);
  // The study gives no in-view count; its share is of every frame of the recording (5 Hz × 97 s).
  const double study_frames = 5.0 * moth::kStudyTrackingSeconds;
  std::printf("  detection share    %6.1f %% of %d in-view frames | %6.1f %% of %.0f frames\n",
              report.possible_frames > 0 ? 100.0 * static_cast<double>(n) / report.possible_frames : 0.0,
              report.possible_frames, 100.0 * static_cast<double>(s.total_n) / study_frames, study_frames);
  std::printf("  tracks %lld, false tracks %lld, false positions %lld, tracks while mapping %lld, %.2f ms/frame\n\n",
              static_cast<long long>(r.tracks), static_cast<long long>(r.false_tracks),
              static_cast<long long>(r.false_positions), static_cast<long long>(r.mapping_false_tracks),
              1000.0 * r.seconds_per_frame);
}

}  // namespace

int main(int argc, char** argv) {
  moth::VoxelStudyOptions o;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    }
    if (a == "--verbose") {
      verbose = true;
      continue;
    }
    if (i + 1 >= argc) {
      usage();
      return 2;
    }
    const char* v = argv[++i];
    if (a == "--protocol") {
      if (std::strcmp(v, "tracking") == 0) o.protocol = moth::StudyProtocol::kTracking;
      else if (std::strcmp(v, "entries") == 0) o.protocol = moth::StudyProtocol::kEntries;
      else {
        usage();
        return 2;
      }
    } else if (a == "--seed") o.seed = std::strtoull(v, nullptr, 10);
    else if (a == "--mapping") o.mapping_duration = std::atof(v);
    else if (a == "--tracking") o.tracking_duration = std::atof(v);
    else if (a == "--rate") o.rate_hz = std::atof(v);
    else if (a == "--offset") o.pipeline.pipeline.centre_offset = std::atof(v);
    else if (a == "--resolution") o.pipeline.map.resolution = static_cast<float>(std::atof(v));
    else if (a == "--hold") o.pipeline.differencer.hold_frames = std::atoi(v);
    else {
      usage();
      return 2;
    }
  }
  try {
    const moth::VoxelStudyReport r = moth::run_voxel_study(o);
    const bool tracking = r.protocol == moth::StudyProtocol::kTracking;
    std::printf("HMD study, %s, simulated (seed %llu): %.0f s mapping + %.0f s %s, %d frames at %.1f Hz,\n"
                "person in view %.1f s (%d tracking frames), %d entries into the view\n\n",
                tracking ? "Experiment 3 (tracking area, Table 1)" : "Experiment 1 (six entries)",
                static_cast<unsigned long long>(o.seed), r.mapping_seconds, r.tracking_seconds,
                tracking ? "walking in the tracking area" : "entering and leaving the view", r.frames, o.rate_hz,
                r.person_in_view_s, r.possible_frames, r.view_entries);
    column("moth, no map updates", r.without_updates, moth::kStudyVoxelNoUpdates, r);
    column("moth, map updates", r.with_updates, moth::kStudyVoxelWithUpdates, r);
    if (verbose) {
      // Per tracking frame: the person's truth, then per configuration the dynamic voxels,
      // clusters (person-classified), detections, tracks, and the nearest track and its error.
      std::printf("per frame: t s, person vis %%, speed m/s, x y | no map updates: vox clu(pers) det trk, "
                  "track err m | map updates: same\n");
      for (std::size_t i = 0; i < r.frame_list.size(); ++i) {
        const moth::StudyFrame& f = r.frame_list[i];
        std::printf("  %7.2f %5.1f %4.2f %5.2f %5.2f", f.time, 100.0 * f.visible_fraction, f.speed, f.position.x(),
                    f.position.y());
        for (const auto* run : {&r.without_updates, &r.with_updates}) {
          const moth::StudyRunFrame& q = run->frame_list[i];
          std::printf(" | %4d %2d(%d) %2d %2d ", q.dynamic_voxels, q.clusters, q.person_clusters, q.detections,
                      q.tracks);
          if (q.track != moth::kNoTrack) std::printf("%3lld %5.3f", static_cast<long long>(q.track), q.error);
          else std::printf("  -     - ");
        }
        std::printf("\n");
      }
      for (const auto* run : {&r.without_updates, &r.with_updates}) {
        std::printf("false positions (%s):\n", run->map_updates ? "map updates" : "no map updates");
        for (const auto& f : run->false_position_list) {
          std::printf("  t %7.2f s  track %3lld  at (%.2f, %.2f)\n", f.time, static_cast<long long>(f.track),
                      f.position.x(), f.position.y());
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moth-voxel-study: %s\n", e.what());
    return 1;
  }
  return 0;
}
