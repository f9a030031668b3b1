// The filter conformance suite (filter_conformance.hpp) for every KalmanFilter model.
#include "filter/filter_conformance.hpp"

namespace moth_test {
using KalmanFilters = ::testing::Types<
    moth::KalmanFilter<moth::ConstantVelocity<2>>, moth::KalmanFilter<moth::ConstantVelocity<3>>,
    moth::KalmanFilter<moth::ConstantAcceleration<2>>,
    moth::KalmanFilter<moth::ConstantAcceleration<3>>,
    moth::KalmanFilter<moth::BoxConstantVelocity>>;
INSTANTIATE_TYPED_TEST_SUITE_P(Kalman, FilterConformance, KalmanFilters);
}  // namespace moth_test
