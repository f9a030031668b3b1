// The PCL adapter: pcl::PointCloud<P> with xyz fields reads and writes as a moth cloud.
#include <gtest/gtest.h>

#include <moth/pcl/point_cloud.hpp>
#include <pcl/point_types.h>

namespace {

template <class P>
class PclCloud : public ::testing::Test {};
using PointTypes = ::testing::Types<pcl::PointXYZ, pcl::PointXYZI, pcl::PointXYZRGB, pcl::PointNormal>;
TYPED_TEST_SUITE(PclCloud, PointTypes);

TYPED_TEST(PclCloud, ModelsMutablePointCloud) {
  static_assert(moth::MutablePointCloud<pcl::PointCloud<TypeParam>>);
  pcl::PointCloud<TypeParam> cloud;
  moth::traits::resize(cloud, 2);
  moth::traits::set_point(cloud, 0, Eigen::Vector3f(1, 2, 3));
  moth::traits::set_point(cloud, 1, Eigen::Vector3f(-4, 5, -6));
  ASSERT_EQ(moth::traits::size(cloud), 2u);
  EXPECT_EQ(cloud[1].x, -4.0f);
  EXPECT_EQ(moth::traits::point(cloud, 0), Eigen::Vector3f(1, 2, 3));
}

TEST(PclCloud, TypesWithoutXyzAreNotClouds) {
  static_assert(!moth::PointCloud<pcl::PointCloud<pcl::Normal>>);
  static_assert(!moth::PointCloud<pcl::PointCloud<pcl::Intensity>>);
}

}  // namespace
