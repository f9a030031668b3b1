// Uses the PCL and OpenCV adapters and moth::tools from an installed moth.
#include <moth/io/class_names.hpp>
#include <moth/opencv/image_view.hpp>
#include <moth/pcl/point_cloud.hpp>
#include <pcl/point_types.h>

#include <cstdio>

int main() {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  moth::traits::resize(cloud, 1);
  moth::traits::set_point(cloud, 0, Eigen::Vector3f(1, 2, 3));
  cv::Mat depth(2, 2, CV_16UC1, cv::Scalar(500));
  const auto view = moth::image_view<std::uint16_t>(depth);
  std::printf("moth downstream adapters: %s, point x %.1f, depth %d\n",
              std::string(moth::io::class_name(moth::classes::kPerson)).c_str(), cloud[0].x,
              static_cast<int>(view(1, 1)));
  return (cloud[0].x == 1.0f && view(1, 1) == 500) ? 0 : 1;
}
