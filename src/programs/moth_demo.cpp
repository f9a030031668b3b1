// moth-demo: moth's main job on built-in data. People walk in a simulated room seen by a static
// and a head-mounted rig; simulated detections (noise, misses, clutter) are tracked on the ground
// plane and scored against ground truth. Prints the metrics table and writes a bird's-eye view
// of ground truth vs tracks per rig (PNG, with OpenCV).
//
//   moth-demo [--seed N] [--people N] [--duration S] [--rate HZ] [--out DIR] [--q Q] [--gate P]
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "moth/eval/hota.hpp"
#include "moth/tools/sim_tracking.hpp"

#ifdef MOTH_HAVE_OPENCV
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace fs = std::filesystem;

namespace {

void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: moth-demo [--seed N] [--people N] [--duration S] [--rate HZ] [--out DIR]\n"
               "  --seed      scene and noise seed (default 20240611)\n"
               "  --people    people walking, 1..32 (default 4)\n"
               "  --duration  seconds simulated (default 40)\n"
               "  --rate      frames per second (default 5, the HoloLens 2 long-throw rate)\n"
               "  --out       folder for the bird's-eye-view PNGs (default moth-demo-out)\n"
               "  --q         tracker's acceleration spectral density, m^2/s^3 (default 1)\n"
               "  --gate      chi-square gate probability of the Mahalanobis cost (default 0.999)\n");
}

template <class T>
bool parse(std::string_view s, T& out) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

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

int main(int argc, char** argv) {
  moth::SimTrackingOptions options;
  fs::path out = "moth-demo-out";
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "moth-demo: %s needs a value\n", argv[i]);
      usage(stderr);
      return 2;
    }
    const std::string_view v = argv[++i];
    bool ok = true;
    if (a == "--seed") ok = parse(v, options.seed);
    else if (a == "--people") ok = parse(v, options.people);
    else if (a == "--duration") ok = parse(v, options.duration);
    else if (a == "--rate") ok = parse(v, options.rate_hz);
    else if (a == "--out") out = std::string(v);
    else if (a == "--q") ok = parse(v, options.acceleration_psd);
    else if (a == "--gate") ok = parse(v, options.gate_probability);
    else {
      std::fprintf(stderr, "moth-demo: unknown option %s\n", argv[i - 1]);
      usage(stderr);
      return 2;
    }
    if (!ok) {
      std::fprintf(stderr, "moth-demo: bad value for %s: '%s'\n", argv[i - 1], argv[i]);
      return 2;
    }
  }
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
