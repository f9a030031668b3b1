#pragma once
// Shared inputs of the segment tests: a simulated HDL-64E-like scan of a flat floor with boxes,
// pillars and people-sized cylinders, and the KITTI .bin reader for the real scans.

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <moth/geometry/transform.hpp>
#include <moth/sim/lidar.hpp>
#include <moth/sim/world.hpp>
#include <vector>

namespace moth::test {

/// A level LiDAR `height` m above a flat floor at world z = 0; the cloud is in the sensor frame
/// (z up), so the floor is at z = −height. `ring`/`column` give the organised range image.
struct SimScan {
  std::vector<Eigen::Vector3f> cloud;
  std::vector<int> ring, column;
  double height = 1.73;
  int rings = 0, columns = 0;
  std::vector<float> elevations;  // rad, ascending
};

inline SimScan simulated_scan(double height = 1.73, std::uint64_t seed = 7,
                              int azimuth_steps = 1000) {
  moth::sim::World w;
  w.add_static(moth::sim::Plane{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});
  // Car-sized boxes (flat roofs), a low crate, pillars and people-sized cylinders.
  w.add_static(moth::Box3{Eigen::Vector3d(8.0, 3.0, 0.75), Eigen::Vector3d(4.2, 1.8, 1.5), 0.3});
  w.add_static(moth::Box3{Eigen::Vector3d(-6.0, -4.0, 0.8), Eigen::Vector3d(4.5, 1.9, 1.6), -0.2});
  w.add_static(moth::Box3{Eigen::Vector3d(3.0, -5.0, 0.25), Eigen::Vector3d(0.8, 0.6, 0.5), 0.0});
  w.add_static(moth::sim::Cylinder{-3.0, 6.0, 0.0, 4.0, 0.3});
  w.add_static(moth::sim::Cylinder{15.0, -2.0, 0.0, 4.0, 0.4});
  for (int k = 0; k < 6; ++k) {
    const double a = 0.9 * k + 0.4, r = 4.0 + 3.0 * k;
    w.add_static(moth::sim::Cylinder{r * std::cos(a), r * std::sin(a), 0.0, 1.75, 0.25});
  }
  moth::sim::LidarParams p = moth::sim::hdl64_like();
  p.azimuth_steps = azimuth_steps;
  const moth::sim::Lidar lidar(p);
  moth::sim::Rng rng(seed);
  const auto scan = lidar.render(w, moth::make_rigid_yaw(0.0, Eigen::Vector3d(0.0, 0.0, height)),
                                 moth::Timestamp::from_seconds(0.0), rng);
  SimScan s;
  s.height = height;
  s.rings = static_cast<int>(p.elevations.size());
  s.columns = p.azimuth_steps;
  for (double e : p.elevations) s.elevations.push_back(static_cast<float>(e));
  for (const auto& pt : scan.points) {
    s.cloud.push_back(pt.point);
    s.ring.push_back(pt.ring);
    s.column.push_back(
        static_cast<int>(std::lround(pt.azimuth / 6.283185307179586 * p.azimuth_steps)) %
        p.azimuth_steps);
  }
  return s;
}

/// A KITTI Velodyne scan (float32 x y z reflectance, little-endian); empty when unreadable.
inline std::vector<Eigen::Vector3f> read_kitti_bin(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<Eigen::Vector3f> out;
  if (!in) return out;
  in.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  std::vector<float> raw(bytes / sizeof(float));
  in.read(reinterpret_cast<char*>(raw.data()),
          static_cast<std::streamsize>(raw.size() * sizeof(float)));
  out.reserve(raw.size() / 4);
  for (std::size_t i = 0; i + 3 < raw.size(); i += 4)
    out.emplace_back(raw[i], raw[i + 1], raw[i + 2]);
  return out;
}

inline std::vector<std::filesystem::path> kitti_scans(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> v;
  for (int i = 0; i < 6; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.bin", i);
    if (std::filesystem::exists(dir / name)) v.push_back(dir / name);
  }
  return v;
}

}  // namespace moth::test
