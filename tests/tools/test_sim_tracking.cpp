// The main job (moth-demo's engine): deterministic, and tracking people in the simulated room
// well enough to be worth looking at. The bounds are regression bounds, set below the values
// measured at the default seed: the static row of `build/default/src/moth-demo` (no options) at
// commit 023804f and again after the composition change gave HOTA 40.3, DetA 76.5, MOTA 77.0,
// mean error 0.092 m over 264 pairs. A regression trips them; they are not a quality claim.
#include <gtest/gtest.h>

#include <moth/core/error.hpp>
#include <moth/eval/hota.hpp>
#include <moth/tools/sim_tracking.hpp>

namespace {

TEST(SimTracking, DeterministicForASeed) {
  moth::SimTrackingOptions o;
  o.duration = 10.0;
  const auto a = moth::run_sim_tracking(o);
  const auto b = moth::run_sim_tracking(o);
  ASSERT_EQ(a.rigs.size(), 2u);
  for (std::size_t r = 0; r < a.rigs.size(); ++r) {
    EXPECT_EQ(a.rigs[r].detections, b.rigs[r].detections);
    EXPECT_EQ(a.rigs[r].clear.tp, b.rigs[r].clear.tp);
    EXPECT_EQ(a.rigs[r].hota.hota, b.rigs[r].hota.hota);
    EXPECT_EQ(a.rigs[r].position.total.mean, b.rigs[r].position.total.mean);
  }
  o.seed += 1;
  const auto c = moth::run_sim_tracking(o);
  EXPECT_NE(a.rigs[0].detections + a.rigs[1].detections * 1000, c.rigs[0].detections + c.rigs[1].detections * 1000);
}

TEST(SimTracking, TracksPeopleFromTheStaticRig) {
  const auto report = moth::run_sim_tracking();
  const auto& r = report.rigs.at(0);
  ASSERT_EQ(r.rig, "static");
  EXPECT_GT(r.clear.mota, 0.65);
  EXPECT_GT(moth::mean_over_alphas(r.hota.hota), 0.33);
  EXPECT_GT(moth::mean_over_alphas(r.hota.det_a), 0.65);
  EXPECT_LT(r.position.total.mean, 0.12);  // metres, planar
  EXPECT_GT(r.position.total.count, 200);
  EXPECT_GT(r.false_detections, 0);  // clutter exists, and the tracker must not report it all
  EXPECT_LT(r.clear.fp, r.false_detections);
}

TEST(SimTracking, RejectsBadOptions) {
  moth::SimTrackingOptions o;
  o.people = 0;
  EXPECT_THROW((void)moth::run_sim_tracking(o), moth::InvalidArgument);
  o = {};
  o.rate_hz = -1;
  EXPECT_THROW((void)moth::run_sim_tracking(o), moth::InvalidArgument);
  o = {};
  o.gate_probability = 1.0;
  EXPECT_THROW((void)moth::run_sim_tracking(o), moth::InvalidArgument);
}

}  // namespace
