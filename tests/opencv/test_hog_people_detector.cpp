// HogPeopleDetector: OpenCV's HOG + linear SVM people detector as a Detector2D — no people in a
// blank image, people in real colour frames (rgbd-lab, skipped when absent), bad input.
#include <gtest/gtest.h>

#include <moth/opencv/hog_people_detector.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "support/data_dir.hpp"

namespace {

using moth::HogPeopleDetector;
using moth::HogPeopleParams;

TEST(HogPeopleDetector, FindsNobodyInAFlatImage) {
  HogPeopleDetector detector;
  const cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(128));
  EXPECT_TRUE(detector.detect(grey, 0).empty());
  const cv::Mat bgra(240, 320, CV_8UC4, cv::Scalar(10, 20, 30, 255));
  EXPECT_TRUE(detector.detect(bgra, 0).empty());
}

TEST(HogPeopleDetector, FindsPeopleInRealColourFrames) {
  MOTH_REQUIRE_DATA("rgbd-lab/color");
  HogPeopleDetector detector;
  int people = 0;
  for (const char* name : {"000000.jpg", "000040.jpg", "000080.jpg"}) {
    const cv::Mat image = cv::imread((data_path / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << name;
    for (const moth::Detection2D& d : detector.detect(image, 0)) {
      ++people;
      EXPECT_EQ(d.label, moth::classes::kPerson);
      EXPECT_GT(d.box.height(), d.box.width());  // upright
      EXPECT_GE(d.box.height(), 64.0);
      EXPECT_GE(d.score, 0.0);
    }
  }
  EXPECT_GE(people, 1);
}

TEST(HogPeopleDetector, BadImagesAndParametersThrow) {
  HogPeopleDetector detector;
  EXPECT_THROW((void)detector.detect(cv::Mat(), 0), moth::InvalidArgument);
  EXPECT_THROW((void)detector.detect(cv::Mat(200, 100, CV_32FC1, cv::Scalar(0)), 0),
               moth::InvalidArgument);
  EXPECT_THROW((void)detector.detect(cv::Mat(200, 100, CV_8UC2, cv::Scalar(0)), 0),
               moth::InvalidArgument);
  EXPECT_THROW(HogPeopleDetector(HogPeopleParams{.scale = 1.0}), moth::InvalidArgument);
  EXPECT_THROW(HogPeopleDetector(HogPeopleParams{.upscale = 0.5}), moth::InvalidArgument);
}

}  // namespace
