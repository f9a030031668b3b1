// GroundHogPeopleDetector on PCL's five_people.pcd (a real organised Kinect frame, five people
// standing in a room; PCL's own people test finds exactly five): all five and no false one.
// The PCD is read with PCL's io (this test binary links PCL).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <random>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "moth/opencv/ground_hog_people_detector.hpp"
#include "support/data_dir.hpp"

namespace {

TEST(GroundHogPeopleDetector, FindsTheFivePeopleOfPclsTestFrameAndNoFalseOne) {
  MOTH_REQUIRE_DATA("rgbd-people/five_people.pcd");
  pcl::PointCloud<pcl::PointXYZRGBA> pcd;
  ASSERT_EQ(pcl::io::loadPCDFile(data_path.string(), pcd), 0);
  ASSERT_EQ(pcd.width, 640u);
  ASSERT_EQ(pcd.height, 480u);
  moth::Cloud3f cloud;
  cv::Mat bgr(480, 640, CV_8UC3);
  for (std::size_t i = 0; i < pcd.size(); ++i) {
    const auto& p = pcd[i];
    cloud.emplace_back(p.x, p.y, p.z);
    bgr.at<cv::Vec3b>(static_cast<int>(i / 640), static_cast<int>(i % 640)) = cv::Vec3b(p.b, p.g, p.r);
  }
  // The Kinect's nominal intrinsics (those PCL's people test uses for this frame).
  const moth::RgbdPeopleInput in{&bgr, &cloud, [](const Eigen::Vector3f& p) -> std::optional<Eigen::Vector2d> {
                                   if (!(p.z() > 0.05f)) return std::nullopt;
                                   return Eigen::Vector2d(525.0 * p.x() / p.z() + 319.5, 525.0 * p.y() / p.z() + 239.5);
                                 }};
  moth::GroundHogPeopleDetector detector;
  const std::vector<moth::Detection2D> people = detector.detect(in);
  const auto& cand = detector.last_candidates();
  ASSERT_TRUE(cand.ground.has_value());
  // PCL's test gives this frame's floor 1.27 m below the camera, normal (−0.010, 0.997, 0.077)
  // pointing down; moth's points up.
  EXPECT_NEAR(cand.ground->offset, 1.27f, 0.05f);
  EXPECT_GT(-cand.ground->normal.y(), 0.99f);
  ASSERT_EQ(people.size(), 5u);
  for (const auto& d : people) {
    EXPECT_EQ(d.label, moth::classes::kPerson);
    EXPECT_GE(d.score, 0.0);
  }
  // The five are distinct people: their boxes' centres are at least 40 px apart.
  for (std::size_t a = 0; a < people.size(); ++a) {
    for (std::size_t b = a + 1; b < people.size(); ++b) {
      EXPECT_GT((people[a].box.centre() - people[b].box.centre()).norm(), 40.0);
    }
  }
  // The depth stage alone proposes more (far background objects of person height); the HOG
  // check is what rejects them.
  EXPECT_GT(cand.candidates.size(), people.size());

  // moth-rgbd's lift threshold (RgbdLiftOptions::rgbd_min_score = -1): the same five.
  moth::GroundHogPeopleParams lift_params;
  lift_params.min_score = -1.0;
  moth::GroundHogPeopleDetector lift_detector(lift_params);
  EXPECT_EQ(lift_detector.detect(in).size(), 5u);

  // cut_margin: with only the image's upper 300 rows every person's foot is below the image;
  // those candidates pass at min_score - cut_margin, the others at min_score.
  const cv::Mat top = bgr.rowRange(0, 300).clone();
  const moth::RgbdPeopleInput cut_in{&top, &cloud, in.to_colour};
  for (const double margin : {0.0, 1.0, 1e6}) {
    moth::GroundHogPeopleParams cp;
    cp.cut_margin = margin;
    moth::GroundHogPeopleDetector cut_detector(cp);
    const std::size_t found = cut_detector.detect(cut_in).size();
    std::size_t expected = 0, cut = 0;
    const auto& cs = cut_detector.last_candidates().candidates;
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const auto b = moth::GroundPeopleCandidates::image_box(cs[k], in.to_colour);
      if (!b) continue;
      const bool is_cut = b->max.y() >= 300.0;
      cut += is_cut ? 1 : 0;
      expected += cut_detector.last_scores()[k] >= (is_cut ? -margin : 0.0) ? 1 : 0;
    }
    EXPECT_GE(cut, 5u);
    EXPECT_EQ(found, expected) << "cut_margin " << margin;
    if (margin == 1e6) {
      EXPECT_GE(found, 5u);  // the five people, cut at the waist
    }
  }
  moth::GroundHogPeopleParams bad;
  bad.cut_margin = -1.0;
  EXPECT_THROW(moth::GroundHogPeopleDetector{bad}, moth::InvalidArgument);
}

// The detector's area downscale (rows first, border by clamping) against what it replaces:
// cv::copyMakeBorder(BORDER_REPLICATE) of the region, then cv::resize(INTER_AREA). Small random
// images, regions inside, across and mostly outside the image, integer and fractional scales:
// at most one grey level apart (float rounding), and almost everywhere equal.
TEST(GroundHogPeopleDetector, AreaDownscaleMatchesOpenCvInterArea) {
  std::mt19937 rng(11);
  moth::detail::AreaDownscaler fast;
  std::size_t values = 0, differ = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int cols = std::uniform_int_distribution<int>(8, 48)(rng);
    const int rows = std::uniform_int_distribution<int>(8, 48)(rng);
    cv::Mat img(rows, cols, CV_8UC3);
    cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(256));
    const cv::Size dst(std::uniform_int_distribution<int>(1, 12)(rng),
                       std::uniform_int_distribution<int>(1, 12)(rng));
    const int w = std::uniform_int_distribution<int>(dst.width, 4 * dst.width + 9)(rng);
    const int h = std::uniform_int_distribution<int>(dst.height, 4 * dst.height + 9)(rng);
    const int x0 = std::uniform_int_distribution<int>(1 - w, cols - 1)(rng);
    const int y0 = std::uniform_int_distribution<int>(1 - h, rows - 1)(rng);
    const cv::Rect r(x0, y0, w, h), inside = r & cv::Rect(0, 0, cols, rows);
    ASSERT_FALSE(inside.empty());
    cv::Mat padded, want, got;
    cv::copyMakeBorder(img(inside), padded, inside.y - y0, y0 + h - inside.br().y, inside.x - x0,
                       x0 + w - inside.br().x, cv::BORDER_REPLICATE);
    cv::resize(padded, want, dst, 0, 0, cv::INTER_AREA);
    fast.resize(img, r, dst, got);
    ASSERT_EQ(got.size(), dst);
    ASSERT_EQ(got.type(), CV_8UC3);
    cv::Mat diff;
    cv::absdiff(got, want, diff);
    double worst = 0.0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    EXPECT_LE(worst, 1.0) << "trial " << trial << " region " << r << " to " << dst;
    values += diff.total() * 3;
    differ += static_cast<std::size_t>(cv::countNonZero(diff.reshape(1)));
  }
  EXPECT_LT(static_cast<double>(differ), 0.01 * static_cast<double>(values));
}

// What the detector relies on to run HOG on its tile without the rim: OpenCV's gradients at
// the edge of a view read the pixels around it, so the view's 3 × 3 windows have the very
// descriptors of the centre windows of the whole tile's 5 × 5.
TEST(GroundHogPeopleDetector, HogOnTheTileViewEqualsTheCentreWindowsOfTheTile) {
  cv::Mat tile(160, 96, CV_8UC3);
  cv::randu(tile, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::GaussianBlur(tile, tile, cv::Size(5, 5), 1.5);
  cv::HOGDescriptor hog;
  std::vector<float> all, view;
  hog.compute(tile, all, cv::Size(8, 8), cv::Size(0, 0));
  hog.compute(tile(cv::Rect(8, 8, 80, 144)), view, cv::Size(8, 8), cv::Size(0, 0));
  const std::size_t len = hog.getDescriptorSize();
  ASSERT_EQ(all.size(), 25 * len);
  ASSERT_EQ(view.size(), 9 * len);
  for (int wy = 0; wy < 3; ++wy) {
    for (int wx = 0; wx < 3; ++wx) {
      const float* a = all.data() + static_cast<std::size_t>((wy + 1) * 5 + wx + 1) * len;
      const float* b = view.data() + static_cast<std::size_t>(wy * 3 + wx) * len;
      for (std::size_t i = 0; i < len; ++i) ASSERT_EQ(a[i], b[i]) << wx << ", " << wy << ": " << i;
    }
  }
}

TEST(GroundHogPeopleDetector, MissingInputThrows) {
  moth::GroundHogPeopleDetector detector;
  cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar::all(0));
  moth::Cloud3f cloud;
  const auto proj = [](const Eigen::Vector3f&) -> std::optional<Eigen::Vector2d> { return {}; };
  EXPECT_THROW((void)detector.detect({nullptr, &cloud, proj}), moth::InvalidArgument);
  EXPECT_THROW((void)detector.detect({&bgr, nullptr, proj}), moth::InvalidArgument);
  EXPECT_THROW((void)detector.detect({&bgr, &cloud, {}}), moth::InvalidArgument);
  cv::Mat f32(48, 64, CV_32FC1);
  EXPECT_THROW((void)detector.detect({&f32, &cloud, proj}), moth::InvalidArgument);
  EXPECT_TRUE(detector.detect({&bgr, &cloud, proj}).empty());
}

}  // namespace
