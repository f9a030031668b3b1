// KalmanFilter and the linear models against closed forms and independent algorithms: the
// static-state posterior, batch weighted least squares (no process noise), the steady-state
// Riccati solution by the structured doubling algorithm, the textbook (non-Joseph) update, exact
// composition of the continuous white-noise process noise, and the UAV study's matrices.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "filter/filter_cases.hpp"

namespace {

using moth::BoxConstantVelocity;
using moth::ConstantAcceleration;
using moth::ConstantVelocity;
using moth::Duration;
using moth::KalmanFilter;
using moth::Status;
using moth::Timestamp;
using moth_test::rel_diff;

/// Inverse of an SPD matrix through Eigen's Cholesky (independent of moth's own).
template <class M>
M spd_inverse(const M& A) {
  const Eigen::LLT<M> llt(A);
  EXPECT_EQ(llt.info(), Eigen::Success);
  return llt.solve(M::Identity());
}

/// Transition matrices written out by hand (block layout [p; v; a]).
template <int D>
Eigen::Matrix<double, 2 * D, 2 * D> cv_phi(double dt) {
  Eigen::Matrix<double, 2 * D, 2 * D> F = Eigen::Matrix<double, 2 * D, 2 * D>::Identity();
  for (int i = 0; i < D; ++i) F(i, D + i) = dt;
  return F;
}
template <int D>
Eigen::Matrix<double, 3 * D, 3 * D> ca_phi(double dt) {
  Eigen::Matrix<double, 3 * D, 3 * D> F = Eigen::Matrix<double, 3 * D, 3 * D>::Identity();
  for (int i = 0; i < D; ++i) {
    F(i, D + i) = dt;
    F(i, 2 * D + i) = dt * dt / 2.0;
    F(D + i, 2 * D + i) = dt;
  }
  return F;
}
Eigen::Matrix<double, 10, 10> box_phi(double dt) {
  Eigen::Matrix<double, 10, 10> F = Eigen::Matrix<double, 10, 10>::Identity();
  for (int i = 0; i < 3; ++i) F(i, 7 + i) = dt;
  return F;
}

TEST(KalmanFilter, StaticMeasurementsGiveTheClosedFormPosterior) {
  // Repeated measurements at one instant of a position with prior N(x0, p0) and independent
  // velocity: posterior variance 1/(1/p0 + n/r), mean the precision-weighted average.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const double p0 = 0.1 + 5.0 * u(rng);
    const double r = 0.01 + 2.0 * u(rng);
    const int n = 1 + static_cast<int>(50.0 * u(rng));
    Eigen::Vector4d x0(u(rng) * 10 - 5, u(rng) * 10 - 5, u(rng), -u(rng));
    const Eigen::Vector4d P0diag(p0, p0, 3.0, 4.0);
    auto f = KalmanFilter<ConstantVelocity<2>>::from_state(ConstantVelocity<2>{}, x0,
                                                          P0diag.asDiagonal(), Timestamp{});
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d z(x0(0) + u(rng) - 0.5, x0(1) + 2.0 * u(rng) - 1.0);
      sum += z;
      ASSERT_EQ(f.predict(Timestamp{}), Status::kOk);  // dt = 0: no process noise
      ASSERT_EQ(f.update(z, r * Eigen::Matrix2d::Identity()), Status::kOk);
    }
    const double var = 1.0 / (1.0 / p0 + n / r);
    const Eigen::Vector2d mean = var * (x0.head<2>() / p0 + sum / r);
    EXPECT_NEAR(f.covariance()(0, 0), var, 1e-12 * (1 + var));
    EXPECT_NEAR(f.covariance()(1, 1), var, 1e-12 * (1 + var));
    EXPECT_NEAR(f.covariance()(0, 1), 0.0, 1e-14);
    EXPECT_NEAR(f.covariance()(0, 2), 0.0, 1e-14);
    EXPECT_NEAR(f.covariance()(2, 2), 3.0, 1e-12);
    EXPECT_NEAR(f.covariance()(3, 3), 4.0, 1e-12);
    EXPECT_LT((f.position() - mean).norm(), 1e-10 * (1 + mean.norm()));
    EXPECT_LT((f.velocity() - x0.tail<2>()).norm(), 1e-12);
  }
}

/// With q = 0, the KF after measurements z_1..z_N equals the batch weighted least-squares
/// solution at t_N in information form: Λ = (Φ P0 Φᵀ)⁻¹ + Σ A_kᵀ R_k⁻¹ A_k, A_k = H Φ(t_k − t_N).
template <class Model, class Phi>
void expect_batch_least_squares(const Model& model, Phi phi, unsigned seed) {
  using F = KalmanFilter<Model>;
  using State = typename F::State;
  using Cov = typename F::Covariance;
  constexpr int N = F::kStateDim;
  constexpr int M = F::kMeasurementDim;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State x0;
  for (int i = 0; i < N; ++i) x0(i) = u(rng) - 0.5;
  const Cov P0 = moth_test::random_spd<N>(rng, 4.0, 0.5);
  const Timestamp t0 = Timestamp::from_seconds(100.0);
  F f = F::from_state(model, x0, P0, t0);
  const Eigen::Matrix<double, M, N> H = model.observation();
  struct Obs {
    double t;
    Eigen::Matrix<double, M, 1> z;
    Eigen::Matrix<double, M, M> R;
  };
  std::vector<Obs> obs;
  Timestamp t = t0;
  for (int k = 0; k < 25; ++k) {
    t = t + Duration::from_seconds(0.05 + 0.25 * u(rng));
    Obs o{(t - t0).seconds(), {}, moth_test::random_spd<M>(rng, 0.5, 0.05)};
    for (int i = 0; i < M; ++i) o.z(i) = 3.0 * (u(rng) - 0.5);
    ASSERT_EQ(f.predict(t), Status::kOk);
    ASSERT_EQ(f.update(o.z, o.R), Status::kOk);
    obs.push_back(o);
  }
  const double tn = (t - t0).seconds();
  const Cov Phi_n0 = phi(tn);
  const Cov prior_cov = Phi_n0.lazyProduct(P0).lazyProduct(Phi_n0.transpose());
  const Cov prior_info = spd_inverse(prior_cov);
  Cov Lambda = prior_info;
  State eta = prior_info.lazyProduct(Phi_n0.lazyProduct(x0));
  for (const Obs& o : obs) {
    const Eigen::Matrix<double, M, N> A = H.lazyProduct(phi(o.t - tn));
    const Eigen::Matrix<double, M, M> Rinv = spd_inverse(o.R);
    Lambda += A.transpose().lazyProduct(Rinv).lazyProduct(A);
    eta += A.transpose().lazyProduct(Rinv.lazyProduct(o.z));
  }
  const Cov P_batch = spd_inverse(Cov(0.5 * (Lambda + Lambda.transpose())));
  const State x_batch = P_batch.lazyProduct(eta);
  EXPECT_LT(rel_diff(f.covariance(), P_batch), 1e-8) << f.covariance() << "\n\n" << P_batch;
  EXPECT_LT(rel_diff(f.state(), x_batch), 1e-8) << f.state().transpose() << "\n" << x_batch.transpose();
}

TEST(KalmanFilter, WithoutProcessNoiseEqualsBatchLeastSquares) {
  ConstantVelocity<2>::Params cv2;
  cv2.acceleration_psd.setZero();
  expect_batch_least_squares(ConstantVelocity<2>(cv2), cv_phi<2>, 11);
  ConstantVelocity<3>::Params cv3;
  cv3.acceleration_psd.setZero();
  expect_batch_least_squares(ConstantVelocity<3>(cv3), cv_phi<3>, 12);
  ConstantAcceleration<2>::Params ca2;
  ca2.jerk_psd.setZero();
  expect_batch_least_squares(ConstantAcceleration<2>(ca2), ca_phi<2>, 13);
}

/// Steady-state predicted covariance from the discrete algebraic Riccati equation
/// X = F X Fᵀ − F X Hᵀ (H X Hᵀ + R)⁻¹ H X Fᵀ + Q, solved by the structured doubling algorithm
/// (Chu, Fan & Lin 2005) on the dual control form A = Fᵀ, G = Hᵀ R⁻¹ H, H₀ = Q.
template <int N, int M>
Eigen::Matrix<double, N, N> dare_sda(const Eigen::Matrix<double, N, N>& F,
                                     const Eigen::Matrix<double, M, N>& H,
                                     const Eigen::Matrix<double, M, M>& R,
                                     const Eigen::Matrix<double, N, N>& Q) {
  using Mat = Eigen::Matrix<double, N, N>;
  Mat A = F.transpose();
  Mat G = H.transpose().lazyProduct(spd_inverse(R)).lazyProduct(H);
  Mat X = Q;
  for (int k = 0; k < 60; ++k) {
    const Mat W = (Mat::Identity() + G.lazyProduct(X)).inverse();
    const Mat AW = A.lazyProduct(W);
    const Mat A1 = AW.lazyProduct(A);
    const Mat G1 = G + AW.lazyProduct(G).lazyProduct(A.transpose());
    const Mat X1 = X + A.transpose().lazyProduct(X).lazyProduct(W).lazyProduct(A);
    A = A1;
    G = 0.5 * (G1 + G1.transpose());
    X = 0.5 * (X1 + X1.transpose());
  }
  return X;
}

template <class Model>
void expect_riccati_steady_state(const Model& model, double dt, double r) {
  using F = KalmanFilter<Model>;
  constexpr int N = F::kStateDim;
  constexpr int M = F::kMeasurementDim;
  const Eigen::Matrix<double, M, M> R = r * Eigen::Matrix<double, M, M>::Identity();
  F f(model, F::Measurement::Zero(), R, Timestamp{});
  for (int k = 1; k <= 2000; ++k) {
    ASSERT_EQ(f.predict(Timestamp::from_seconds(dt * k)), Status::kOk);
    ASSERT_EQ(f.update(F::Measurement::Zero(), R), Status::kOk);
  }
  const Eigen::Matrix<double, N, N> X =
      dare_sda<N, M>(model.transition(dt), model.observation(), R, model.process_noise(dt));
  // Posterior from the steady predicted covariance.
  const Eigen::Matrix<double, M, N> H = model.observation();
  const Eigen::Matrix<double, M, M> S = H.lazyProduct(X).lazyProduct(H.transpose()) + R;
  const Eigen::Matrix<double, N, M> K = X.lazyProduct(H.transpose()).lazyProduct(spd_inverse(S));
  const Eigen::Matrix<double, N, N> P_post = X - K.lazyProduct(H).lazyProduct(X);
  EXPECT_LT(rel_diff(f.covariance(), P_post), 1e-9) << f.covariance() << "\n\n" << P_post;
}

TEST(KalmanFilter, SteadyStateCovarianceSolvesTheRiccatiEquation) {
  ConstantVelocity<2>::Params p;
  p.acceleration_psd << 0.5, 2.0;
  expect_riccati_steady_state(ConstantVelocity<2>(p), 0.1, 0.04);
  expect_riccati_steady_state(ConstantVelocity<3>{}, 0.05, 0.2);
}

TEST(KalmanFilter, JosephUpdateMatchesTheStandardFormWhenWellConditioned) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 50; ++trial) {
    using F = KalmanFilter<BoxConstantVelocity>;
    const F::Covariance P0 = moth_test::random_spd<10>(rng, 1.0, 0.1);
    F::State x0 = F::State::Zero();
    x0(3) = 0.3;
    x0.segment<3>(4) << 4.0, 1.8, 1.5;
    F f = F::from_state(BoxConstantVelocity{}, x0, P0, Timestamp{});
    const F::MeasurementCovariance R = moth_test::random_spd<7>(rng, 0.5, 0.05);
    F::Measurement z = f.predicted_measurement() + moth_test::sample_noise(R, rng);
    const F::Observation H = f.model().observation();
    const F::Covariance P = f.covariance();
    const F::MeasurementCovariance S = H.lazyProduct(P).lazyProduct(H.transpose()) + R;
    const Eigen::Matrix<double, 10, 7> K =
        P.lazyProduct(H.transpose()).lazyProduct(spd_inverse(S));
    const F::Covariance P_standard = (F::Covariance::Identity() - K.lazyProduct(H)).lazyProduct(P);
    const F::State x_standard = f.state() + K.lazyProduct(z - H.lazyProduct(f.state()));
    ASSERT_EQ(f.update(z, R), Status::kOk);
    EXPECT_LT(rel_diff(f.covariance(), P_standard), 1e-10);
    EXPECT_LT(rel_diff(f.state(), x_standard), 1e-10);
  }
}

template <class Model>
void expect_noise_composes(const Model& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double dt1 = 2.0 * u(rng);
    const double dt2 = 2.0 * u(rng);
    const auto F2 = m.transition(dt2);
    const auto Q12 = m.process_noise(dt1 + dt2);
    const decltype(Q12) two_steps =
        F2.lazyProduct(m.process_noise(dt1)).lazyProduct(F2.transpose()) + m.process_noise(dt2);
    EXPECT_LT(rel_diff(two_steps, Q12), 1e-12);
    const decltype(Q12) F12 = F2.lazyProduct(m.transition(dt1));
    EXPECT_LT(rel_diff(F12, m.transition(dt1 + dt2)), 1e-12);
    EXPECT_EQ(m.process_noise(0.0).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(LinearModels, ContinuousWhiteNoiseComposesExactly) {
  ConstantVelocity<2>::Params cv2;
  cv2.acceleration_psd << 0.3, 2.0;
  expect_noise_composes(ConstantVelocity<2>(cv2), 1);
  expect_noise_composes(ConstantVelocity<3>{}, 2);
  expect_noise_composes(ConstantAcceleration<2>{}, 3);
  ConstantAcceleration<3>::Params ca3;
  ca3.jerk_psd << 0.1, 0.2, 5.0;
  expect_noise_composes(ConstantAcceleration<3>(ca3), 4);
  BoxConstantVelocity::Params box;
  box.yaw_psd = 0.3;
  box.size_psd = 0.05;
  expect_noise_composes(BoxConstantVelocity(box), 5);
}

TEST(LinearModels, TransitionMatchesHandWrittenMatrices) {
  for (const double dt : {0.0, 0.05, 0.7, 3.0}) {
    EXPECT_EQ(ConstantVelocity<2>{}.transition(dt), cv_phi<2>(dt));
    EXPECT_EQ(ConstantAcceleration<3>{}.transition(dt), ca_phi<3>(dt));
    EXPECT_EQ(BoxConstantVelocity{}.transition(dt), box_phi(dt));
  }
}

TEST(LinearModels, ProcessNoiseHasTheTextbookEntries) {
  const double dt = 0.4;
  ConstantVelocity<2>::Params cvp;
  cvp.acceleration_psd << 2.0, 3.0;
  const Eigen::Matrix4d Q = ConstantVelocity<2>(cvp).process_noise(dt);
  EXPECT_DOUBLE_EQ(Q(0, 0), 2.0 * dt * dt * dt / 3.0);
  EXPECT_DOUBLE_EQ(Q(0, 2), 2.0 * dt * dt / 2.0);
  EXPECT_DOUBLE_EQ(Q(2, 2), 2.0 * dt);
  EXPECT_DOUBLE_EQ(Q(1, 1), 3.0 * dt * dt * dt / 3.0);
  EXPECT_DOUBLE_EQ(Q(1, 3), 3.0 * dt * dt / 2.0);
  EXPECT_EQ(Q(0, 1), 0.0);
  EXPECT_EQ(Q(0, 3), 0.0);
  ConstantAcceleration<2>::Params cap;
  cap.jerk_psd << 1.5, 1.0;
  const Eigen::Matrix<double, 6, 6> Qa = ConstantAcceleration<2>(cap).process_noise(dt);
  const double q = 1.5;
  EXPECT_DOUBLE_EQ(Qa(0, 0), q * std::pow(dt, 5) / 20.0);
  EXPECT_DOUBLE_EQ(Qa(0, 2), q * std::pow(dt, 4) / 8.0);
  EXPECT_DOUBLE_EQ(Qa(0, 4), q * std::pow(dt, 3) / 6.0);
  EXPECT_DOUBLE_EQ(Qa(2, 2), q * std::pow(dt, 3) / 3.0);
  EXPECT_DOUBLE_EQ(Qa(2, 4), q * dt * dt / 2.0);
  EXPECT_DOUBLE_EQ(Qa(4, 4), q * dt);
  EXPECT_EQ(Qa, Qa.transpose());
}

TEST(LinearModels, ConstantVelocity3IsTheUavStudyModel) {
  // Equations (5) and (6) of the UAV study, written out.
  const double dt = 0.033;
  Eigen::Matrix<double, 6, 6> A;
  A << 1, 0, 0, dt, 0, 0,  //
      0, 1, 0, 0, dt, 0,   //
      0, 0, 1, 0, 0, dt,   //
      0, 0, 0, 1, 0, 0,    //
      0, 0, 0, 0, 1, 0,    //
      0, 0, 0, 0, 0, 1;
  Eigen::Matrix<double, 3, 6> H;
  H << 1, 0, 0, 0, 0, 0,  //
      0, 1, 0, 0, 0, 0,   //
      0, 0, 1, 0, 0, 0;
  const ConstantVelocity<3> m;
  EXPECT_EQ(m.transition(dt), A);
  EXPECT_EQ(m.observation(), H);
  Eigen::Matrix<double, 6, 1> x;
  x << 1, 2, 3, 4, 5, 6;
  EXPECT_TRUE(m.predict(x, dt).isApprox(A * x));
  EXPECT_EQ(m.measure(x), (H * x).eval());
}

TEST(KalmanFilter, SplittingAPredictionChangesNothing) {
  std::mt19937 rng(5);
  using F = KalmanFilter<ConstantAcceleration<3>>;
  const F::Covariance P0 = moth_test::random_spd<9>(rng, 2.0, 0.1);
  F::State x0;
  x0.setLinSpaced(-1.0, 2.0);
  F a = F::from_state(ConstantAcceleration<3>{}, x0, P0, Timestamp::from_seconds(1.0));
  F b = a;
  ASSERT_EQ(a.predict(Timestamp::from_seconds(1.3)), Status::kOk);
  ASSERT_EQ(a.predict(Timestamp::from_seconds(1.75)), Status::kOk);
  ASSERT_EQ(a.predict(Timestamp::from_seconds(2.5)), Status::kOk);
  ASSERT_EQ(b.predict(Timestamp::from_seconds(2.5)), Status::kOk);
  EXPECT_LT(rel_diff(a.state(), b.state()), 1e-12);
  EXPECT_LT(rel_diff(a.covariance(), b.covariance()), 1e-12);
}

TEST(KalmanFilter, InitialisesFromTheFirstMeasurement) {
  ConstantVelocity<3>::Params p;
  p.initial_velocity_variance = 42.0;
  const Eigen::Vector3d z(1.0, 2.0, 3.0);
  Eigen::Matrix3d R;
  R << 0.2, 0.01, 0.0, 0.01, 0.3, 0.02, 0.0, 0.02, 0.1;
  const KalmanFilter<ConstantVelocity<3>> f(ConstantVelocity<3>(p), z, R,
                                            Timestamp::from_ns(17));
  EXPECT_EQ(f.position(), z);
  EXPECT_EQ(f.velocity(), Eigen::Vector3d::Zero());
  const Eigen::Matrix<double, 6, 6> P = f.covariance();
  EXPECT_EQ(Eigen::Matrix3d(P.topLeftCorner(3, 3)), R);
  EXPECT_EQ(Eigen::Matrix3d(P.bottomRightCorner(3, 3)), Eigen::Matrix3d(42.0 * Eigen::Matrix3d::Identity()));
  EXPECT_EQ(Eigen::Matrix3d(P.topRightCorner(3, 3)), Eigen::Matrix3d::Zero());
  EXPECT_EQ(f.stamp(), Timestamp::from_ns(17));
  EXPECT_EQ(f.last_innovation(), Eigen::Vector3d::Zero());
  // A prior that is not positive definite is rejected.
  EXPECT_THROW(KalmanFilter<ConstantVelocity<3>>(ConstantVelocity<3>{}, z, Eigen::Matrix3d::Zero(),
                                                 Timestamp{}),
               moth::InvalidArgument);
  EXPECT_THROW((void)KalmanFilter<ConstantVelocity<3>>::from_state(
                   ConstantVelocity<3>{}, Eigen::Matrix<double, 6, 1>::Zero(),
                   -Eigen::Matrix<double, 6, 6>::Identity(), Timestamp{}),
               moth::InvalidArgument);
}

TEST(LinearModels, ParamsAreValidated) {
  auto expect_message = [](auto make, const std::string& needle) {
    try {
      make();
      ADD_FAILURE() << "no exception for " << needle;
    } catch (const moth::InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_message([] {
    ConstantVelocity<2>::Params p;
    p.acceleration_psd(1) = -1.0;
    ConstantVelocity<2> m(p);
  }, "acceleration_psd(1)");
  expect_message([] {
    ConstantVelocity<3>::Params p;
    p.initial_velocity_variance = 0.0;
    ConstantVelocity<3> m(p);
  }, "initial_velocity_variance");
  expect_message([] {
    ConstantAcceleration<2>::Params p;
    p.jerk_psd(0) = std::nan("");
    ConstantAcceleration<2> m(p);
  }, "jerk_psd(0)");
  expect_message([] {
    ConstantAcceleration<3>::Params p;
    p.initial_acceleration_variance = -2.0;
    ConstantAcceleration<3> m(p);
  }, "initial_acceleration_variance");
  expect_message([] {
    BoxConstantVelocity::Params p;
    p.yaw_psd = -0.1;
    BoxConstantVelocity m(p);
  }, "yaw_psd");
  expect_message([] {
    BoxConstantVelocity::Params p;
    p.size_psd = std::numeric_limits<double>::infinity();
    BoxConstantVelocity m(p);
  }, "size_psd");
}

/// A box filter whose yaw is `yaw` and well known.
KalmanFilter<BoxConstantVelocity> box_filter(double yaw, bool correction = true) {
  BoxConstantVelocity::Params p;
  p.orientation_correction = correction;
  BoxConstantVelocity::Measurement z;
  z << 1.0, 2.0, 0.5, yaw, 4.0, 1.8, 1.5;
  BoxConstantVelocity::MeasurementCovariance R =
      0.01 * BoxConstantVelocity::MeasurementCovariance::Identity();
  return {BoxConstantVelocity(p), z, R, Timestamp{}};
}

TEST(BoxConstantVelocity, FlipsMeasurementsThatPointBackwards) {
  auto f = box_filter(0.1);
  BoxConstantVelocity::Measurement z = f.predicted_measurement();
  z(3) = moth::wrap_angle(0.1 + std::numbers::pi + 0.05);
  EXPECT_NEAR(f.innovation(z)(3), 0.05, 1e-12);
  const BoxConstantVelocity::MeasurementCovariance R =
      0.01 * BoxConstantVelocity::MeasurementCovariance::Identity();
  ASSERT_EQ(f.update(z, R), Status::kOk);
  EXPECT_GT(f.state()(3), 0.1);
  EXPECT_LT(f.state()(3), 0.15);
  EXPECT_NEAR(f.last_innovation()(3), 0.05, 1e-12);

  // Without the correction the same measurement is a residual of about pi.
  auto g = box_filter(0.1, false);
  EXPECT_NEAR(std::abs(g.innovation(z)(3)), std::numbers::pi - 0.05, 1e-12);
}

TEST(BoxConstantVelocity, YawResidualIsWrappedAcrossPi) {
  auto f = box_filter(3.1);
  BoxConstantVelocity::Measurement z = f.predicted_measurement();
  z(3) = -3.1;
  const double expected = 2.0 * std::numbers::pi - 6.2;
  EXPECT_NEAR(f.innovation(z)(3), expected, 1e-12);
  const BoxConstantVelocity::MeasurementCovariance R =
      0.01 * BoxConstantVelocity::MeasurementCovariance::Identity();
  ASSERT_EQ(f.update(z, R), Status::kOk);
  // The estimate moved towards -3.1 through pi, and stays in (-pi, pi].
  const double yaw = f.state()(3);
  EXPECT_LE(yaw, std::numbers::pi);
  EXPECT_GT(yaw, -std::numbers::pi);
  EXPECT_NEAR(moth::wrap_angle(yaw - 3.1), expected / 2.0, 0.01);
}

TEST(BoxConstantVelocity, CorrectedYawResidualIsWithinAQuarterTurn) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> ang(-4.0, 4.0);
  for (int trial = 0; trial < 500; ++trial) {
    auto f = box_filter(moth::wrap_angle(ang(rng)));
    BoxConstantVelocity::Measurement z = f.predicted_measurement();
    z(3) = ang(rng);
    const double r = f.innovation(z)(3);
    EXPECT_LE(std::abs(r), std::numbers::pi / 2.0 + 1e-12);
    // The residual is the measured orientation (mod pi) seen from the state.
    const double back = f.state()(3) + r;
    EXPECT_NEAR(std::remainder(back - z(3), std::numbers::pi), 0.0, 1e-9);
  }
}

}  // namespace
