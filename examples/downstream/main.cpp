// Builds against an installed moth through find_package(moth COMPONENTS core) and checks a
// few results, so the CI step fails if the installed headers or targets are broken.
#include <moth/moth.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const moth::Box3 a{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2), 0.0};
  const moth::Box3 b{Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 2, 2), 0.0};
  const double iou = moth::iou(a, b);
  const moth::Timestamp t = moth::Timestamp::from_seconds(1.5);
  std::printf("moth downstream: IoU %.4f, t = %lld ns\n", iou, static_cast<long long>(t.ns()));
  return (std::abs(iou - 1.0 / 3.0) < 1e-12 && t.ns() == 1'500'000'000) ? 0 : 1;
}
