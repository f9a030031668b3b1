// The main job's engine: simulated HoloLens 2 depth -> VoxelMotionPipeline -> tracks, scored.
#include <gtest/gtest.h>

#include <limits>

#include <moth/core/error.hpp>
#include <moth/eval/hota.hpp>
#include <moth/tools/humanoid_demo.hpp>
#include <moth/tools/sim_voxel_demo.hpp>

namespace {

moth::SimVoxelDemoOptions short_run() {
  moth::SimVoxelDemoOptions o;
  o.people = 2;
  o.duration = 12.0;
  o.pictures = 3;
  return o;
}

TEST(SimVoxelDemo, TracksPeopleNearTheirTruthOnBothRigs) {
  const moth::SimVoxelDemoReport r = moth::run_sim_voxel_demo(short_run());
  ASSERT_EQ(r.rigs.size(), 2u);
  EXPECT_EQ(r.rigs[0].scores.rig, "static");
  EXPECT_EQ(r.rigs[1].scores.rig, "hmd");
  const auto& s = r.rigs[0].scores;
  EXPECT_EQ(s.frames, 60);
  EXPECT_GT(s.position.total.count, 20);    // the static rig sees the people most of the time
  EXPECT_LT(s.position.total.mean, 0.15);   // m: within a body's half-width of the truth
  EXPECT_GT(moth::mean_over_alphas(s.hota.hota), 0.2);
  EXPECT_FALSE(s.tracks.empty());
  for (const auto& rig : r.rigs) {
    EXPECT_EQ(rig.pictures.size(), 3u);
    for (const auto& p : rig.pictures) {
      EXPECT_EQ(p.depth.width(), r.camera.width);
      EXPECT_EQ(p.depth.height(), r.camera.height);
    }
    EXPECT_GT(rig.pipeline_ms_per_frame, 0.0);
  }
}

TEST(SimVoxelDemo, DeterministicForEqualOptions) {
  moth::SimVoxelDemoOptions o = short_run();
  o.duration = 6.0;
  o.pictures = 0;
  const auto a = moth::run_sim_voxel_demo(o), b = moth::run_sim_voxel_demo(o);
  for (std::size_t i = 0; i < a.rigs.size(); ++i) {
    EXPECT_EQ(a.rigs[i].scores.detections, b.rigs[i].scores.detections);
    EXPECT_EQ(a.rigs[i].scores.position.total.count, b.rigs[i].scores.position.total.count);
    EXPECT_DOUBLE_EQ(a.rigs[i].scores.position.total.mean, b.rigs[i].scores.position.total.mean);
  }
}

TEST(SimVoxelDemo, BadOptionsAreNamed) {
  moth::SimVoxelDemoOptions o;
  o.people = 0;
  EXPECT_THROW((void)moth::run_sim_voxel_demo(o), moth::InvalidArgument);
  o = {};
  o.pictures = 65;
  EXPECT_THROW((void)moth::run_sim_voxel_demo(o), moth::InvalidArgument);
  o = {};
  o.pipeline.pipeline.measurement_sigma = -1.0;
  EXPECT_THROW((void)moth::run_sim_voxel_demo(o), moth::InvalidArgument);
}

// The humanoid engine of the main job checks its options before it simulates anything, so each
// bad value below throws at once (no scene is rendered).
TEST(HumanoidDemo, RejectsBadOptionsBeforeSimulating) {
  const auto rejects = [](auto change) {
    moth::HumanoidDemoOptions o;
    change(o);
    EXPECT_THROW(o.validate(), moth::InvalidArgument);
    EXPECT_THROW((void)moth::run_humanoid_demo(o), moth::InvalidArgument);
  };
  rejects([](moth::HumanoidDemoOptions& o) { o.columns = 512; });   // not an OS0-128 10 Hz mode
  rejects([](moth::HumanoidDemoOptions& o) { o.columns = 0; });
  rejects([](moth::HumanoidDemoOptions& o) { o.camera_scale = 0.05; });
  rejects([](moth::HumanoidDemoOptions& o) { o.camera_scale = 1.5; });
  rejects([](moth::HumanoidDemoOptions& o) { o.camera_scale = std::numeric_limits<double>::quiet_NaN(); });
  rejects([](moth::HumanoidDemoOptions& o) { o.camera_scale = std::numeric_limits<double>::infinity(); });
  rejects([](moth::HumanoidDemoOptions& o) { o.laps = 0; });
  rejects([](moth::HumanoidDemoOptions& o) { o.laps = 101; });
  moth::HumanoidDemoOptions o;
  EXPECT_NO_THROW(o.validate());  // the defaults are valid
  o.columns = 2048;
  o.camera_scale = 1.0;
  o.laps = 100;
  EXPECT_NO_THROW(o.validate());  // and so are the range ends
}

}  // namespace
