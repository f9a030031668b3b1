// cv::Mat depth images into DepthToCloud: same clouds as the ImageView path, ROIs included.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include <moth/opencv/depth.hpp>
#include <moth/sensor/pinhole_camera.hpp>
#include <opencv2/core.hpp>

namespace {

using moth::DepthCloud;
using moth::DepthToCloud;
using moth::DepthToCloudParams;
using moth::PinholeCamera;
using moth::PinholeIntrinsics;

PinholeCamera small_camera() {
  PinholeIntrinsics k;
  k.width = 40, k.height = 30, k.fx = k.fy = 35.0, k.cx = 19.5, k.cy = 14.5, k.k1 = -0.05;
  return PinholeCamera(k);
}

/// A tilted plane with a step, in millimetres.
cv::Mat depth_mm(int rows, int cols) {
  cv::Mat m(rows, cols, CV_16UC1);
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u)
      m.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(u < cols / 2 ? 1500 + 10 * v : 2600 + 5 * u);
  m.at<std::uint16_t>(3, 4) = 0;
  return m;
}

const moth::Rigid3d kPose = moth::make_rigid_yaw(0.4, Eigen::Vector3d(1.0, 2.0, 1.5));

void expect_same(const DepthCloud& a, const DepthCloud& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]);
  EXPECT_EQ(a.invalid, b.invalid);
  EXPECT_EQ(a.clustered_out, b.clustered_out);
}

// The small camera's images hold z-depth.
DepthToCloudParams z_depth() {
  DepthToCloudParams p;
  p.encoding = moth::DepthEncoding::kZ;
  return p;
}

TEST(OpenCvDepth, Uint16AndFloatMatsMatchTheImageViewPath) {
  DepthToCloudParams p = z_depth();
  p.clustering.min_cluster_pixels = 5;
  DepthToCloud stage(small_camera(), p);
  const cv::Mat mm = depth_mm(30, 40);
  cv::Mat metres;
  mm.convertTo(metres, CV_32FC1, 0.001);
  DepthCloud from_mat, from_view;
  moth::convert(stage, mm, kPose, from_mat);
  stage.convert(moth::image_view<std::uint16_t>(mm), kPose, from_view);
  expect_same(from_mat, from_view);
  EXPECT_GT(from_mat.points.size(), 1000u);
  moth::convert(stage, metres, kPose, from_mat);
  stage.convert(moth::image_view<float>(metres), kPose, from_view);
  expect_same(from_mat, from_view);
}

TEST(OpenCvDepth, RegionOfInterestIsReadWithoutCopying) {
  DepthToCloud stage(small_camera(), z_depth());
  const cv::Mat big = depth_mm(50, 70);
  const cv::Mat roi = big(cv::Rect(10, 5, 40, 30));  // x, y, width, height
  ASSERT_FALSE(roi.isContinuous());
  const cv::Mat copy = roi.clone();
  DepthCloud a, b;
  moth::convert(stage, roi, kPose, a);
  moth::convert(stage, copy, kPose, b);
  expect_same(a, b);
  cv::Mat big_f;
  big.convertTo(big_f, CV_32FC1, 0.001);
  moth::convert(stage, big_f(cv::Rect(10, 5, 40, 30)), kPose, a);
  EXPECT_EQ(a.points.size(), b.points.size());
}

TEST(OpenCvDepth, OtherTypesAreRejected) {
  DepthToCloud stage(small_camera(), z_depth());
  DepthCloud out;
  const cv::Mat bytes(30, 40, CV_8UC1, cv::Scalar(3));
  try {
    moth::convert(stage, bytes, kPose, out);
    FAIL() << "expected InvalidArgument";
  } catch (const moth::InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CV_8UC1"), std::string::npos) << what;
    EXPECT_NE(what.find("CV_16UC1"), std::string::npos) << what;
    EXPECT_NE(what.find("CV_32FC1"), std::string::npos) << what;
  }
  EXPECT_THROW(moth::convert(stage, cv::Mat(30, 40, CV_16UC3), kPose, out), moth::InvalidArgument);
  EXPECT_THROW(moth::convert(stage, cv::Mat(31, 40, CV_16UC1, cv::Scalar(1000)), kPose, out), moth::InvalidArgument);
}

}  // namespace
