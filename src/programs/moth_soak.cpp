// moth-soak: the soak run (moth/tools/soak.hpp). VoxelMotionPipeline with a HoloLens 2 preset on
// simulated depth frames while the head-mounted rig walks laps through a building with people
// and comes back; records memory, map size and frame time per frame, plots them, and checks the
// goals (memory bounded, frame time stable, no output lost).
//
//   moth-soak [--preset long-throw|ahat] [--duration S] [--rate HZ] [--seed N] [--frames N]
//             [--start S] [--people N] [--eviction-radius M] [--out DIR] [--quiet]
//   moth-soak --plot-only DIR/soak_<preset>.csv [--out DIR]   (re-plot and summarise a CSV,
//                                                              e.g. of an unfinished run)
//
// Writes DIR/soak_<preset>.csv (one row per frame, flushed every 50 frames), DIR/tracks_<preset>.csv
// (frame,time,track_id,label,x,y; world frame, m), DIR/soak_<preset>.png (memory, map size and
// frame time against time; needs OpenCV) and DIR/soak_<preset>_summary.txt (the goals).
//
// Exit codes: 0 run complete and every goal met, 1 the run failed (message on stderr), 2 bad
// arguments, 3 run complete but a goal was missed.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/tools/soak.hpp"

#if defined(MOTH_HAVE_OPENCV)
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace fs = std::filesystem;

namespace {

void print_summary(std::FILE* f, const std::string& preset, const moth::SoakSummary& s, double rate) {
  std::fprintf(f, "moth-soak %s: %lld frames at %.3g Hz = %.1f simulated min", preset.c_str(),
               static_cast<long long>(s.outputs), rate, s.duration / 60.0);
  if (s.wall_seconds > 0.0) std::fprintf(f, ", wall %.1f min", s.wall_seconds / 60.0);
  std::fprintf(f, "\n");
  std::fprintf(f, "  resident memory: start %.1f MiB, end %.1f MiB, max %.1f MiB; first half max %.1f, last %.0f min max %.1f\n",
               s.rss_start_mib, s.rss_end_mib, s.rss_max_mib, s.rss_first_half_max, s.tail_window / 60.0,
               s.rss_tail_max);
  std::fprintf(f, "  map voxels: first half max %zu, last %.0f min max %zu (ratio %.3f)\n", s.voxels_first_half_max,
               s.tail_window / 60.0, s.voxels_tail_max,
               s.voxels_first_half_max > 0 ? static_cast<double>(s.voxels_tail_max) / static_cast<double>(s.voxels_first_half_max) : 0.0);
  std::fprintf(f, "  frame time (pipeline step, no rendering): median first %.0f s %.2f ms, last %.0f s %.2f ms (%+.1f %%); mean %.2f ms; rendering mean %.2f ms\n",
               s.timing_window, s.step_first_median_ms, s.timing_window, s.step_last_median_ms,
               s.step_first_median_ms > 0 ? 100.0 * (s.step_last_median_ms / s.step_first_median_ms - 1.0) : 0.0,
               s.step_mean_ms, s.render_mean_ms);
  std::fprintf(f, "  step CPU time (thread): median first %.2f ms, last %.2f ms (%+.1f %%)\n", s.step_cpu_first_median_ms,
               s.step_cpu_last_median_ms,
               s.step_cpu_first_median_ms > 0 ? 100.0 * (s.step_cpu_last_median_ms / s.step_cpu_first_median_ms - 1.0) : 0.0);
  std::fprintf(f, "  outputs %lld of %lld frames, %lld track records", static_cast<long long>(s.outputs),
               static_cast<long long>(s.frames), static_cast<long long>(s.track_records));
  if (s.distinct_tracks > 0) std::fprintf(f, " (%lld distinct tracks)", static_cast<long long>(s.distinct_tracks));
  std::fprintf(f, "\n");
  std::fprintf(f, "  goals: memory bounded (tail max <= 1.1 x first half max, voxels and RSS): %s\n",
               s.map_bounded ? "met" : "NOT met");
  std::fprintf(f, "         last-window median frame time within 10 %% of the first's: wall %s, CPU %s\n",
               s.time_stable ? "met" : "NOT met", s.cpu_time_stable ? "met" : "NOT met");
  std::fprintf(f, "         every frame gave an output, track records add up: %s\n",
               s.nothing_lost ? "met" : "NOT met");
}

#if defined(MOTH_HAVE_OPENCV)
/// Three panels against simulated time (min): resident memory and the map's heap (MiB), the
/// map's known voxels, and the per-frame step and render times (medians over 1/300 of the run).
void plot(const fs::path& file, const std::string& title, const std::vector<moth::SoakSample>& samples) {
  const int W = 1100, panel_h = 200, L = 95, R = 200, T = 70, gap = 65, B = 50;
  const int H = T + 4 * panel_h + 3 * gap + B;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grey(215, 215, 215);
  const double tmax = std::max(1e-9, samples.empty() ? 1.0 : samples.back().time / 60.0);
  cv::putText(img, title, {L, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  struct Series {
    std::string name;
    cv::Scalar colour;
    std::vector<cv::Point2d> pts;  // (min, value)
  };
  auto nice_max = [](double v) {
    if (!(v > 0.0)) return 1.0;
    const double e = std::pow(10.0, std::floor(std::log10(v)));
    for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0})
      if (v <= m * e) return m * e;
    return 10.0 * e;
  };
  const double xstep = nice_max(tmax / 6.0);
  auto panel = [&](int index, const std::string& ylabel, const std::vector<Series>& series) {
    const int top = T + index * (panel_h + gap), bottom = top + panel_h;
    double ymax = 0.0;
    for (const auto& s : series)
      for (const auto& p : s.pts) ymax = std::max(ymax, p.y);
    ymax = nice_max(1.05 * ymax);
    auto X = [&](double x) { return L + static_cast<int>(std::lround((W - L - R) * x / tmax)); };
    auto Y = [&](double y) { return bottom - static_cast<int>(std::lround(panel_h * y / ymax)); };
    char b[32];
    for (int i = 0; i <= 5; ++i) {
      const double y = ymax * i / 5.0;
      cv::line(img, {L, Y(y)}, {W - R, Y(y)}, grey);
      std::snprintf(b, sizeof b, y >= 1e5 ? "%.3g" : "%g", y);
      cv::putText(img, b, {L - 8 - 9 * static_cast<int>(std::strlen(b)), Y(y) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                  black, 1, cv::LINE_AA);
    }
    for (double x = 0.0; x <= tmax + 1e-9; x += xstep) {
      cv::line(img, {X(x), top}, {X(x), bottom}, grey);
      std::snprintf(b, sizeof b, "%g", x);
      cv::putText(img, b, {X(x) - 8, bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.42, black, 1, cv::LINE_AA);
    }
    cv::rectangle(img, {L, top}, {W - R, bottom}, black);
    cv::putText(img, ylabel, {L, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
    cv::putText(img, "simulated time, min", {W - R - 170, bottom + 38}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
    int legend_y = top + 15;
    for (const auto& s : series) {
      for (std::size_t i = 1; i < s.pts.size(); ++i)
        cv::line(img, {X(s.pts[i - 1].x), Y(s.pts[i - 1].y)}, {X(s.pts[i].x), Y(s.pts[i].y)}, s.colour, 2, cv::LINE_AA);
      cv::line(img, {W - R + 12, legend_y}, {W - R + 40, legend_y}, s.colour, 2);
      cv::putText(img, s.name, {W - R + 46, legend_y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.42, black, 1, cv::LINE_AA);
      legend_y += 22;
    }
  };
  // Bins of 1/300 of the run: memory and map size at the bin's end, times as the bin's median.
  const std::size_t n = samples.size(), bins = std::min<std::size_t>(n, 300);
  Series rss{"resident (RSS)", cv::Scalar(200, 60, 0), {}}, map_mib{"map heap", cv::Scalar(0, 140, 0), {}};
  Series voxels{"known voxels", cv::Scalar(0, 0, 200), {}}, blocks{"blocks x 512", cv::Scalar(150, 150, 150), {}};
  Series step{"step, wall", cv::Scalar(200, 60, 0), {}}, step_cpu{"step, CPU", cv::Scalar(0, 140, 0), {}}, render{"rendering", cv::Scalar(150, 150, 150), {}};
  for (std::size_t b = 0; b < bins; ++b) {
    const std::size_t i0 = b * n / bins, i1 = (b + 1) * n / bins;
    if (i1 <= i0) continue;
    const moth::SoakSample& e = samples[i1 - 1];
    const double x = e.time / 60.0;
    rss.pts.emplace_back(x, e.rss_mib);
    map_mib.pts.emplace_back(x, e.map_mib);
    voxels.pts.emplace_back(x, static_cast<double>(e.map_voxels));
    blocks.pts.emplace_back(x, 512.0 * static_cast<double>(e.map_blocks));
    std::vector<double> st, ct, rt;
    for (std::size_t i = i0; i < i1; ++i) {
      st.push_back(samples[i].step_ms);
      ct.push_back(samples[i].step_cpu_ms);
      rt.push_back(samples[i].render_ms);
    }
    std::nth_element(st.begin(), st.begin() + static_cast<std::ptrdiff_t>(st.size() / 2), st.end());
    std::nth_element(ct.begin(), ct.begin() + static_cast<std::ptrdiff_t>(ct.size() / 2), ct.end());
    std::nth_element(rt.begin(), rt.begin() + static_cast<std::ptrdiff_t>(rt.size() / 2), rt.end());
    step.pts.emplace_back(x, st[st.size() / 2]);
    step_cpu.pts.emplace_back(x, ct[ct.size() / 2]);
    render.pts.emplace_back(x, rt[rt.size() / 2]);
  }
  panel(0, "memory, MiB", {rss, map_mib});
  panel(1, "occupancy map size, voxels", {blocks, voxels});
  panel(2, "wall time per frame, ms (median per bin of 1/300 of the run; includes waiting for a core)", {step, render});
  panel(3, "pipeline step, thread CPU time per frame, ms (median per bin)", {step_cpu});
  if (!cv::imwrite(file.string(), img)) throw std::runtime_error("cannot write " + file.string());
}
#endif

std::string title_of(const std::string& preset, double rate, const moth::SoakSummary& s) {
  char b[256];
  std::snprintf(b, sizeof b, "moth-soak %s: VoxelMotionPipeline, %.3g Hz, %.1f min of simulated building walk",
                preset.c_str(), rate, s.duration / 60.0);
  return b;
}

void finish(const fs::path& out, const std::string& preset, const std::vector<moth::SoakSample>& samples,
            const moth::SoakSummary& s, double rate) {
  print_summary(stdout, preset, s, rate);
  const fs::path txt = out / ("soak_" + preset + "_summary.txt");
  if (std::FILE* f = std::fopen(txt.c_str(), "w")) {
    print_summary(f, preset, s, rate);
    std::fclose(f);
  }
#if defined(MOTH_HAVE_OPENCV)
  const fs::path png = out / ("soak_" + preset + ".png");
  plot(png, title_of(preset, rate, s), samples);
  std::printf("wrote %s\n", png.c_str());
#else
  (void)samples;
  std::printf("no PNG plot: built without OpenCV\n");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"moth-soak: long run of the HMD voxel pipeline on a simulated building walk (memory, map size, frame time)"};
  std::string preset_name = "long-throw", out = "soak-out", plot_only;
  moth::SoakOptions o;
  bool quiet = false;
  app.add_option("--preset", preset_name, "long-throw (default: 60 min at 5 Hz) or ahat (10 min at 45 Hz)");
  app.add_option("--duration", o.duration, "simulated time, s (default: the preset's)");
  app.add_option("--rate", o.rate_hz, "frame rate, Hz (default: the preset's)");
  app.add_option("--seed", o.seed, "scene and noise seed");
  app.add_option("--frames", o.max_frames, "stop after N frames (a short run)");
  app.add_option("--start", o.start_time,
                 "simulated time of the first frame, s (default 0; a stretch of the walk, the map starting empty)");
  app.add_option("--people", o.people, "people in the building (default 10)");
  app.add_option("--eviction-radius", o.eviction_radius,
                 "map eviction radius, m (default: long throw 12, AHAT 4; 0: none)");
  app.add_option("--voxel-count-every", o.voxel_count_every, "count the map's voxels every N frames (default 1)");
  app.add_option("--out", out, "output folder (default soak-out)");
  app.add_option("--plot-only", plot_only, "re-plot and summarise an existing soak CSV instead of running");
  app.add_flag("--quiet", quiet, "no progress line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const fs::path dir(out);
    fs::create_directories(dir);
    if (!plot_only.empty()) {
      std::ifstream in(plot_only);
      if (!in) throw std::runtime_error("cannot open " + plot_only);
      const std::vector<moth::SoakSample> samples = moth::read_soak_csv(in, plot_only);
      std::int64_t records = 0;
      for (const auto& s : samples) records += static_cast<std::int64_t>(s.tracks);
      const double rate = samples.size() > 1 ? static_cast<double>(samples.size() - 1) / (samples.back().time - samples.front().time) : 0.0;
      std::string name = fs::path(plot_only).stem().string();
      if (name.rfind("soak_", 0) == 0) name = name.substr(5);
      const moth::SoakSummary s =
          moth::summarise_soak(samples, static_cast<std::int64_t>(samples.size()), records, 0);
      finish(dir, name, samples, s, rate);
      return 0;
    }
    o.preset = moth::parse_soak_preset(preset_name);
    o.validate();
  } catch (const moth::InvalidArgument& e) {
    std::fprintf(stderr, "moth-soak: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moth-soak: %s\n", e.what());
    return 1;
  }
  try {
    const fs::path dir(out);
    const std::string name = moth::soak_preset_name(o.preset);
    const fs::path csv_path = dir / ("soak_" + name + ".csv"), tracks_path = dir / ("tracks_" + name + ".csv");
    std::ofstream csv(csv_path), tracks(tracks_path);
    if (!csv) throw std::runtime_error("cannot write " + csv_path.string());
    if (!tracks) throw std::runtime_error("cannot write " + tracks_path.string());
    csv << moth::kSoakCsvHeader << '\n';
    tracks << "frame,time,track_id,label,x,y\n";
    const std::int64_t frames = o.frame_count(), first = o.first_frame();
    const bool progress = !quiet && isatty(fileno(stderr)) != 0;
    std::printf("moth-soak %s: %lld frames at %.3g Hz (%.1f simulated min); writing %s\n", name.c_str(),
                static_cast<long long>(frames), o.resolved_rate(), static_cast<double>(frames) / o.resolved_rate() / 60.0, csv_path.c_str());
    std::fflush(stdout);
    std::int64_t track_rows = 0;
    const auto wall0 = std::chrono::steady_clock::now();
    const moth::SoakReport report = moth::run_soak(o, [&](const moth::SoakSample& s, const moth::VoxelMotionFrame& f) {
      moth::write_soak_row(csv, s);
      for (const auto& trk : f.tracks) {
        char b[160];
        std::snprintf(b, sizeof b, "%lld,%.4f,%llu,%d,%.3f,%.3f\n", static_cast<long long>(s.frame), s.time,
                      static_cast<unsigned long long>(trk.id), static_cast<int>(trk.label), trk.state(0), trk.state(1));
        tracks << b;
        ++track_rows;
      }
      const std::int64_t done = s.frame - first + 1;  // frames run so far
      if (done % 50 == 0) {
        csv.flush();
        tracks.flush();
        if (!csv || !tracks) throw std::runtime_error("writing " + csv_path.string() + " failed");
      }
      if (progress && done % 20 == 1) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        const double fps = static_cast<double>(done) / std::max(el, 1e-9);
        std::fprintf(stderr, "\r  frame %lld/%lld  %.1f frames/s  ETA %.0f s  RSS %.0f MiB  voxels %zu   ",
                     static_cast<long long>(done), static_cast<long long>(frames), fps,
                     static_cast<double>(frames - done) / fps, s.rss_mib, s.map_voxels);
      }
    });
    if (progress) std::fprintf(stderr, "\n");
    csv.flush();
    tracks.flush();
    if (!csv || !tracks) throw std::runtime_error("writing " + csv_path.string() + " failed");
    moth::SoakSummary s = moth::summarise_soak(report.samples, frames, track_rows, report.summary.distinct_tracks);
    s.wall_seconds = report.summary.wall_seconds;
    std::printf("building %.0f x %.0f m, lap %.0f m, %d laps in the full duration; map voxel %.3f m, eviction radius %.1f m\n",
                report.building_size.x(), report.building_size.y(), report.lap_length, report.laps, report.voxel,
                report.eviction_radius);
    finish(dir, name, report.samples, s, o.resolved_rate());
    return s.map_bounded && s.cpu_time_stable && s.nothing_lost ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moth-soak: %s\n", e.what());
    return 1;
  }
}
