// The OpenCV adapter: cv::Mat viewed without copies, with type checks.
#include <gtest/gtest.h>

#include <moth/opencv/image_view.hpp>
#include <opencv2/core.hpp>

namespace {

TEST(OpenCvImageView, ViewsWithoutCopying) {
  cv::Mat depth(4, 6, CV_16UC1, cv::Scalar(0));
  depth.at<std::uint16_t>(2, 5) = 1234;
  const auto view = moth::image_view<std::uint16_t>(depth);
  EXPECT_EQ(view.width(), 6);
  EXPECT_EQ(view.height(), 4);
  EXPECT_EQ(view(5, 2), 1234);
  EXPECT_EQ(view.row(0), depth.ptr<std::uint16_t>(0));  // same memory
}

TEST(OpenCvImageView, RegionOfInterestKeepsStride) {
  cv::Mat depth(10, 10, CV_32FC1);
  for (int v = 0; v < 10; ++v)
    for (int u = 0; u < 10; ++u) depth.at<float>(v, u) = static_cast<float>(10 * v + u);
  const cv::Mat roi = depth(cv::Rect(2, 3, 4, 5));  // x, y, width, height
  const auto view = moth::image_view<float>(roi);
  EXPECT_EQ(view.width(), 4);
  EXPECT_EQ(view.height(), 5);
  EXPECT_EQ(view(0, 0), 32.0f);
  EXPECT_EQ(view(3, 4), 75.0f);
}

TEST(OpenCvImageView, WrongTypeIsAClearError) {
  const cv::Mat depth(4, 4, CV_16UC1);
  try {
    (void)moth::image_view<float>(depth);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CV_16UC1"), std::string::npos) << what;
    EXPECT_NE(what.find("CV_32FC1"), std::string::npos) << what;
  }
  EXPECT_THROW((void)moth::image_view<std::uint16_t>(cv::Mat(4, 4, CV_16UC3)), moth::InvalidArgument);
}

TEST(OpenCvImageView, MothImageAsMat) {
  moth::Image<float> image(3, 2, 0.5f);
  cv::Mat m = moth::as_mat(image);
  EXPECT_EQ(m.cols, 3);
  EXPECT_EQ(m.rows, 2);
  m.at<float>(1, 2) = 7.0f;
  EXPECT_EQ(image(2, 1), 7.0f);
}

}  // namespace
