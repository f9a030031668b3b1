// Core vocabulary: time arithmetic, the error model, images and cloud traits.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <moth/core.hpp>
#include <limits>

namespace {

TEST(Timestamp, ArithmeticAndOrdering) {
  const auto a = moth::Timestamp::from_seconds(1.25);
  const auto b = a + moth::Duration::from_seconds(0.5);
  EXPECT_EQ(a.ns(), 1'250'000'000);
  EXPECT_EQ((b - a).ns(), 500'000'000);
  EXPECT_DOUBLE_EQ((b - a).seconds(), 0.5);
  EXPECT_LT(a, b);
  EXPECT_EQ(b - moth::Duration::from_seconds(0.5), a);
  EXPECT_EQ((a - b).ns(), -500'000'000);
  // Rounds to the nearest nanosecond, symmetrically for negative values.
  EXPECT_EQ(moth::Duration::from_seconds(1e-9 * 0.6).ns(), 1);
  EXPECT_EQ(moth::Duration::from_seconds(-1e-9 * 0.6).ns(), -1);
}

TEST(Errors, MessagesNameParameterValueAndRange) {
  try {
    moth::require_in_range("voxel_size", 2.5, 0.01, 1.0);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("voxel_size"), std::string::npos) << what;
    EXPECT_NE(what.find("2.5"), std::string::npos) << what;
    EXPECT_NE(what.find("[0.01, 1]"), std::string::npos) << what;
  }
  EXPECT_THROW(moth::require_positive("sigma", 0.0), moth::InvalidArgument);
  EXPECT_THROW(moth::require_positive("sigma", std::numeric_limits<double>::infinity()),
               moth::InvalidArgument);
  EXPECT_THROW(moth::require_positive("count", -1), moth::InvalidArgument);
  EXPECT_THROW(moth::require_finite("z", std::numeric_limits<double>::quiet_NaN()),
               moth::InvalidArgument);
  EXPECT_NO_THROW(moth::require_in_range("k", 3, 1, 5));
  // NaN is never in range.
  EXPECT_THROW(moth::require_in_range("x", std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0),
               moth::InvalidArgument);
  // InvalidArgument is a std::invalid_argument, so generic handlers catch it.
  EXPECT_THROW(moth::raise_invalid("x"), std::invalid_argument);
  EXPECT_EQ(moth::to_string(moth::Status::kNotPositiveDefinite), "not positive definite");
}

TEST(ImageView, StridedAccessAndValidation) {
  // A 3x2 view into a buffer with 5 floats per row (a region of interest).
  std::vector<float> buffer(10);
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = static_cast<float>(i);
  const moth::ImageView<const float> view(buffer.data(), 3, 2, 5 * sizeof(float));
  EXPECT_EQ(view.width(), 3);
  EXPECT_EQ(view.height(), 2);
  EXPECT_EQ(view(0, 0), 0.0f);
  EXPECT_EQ(view(2, 0), 2.0f);
  EXPECT_EQ(view(0, 1), 5.0f);
  EXPECT_EQ(view(2, 1), 7.0f);
  EXPECT_THROW(moth::ImageView<const float>(buffer.data(), 3, 2, 2 * sizeof(float)),
               moth::InvalidArgument);
  EXPECT_THROW(moth::ImageView<const float>(buffer.data(), -1, 2), moth::InvalidArgument);
  EXPECT_THROW(moth::ImageView<const float>(nullptr, 3, 2), moth::InvalidArgument);
  EXPECT_TRUE(moth::ImageView<const float>().empty());
}

TEST(Image, OwnsPixelsAndViewsThem) {
  moth::Image<std::uint16_t> image(4, 3, 7);
  image(3, 2) = 42;
  const auto view = image.view();
  EXPECT_EQ(view(3, 2), 42);
  EXPECT_EQ(view(0, 0), 7);
  EXPECT_EQ(view.stride_bytes(), 4 * sizeof(std::uint16_t));
  EXPECT_THROW(moth::Image<float>(-2, 3), moth::InvalidArgument);
}

template <class C>
class CloudTraits : public ::testing::Test {};
using CloudTypes = ::testing::Types<std::vector<Eigen::Vector3f>, std::vector<Eigen::Vector3d>,
                                    Eigen::Matrix3Xf, Eigen::Matrix3Xd>;
TYPED_TEST_SUITE(CloudTraits, CloudTypes);

TYPED_TEST(CloudTraits, WriteThenReadBack) {
  static_assert(moth::PointCloud<TypeParam>);
  static_assert(moth::MutablePointCloud<TypeParam>);
  TypeParam cloud;
  moth::traits::resize(cloud, 3);
  ASSERT_EQ(moth::traits::size(cloud), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    moth::traits::set_point(cloud, i, Eigen::Vector3f(float(i), 2.0f * float(i), -1.0f));
  }
  moth::traits::resize(cloud, 4);  // growing keeps the existing points
  moth::traits::set_point(cloud, 3, Eigen::Vector3f(9, 9, 9));
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(moth::traits::point(cloud, i), Eigen::Vector3f(float(i), 2.0f * float(i), -1.0f));
  }
  EXPECT_EQ(moth::traits::point(cloud, 3), Eigen::Vector3f(9, 9, 9));
}

TEST(Detection, DefaultsAreSafe) {
  const moth::Detection3 d;
  EXPECT_TRUE(d.position.allFinite());
  EXPECT_EQ(d.label, moth::kUnknownClass);
  EXPECT_FALSE(d.box.has_value());
  // The covariance default is symmetric positive definite.
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix3d>(d.covariance).info(), Eigen::Success);
  static_assert(sizeof(moth::Detection2) < sizeof(moth::Detection3));
  const moth::Track<4> t;
  EXPECT_EQ(t.status, moth::TrackStatus::kTentative);
  EXPECT_EQ(moth::to_string(moth::TrackStatus::kConfirmed), "confirmed");
}

}  // namespace
