#pragma once
// Shared test fixtures for the filter tests: per-model constant-velocity ground truth, noise
// sampling and random covariances. Test-only; not part of the library.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <moth/filter.hpp>
#include <random>

namespace moth_test {

/// Ground truth and measurement noise for one motion model: an object moving with constant
/// velocity, observed through the model's measurement.
template <class Model>
struct ModelCase;

inline Eigen::Vector3d truth_p0() { return Eigen::Vector3d(1.0, -2.0, 0.5); }
inline Eigen::Vector3d truth_v() { return Eigen::Vector3d(1.2, -0.7, 0.3); }

template <int D>
struct PositionCase {
  using Measurement = Eigen::Matrix<double, D, 1>;
  using Covariance = Eigen::Matrix<double, D, D>;
  static Measurement truth(double t) { return (truth_p0() + t * truth_v()).head<D>(); }
  static Eigen::Matrix<double, D, 1> true_velocity() { return truth_v().head<D>(); }
  static Covariance noise() { return Covariance::Identity() * 0.01; }
};

template <int D>
struct ModelCase<moth::ConstantVelocity<D>> : PositionCase<D> {
  static moth::ConstantVelocity<D> model() { return moth::ConstantVelocity<D>{}; }
};

template <int D>
struct ModelCase<moth::ConstantAcceleration<D>> : PositionCase<D> {
  static moth::ConstantAcceleration<D> model() { return moth::ConstantAcceleration<D>{}; }
};

template <>
struct ModelCase<moth::CoordinatedTurn> : PositionCase<2> {
  static moth::CoordinatedTurn model() { return moth::CoordinatedTurn{}; }
};

template <>
struct ModelCase<moth::BoxConstantVelocity> {
  using Measurement = moth::BoxConstantVelocity::Measurement;
  using Covariance = moth::BoxConstantVelocity::MeasurementCovariance;
  static moth::BoxConstantVelocity model() { return moth::BoxConstantVelocity{}; }
  static Measurement truth(double t) {
    Measurement z;
    z.head<3>() = truth_p0() + t * truth_v();
    z.tail<4>() << -0.53, 4.0, 1.8, 1.5;  // yaw along the velocity, car-sized box
    return z;
  }
  static Eigen::Vector3d true_velocity() { return truth_v(); }
  static Covariance noise() {
    Covariance R = Covariance::Identity() * 0.01;
    R(3, 3) = 0.0025;
    return R;
  }
};

/// Sample of N(0, R).
template <class Cov, class Rng>
Eigen::Matrix<double, Cov::RowsAtCompileTime, 1> sample_noise(const Cov& R, Rng& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::Matrix<double, Cov::RowsAtCompileTime, 1> w;
  for (int i = 0; i < w.size(); ++i) w(i) = n01(rng);
  const Eigen::LLT<Cov> llt(R);
  return llt.matrixL() * w;
}

/// A random symmetric positive definite matrix with eigenvalues roughly in [floor, scale].
template <int N, class Rng>
Eigen::Matrix<double, N, N> random_spd(Rng& rng, double scale, double floor) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, N, N> B;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) B(r, c) = u(rng);
  Eigen::Matrix<double, N, N> S = (scale / N) * B.lazyProduct(B.transpose());
  S.diagonal().array() += floor;
  return 0.5 * (S + S.transpose());
}

/// Largest absolute entry of a - b relative to max(1, |b|).
template <class A, class B>
double rel_diff(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

}  // namespace moth_test
