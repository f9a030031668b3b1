// The filter conformance suite (filter_conformance.hpp) for the UnscentedKalmanFilter models.
#include "filter/filter_conformance.hpp"

namespace moth_test {
using UnscentedFilters = ::testing::Types<moth::UnscentedKalmanFilter<moth::ConstantVelocity<2>>,
                                          moth::UnscentedKalmanFilter<moth::ConstantVelocity<3>>,
                                          moth::UnscentedKalmanFilter<moth::CoordinatedTurn>,
                                          moth::UnscentedKalmanFilter<moth::BoxConstantVelocity>>;
INSTANTIATE_TYPED_TEST_SUITE_P(Unscented, FilterConformance, UnscentedFilters);
}  // namespace moth_test
