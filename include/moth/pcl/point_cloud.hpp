#pragma once
/// \file
/// `pcl::PointCloud<P>` as a moth point cloud, for every point type with x, y, z fields
/// (`pcl::traits::has_xyz_v<P>`), so custom PCL point types work without instantiation lists.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>  // pcl::traits::has_xyz_v

#include "moth/core/point_cloud.hpp"

namespace moth::traits {

template <class P>
  requires pcl::traits::has_xyz_v<P>
struct Traits<pcl::PointCloud<P>> {
  using Cloud = pcl::PointCloud<P>;
  static std::size_t size(const Cloud& c) { return c.size(); }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) { return c[i].getVector3fMap(); }
  /// Resizing makes the cloud unorganised (height 1), as PCL does for `resize(n)`.
  static void resize(Cloud& c, std::size_t n) { c.resize(n); }
  static void set_point(Cloud& c, std::size_t i, const Eigen::Vector3f& p) {
    c[i].getVector3fMap() = p;
  }
};

}  // namespace moth::traits
