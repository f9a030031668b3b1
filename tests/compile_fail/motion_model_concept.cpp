// A motion model without process_noise() given to the unscented Kalman filter: the error names
// the MotionModel concept, for this type, and the member it lacks. Compiled with
// -DMOTH_GOOD_TWIN the model has process_noise() and the same file compiles.
// expect: satisfaction of [^ ]*MotionModel<ModelT>[^ ]* \[with ModelT = BadModel\].*required expression [^ ]*m\.process_noise\(x, dt\)[^ ]* is invalid
#include <moth/core/timestamp.hpp>
#include <moth/filter/unscented_kalman_filter.hpp>

#include <Eigen/Core>

// A 1D constant-velocity model: state [x, v], measurement x.
struct BadModel {
  static constexpr int kStateDim = 2;
  static constexpr int kMeasurementDim = 1;
  static constexpr int kPositionDim = 1;
  using State = Eigen::Vector2d;
  using Covariance = Eigen::Matrix2d;
  using Measurement = Eigen::Matrix<double, 1, 1>;
  using MeasurementCovariance = Eigen::Matrix<double, 1, 1>;
  using Position = Eigen::Matrix<double, 1, 1>;

  State predict(const State& x, double dt) const { return State(x(0) + dt * x(1), x(1)); }
  Measurement measure(const State& x) const { return Measurement(x(0)); }
  State initial_state(const Measurement& z) const { return State(z(0), 0.0); }
  Covariance initial_covariance(const MeasurementCovariance& R) const {
    Covariance P = Covariance::Zero();
    P(0, 0) = R(0, 0);
    P(1, 1) = 100.0;
    return P;
  }
  Position velocity(const State& x) const { return Position(x(1)); }
#ifdef MOTH_GOOD_TWIN
  Covariance process_noise(const State&, double dt) const { return dt * Covariance::Identity(); }
#endif
};

int main() {
  moth::UnscentedKalmanFilter<BadModel> f(BadModel{}, BadModel::Measurement(0.0),
                                          BadModel::MeasurementCovariance(1.0), moth::Timestamp{});
  (void)f.predict(moth::Timestamp::from_seconds(0.1));
}
