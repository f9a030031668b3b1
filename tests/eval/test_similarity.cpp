// Similarity builders (TrackEval formulas) and the TrackEval-style matching building blocks.
#include <gtest/gtest.h>

#include <random>

#include "moth/core/error.hpp"
#include "moth/eval/matching.hpp"
#include "moth/eval/similarity.hpp"

namespace {

TEST(Similarity, TrackEvalBoxIouEqualsIouOnProperBoxes) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 100.0), s(1.0, 50.0);
  for (int k = 0; k < 1000; ++k) {
    const auto a = moth::Box2::from_centre_size({u(rng), u(rng)}, {s(rng), s(rng)});
    const auto b = moth::Box2::from_centre_size({u(rng), u(rng)}, {s(rng), s(rng)});
    EXPECT_NEAR(moth::trackeval_box_iou(a, b), moth::iou(a, b), 1e-12);
  }
  // Degenerate boxes give 0 (TrackEval zeroes the intersection when an area is <= eps).
  const auto box = moth::Box2::from_corners(0, 0, 10, 10);
  EXPECT_EQ(moth::trackeval_box_iou(moth::Box2::from_corners(5, 5, 5, 8), box), 0.0);
  EXPECT_EQ(moth::trackeval_box_iou(moth::Box2::from_corners(0, 0, 0, 0),
                                    moth::Box2::from_corners(0, 0, 0, 0)),
            0.0);
  // Intersection over the first box's area: a 10x10 box half inside the region -> 0.5.
  EXPECT_DOUBLE_EQ(moth::trackeval_box_ioa(moth::Box2::from_corners(5, 0, 15, 10), box), 0.5);
}

TEST(Similarity, Matrices) {
  const std::vector<moth::Box2> g = {moth::Box2::from_corners(0, 0, 10, 10),
                                     moth::Box2::from_corners(20, 20, 30, 30)};
  const std::vector<moth::Box2> t = {moth::Box2::from_corners(0, 0, 10, 5)};
  const Eigen::MatrixXd s = moth::box2_iou_similarity(g, t);
  ASSERT_EQ(s.rows(), 2);
  ASSERT_EQ(s.cols(), 1);
  EXPECT_DOUBLE_EQ(s(0, 0), 0.5);  // 50 / 100
  EXPECT_DOUBLE_EQ(s(1, 0), 0.0);

  const moth::Box3 b{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, 1), 0.3};
  moth::Box3 c = b;
  c.centre.x() += 1.0;
  const Eigen::MatrixXd s3 = moth::box3_iou_similarity({b}, {b, c});
  EXPECT_NEAR(s3(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(s3(0, 1), moth::iou(b, c), 1e-15);
  EXPECT_NEAR(moth::box3_bev_iou_similarity({b}, {c})(0, 0), moth::iou_bev(b, c), 1e-15);

  // 1 - d / 2: d = 1 -> 0.5, d = 3 -> 0 (clamped).
  const Eigen::MatrixXd e = moth::euclidean_similarity(
      {Eigen::Vector3d(0, 0, 0)}, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 3, 0)});
  EXPECT_DOUBLE_EQ(e(0, 0), 0.5);
  EXPECT_DOUBLE_EQ(e(0, 1), 0.0);
  EXPECT_THROW((void)moth::euclidean_similarity({}, {}, 0.0), moth::InvalidArgument);

  // Any callback.
  const Eigen::MatrixXd cb = moth::similarity_matrix(std::vector<int>{1, 2}, std::vector<int>{2},
                                                     [](int x, int y) { return x == y ? 1 : 0; });
  EXPECT_EQ(cb(0, 0), 0.0);
  EXPECT_EQ(cb(1, 0), 1.0);
}

TEST(Matching, ThresholdAndPositivity) {
  Eigen::MatrixXd s(2, 3);
  s << 0.9, 0.6, 0.0,  //
      0.7, 0.2, 0.49;
  // Gate at 0.5: (1,2) = 0.49 and (1,1) = 0.2 are zeroed. Best: (0,1) + (1,0) = 1.3 beats
  // (0,0) = 0.9 alone.
  const auto m = moth::match_above_threshold(s, 0.5);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], (moth::MatchPair{0, 1}));
  EXPECT_EQ(m[1], (moth::MatchPair{1, 0}));
  // Zero-score pairs made by the solver are dropped.
  EXPECT_TRUE(moth::match_positive(Eigen::MatrixXd::Zero(2, 2)).empty());
  EXPECT_TRUE(moth::match_positive(Eigen::MatrixXd(0, 4)).empty());
}

}  // namespace
