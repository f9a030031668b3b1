// 2D box files and RecordedDetector: the documented format, round trips, errors naming the line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "moth/io/boxes_2d.hpp"
#include "moth/sensor/detector_2d.hpp"
#include "moth/sensor/recorded_detector.hpp"

namespace {

using moth::FrameDetection2D;
using moth::RecordedDetector;

TEST(Boxes2DFile, ParsesTheDocumentedFormat) {
  const auto boxes = moth::io::parse_boxes_2d(
      "# frame label score x1 y1 x2 y2\n"
      "0 0 0.9 10 20 30 60\r\n"
      "\n"
      "  3\tPerson  0.5 1.5 2.5 3.5 4.5\n"
      "1 -1 +1e-2 0 0 0 0\n"
      "2 5 -3 -10 -20 700 500");
  ASSERT_EQ(boxes.size(), 4u);
  EXPECT_EQ(boxes[0].frame, 0);
  EXPECT_EQ(boxes[0].detection.label, moth::classes::kPerson);
  EXPECT_DOUBLE_EQ(boxes[0].detection.score, 0.9);
  EXPECT_EQ(boxes[0].detection.box, moth::Box2::from_corners(10, 20, 30, 60));
  EXPECT_EQ(boxes[1].frame, 3);
  EXPECT_EQ(boxes[1].detection.label, moth::classes::kPerson);
  EXPECT_EQ(boxes[2].detection.label, moth::kUnknownClass);
  EXPECT_DOUBLE_EQ(boxes[2].detection.score, 0.01);
  EXPECT_EQ(boxes[3].detection.label, moth::classes::kDrone);
}

TEST(Boxes2DFile, MalformedLinesNameTheLine) {
  const auto message = [](const std::string& text) {
    try {
      (void)moth::io::parse_boxes_2d(text, "boxes.txt");
    } catch (const moth::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("0 0 1 0 0 1 1\n0 0 1 0 0 1\n"),
            "boxes.txt:2: expected 7 fields 'frame label score x1 y1 x2 y2', found 6");
  EXPECT_EQ(message("0 0 1 0 0 1 1 9\n").substr(0, 12), "boxes.txt:1:");
  EXPECT_EQ(message("\n\n-1 0 1 0 0 1 1\n"), "boxes.txt:3: frame '-1' is not an integer >= 0");
  EXPECT_EQ(message("1.5 0 1 0 0 1 1\n"), "boxes.txt:1: frame '1.5' is not an integer >= 0");
  EXPECT_EQ(message("0 Unicorn 1 0 0 1 1\n"),
            "boxes.txt:1: label 'Unicorn' is neither a class id nor a known class name");
  EXPECT_EQ(message("0 -2 1 0 0 1 1\n"), "boxes.txt:1: label -2 must be >= -1 (-1 = unknown)");
  EXPECT_EQ(message("0 0 high 0 0 1 1\n"), "boxes.txt:1: score 'high' is not a number");
  EXPECT_EQ(message("0 0 1 0 nan 1 1\n"), "boxes.txt:1: y1 'nan' is not finite");
  EXPECT_EQ(message("0 0 1 5 0 1 1\n"),
            "boxes.txt:1: inverted box (5, 0) - (1, 1); expected x1 <= x2 and y1 <= y2");
}

TEST(Boxes2DFile, WriteThenReadRoundTripsAndMissingFilesAreNamed) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("moth_boxes_2d_" + std::to_string(::getpid()) + ".txt");
  std::vector<FrameDetection2D> boxes = {
      {4, {moth::Box2::from_corners(0.1, 0.2, 10.3, 20.7), moth::classes::kDrone, 0.123456789}},
      {0, {moth::Box2::from_corners(-5, 1, 5, 2), moth::kUnknownClass, -1.0}}};
  moth::io::write_boxes_2d(path, boxes);
  EXPECT_EQ(moth::io::read_boxes_2d(path), boxes);
  std::filesystem::remove(path);
  try {
    (void)moth::io::read_boxes_2d(path);
    FAIL() << "no error";
  } catch (const moth::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
  }
}

TEST(RecordedDetector, ReplaysEachFramesBoxesInFileOrder) {
  const RecordedDetector detector(
      moth::io::parse_boxes_2d("2 0 0.9 1 1 5 5\n0 0 0.8 2 2 6 6\n2 5 0.7 3 3 7 7\n"));
  static_assert(moth::Detector2D<RecordedDetector, int>);
  const int no_image = 0;
  EXPECT_EQ(detector.detect(no_image, 0).size(), 1u);
  EXPECT_TRUE(detector.detect(no_image, 1).empty());
  const auto two = detector.detect(no_image, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].label, moth::classes::kPerson);
  EXPECT_EQ(two[1].label, moth::classes::kDrone);
  EXPECT_TRUE(detector.detect(no_image, 99).empty());
  EXPECT_THROW(RecordedDetector(std::vector<FrameDetection2D>{{-1, {}}}), moth::InvalidArgument);
}

}  // namespace
