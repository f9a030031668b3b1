// The soak run's bookkeeping (moth-soak's engine): one record a frame, counts that add up, a
// complete CSV, and the goals' measures. The run itself (an hour of frames) is a tool, not a test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <moth/core/error.hpp>
#include <moth/sim/building.hpp>
#include <moth/tools/soak.hpp>

namespace {

TEST(Soak, ShortRunKeepsOneCompleteRecordPerFrame) {
  moth::SoakOptions o;
  o.max_frames = 25;  // 5 s of long throw at 5 Hz (about 1 s of CPU in RelWithDebInfo)
  o.people = 4;
  std::ostringstream csv;
  csv << moth::kSoakCsvHeader << '\n';
  std::int64_t calls = 0, track_rows = 0;
  const moth::SoakReport r = moth::run_soak(o, [&](const moth::SoakSample& s, const moth::VoxelMotionFrame& f) {
    EXPECT_EQ(s.frame, calls);
    EXPECT_EQ(s.tracks, f.tracks.size());
    EXPECT_EQ(s.detections, f.detections.size());
    track_rows += static_cast<std::int64_t>(f.tracks.size());
    moth::write_soak_row(csv, s);
    ++calls;
  });
  EXPECT_EQ(calls, 25);
  ASSERT_EQ(r.samples.size(), 25u);
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    EXPECT_EQ(r.samples[i].frame, static_cast<std::int64_t>(i));
    EXPECT_NEAR(r.samples[i].time, static_cast<double>(i) / 5.0, 1e-9);
    EXPECT_GT(r.samples[i].cloud_points, 0u);
    EXPECT_GT(r.samples[i].map_voxels, 0u);
    EXPECT_GT(r.samples[i].map_blocks, 0u);
    EXPECT_GT(r.samples[i].rss_mib, 0.0);
  }
  EXPECT_EQ(r.summary.frames, 25);
  EXPECT_EQ(r.summary.outputs, 25);
  EXPECT_EQ(r.summary.track_records, track_rows);
  EXPECT_TRUE(r.summary.nothing_lost);
  EXPECT_FLOAT_EQ(r.eviction_radius, 12.0f);
  EXPECT_GE(r.laps, 1);

  std::istringstream in(csv.str());
  const std::vector<moth::SoakSample> back = moth::read_soak_csv(in, "soak.csv");
  ASSERT_EQ(back.size(), r.samples.size());
  std::int64_t tracks = 0;
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].frame, r.samples[i].frame);
    EXPECT_EQ(back[i].map_voxels, r.samples[i].map_voxels);
    EXPECT_EQ(back[i].cloud_points, r.samples[i].cloud_points);
    tracks += static_cast<std::int64_t>(back[i].tracks);
  }
  EXPECT_EQ(tracks, track_rows);
}

TEST(Soak, PartialLastCsvLineIsDroppedAndBadLinesNamed) {
  moth::SoakSample s;
  std::ostringstream csv;
  csv << moth::kSoakCsvHeader << '\n';
  for (int i = 0; i < 3; ++i) {
    s.frame = i;
    moth::write_soak_row(csv, s);
  }
  std::istringstream cut(csv.str() + "3,0.6,1");  // a run stopped mid-write
  EXPECT_EQ(moth::read_soak_csv(cut, "a.csv").size(), 3u);
  std::istringstream bad(moth::kSoakCsvHeader + std::string("\n1,2\n") + "x\n");
  EXPECT_THROW((void)moth::read_soak_csv(bad, "b.csv"), std::runtime_error);
  std::istringstream header("frame,time\n");
  EXPECT_THROW((void)moth::read_soak_csv(header, "c.csv"), std::runtime_error);
}

std::vector<moth::SoakSample> synthetic(bool levels_off, double last_minute_ms) {
  std::vector<moth::SoakSample> v;
  for (int f = 0; f < 1800; ++f) {  // 30 min at 1 Hz
    moth::SoakSample s;
    s.frame = f;
    s.time = f;
    s.map_voxels = levels_off ? static_cast<std::size_t>(std::min(f, 300) * 100) : static_cast<std::size_t>(f * 100);
    s.rss_mib = 50.0 + static_cast<double>(s.map_voxels) * 1e-4;
    s.step_ms = s.step_cpu_ms = f >= 1740 ? last_minute_ms : 10.0;
    s.tracks = static_cast<std::size_t>(f % 3);
    v.push_back(s);
  }
  return v;
}

TEST(Soak, SummaryComparesTheLastTenMinutesAndMinutes) {
  std::vector<moth::SoakSample> v = synthetic(true, 10.5);
  std::int64_t tracks = 0;
  for (const auto& s : v) tracks += static_cast<std::int64_t>(s.tracks);
  moth::SoakSummary s = moth::summarise_soak(v, 1800, tracks, 3);
  EXPECT_DOUBLE_EQ(s.duration, 1800.0);
  EXPECT_DOUBLE_EQ(s.tail_window, 600.0);
  EXPECT_DOUBLE_EQ(s.timing_window, 60.0);
  EXPECT_EQ(s.voxels_first_half_max, 30000u);
  EXPECT_EQ(s.voxels_tail_max, 30000u);
  EXPECT_TRUE(s.map_bounded);
  EXPECT_DOUBLE_EQ(s.step_first_median_ms, 10.0);
  EXPECT_DOUBLE_EQ(s.step_last_median_ms, 10.5);
  EXPECT_TRUE(s.time_stable);
  EXPECT_TRUE(s.cpu_time_stable);
  EXPECT_TRUE(s.nothing_lost);

  s = moth::summarise_soak(synthetic(false, 12.0), 1800, tracks, 3);
  EXPECT_FALSE(s.map_bounded);   // still growing in the last 10 minutes
  EXPECT_FALSE(s.time_stable);   // +20 %
  s = moth::summarise_soak(v, 1801, tracks, 3);
  EXPECT_FALSE(s.nothing_lost);  // a frame without a record
  s = moth::summarise_soak(v, 1800, tracks - 1, 3);
  EXPECT_FALSE(s.nothing_lost);  // a track record missing downstream
}

TEST(Soak, AStartTimeRunsAStretchWithTheFullRunsFrameNumbers) {
  moth::SoakOptions o;
  o.start_time = 1800.1;  // long throw, 5 Hz: the first frame after it is 9001 at 1800.2 s
  o.max_frames = 3;
  o.people = 2;
  EXPECT_EQ(o.first_frame(), 9001);
  EXPECT_EQ(o.frame_count(), 3);
  const moth::SoakReport r = moth::run_soak(o);
  ASSERT_EQ(r.samples.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.samples[i].frame, 9001 + static_cast<std::int64_t>(i));
    EXPECT_NEAR(r.samples[i].time, 1800.2 + 0.2 * static_cast<double>(i), 1e-9);
    EXPECT_GT(r.samples[i].map_voxels, 0u);
  }
  EXPECT_EQ(r.summary.outputs, 3);
  EXPECT_TRUE(r.summary.nothing_lost);
  o.max_frames = 0;
  o.start_time = 3599.0;
  EXPECT_EQ(o.frame_count(), 5);  // 3599.0 … 3599.8 s
  for (const double bad : {3600.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    o.start_time = bad;
    EXPECT_THROW(o.validate(), moth::InvalidArgument) << bad;
  }
}

TEST(Soak, BadOptionsAreNamed) {
  moth::SoakOptions o;
  o.people = 65;
  EXPECT_THROW((void)moth::run_soak(o), moth::InvalidArgument);
  o = {};
  o.rate_hz = 500.0;
  EXPECT_THROW((void)moth::run_soak(o), moth::InvalidArgument);
  EXPECT_THROW((void)moth::parse_soak_preset("short-throw"), moth::InvalidArgument);
  EXPECT_EQ(moth::parse_soak_preset("ahat"), moth::SoakPreset::kAhat);
}

TEST(Building, TheWearerComesBackToTheStartAndSeesOnlyWhatIsNear) {
  moth::sim::BuildingParams p;
  p.duration = 1200.0;
  p.people = 6;
  const moth::sim::Building b = moth::sim::building_walk(p);
  EXPECT_GE(b.laps, 1);
  EXPECT_LE(b.end_time, p.duration + 1e-6);
  const Eigen::Vector3d end = b.rig.pose(moth::Timestamp::from_seconds(b.end_time)).translation();
  EXPECT_NEAR(end.x(), b.start.x(), 1e-6);
  EXPECT_NEAR(end.y(), b.start.y(), 1e-6);
  const moth::Rigid3d T = b.rig.pose(moth::Timestamp::from_seconds(10.0));
  const moth::sim::Scene all = b.world.snapshot(moth::Timestamp::from_seconds(10.0));
  const moth::sim::Scene near = moth::sim::snapshot_near(
      b.world, moth::Timestamp::from_seconds(10.0), moth::sim::pinhole_reach(T, 6.5, 320, 288, 208.5, 208.5, 159.5, 143.5));
  // The culled scene gives the same first hit on rays of the field of view.
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.5, 0.3, 1), Eigen::Vector3d(-0.6, -0.5, 1)}) {
    const Eigen::Vector3d dir = T.linear() * d.normalized();
    const auto a = all.cast(T.translation(), dir, 6.0), n = near.cast(T.translation(), dir, 6.0);
    ASSERT_EQ(a.has_value(), n.has_value());
    if (a) {
      EXPECT_DOUBLE_EQ(a->distance, n->distance);
      EXPECT_EQ(a->static_id, n->static_id);
    }
  }
  p.rooms_per_side = 0;
  EXPECT_THROW((void)moth::sim::building_walk(p), moth::InvalidArgument);
}

TEST(Building, TheWearerWalksStraightThroughTheJunctionOfTwoLaps) {
  // A lap started at the corridor's west end had a spur there, walked out and back within
  // seconds (a U-turn at the start point): 2 s before and after the junction the wearer stood at
  // the same place. The lap now closes on its way between the first two rooms' doorways.
  moth::sim::BuildingParams p;
  p.duration = 1200.0;
  p.people = 0;
  const moth::sim::Building b = moth::sim::building_walk(p);
  ASSERT_GE(b.laps, 2);
  const double lap_time = b.lap_length / b.wearer_speed;
  EXPECT_NEAR(b.start.x(), 0.5 * p.room_length, 1e-9);
  for (int k = 1; k < b.laps; ++k) {
    const double t = k * lap_time;
    auto at = [&](double s) { return b.rig.pose(moth::Timestamp::from_seconds(s)).translation().head<2>().eval(); };
    EXPECT_NEAR((at(t) - b.start).norm(), 0.0, 1e-6);
    EXPECT_NEAR((at(t + 2.0) - at(t - 2.0)).norm(), 4.0 * b.wearer_speed, 0.05) << "lap junction " << k;
  }
}

}  // namespace
