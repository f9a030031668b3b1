// moth-rgbd's engine on recordings the tests write themselves (a simulated static depth camera
// and a person walking, in the rgbd-lab and TUM layouts), on broken recordings, and on the real
// rgbd-lab when MOTH_DATA_DIR has it.
#ifdef MOTH_HAVE_TOOLS_OPENCV

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <moth/io/boxes_2d.hpp>
#include <moth/sim.hpp>
#include <moth/tools/floor_annotation.hpp>
#include <moth/tools/rgbd_recording.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/data_dir.hpp"

namespace {

namespace fs = std::filesystem;
using moth::RgbdToolOptions;
using moth::RgbdToolReport;

constexpr double kRate = 10.0;
constexpr double kCameraHeight = 1.6;
constexpr double kTumEpoch = 1305031102.0;  // the TUM recordings' first timestamp

moth::sim::DepthCameraParams small_kinect() {
  moth::sim::DepthCameraParams p = moth::sim::kinect_like();
  p.width = 160, p.height = 120;
  p.fx = p.fy = 131.25;
  p.cx = 79.5, p.cy = 59.5;
  p.max_range = 8.0;
  p.flying_pixel_probability = 0.0;
  return p;
}

/// A 7 × 5 m room; the person (id 1) walks across the camera's view and back.
struct Scene {
  moth::sim::World world;
  moth::Rigid3d T_world_camera;
  moth::sim::DepthCamera camera{small_kinect()};
  /// `stand`: the person stands at the first waypoint for this long (s) before walking.
  explicit Scene(double stand = 0.0) {
    moth::sim::RoomParams room;
    room.length = 7.0, room.width = 5.0, room.door_x = 6.0;
    moth::sim::add_room(world, room);
    moth::sim::PersonParams pp;
    pp.id = 1;
    pp.path.speed = 1.0;
    pp.path.start_time = 0.5;
    pp.path.waypoints = {{{3.5, 0.9}, 0.0}, {{3.5, 4.1}, 0.0}, {{3.0, 1.0}, 0.0}};
    if (stand > 0.0) {  // in view from frame 0, standing, then walking out of the view
      pp.path.start_time = 0.0;
      pp.path.waypoints = {{{3.0, 2.5}, stand}, {{3.2, 4.6}, 0.0}, {{6.5, 4.6}, 0.0}};
    }
    world.add_actor(moth::sim::Person(pp));
    T_world_camera = moth::sim::look_at(Eigen::Vector3d(0.3, 2.5, kCameraHeight), Eigen::Vector3d(4.0, 2.5, 0.7));
  }
};

struct Written {
  std::vector<double> times;
  std::vector<Eigen::Vector2d> truth;  // the person's box centre, sim world xy
  std::vector<moth::FrameDetection2D> boxes;  // the person's pixels' box per frame (colour = depth camera)
};

std::string name6(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", i);
  return b;
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

void write_calibration_json(const fs::path& p, const moth::sim::DepthCameraParams& k, int frames) {
  std::ostringstream s;
  s.precision(17);
  s << "{\"depth_K\": [[" << k.fx << ", 0, " << k.cx << "], [0, " << k.fy << ", " << k.cy << "], [0, 0, 1]],\n"
    << " \"color_K\": [[" << k.fx << ", 0, " << k.cx << "], [0, " << k.fy << ", " << k.cy << "], [0, 0, 1]],\n"
    << " \"R_depth_to_color\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], \"t_depth_to_color_m\": [0, 0, 0],\n"
    << " \"depth_unit_m\": 0.001, \"width\": " << k.width << ", \"height\": " << k.height
    << ", \"frames\": " << frames << ", \"frame_rate_hz_approx\": null}\n";
  write_text(p, s.str());
}

/// Renders `frames` frames at 10 Hz into `dir` in the rgbd-lab layout (tum = false) or the TUM
/// layout (depth scaled by 5000, colour stamps 10 ms after the depth ones, poses when asked).
Written write_recording(const fs::path& dir, int frames, bool tum, bool poses = false, double stand = 0.0) {
  fs::remove_all(dir);
  fs::create_directories(dir / "depth");
  fs::create_directories(dir / (tum ? "rgb" : "color"));
  Scene scene(stand);
  moth::sim::Rng rng(7);
  Written w;
  std::ostringstream depth_txt, rgb_txt, gt_txt;
  depth_txt << "# depth maps\n# file: 'synthetic'\n# timestamp filename\n";
  rgb_txt << "# color images\n# timestamp filename\n";
  gt_txt << "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  // The mocap frame of the poses: any rigid motion away from the sim world.
  const moth::Rigid3d T_mocap_world = moth::make_rigid_yaw(0.7, Eigen::Vector3d(-2.0, 1.0, 0.3)) *
                                      moth::Rigid3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  const double unit = tum ? 5000.0 : 1000.0;
  for (int i = 0; i < frames; ++i) {
    const double t = i / kRate;
    const auto stamp = moth::Timestamp::from_seconds(t);
    const moth::sim::DepthFrame f = scene.camera.render(scene.world.snapshot(stamp), scene.T_world_camera, rng);
    cv::Mat depth(f.depth.height(), f.depth.width(), CV_16UC1);
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u)
        depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(std::min(f.depth(u, v) * unit, 65535.0)));
    cv::Mat colour;
    cv::Mat grey;
    depth.convertTo(grey, CV_8U, 255.0 / (8.0 * unit));
    cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
    const double ts = kTumEpoch + t;  // TUM-like epoch seconds
    char stamp_name[32];
    std::snprintf(stamp_name, sizeof stamp_name, "%.6f", ts);
    char rgb_stamp[32];
    std::snprintf(rgb_stamp, sizeof rgb_stamp, "%.6f", ts + 0.01);
    if (tum) {
      cv::imwrite((dir / "depth" / (std::string(stamp_name) + ".png")).string(), depth);
      cv::imwrite((dir / "rgb" / (std::string(rgb_stamp) + ".png")).string(), colour);
      depth_txt << stamp_name << " depth/" << stamp_name << ".png\n";
      rgb_txt << rgb_stamp << " rgb/" << rgb_stamp << ".png\n";
      const moth::Rigid3d T = T_mocap_world * scene.T_world_camera;
      const Eigen::Quaterniond q(T.linear());
      char line[256];
      std::snprintf(line, sizeof line, "%.4f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", ts - 0.005, T.translation().x(),
                    T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w());
      gt_txt << line;
    } else {
      cv::imwrite((dir / "depth" / (name6(i) + ".png")).string(), depth);
      cv::imwrite((dir / "color" / (name6(i) + ".png")).string(), colour);
    }
    w.times.push_back(t);
    int u0 = 1 << 20, v0 = 1 << 20, u1 = -1, v1 = -1;
    for (int v = 0; v < f.labels.height(); ++v) {
      for (int u = 0; u < f.labels.width(); ++u) {
        if (f.labels(u, v) != 1) continue;
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      }
    }
    if (u1 >= 0 && v1 - v0 >= 20) {
      w.boxes.push_back({i, {moth::Box2::from_corners(u0, v0, u1, v1), moth::classes::kPerson, 0.8}});
    }
    const auto truth = moth::sim::ground_truth(scene.world, stamp);
    w.truth.push_back(truth.empty() ? Eigen::Vector2d(NAN, NAN) : Eigen::Vector2d(truth[0].centre.head<2>()));
  }
  if (tum) {
    write_text(dir / "depth.txt", depth_txt.str());
    write_text(dir / "rgb.txt", rgb_txt.str());
    if (poses) write_text(dir / "groundtruth.txt", gt_txt.str());
  } else {
    write_calibration_json(dir / "calibration.json", scene.camera.params(), frames);
  }
  return w;
}

struct Row {
  long long frame = 0;
  double time = 0;
  long long id = 0;
  std::string label;
  Eigen::Vector3d p;
};

/// Parses a tracks CSV; every line must be complete (7 fields, newline-terminated).
std::vector<Row> read_rows(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(all.empty());
  EXPECT_EQ(all.back(), '\n') << path << " ends in a partial line";
  std::istringstream s(all);
  std::string line;
  std::getline(s, line);
  EXPECT_EQ(line, "frame,time,track_id,label,x,y,z");
  std::vector<Row> rows;
  while (std::getline(s, line)) {
    Row r;
    char label[64];
    const int n = std::sscanf(line.c_str(), "%lld,%lf,%lld,%63[^,],%lf,%lf,%lf", &r.frame, &r.time, &r.id, label,
                              &r.p.x(), &r.p.y(), &r.p.z());
    EXPECT_EQ(n, 7) << "bad line: " << line;
    r.label = label;
    rows.push_back(r);
  }
  return rows;
}

RgbdToolOptions options_for(const fs::path& data, const fs::path& out) {
  RgbdToolOptions o;
  o.data_dir = data;
  o.out_dir = out;
  o.video = false;
  o.overlays = false;
  return o;
}

fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("moth_test_rgbd_" + name); }

// The world frame the engine sets up is the sim world's, up to a rotation about z and a shift
// in the floor: the camera sits at (0, 0, h) and looks along +x. Map sim xy into it.
Eigen::Vector2d sim_to_tool(const moth::Rigid3d& T_world_camera, const Eigen::Vector2d& p) {
  const Eigen::Vector3d c = T_world_camera.translation();
  Eigen::Vector3d fwd = T_world_camera.linear().col(2);
  fwd.z() = 0;
  fwd.normalize();
  const Eigen::Vector2d d = p - c.head<2>();
  return {fwd.x() * d.x() + fwd.y() * d.y(), -fwd.y() * d.x() + fwd.x() * d.y()};
}

/// `time_offset`: what the CSV's time adds to the frame's time from the start (TUM: its epoch).
void expect_tracks_follow_truth(const std::vector<Row>& rows, const Written& w, double tol, double time_offset = 0.0) {
  const Scene scene;
  ASSERT_FALSE(rows.empty());
  std::map<long long, int> per_id;
  int close = 0;
  for (const Row& r : rows) {
    ++per_id[r.id];
    EXPECT_EQ(r.label, "Person");
    ASSERT_GE(r.frame, 0);
    ASSERT_LT(r.frame, static_cast<long long>(w.truth.size()));
    EXPECT_NEAR(r.time - time_offset, w.times[static_cast<std::size_t>(r.frame)], 1e-3);
    const Eigen::Vector2d truth = sim_to_tool(scene.T_world_camera, w.truth[static_cast<std::size_t>(r.frame)]);
    close += (r.p.head<2>() - truth).norm() < tol;
  }
  // One person: one track (a re-found track at the turn is tolerated), near the truth.
  EXPECT_LE(per_id.size(), 2u);
  EXPECT_GE(static_cast<double>(close), 0.9 * static_cast<double>(rows.size()));
}

TEST(RgbdTool, RgbdLabLayoutTracksThePersonInBothFrames) {
  const fs::path data = temp("lab"), out = temp("lab_out");
  const Written w = write_recording(data, 40, false);
  RgbdToolOptions o = options_for(data, out);
  o.rate_hz = kRate;
  o.overlays = true;
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  EXPECT_EQ(r.layout, moth::io::RgbdLayout::kRgbdLab);
  EXPECT_EQ(r.frames_processed, 40);
  EXPECT_TRUE(r.skipped.empty());
  EXPECT_NEAR(r.camera_height, kCameraHeight, 0.05);
  const Scene scene;  // the camera's true pitch
  const Eigen::Vector3d fwd = scene.T_world_camera.linear().col(2);
  EXPECT_NEAR(r.camera_pitch_deg, std::asin(-fwd.z()) * 180.0 / 3.14159265358979, 1.5);
  const auto world = read_rows(out / "tracks.csv");
  const auto sensor = read_rows(out / "tracks_sensor.csv");
  expect_tracks_follow_truth(world, w, 0.35);
  ASSERT_EQ(world.size(), sensor.size());
  EXPECT_EQ(static_cast<std::int64_t>(world.size()), r.csv_rows);
  for (std::size_t i = 0; i < world.size(); ++i) {
    // Same point in the camera frame: its distance from the camera matches; it lies in front.
    const Eigen::Vector3d cam(0, 0, r.camera_height);
    EXPECT_NEAR((world[i].p - cam).norm(), sensor[i].p.norm(), 1e-3);
    EXPECT_GT(sensor[i].p.z(), 0.5);
  }
  EXPECT_TRUE(fs::exists(out / "bev.png"));
  EXPECT_TRUE(fs::exists(out / "montage.png"));
  EXPECT_TRUE(fs::exists(out / "overlay" / "000039.png"));
}

TEST(RgbdTool, TumLayoutWithAndWithoutPosesGivesTheSameTracks) {
  const fs::path data = temp("tum"), out = temp("tum_out");
  const Written w = write_recording(data, 40, true, true);
  RgbdToolOptions o = options_for(data, out);
  // The test camera's own intrinsics, through a calibration file (TUM's presets are 640x480).
  write_calibration_json(temp("tum_calib.json"), small_kinect(), 40);
  o.listing.calibration = temp("tum_calib.json");
  const RgbdToolReport with_poses = moth::run_rgbd_tool(o);
  EXPECT_EQ(with_poses.layout, moth::io::RgbdLayout::kTum);
  EXPECT_EQ(with_poses.frames_processed, 40);
  EXPECT_EQ(with_poses.time_source_rate, 0.0);  // timestamps
  const auto a = read_rows(out / "tracks.csv");
  expect_tracks_follow_truth(a, w, 0.35, kTumEpoch);  // the CSV keeps TUM's own timestamps

  fs::remove(data / "groundtruth.txt");
  const RgbdToolReport without = moth::run_rgbd_tool(o);
  const auto b = read_rows(out / "tracks.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame, b[i].frame);
    EXPECT_NEAR((a[i].p - b[i].p).norm(), 0.0, 0.02);  // the poses only re-express a static camera
  }
  EXPECT_EQ(with_poses.tracks.size(), without.tracks.size());
}

// The case: a person stands in the first frame, then walks away. No frame is assumed to
// be empty: once they move they are tracked, and where they stood leaves no false track.
TEST(RgbdTool, PersonInTheFirstFrameWhoWalksAwayLeavesNoTrackBehind) {
  const fs::path data = temp("stand"), out = temp("stand_out");
  const Written w = write_recording(data, 60, false, false, 2.0);
  RgbdToolOptions o = options_for(data, out);
  o.rate_hz = kRate;
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  const auto rows = read_rows(out / "tracks.csv");
  const Scene scene(2.0);
  const Eigen::Vector2d spot = sim_to_tool(scene.T_world_camera, Eigen::Vector2d(3.0, 2.5));
  bool tracked_walking = false;
  for (const Row& row : rows) {
    const double t = row.time;
    const Eigen::Vector2d truth = sim_to_tool(scene.T_world_camera, w.truth[static_cast<std::size_t>(row.frame)]);
    if (t > 2.5 && (row.p.head<2>() - truth).norm() < 0.4) tracked_walking = true;
    // Once the person is 1 m away from where they stood, nothing is reported at that spot.
    if ((truth - spot).norm() > 1.0) {
      EXPECT_GT((row.p.head<2>() - spot).norm(), 0.5) << "a track at the first frame's spot, t = " << t;
    }
  }
  EXPECT_TRUE(tracked_walking);
  EXPECT_LE(r.tracks.size(), 2u);
}

TEST(RgbdTool, TruncatedImageStopsWithTheFileAndKeepsCompleteLines) {
  const fs::path data = temp("trunc"), out = temp("trunc_out");
  write_recording(data, 30, false);
  const fs::path bad = data / "depth" / "000025.png";
  std::string bytes;
  {
    std::ifstream in(bad, std::ios::binary);
    bytes.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  write_text(bad, bytes.substr(0, bytes.size() / 3));
  RgbdToolOptions o = options_for(data, out);
  o.rate_hz = kRate;
  try {
    (void)moth::run_rgbd_tool(o);
    FAIL() << "no error for a truncated depth PNG";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("000025.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be decoded"), std::string::npos) << e.what();
  }
  const auto rows = read_rows(out / "tracks.csv");  // written before the error: complete lines
  for (const Row& r : rows) EXPECT_LT(r.frame, 25);
  EXPECT_FALSE(rows.empty());

  o.on_bad_frame = moth::BadFramePolicy::kSkip;
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].frame, 25);
  EXPECT_EQ(r.frames_processed, 29);
}

TEST(RgbdTool, WrongDepthTypeAndMissingFileAreNamed) {
  const fs::path data = temp("type"), out = temp("type_out");
  write_recording(data, 12, false);
  cv::imwrite((data / "depth" / "000004.png").string(), cv::Mat(120, 160, CV_8UC1, cv::Scalar(7)));
  RgbdToolOptions o = options_for(data, out);
  o.rate_hz = kRate;
  try {
    (void)moth::run_rgbd_tool(o);
    FAIL() << "no error for an 8-bit depth PNG";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("000004.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CV_8UC1"), std::string::npos) << e.what();
  }
  // A TUM list naming a file that is not there.
  const fs::path tum = temp("missing");
  write_recording(tum, 12, true);
  std::ifstream in(tum / "depth.txt");
  std::string line, last;
  while (std::getline(in, line)) last = line;
  const std::string file = last.substr(last.find(' ') + 1);
  fs::remove(tum / file);
  RgbdToolOptions t = options_for(tum, out);
  t.listing.calibration = temp("missing_calib.json");
  write_calibration_json(*t.listing.calibration, small_kinect(), 12);
  try {
    (void)moth::run_rgbd_tool(t);
    FAIL() << "no error for a missing depth image";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

TEST(RgbdTool, FrameGapsAreAnErrorOrCountedSkips) {
  const fs::path data = temp("gap"), out = temp("gap_out");
  write_recording(data, 12, false);
  fs::remove(data / "depth" / "000005.png");
  RgbdToolOptions o = options_for(data, out);
  o.rate_hz = kRate;
  try {
    (void)moth::run_rgbd_tool(o);
    FAIL() << "no error for a gap";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("000005.png"), std::string::npos) << e.what();
  }
  o.listing.allow_gaps = true;
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].frame, 5);
  EXPECT_EQ(r.frames_processed, 11);
  for (const Row& row : read_rows(out / "tracks.csv")) {
    EXPECT_NE(row.frame, 5);
    EXPECT_NEAR(row.time, static_cast<double>(row.frame) / kRate, 1e-6);  // numbering kept
  }
}

TEST(RgbdTool, NoTimestampsAndNoRateIsAnError) {
  const fs::path data = temp("rate");
  write_recording(data, 3, false);
  RgbdToolOptions o = options_for(data, temp("rate_out"));
  EXPECT_THROW((void)moth::run_rgbd_tool(o), moth::InvalidArgument);
}

TEST(RgbdTool, LiftPipelineTracksThePersonFromColourBoxes) {
  const fs::path data = temp("lift"), out = temp("lift_out"), boxes = temp("lift_boxes.txt");
  const Written w = write_recording(data, 40, false);
  ASSERT_GE(w.boxes.size(), 30u);
  moth::io::write_boxes_2d(boxes, w.boxes);
  RgbdToolOptions o = options_for(data, out);
  o.rate_hz = kRate;
  o.overlays = true;
  o.pipeline = moth::RgbdPipeline::kLift;
  o.lift.detector = moth::RgbdLiftDetector::kBoxes;
  o.lift.boxes = boxes;
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  EXPECT_EQ(r.pipeline, moth::RgbdPipeline::kLift);
  EXPECT_EQ(r.frames_processed, 40);
  EXPECT_EQ(r.boxes, static_cast<std::int64_t>(w.boxes.size()));
  EXPECT_EQ(r.lifted, r.boxes);
  EXPECT_NEAR(r.camera_height, kCameraHeight, 0.05);
  ASSERT_GE(r.tracks.size(), 1u);
  EXPECT_LE(r.tracks.size(), 2u);  // one person (a track broken where the lift jumps is tolerated)
  EXPECT_EQ(r.tracks[0].label, "Person");
  // Same outputs as the voxel pipeline: world (the lift's median lies on the body's near side,
  // hence the wider tolerance) and depth camera frame, the same point.
  const auto world = read_rows(out / "tracks.csv");
  const auto sensor = read_rows(out / "tracks_sensor.csv");
  {
    const Scene scene;
    std::vector<double> errors;
    for (const Row& row : world) {
      EXPECT_EQ(row.label, "Person");
      EXPECT_NEAR(row.time, w.times[static_cast<std::size_t>(row.frame)], 1e-3);
      const Eigen::Vector2d truth = sim_to_tool(scene.T_world_camera, w.truth[static_cast<std::size_t>(row.frame)]);
      errors.push_back((row.p.head<2>() - truth).norm());
    }
    ASSERT_FALSE(errors.empty());
    std::sort(errors.begin(), errors.end());
    std::string all;
    for (double e : errors) all += std::to_string(e) + " ";
    // YOLO-MAD keeps the box's depth mode: the person where the box is mostly person; where the
    // walking person fills less of its box (legs apart, the view's centre in front of the far
    // wall) the mode may land behind them. Measured: median 0.16 m, 70th percentile 0.34 m.
    EXPECT_LT(errors[errors.size() / 2], 0.25) << all;
    EXPECT_LT(errors[errors.size() * 7 / 10], 0.45) << all;
  }
  ASSERT_EQ(world.size(), sensor.size());
  EXPECT_EQ(static_cast<std::int64_t>(world.size()), r.csv_rows);
  EXPECT_GE(r.csv_rows, 30);
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3d cam(0, 0, r.camera_height);
    EXPECT_NEAR((world[i].p - cam).norm(), sensor[i].p.norm(), 1e-3);
    EXPECT_GT(world[i].p.z(), 0.3);  // the body's middle, above the floor
    EXPECT_LT(world[i].p.z(), 1.5);
  }
  // MOTChallenge 2D: one line per row, frame + 1, the colour box in 1-based pixels.
  std::map<long long, moth::Box2> box_of;
  for (const auto& b : w.boxes) box_of[b.frame] = b.detection.box;
  std::ifstream mot(out / "tracks_mot.txt");
  std::string line;
  std::size_t lines = 0;
  while (std::getline(mot, line)) {
    long long f = 0, id = 0;
    double l = 0, t = 0, bw = 0, bh = 0, conf = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lld,%lf,%lf,%lf,%lf,%lf,-1,-1,-1", &f, &id, &l, &t, &bw, &bh, &conf), 7)
        << line;
    EXPECT_EQ(id, world[lines].id);
    EXPECT_EQ(f - 1, world[lines].frame);
    ASSERT_TRUE(box_of.count(f - 1));
    const moth::Box2& b = box_of[f - 1];
    EXPECT_NEAR(l, b.min.x() + 1, 0.01);
    EXPECT_NEAR(t, b.min.y() + 1, 0.01);
    EXPECT_NEAR(bw, b.max.x() - b.min.x() + 1, 0.01);
    EXPECT_NEAR(bh, b.max.y() - b.min.y() + 1, 0.01);
    EXPECT_NEAR(conf, 0.8, 1e-9);
    ++lines;
  }
  EXPECT_EQ(lines, world.size());
  EXPECT_TRUE(fs::exists(out / "bev.png"));
  EXPECT_TRUE(fs::exists(out / "montage.png"));
  EXPECT_TRUE(fs::exists(out / "overlay" / "000039.png"));

  // A boxes file that is missing, and the boxes detector without one, are errors.
  o.lift.boxes = temp("no_such_boxes.txt");
  EXPECT_THROW((void)moth::run_rgbd_tool(o), moth::InvalidArgument);
  o.lift.boxes.clear();
  EXPECT_THROW((void)moth::run_rgbd_tool(o), moth::InvalidArgument);
}

TEST(RgbdConfig, PrintedConfigReadsBackToTheSameOptions) {
  RgbdToolOptions o;
  o.rate_hz = 12.5;
  o.listing.tum_camera = "fr2";
  o.listing.allow_gaps = true;
  o.on_bad_frame = moth::BadFramePolicy::kSkip;
  o.max_frames = 17;
  o.person_min_top = 1.3f;
  o.video = false;
  o.pipeline = moth::RgbdPipeline::kLift;
  o.lift.detector = moth::RgbdLiftDetector::kBoxes;
  o.lift.boxes = "some boxes.txt";
  o.lift.min_score = 0.25;
  o.lift.appearance_update = moth::RgbdAppearanceUpdate::kMean;
  o.lift.hog_window = 64;
  o.lift.coast_seconds = 0.3;
  o.lift.lift_width_fraction = 0.75;
  o.lift.near_surface = true;
  o.lift.log_det_cost = false;
  o.lift.min_separation = 0.25;
  const std::string text = moth::rgbd_config_toml(o);
  const RgbdToolOptions back = moth::apply_rgbd_config(RgbdToolOptions{}, text, "printed");
  EXPECT_EQ(moth::rgbd_config_toml(back), text);
  EXPECT_EQ(back.rate_hz, 12.5);
  EXPECT_EQ(back.listing.tum_camera, "fr2");
  EXPECT_EQ(back.max_frames, 17);
  EXPECT_EQ(back.on_bad_frame, moth::BadFramePolicy::kSkip);
  ASSERT_TRUE(back.person_min_top);
  EXPECT_FLOAT_EQ(*back.person_min_top, 1.3f);
  EXPECT_EQ(back.pipeline, moth::RgbdPipeline::kLift);
  EXPECT_EQ(back.lift.detector, moth::RgbdLiftDetector::kBoxes);
  EXPECT_EQ(back.lift.boxes, "some boxes.txt");
  EXPECT_EQ(back.lift.min_score, 0.25);
  EXPECT_EQ(back.lift.appearance_update, moth::RgbdAppearanceUpdate::kMean);
  EXPECT_EQ(back.lift.hog_window, 64);
  EXPECT_EQ(back.lift.coast_seconds, 0.3);
  EXPECT_EQ(back.lift.lift_width_fraction, 0.75);
  EXPECT_TRUE(back.lift.near_surface);
  EXPECT_FALSE(back.lift.log_det_cost);
  EXPECT_EQ(back.lift.min_separation, 0.25);
  // The defaults' config reads back to the defaults.
  EXPECT_EQ(moth::rgbd_config_toml(moth::apply_rgbd_config({}, moth::rgbd_config_toml(), "d")), moth::rgbd_config_toml());
}

TEST(RgbdConfig, BadConfigsNameTheProblem) {
  auto message = [](const std::string& toml) {
    try {
      (void)moth::apply_rgbd_config({}, toml, "cfg.toml");
    } catch (const moth::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("[input]\nrate = 5\n").find("unknown key 'input.rate'"), std::string::npos);
  EXPECT_NE(message("[inptu]\n").find("unknown table"), std::string::npos);
  EXPECT_NE(message("[input]\nmax_frames = \"ten\"\n").find("expected an integer"), std::string::npos);
  EXPECT_NE(message("[output]\nvideo = 1\n").find("expected true or false"), std::string::npos);
  EXPECT_NE(message("[world]\nfloor_tolerance = 2.0\n").find("floor_tolerance"), std::string::npos);
  EXPECT_NE(message("[input]\non_bad_frame = \"maybe\"\n").find("on_bad_frame"), std::string::npos);
  EXPECT_NE(message("[input]\ntum_camera = \"fr9\"\n").find("fr9"), std::string::npos);
  EXPECT_NE(message("[input\n").find("cfg.toml:1"), std::string::npos);
  EXPECT_EQ(message("[pipeline]\nmax_depth = 6\n"), "no error");  // an integer is a number
  EXPECT_NE(message("[pipeline]\npipeline = \"cluster\"\n").find("pipeline.pipeline"), std::string::npos);
  EXPECT_NE(message("[lift]\ndetector = \"ssd\"\n").find("lift.detector"), std::string::npos);
  EXPECT_NE(message("[pipeline]\npipeline = \"lift\"\n[lift]\ndetector = \"boxes\"\n").find("boxes file"),
            std::string::npos);
  EXPECT_NE(message("[lift]\nhog_window = 48\n").find("hog_window"), std::string::npos);
  EXPECT_NE(message("[lift]\ngate_probability = 1.0\n").find("gate_probability"), std::string::npos);
  EXPECT_NE(message("[lift]\nlift_width_fraction = 0.0\n").find("lift_width_fraction"), std::string::npos);
  EXPECT_NE(message("[lift]\nmin_separation = -0.5\n").find("min_separation"), std::string::npos);
  EXPECT_NE(message("[lift]\ncoast_seconds = -1.0\n").find("coast_seconds"), std::string::npos);
}

TEST(RgbdTool, RealRgbdLab) {
  MOTH_REQUIRE_DATA("rgbd-lab");
  RgbdToolOptions o = options_for(data_path, temp("real_out"));
  o.rate_hz = 10.0;
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  EXPECT_EQ(r.frames_processed, 108);
  EXPECT_TRUE(r.skipped.empty());
  // Six people walk through; some are lost behind others and re-found (examples/rgbd_lab: 6-9).
  EXPECT_GE(r.tracks.size(), 6u);
  EXPECT_LE(r.tracks.size(), 9u);
  for (const auto& t : r.tracks) EXPECT_GT(t.moved, 0.3) << "track " << t.id << " never moved: furniture?";
  EXPECT_GT(r.camera_height, 1.5);  // a camera on a high shelf looking down into the lab
  EXPECT_LT(r.camera_height, 3.5);

  // Against the repository's own annotation of the sequence (tests/data/rgbd-lab, by eye):
  // at least 90 % of the person-frames tracked, no false track, at most one identity switch
  // per crossing. Measured: 0.920, 0 false tracks, 1 switch over 13 crossings (without the
  // floor split, border classes and warm-up: 0.774, 0, 5).
  const auto annotation = moth::tools::read_floor_annotation(fs::path(MOTH_SOURCE_DIR) / "tests/data/rgbd-lab/annotation.csv");
  const auto tracks = moth::tools::read_camera_tracks_csv(temp("real_out") / "tracks_sensor.csv");
  const auto score = moth::tools::score_floor_tracks(annotation, tracks);
  std::printf("%s", moth::tools::format_floor_score(score).c_str());
  EXPECT_EQ(score.person_frames, 226);
  EXPECT_GE(score.coverage, 0.9);
  EXPECT_EQ(score.false_tracks, 0);
  EXPECT_LE(score.id_switches, score.crossings);
  EXPECT_LT(score.mean_error, 0.15);
}

// With HOG + Hellinger appearance in the association (colour crops of each detection's points):
// the first 60 frames, where the first crossings are, at the same levels. Measured over the
// whole sequence: the same 0.920 and 1 switch as without (the remaining switch is a track
// lost and reborn, which appearance does not rejoin).
TEST(RgbdTool, RealRgbdLabWithAppearance) {
  MOTH_REQUIRE_DATA("rgbd-lab");
  RgbdToolOptions o = options_for(data_path, temp("real_app_out"));
  o.rate_hz = 10.0;
  o.max_frames = 60;
  o.appearance = true;
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  EXPECT_EQ(r.frames_processed, 60);
  const auto annotation = moth::tools::read_floor_annotation(fs::path(MOTH_SOURCE_DIR) / "tests/data/rgbd-lab/annotation.csv");
  const auto tracks = moth::tools::read_camera_tracks_csv(temp("real_app_out") / "tracks_sensor.csv");
  moth::tools::FloorScoreParams sp;
  sp.last_frame = r.last_frame;
  const auto score = moth::tools::score_floor_tracks(annotation, tracks, sp);
  std::printf("%s", moth::tools::format_floor_score(score).c_str());
  EXPECT_GE(score.coverage, 0.85);
  EXPECT_EQ(score.false_tracks, 0);
  EXPECT_LE(score.id_switches, score.crossings);
}

// The track-based split alone (clusters holding two tracks' predictions are split between
// them; no floor-mode split) reaches the same levels on this sequence: 0.920, 1 switch.
TEST(RgbdTool, RealRgbdLabSplitByTracks) {
  MOTH_REQUIRE_DATA("rgbd-lab");
  RgbdToolOptions o = options_for(data_path, temp("real_tracksplit_out"));
  o.rate_hz = 10.0;
  o.split_people = false;
  o.split_by_tracks = true;
  (void)moth::run_rgbd_tool(o);
  const auto annotation = moth::tools::read_floor_annotation(fs::path(MOTH_SOURCE_DIR) / "tests/data/rgbd-lab/annotation.csv");
  const auto tracks = moth::tools::read_camera_tracks_csv(temp("real_tracksplit_out") / "tracks_sensor.csv");
  const auto score = moth::tools::score_floor_tracks(annotation, tracks);
  EXPECT_GE(score.coverage, 0.9);
  EXPECT_EQ(score.false_tracks, 0);
  EXPECT_LE(score.id_switches, score.crossings);
}

// The same sequence started at frame 40, with two people in view from the first frame: they
// are in the map as static until they move, and must still be tracked once they walk, without
// a track left behind where they stood. Measured: 0.901 of frames 40-107, 0 false tracks,
// 2 identity switches.
TEST(RgbdTool, RealRgbdLabStartedWithPeopleInView) {
  MOTH_REQUIRE_DATA("rgbd-lab");
  const fs::path part = temp("real_from40");
  fs::remove_all(part);
  fs::create_directories(part / "depth");
  fs::create_directories(part / "color");
  fs::copy_file(data_path / "calibration.json", part / "calibration.json");
  for (int i = 40; i < 108; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d", i);
    fs::create_symlink(data_path / "depth" / (std::string(name) + ".png"), part / "depth" / (std::string(name) + ".png"));
    fs::create_symlink(data_path / "color" / (std::string(name) + ".jpg"), part / "color" / (std::string(name) + ".jpg"));
  }
  RgbdToolOptions o = options_for(part, temp("real_from40_out"));
  o.rate_hz = 10.0;
  o.listing.allow_gaps = true;  // frame numbers start at 40
  const RgbdToolReport r = moth::run_rgbd_tool(o);
  EXPECT_EQ(r.frames_processed, 68);
  EXPECT_EQ(r.first_frame, 40);
  const auto annotation = moth::tools::read_floor_annotation(fs::path(MOTH_SOURCE_DIR) / "tests/data/rgbd-lab/annotation.csv");
  const auto tracks = moth::tools::read_camera_tracks_csv(temp("real_from40_out") / "tracks_sensor.csv");
  moth::tools::FloorScoreParams sp;
  sp.first_frame = r.first_frame;
  sp.last_frame = r.last_frame;
  const auto score = moth::tools::score_floor_tracks(annotation, tracks, sp);
  std::printf("%s", moth::tools::format_floor_score(score).c_str());
  EXPECT_EQ(score.person_frames, 202);
  EXPECT_GE(score.coverage, 0.88);
  EXPECT_EQ(score.false_tracks, 0);
  EXPECT_LE(score.id_switches, score.crossings);
}

}  // namespace

#endif  // MOTH_HAVE_TOOLS_OPENCV
