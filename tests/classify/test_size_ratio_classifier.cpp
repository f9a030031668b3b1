#include <gtest/gtest.h>

#include "moth/classify/size_ratio_classifier.hpp"

namespace moth {
namespace {

VoxelCluster box(Eigen::Vector3f lo, Eigen::Vector3f hi) {
  VoxelCluster c;
  c.min = lo;
  c.max = hi;
  c.centroid = (lo + hi) / 2.0f;
  return c;
}

TEST(SizeRatioClassifier, DefaultIndoorClasses) {
  const SizeRatioClassifier cls;
  EXPECT_EQ(cls.classify(box({0, 0, 0}, {0.5f, 0.3f, 1.8f})), classes::kPerson);
  EXPECT_EQ(cls.classify(box({0, 0, 0}, {0.3f, 0.5f, 1.1f})), classes::kPerson) << "seen from the chest down";
  EXPECT_EQ(cls.classify(box({0, 0, 0.5f}, {1.2f, 0.4f, 1.3f})), classes::kRobotArm) << "low, wide";
  EXPECT_EQ(cls.classify(box({0, 0, 0}, {0.2f, 0.2f, 0.2f})), classes::kSmallObject);
  EXPECT_EQ(cls.classify(box({0, 0, 0}, {3.0f, 2.0f, 1.0f})), kUnknownClass) << "furniture-sized";
  // The floor offset moves the top-of-box test.
  EXPECT_EQ(cls.classify(box({0, 0, 1.0f}, {0.5f, 0.3f, 2.8f}), 1.0f), classes::kPerson);
}

TEST(SizeRatioClassifier, CustomClassesFirstMatchWins) {
  const SizeRatioClassifier cls({{42, {0, 10}, {0, 10}, {0, 10}, {0, 100}, {-10, 10}}, {7, {0, 10}, {0, 10}, {0, 10}, {0, 100}, {-10, 10}}});
  EXPECT_EQ(cls.classify(box({0, 0, 0}, {1, 1, 1})), 42);
  EXPECT_THROW(SizeRatioClassifier({{1, {2, 1}, {}, {}, {}, {}}}), InvalidArgument);
}

}  // namespace
}  // namespace moth
