// moth-voxel-study: the HMD study's protocol on simulated data, Table 1 for moth's
// VoxelMotionPipeline next to the study's numbers (paper 000, Table 1, voxel grid columns).
//
//   moth-voxel-study [--seed N] [--mapping S] [--tracking S] [--rate HZ] [--offset M]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "moth/pipeline/voxel_study.hpp"

namespace {

void usage() {
  std::fprintf(stderr,
               "usage: moth-voxel-study [--seed N] [--mapping SECONDS] [--tracking SECONDS] [--rate HZ]\n"
               "                        [--offset METRES] [--resolution METRES] [--verbose]\n");
}

void row(const char* name, const moth::ErrorStats& s, double study_mean, double study_max, long long study_n) {
  std::printf("  %-18s %7.3f %7.3f %6lld   | %7.3f %7.3f %6lld\n", name, s.mean, s.max, static_cast<long long>(s.count),
              study_mean, study_max, study_n);
}

void column(const char* title, const moth::VoxelStudyRun& r, const moth::StudyTableColumn& s) {
  std::printf("%s\n  %-18s %7s %7s %6s   | %7s %7s %6s\n", title, "", "mean m", "max m", "n", "study", "max", "n");
  row("total error", r.position.total, s.total_mean, s.total_max, s.total_n);
  row("stationary error", r.position.stationary, s.stationary_mean, s.stationary_max, s.stationary_n);
  row("moving error", r.position.moving, s.moving_mean, s.moving_max, s.moving_n);
  std::printf("  detections/s %.2f (study %.2f), tracks %lld, false tracks %lld, false positions %lld, "
              "tracks while mapping %lld, %.2f ms/frame\n\n",
              r.detections_per_second, static_cast<double>(s.total_n) / 75.0, static_cast<long long>(r.tracks),
              static_cast<long long>(r.false_tracks), static_cast<long long>(r.false_positions),
              static_cast<long long>(r.mapping_false_tracks), 1000.0 * r.seconds_per_frame);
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
    if (a == "--seed") o.seed = std::strtoull(v, nullptr, 10);
    else if (a == "--mapping") o.mapping_duration = std::atof(v);
    else if (a == "--tracking") o.tracking_duration = std::atof(v);
    else if (a == "--rate") o.rate_hz = std::atof(v);
    else if (a == "--offset") o.pipeline.centre_offset = std::atof(v);
    else if (a == "--resolution") o.resolution = static_cast<float>(std::atof(v));
    else {
      usage();
      return 2;
    }
  }
  try {
    const moth::VoxelStudyReport r = moth::run_voxel_study(o);
    std::printf("HMD study protocol, simulated (seed %llu): %d frames at %.1f Hz, person in view %.1f s, "
                "%d entries into the view\n\n",
                static_cast<unsigned long long>(o.seed), r.frames, o.rate_hz, r.person_in_view_s, r.view_entries);
    column("moth, no map updates", r.without_updates, moth::kStudyVoxelNoUpdates);
    column("moth, map updates", r.with_updates, moth::kStudyVoxelWithUpdates);
    if (verbose) {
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
