// UnscentedKalmanFilter: equality with the Kalman filter on linear models (any α, κ), the
// coordinated-turn model against the analytic circle, angle-aware sigma-point means, status on
// numerical failure, a user-defined model, and parameter validation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "filter/filter_cases.hpp"

namespace {

using moth::BoxConstantVelocity;
using moth::ConstantAcceleration;
using moth::ConstantVelocity;
using moth::CoordinatedTurn;
using moth::Duration;
using moth::KalmanFilter;
using moth::Status;
using moth::Timestamp;
using moth::UnscentedKalmanFilter;
using moth::UnscentedParams;
using moth_test::rel_diff;

static_assert(moth::MotionModel<ConstantVelocity<2>> && moth::LinearMotionModel<ConstantVelocity<2>>);
static_assert(moth::MotionModel<BoxConstantVelocity> && moth::LinearMotionModel<BoxConstantVelocity>);
static_assert(moth::MotionModel<CoordinatedTurn> && !moth::LinearMotionModel<CoordinatedTurn>);
static_assert(!moth::MotionModel<int>);

/// Runs a KF and a UKF side by side on the same random inputs; they must agree to 1e-9.
template <class Model>
void expect_ukf_equals_kf(const Model& model, const UnscentedParams& params, unsigned seed) {
  using Kf = KalmanFilter<Model>;
  using Ukf = UnscentedKalmanFilter<Model>;
  constexpr int N = Kf::kStateDim;
  constexpr int M = Kf::kMeasurementDim;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  typename Kf::State x0;
  for (int i = 0; i < N; ++i) x0(i) = u(rng) - 0.5;
  if constexpr (std::is_same_v<Model, BoxConstantVelocity>) x0.template segment<3>(4) << 4, 2, 1.5;
  const typename Kf::Covariance P0 = moth_test::random_spd<N>(rng, 1.0, 0.05);
  Kf kf = Kf::from_state(model, x0, P0, Timestamp{});
  Ukf ukf = Ukf::from_state(model, x0, P0, Timestamp{}, params);
  double worst = 0.0;
  Timestamp t{};
  for (int step = 0; step < 200; ++step) {
    t = t + Duration::from_seconds(u(rng) < 0.1 ? 0.0 : 0.3 * u(rng));
    ASSERT_EQ(kf.predict(t), Status::kOk);
    ASSERT_EQ(ukf.predict(t), Status::kOk);
    worst = std::max({worst, rel_diff(ukf.state(), kf.state()),
                      rel_diff(ukf.covariance(), kf.covariance())});
    if (u(rng) < 0.7) {
      const Eigen::Matrix<double, M, M> R = moth_test::random_spd<M>(rng, 0.2, 0.01);
      // Small residuals keep the box's yaw away from wrapping and flipping (nonlinear).
      const typename Kf::Measurement z =
          kf.predicted_measurement() + 0.5 * moth_test::sample_noise(R, rng);
      ASSERT_LT(rel_diff(ukf.predicted_measurement(), kf.predicted_measurement()), 1e-9);
      ASSERT_LT(rel_diff(ukf.innovation_covariance(R), kf.innovation_covariance(R)), 1e-9);
      ASSERT_EQ(kf.update(z, R), Status::kOk);
      ASSERT_EQ(ukf.update(z, R), Status::kOk);
      worst = std::max({worst, rel_diff(ukf.state(), kf.state()),
                        rel_diff(ukf.covariance(), kf.covariance())});
    }
  }
  EXPECT_LT(worst, 1e-9) << "alpha " << params.alpha << " kappa " << params.kappa;
}

TEST(UnscentedKalmanFilter, EqualsTheKalmanFilterOnLinearModels) {
  unsigned seed = 100;
  for (const double alpha : {1e-3, 0.5, 1.0}) {
    for (const double kappa : {0.0, 1.0}) {
      const UnscentedParams p{alpha, 2.0, kappa};
      expect_ukf_equals_kf(ConstantVelocity<2>{}, p, ++seed);
      expect_ukf_equals_kf(ConstantVelocity<3>{}, p, ++seed);
      expect_ukf_equals_kf(ConstantAcceleration<3>{}, p, ++seed);
      expect_ukf_equals_kf(BoxConstantVelocity{}, p, ++seed);
    }
  }
}

CoordinatedTurn::State ctrv(double x, double y, double v, double yaw, double omega) {
  CoordinatedTurn::State s;
  s << x, y, v, yaw, omega;
  return s;
}

TEST(CoordinatedTurn, FollowsTheCircle) {
  const CoordinatedTurn m;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double v = 3.0 * u(rng);
    const double yaw = 3.0 * u(rng);
    double omega = 2.0 * u(rng);
    if (std::abs(omega) < 0.05) omega = 0.05;
    const double dt = 1.0 + u(rng);
    const auto x = ctrv(u(rng), u(rng), v, yaw, omega);
    const auto y = m.predict(x, dt);
    // Centre of the turn and position on the circle after turning by omega dt.
    const double radius = v / omega;
    const Eigen::Vector2d c = x.head<2>() + radius * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
    const double yaw1 = yaw + omega * dt;
    const Eigen::Vector2d p = c + radius * Eigen::Vector2d(std::sin(yaw1), -std::cos(yaw1));
    EXPECT_LT((y.head<2>() - p).norm(), 1e-9);
    EXPECT_NEAR(moth::wrap_angle(y(3) - yaw1), 0.0, 1e-12);
    EXPECT_EQ(y(2), v);
    EXPECT_EQ(y(4), omega);
    // Splitting the step changes nothing (the motion is a one-parameter group).
    const auto z = m.predict(m.predict(x, 0.3 * dt), 0.7 * dt);
    EXPECT_LT(rel_diff(z.head<3>(), y.head<3>()), 1e-9);
    EXPECT_NEAR(moth::wrap_angle(z(3) - y(3)), 0.0, 1e-9);
  }
}

TEST(CoordinatedTurn, IsContinuousAtZeroTurnRate) {
  const CoordinatedTurn m;
  const auto straight = m.predict(ctrv(1, 2, 2.0, 0.7, 0.0), 1.5);
  EXPECT_NEAR(straight(0), 1 + 3.0 * std::cos(0.7), 1e-12);
  EXPECT_NEAR(straight(1), 2 + 3.0 * std::sin(0.7), 1e-12);
  for (const double omega : {1e-12, 1e-8, 6e-5, 7e-5, 1e-4, 2e-4}) {
    for (const double sign : {-1.0, 1.0}) {
      const auto a = m.predict(ctrv(1, 2, 2.0, 0.7, sign * omega), 1.5);
      // Deviation from the straight line is v dt² ω / 2 to first order.
      EXPECT_NEAR((a.head<2>() - straight.head<2>()).norm(), 2.0 * 1.5 * 1.5 * omega / 2.0,
                  1e-9);
    }
  }
}

TEST(UnscentedKalmanFilter, CoordinatedTurnTracksATurningTargetBetterThanConstantVelocity) {
  // A target on a circle of radius 4 m at 2 m/s, measured at 10 Hz with 0.1 m noise.
  constexpr double kRadius = 4.0;
  constexpr double kSpeed = 2.0;
  constexpr double kOmega = kSpeed / kRadius;
  const Eigen::Matrix2d R = 0.01 * Eigen::Matrix2d::Identity();
  auto truth = [&](double t) {
    return Eigen::Vector2d(kRadius * std::sin(kOmega * t), kRadius * (1.0 - std::cos(kOmega * t)));
  };
  auto truth_velocity = [&](double t) {
    return Eigen::Vector2d(kSpeed * std::cos(kOmega * t), kSpeed * std::sin(kOmega * t));
  };
  double ct_error = 0.0;
  double cv_error = 0.0;
  std::mt19937 rng(77);
  for (int run = 0; run < 10; ++run) {
    UnscentedKalmanFilter<CoordinatedTurn> ct(CoordinatedTurn{}, truth(0.0), R, Timestamp{});
    UnscentedKalmanFilter<ConstantVelocity<2>> cv(ConstantVelocity<2>{}, truth(0.0), R,
                                                  Timestamp{});
    for (int k = 1; k <= 150; ++k) {
      const double t = 0.1 * k;
      const Eigen::Vector2d z = truth(t) + moth_test::sample_noise(R, rng);
      ASSERT_EQ(ct.predict(Timestamp::from_seconds(t)), Status::kOk);
      ASSERT_EQ(cv.predict(Timestamp::from_seconds(t)), Status::kOk);
      ASSERT_EQ(ct.update(z, R), Status::kOk);
      ASSERT_EQ(cv.update(z, R), Status::kOk);
      if (k > 75) {
        ct_error += (ct.velocity() - truth_velocity(t)).norm();
        cv_error += (cv.velocity() - truth_velocity(t)).norm();
      }
    }
  }
  // Measured (library of commit 023804f, default preset, `build/default/tests/moth_test_filter
  // --gtest_filter='UnscentedKalmanFilter.CoordinatedTurn*'` with the factor set to 0 so that the
  // message prints): CTRV 196.9, CV 276.2 summed over the 750 late steps, a ratio of 0.71 (mean
  // velocity errors 0.26 and 0.37 m/s). 0.8 is that ratio plus slack, not a derived bound.
  EXPECT_LT(ct_error, 0.8 * cv_error) << "CTRV " << ct_error << " CV " << cv_error;
}

TEST(UnscentedKalmanFilter, AveragesHeadingsAcrossTheWrap) {
  // Heading near pi with sigma points on both sides of the wrap: the mean stays near pi (a naive
  // average would land near 0) and the variance propagates linearly (yaw' = yaw + omega dt).
  CoordinatedTurn::Covariance P0 = CoordinatedTurn::Covariance::Zero();
  P0.diagonal() << 0.1, 0.1, 0.01, 0.04, 0.01;
  const double yaw0 = std::numbers::pi - 0.01;
  auto f = UnscentedKalmanFilter<CoordinatedTurn>::from_state(
      CoordinatedTurn{}, ctrv(0, 0, 0, yaw0, 0), P0, Timestamp{});
  const double dt = 0.5;
  ASSERT_EQ(f.predict(Timestamp::from_seconds(dt)), Status::kOk);
  EXPECT_NEAR(moth::wrap_angle(f.state()(3) - yaw0), 0.0, 1e-9);
  const double qw = f.model().params().yaw_acceleration_psd;
  EXPECT_NEAR(f.covariance()(3, 3), 0.04 + dt * dt * 0.01 + qw * dt * dt * dt / 3.0, 1e-9);
  EXPECT_NEAR(f.covariance()(3, 4), dt * 0.01 + qw * dt * dt / 2.0, 1e-9);
}

/// A user model (duck-typed, no base class) whose process noise is negative definite: the
/// propagated covariance cannot be factored.
struct BrokenNoiseModel {
  static constexpr int kStateDim = 2;
  static constexpr int kMeasurementDim = 1;
  static constexpr int kPositionDim = 1;
  [[nodiscard]] Eigen::Vector2d predict(const Eigen::Vector2d& x, double dt) const {
    return Eigen::Vector2d(x(0) + dt * x(1), x(1));
  }
  [[nodiscard]] Eigen::Matrix<double, 1, 1> measure(const Eigen::Vector2d& x) const {
    return x.head<1>();
  }
  [[nodiscard]] Eigen::Matrix2d process_noise(const Eigen::Vector2d& /*x*/, double dt) const {
    return -100.0 * dt * Eigen::Matrix2d::Identity();
  }
  [[nodiscard]] Eigen::Vector2d initial_state(const Eigen::Matrix<double, 1, 1>& z) const {
    return Eigen::Vector2d(z(0), 0.0);
  }
  [[nodiscard]] Eigen::Matrix2d initial_covariance(const Eigen::Matrix<double, 1, 1>& R) const {
    return Eigen::Vector2d(R(0, 0), 1.0).asDiagonal();
  }
  [[nodiscard]] Eigen::Matrix<double, 1, 1> velocity(const Eigen::Vector2d& x) const {
    return x.tail<1>();
  }
};
static_assert(moth::MotionModel<BrokenNoiseModel>);
static_assert(moth::Filter<UnscentedKalmanFilter<BrokenNoiseModel>>);

TEST(UnscentedKalmanFilter, FailedSigmaPointsReturnAStatusAndChangeNothing) {
  const Eigen::Matrix<double, 1, 1> z(1.0);
  const Eigen::Matrix<double, 1, 1> R(0.5);
  UnscentedKalmanFilter<BrokenNoiseModel> f(BrokenNoiseModel{}, z, R, Timestamp{});
  const auto before = f;
  EXPECT_EQ(f.predict(Timestamp::from_seconds(1.0)), Status::kNotPositiveDefinite);
  EXPECT_EQ(f.stamp(), before.stamp());
  EXPECT_EQ(f.state(), before.state());
  EXPECT_EQ(f.covariance(), before.covariance());
  EXPECT_FALSE(f.predicted(Timestamp::from_seconds(1.0)).has_value());
  // A tiny step keeps P positive definite and succeeds.
  EXPECT_EQ(f.predict(Timestamp::from_seconds(0.001)), Status::kOk);
}

TEST(UnscentedKalmanFilter, ParamsAreValidated) {
  const Eigen::Vector2d z(0, 0);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  auto make = [&](UnscentedParams p) {
    return UnscentedKalmanFilter<ConstantVelocity<2>>(ConstantVelocity<2>{}, z, R, Timestamp{}, p);
  };
  EXPECT_THROW(make({0.0, 2.0, 0.0}), moth::InvalidArgument);
  EXPECT_THROW(make({1.5, 2.0, 0.0}), moth::InvalidArgument);
  EXPECT_THROW(make({0.5, -1.0, 0.0}), moth::InvalidArgument);
  EXPECT_THROW(make({0.5, 2.0, -4.0}), moth::InvalidArgument);  // n = 4: kappa must be > -4
  EXPECT_NO_THROW(make({0.5, 2.0, -3.5}));
  try {
    make({0.5, 2.0, -4.0});
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("kappa"), std::string::npos) << e.what();
  }
  // An initial covariance that is not positive definite is rejected.
  EXPECT_THROW((void)UnscentedKalmanFilter<ConstantVelocity<2>>::from_state(
                   ConstantVelocity<2>{}, Eigen::Vector4d::Zero(), Eigen::Matrix4d::Zero(),
                   Timestamp{}),
               moth::InvalidArgument);
}

TEST(CoordinatedTurn, ParamsAreValidated) {
  CoordinatedTurn::Params p;
  p.yaw_acceleration_psd = -1.0;
  EXPECT_THROW(CoordinatedTurn{p}, moth::InvalidArgument);
  p = {};
  p.initial_speed_variance = 0.0;
  EXPECT_THROW(CoordinatedTurn{p}, moth::InvalidArgument);
}

}  // namespace
