// The simulated detector: noise statistics, misses, clutter rate, determinism, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <moth/sim/detector_model.hpp>

namespace {

moth::sim::ActorTruth person_at(double x, double y) {
  moth::sim::ActorTruth g;
  g.id = 1;
  g.class_id = moth::classes::kPerson;
  g.centre = Eigen::Vector3d(x, y, 0.9);
  g.box = moth::Box3{g.centre, Eigen::Vector3d(0.4, 0.5, 1.8), 0.0};
  return g;
}

TEST(SimulatedDetector, NoiseMissesAndClutterFollowTheModel) {
  moth::sim::DetectorModelParams p;
  p.sigma_position = 0.05;
  p.sigma_per_metre = 0.0;
  p.miss_probability = 0.2;
  p.false_positives_per_frame = 0.5;
  p.label_confusion = 0.0;
  const moth::sim::SimulatedDetector det(p);
  moth::sim::Rng rng(3);
  const std::vector<moth::sim::ActorTruth> truth{person_at(3, 0)};
  const moth::Rigid3d T = moth::Rigid3d::Identity();
  int hits = 0, clutter = 0;
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    for (const auto& d : det.detect(truth, {1.0}, T, moth::Timestamp{}, rng)) {
      if (d.actor == 1) {
        ++hits;
        const double e = d.detection.position.x() - 3.0;
        sum += e;
        sum2 += e * e;
        EXPECT_EQ(d.detection.label, moth::classes::kPerson);
      } else {
        ++clutter;
        EXPECT_TRUE(p.clutter_region.contains(d.detection.position));
      }
    }
  }
  EXPECT_NEAR(static_cast<double>(hits) / n, 0.8, 0.015);
  EXPECT_NEAR(static_cast<double>(clutter) / n, 0.5, 0.03);  // Poisson mean
  EXPECT_NEAR(sum / hits, 0.0, 0.003);
  EXPECT_NEAR(std::sqrt(sum2 / hits), 0.05, 0.003);
}

TEST(SimulatedDetector, HiddenOrFarActorsAreNotDetected) {
  moth::sim::DetectorModelParams p;
  p.miss_probability = 0.0;
  p.false_positives_per_frame = 0.0;
  const moth::sim::SimulatedDetector det(p);
  moth::sim::Rng rng(4);
  const moth::Rigid3d T = moth::Rigid3d::Identity();
  EXPECT_TRUE(det.detect({person_at(3, 0)}, {0.05}, T, moth::Timestamp{}, rng).empty());   // hidden
  EXPECT_TRUE(det.detect({person_at(30, 0)}, {1.0}, T, moth::Timestamp{}, rng).empty());   // too far
  EXPECT_EQ(det.detect({person_at(3, 0)}, {1.0}, T, moth::Timestamp{}, rng).size(), 1u);
}

TEST(SimulatedDetector, DeterministicAndValidated) {
  const moth::sim::SimulatedDetector det;
  moth::sim::Rng a(9), b(9);
  const auto da = det.detect({person_at(2, 1)}, {0.7}, moth::Rigid3d::Identity(), moth::Timestamp{}, a);
  const auto db = det.detect({person_at(2, 1)}, {0.7}, moth::Rigid3d::Identity(), moth::Timestamp{}, b);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) EXPECT_EQ(da[i].detection.position, db[i].detection.position);
  moth::sim::Rng rng(1);
  EXPECT_THROW((void)det.detect({person_at(2, 1)}, {}, moth::Rigid3d::Identity(), moth::Timestamp{}, rng),
               moth::InvalidArgument);
  moth::Rigid3d bad = moth::Rigid3d::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_THROW((void)det.detect({}, {}, bad, moth::Timestamp{}, rng), moth::InvalidArgument);
  moth::sim::DetectorModelParams p;
  p.miss_probability = 1.5;
  EXPECT_THROW(moth::sim::SimulatedDetector{p}, moth::InvalidArgument);
}

}  // namespace
