#pragma once
// The typed conformance suite for every moth::Filter policy (STYLE 25): time handling, input
// validation, covariance invariants under random use, convergence on constant-velocity truth,
// failed updates, and gating quantities. Defined once here as a type-parameterised suite and
// instantiated for the Kalman and the unscented filters in two translation units (so the two
// halves compile in parallel): test_filter_conformance_kf.cpp, test_filter_conformance_ukf.cpp.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <random>

#include "filter/filter_cases.hpp"

namespace moth_test {

using moth::Duration;
using moth::Status;
using moth::Timestamp;

template <class F>
class FilterConformance : public ::testing::Test {
 public:
  using Case = moth_test::ModelCase<typename F::Model>;

  static F make(Timestamp t0 = Timestamp::from_seconds(10.0)) {
    return F(Case::model(), Case::truth(0.0), Case::noise(), t0);
  }

  /// A filter that has seen a few measurements, so that every state part is correlated.
  static F warmed_up() {
    F f = make();
    for (int k = 1; k <= 5; ++k) {
      EXPECT_EQ(f.predict(f.stamp() + Duration::from_seconds(0.1)), Status::kOk);
      EXPECT_EQ(f.update(Case::truth(0.1 * k), Case::noise()), Status::kOk);
    }
    return f;
  }

  static void expect_same(const F& a, const F& b) {
    EXPECT_EQ(a.stamp(), b.stamp());
    EXPECT_TRUE((a.state().array() == b.state().array()).all());
    EXPECT_TRUE((a.covariance().array() == b.covariance().array()).all());
  }
};

TYPED_TEST_SUITE_P(FilterConformance);

TYPED_TEST_P(FilterConformance, ModelsTheFilterConcept) {
  static_assert(moth::Filter<TypeParam>);
  const TypeParam f = TestFixture::make();
  EXPECT_EQ(f.stamp(), Timestamp::from_seconds(10.0));
  EXPECT_TRUE(f.position().isApprox(TestFixture::Case::truth(0.0).template head<TypeParam::kPositionDim>()));
}

TYPED_TEST_P(FilterConformance, PredictWithZeroDtIsANoOp) {
  TypeParam f = TestFixture::warmed_up();
  const TypeParam before = f;
  EXPECT_EQ(f.predict(f.stamp()), Status::kOk);
  TestFixture::expect_same(f, before);
}

TYPED_TEST_P(FilterConformance, BackwardsTimeThrows) {
  TypeParam f = TestFixture::warmed_up();
  const TypeParam before = f;
  const Timestamp earlier = f.stamp() - Duration::from_ns(1);
  EXPECT_THROW((void)f.predict(earlier), moth::InvalidArgument);
  EXPECT_THROW((void)f.predicted(earlier), moth::InvalidArgument);
  try {
    (void)f.predict(earlier);
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("earlier"), std::string::npos) << e.what();
  }
  TestFixture::expect_same(f, before);
}

TYPED_TEST_P(FilterConformance, NonFiniteInputThrowsAndChangesNothing) {
  using Measurement = typename TypeParam::Measurement;
  using MeasurementCovariance = typename TypeParam::MeasurementCovariance;
  TypeParam f = TestFixture::warmed_up();
  const TypeParam before = f;
  const Measurement z = TestFixture::Case::truth(0.5);
  const MeasurementCovariance R = TestFixture::Case::noise();
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    for (int i = 0; i < z.size(); ++i) {
      Measurement zb = z;
      zb(i) = bad;
      EXPECT_THROW((void)f.update(zb, R), moth::InvalidArgument);
      // A named object: clang 14 cannot emit the discarded temporary here.
      EXPECT_THROW(
          {
            const TypeParam g(TestFixture::Case::model(), zb, R, Timestamp{});
            (void)g;
          },
          moth::InvalidArgument);
      MeasurementCovariance Rb = R;
      Rb(i, i) = bad;
      EXPECT_THROW((void)f.update(z, Rb), moth::InvalidArgument);
      Rb = R;
      Rb(i, 0) = Rb(0, i) = bad;
      EXPECT_THROW((void)f.update(z, Rb), moth::InvalidArgument);
    }
  }
  try {
    Measurement zb = z;
    zb(1) = std::numeric_limits<double>::quiet_NaN();
    (void)f.update(zb, R);
    ADD_FAILURE() << "no exception";
  } catch (const moth::InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("z(1)"), std::string::npos) << what;
    EXPECT_NE(what.find("finite"), std::string::npos) << what;
  }
  TestFixture::expect_same(f, before);
}

TYPED_TEST_P(FilterConformance, AsymmetricMeasurementCovarianceThrows) {
  using MeasurementCovariance = typename TypeParam::MeasurementCovariance;
  TypeParam f = TestFixture::warmed_up();
  MeasurementCovariance R = TestFixture::Case::noise();
  R(0, 1) += 1e-3;
  EXPECT_THROW((void)f.update(TestFixture::Case::truth(0.5), R), moth::InvalidArgument);
}

TYPED_TEST_P(FilterConformance, CovarianceStaysSymmetricPositiveDefiniteUnderRandomUse) {
  using Measurement = typename TypeParam::Measurement;
  using MeasurementCovariance = typename TypeParam::MeasurementCovariance;
  constexpr int M = TypeParam::kMeasurementDim;
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  TypeParam f = TestFixture::make();
  int ok_updates = 0;
  int updates = 0;
  for (int step = 0; step < 1000; ++step) {
    const double dt = u01(rng) < 0.1 ? 0.0 : 0.001 + 0.5 * u01(rng);
    ASSERT_EQ(f.predict(f.stamp() + Duration::from_seconds(dt)), Status::kOk) << "step " << step;
    if (u01(rng) < 0.8) {
      // Measurements near the prediction, with covariances from 1e-4 to ~1 (condition numbers
      // up to 1e4), sometimes far off (outliers) and with arbitrary yaw for the box.
      const MeasurementCovariance R = moth_test::random_spd<M>(rng, u01(rng), 1e-4);
      Measurement z = f.predicted_measurement() + moth_test::sample_noise(R, rng);
      if (u01(rng) < 0.05) z.array() += 5.0;
      if constexpr (std::is_same_v<typename TypeParam::Model, moth::BoxConstantVelocity>) {
        z(3) = -3.14159 + 6.28318 * u01(rng);
      }
      ++updates;
      if (f.update(z, R) == Status::kOk) ++ok_updates;
    }
    const auto& P = f.covariance();
    ASSERT_TRUE(f.state().allFinite()) << "step " << step;
    ASSERT_TRUE((P.array() == P.transpose().array()).all()) << "not exactly symmetric, step " << step;
    // Independent check with Eigen's Cholesky: positive definite.
    ASSERT_EQ(Eigen::LLT<typename TypeParam::Covariance>(P).info(), Eigen::Success)
        << "step " << step << "\n" << P;
  }
  EXPECT_GE(ok_updates, updates * 99 / 100);
}

TYPED_TEST_P(FilterConformance, TracksConstantVelocityTruthWithShrinkingError) {
  using TruthCase = typename TestFixture::Case;
  constexpr int D = TypeParam::kPositionDim;
  constexpr int kSteps = 80;
  constexpr int kRuns = 20;
  constexpr double kDt = 0.1;
  double early_velocity_error = 0.0;
  double late_velocity_error = 0.0;
  double late_position_error = 0.0;
  std::mt19937 rng(42);
  for (int run = 0; run < kRuns; ++run) {
    TypeParam f(TruthCase::model(),
                TruthCase::truth(0.0) + moth_test::sample_noise(TruthCase::noise(), rng),
                TruthCase::noise(), Timestamp{});
    for (int k = 1; k <= kSteps; ++k) {
      const double t = kDt * k;
      ASSERT_EQ(f.predict(Timestamp::from_seconds(t)), Status::kOk);
      ASSERT_EQ(f.update(TruthCase::truth(t) + moth_test::sample_noise(TruthCase::noise(), rng),
                         TruthCase::noise()),
                Status::kOk);
      const double ev = (f.velocity() - TruthCase::true_velocity()).norm();
      const double ep = (f.position() - TruthCase::truth(t).template head<D>()).norm();
      if (k <= 2) early_velocity_error += ev / (2.0 * kRuns);
      if (k > kSteps - 20) {
        late_velocity_error += ev / (20.0 * kRuns);
        late_position_error += ep / (20.0 * kRuns);
      }
    }
  }
  // Measurement noise is 0.1 m per axis: the filtered position is better than one measurement,
  // and the velocity (unknown at birth) is learned: its error shrinks and ends below 0.3 m/s per
  // axis (the default CV model's own steady-state velocity sigma at 10 Hz is 0.46 m/s per axis).
  const double root_d = std::sqrt(static_cast<double>(D));
  EXPECT_LT(late_position_error, 0.9 * 0.1 * root_d);
  EXPECT_LT(late_velocity_error, 0.3 * early_velocity_error);
  EXPECT_LT(late_velocity_error, 0.3 * root_d);
}

TYPED_TEST_P(FilterConformance, FailedUpdateLeavesStateUnchanged) {
  using MeasurementCovariance = typename TypeParam::MeasurementCovariance;
  TypeParam f = TestFixture::warmed_up();
  ASSERT_EQ(f.update(TestFixture::Case::truth(0.5), TestFixture::Case::noise()), Status::kOk);
  const TypeParam before = f;
  const auto innovation_before = f.last_innovation();
  // R = -(H P Hᵀ) - I makes S = -I: symmetric, finite, not positive definite.
  const MeasurementCovariance R =
      -f.innovation_covariance(MeasurementCovariance::Zero()) - MeasurementCovariance::Identity();
  EXPECT_EQ(f.update(TestFixture::Case::truth(0.6), R), Status::kNotPositiveDefinite);
  TestFixture::expect_same(f, before);
  EXPECT_TRUE((f.last_innovation().array() == innovation_before.array()).all());
  EXPECT_FALSE(f.mahalanobis_squared(TestFixture::Case::truth(0.6), R).has_value());
  EXPECT_FALSE(f.log_likelihood(TestFixture::Case::truth(0.6), R).has_value());
}

TYPED_TEST_P(FilterConformance, GatingQuantitiesAreConsistent) {
  using Measurement = typename TypeParam::Measurement;
  using MeasurementCovariance = typename TypeParam::MeasurementCovariance;
  constexpr int M = TypeParam::kMeasurementDim;
  TypeParam f = TestFixture::warmed_up();
  ASSERT_EQ(f.predict(f.stamp() + Duration::from_seconds(0.2)), Status::kOk);
  const MeasurementCovariance R = TestFixture::Case::noise();
  // The predicted measurement itself is at distance 0.
  const auto d0 = f.mahalanobis_squared(f.predicted_measurement(), R);
  ASSERT_TRUE(d0.has_value());
  EXPECT_NEAR(*d0, 0.0, 1e-18);
  EXPECT_LT(f.innovation(f.predicted_measurement()).norm(), 1e-12);
  // Any other measurement: d² = yᵀ S⁻¹ y and log p = -(d² + log|S| + m log 2π)/2.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Measurement z = f.predicted_measurement() + 3.0 * moth_test::sample_noise(R, rng);
    const Measurement y = f.innovation(z);
    const MeasurementCovariance S = f.innovation_covariance(R);
    const Eigen::LLT<MeasurementCovariance> llt(S);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const double expected_d2 = y.dot(llt.solve(y));
    const double log_det = 2.0 * Eigen::Matrix<double, M, M>(llt.matrixL()).diagonal().array().log().sum();
    const auto d2 = f.mahalanobis_squared(z, R);
    ASSERT_TRUE(d2.has_value());
    EXPECT_NEAR(*d2, expected_d2, 1e-9 * (1.0 + expected_d2));
    const auto ll = f.log_likelihood(z, R);
    ASSERT_TRUE(ll.has_value());
    const double expected_ll =
        -0.5 * (expected_d2 + log_det + M * std::log(2.0 * 3.14159265358979323846));
    EXPECT_NEAR(*ll, expected_ll, 1e-9 * (1.0 + std::abs(expected_ll)));
  }
  // The update records the innovation it used.
  const Measurement z = f.predicted_measurement() + moth_test::sample_noise(R, rng);
  const Measurement y = f.innovation(z);
  ASSERT_EQ(f.update(z, R), Status::kOk);
  EXPECT_TRUE(f.last_innovation().isApprox(y));
}

TYPED_TEST_P(FilterConformance, PredictedDoesNotMutateAndMatchesPredict) {
  TypeParam f = TestFixture::warmed_up();
  const TypeParam before = f;
  const Timestamp t = f.stamp() + Duration::from_seconds(0.37);
  const auto p = f.predicted(t);
  ASSERT_TRUE(p.has_value());
  TestFixture::expect_same(f, before);
  ASSERT_EQ(f.predict(t), Status::kOk);
  TestFixture::expect_same(*p, f);
  EXPECT_EQ(p->stamp(), t);
}

TYPED_TEST_P(FilterConformance, PredictionGrowsUncertainty) {
  TypeParam f = TestFixture::warmed_up();
  const double trace_before = f.covariance().trace();
  ASSERT_EQ(f.predict(f.stamp() + Duration::from_seconds(1.0)), Status::kOk);
  EXPECT_GT(f.covariance().trace(), trace_before);
  const double trace_predicted = f.covariance().trace();
  ASSERT_EQ(f.update(TestFixture::Case::truth(1.5), TestFixture::Case::noise()), Status::kOk);
  EXPECT_LT(f.covariance().trace(), trace_predicted);
}

REGISTER_TYPED_TEST_SUITE_P(FilterConformance, ModelsTheFilterConcept, PredictWithZeroDtIsANoOp,
                            BackwardsTimeThrows, NonFiniteInputThrowsAndChangesNothing,
                            AsymmetricMeasurementCovarianceThrows,
                            CovarianceStaysSymmetricPositiveDefiniteUnderRandomUse,
                            TracksConstantVelocityTruthWithShrinkingError,
                            FailedUpdateLeavesStateUnchanged, GatingQuantitiesAreConsistent,
                            PredictedDoesNotMutateAndMatchesPredict, PredictionGrowsUncertainty);

}  // namespace moth_test
