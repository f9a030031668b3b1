// Depth image → world-frame point cloud (Bösing, Puljiz & Hein, "MOTH: Moving Object Tracking
// via Head-Mounted Displays", VAM-HRI 2023, Algorithm 1) on simulated HoloLens 2 frames:
// moth::DepthToCloud (image-space clustering, voxel-centroid downsampling) against the PCL
// pipeline practitioners write for the same job — a pcl::PointCloud<PointXYZ> filled from the
// depth image, VoxelGrid, RadiusOutlierRemoval (radius 2·leaf, ≥ 3 neighbours),
// EuclideanClusterExtraction (tolerance 2·leaf, ≥ 10 points) and pcl::transformPointCloud.
// Same frames for both: hmd_study_scene, rig "hmd", t = begin + 100 s (headset on the table,
// the person walking in view), rendered with the noisy long-throw and AHAT camera models.
// Leaves: 0.1 m for long throw, 0.05 m for AHAT. items/s = frames per second on one core.
#include <benchmark/benchmark.h>

#include <pcl/common/transforms.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <moth/sensor.hpp>
#include <moth/sim/depth_camera.hpp>
#include <moth/sim/scenarios.hpp>

namespace {

struct Frame {
  moth::sim::DepthCameraParams camera;
  moth::sim::DepthFrame frame;
  float leaf = 0.1f;
  float min_depth = 0.2f, max_depth = 6.0f;
};

const Frame& frame(int which) {  // 0 = long throw, 1 = AHAT
  static const std::vector<Frame> frames = [] {
    const moth::sim::Scenario s = moth::sim::hmd_study_scene();
    const moth::Timestamp t = s.begin + moth::Duration::from_seconds(100.0);
    const moth::Rigid3d pose = s.rig("hmd").pose(t);
    std::vector<Frame> out;
    for (int k = 0; k < 2; ++k) {
      Frame f;
      f.camera = k == 0 ? moth::sim::hololens2_long_throw() : moth::sim::hololens2_ahat();
      f.leaf = k == 0 ? 0.1f : 0.05f;
      f.min_depth = static_cast<float>(f.camera.min_range);
      f.max_depth = static_cast<float>(f.camera.max_range);
      moth::sim::Rng rng(42 + static_cast<std::uint64_t>(k));
      f.frame = moth::sim::DepthCamera(f.camera).render(s.world, pose, t, rng);
      out.push_back(std::move(f));
    }
    return out;
  }();
  return frames[static_cast<std::size_t>(which)];
}

moth::PinholeCamera pinhole_of(const moth::sim::DepthCameraParams& p) {
  moth::PinholeIntrinsics k;
  k.width = p.width, k.height = p.height, k.fx = p.fx, k.fy = p.fy, k.cx = p.cx, k.cy = p.cy;
  return moth::PinholeCamera(k);
}

void BM_MothDepthToCloud(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  moth::DepthToCloudParams p;
  p.encoding = moth::DepthEncoding::kRadial;
  p.float_scale = 1.0;
  p.min_depth = f.min_depth;
  p.max_depth = f.max_depth;
  p.cluster = true;
  p.downsample_voxel = f.leaf;
  moth::DepthToCloud stage(pinhole_of(f.camera), p);
  moth::DepthCloud out;  // reused per frame, as a sensor callback would
  const auto view = f.frame.depth.view();
  for (auto _ : state) {
    stage.convert(view, f.frame.T_world_sensor, out);
    benchmark::DoNotOptimize(out.points.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) == 0 ? "long_throw 320x288" : "ahat 512x512");
  state.counters["points"] = static_cast<double>(out.points.size());
  state.counters["kept_px"] = static_cast<double>(out.kept);
}

void BM_PclPipeline(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  const auto& c = f.camera;
  const Eigen::Affine3f T_world_sensor(f.frame.T_world_sensor.matrix().cast<float>());
  std::size_t points = 0;
  for (auto _ : state) {
    // 1. Cloud from the depth image (radial range along the normalised pinhole ray).
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    cloud->reserve(static_cast<std::size_t>(c.width * c.height));
    for (int v = 0; v < c.height; ++v) {
      for (int u = 0; u < c.width; ++u) {
        const float d = f.frame.depth(u, v);
        if (!(d >= f.min_depth && d <= f.max_depth)) continue;
        const float x = static_cast<float>((u - c.cx) / c.fx), y = static_cast<float>((v - c.cy) / c.fy);
        const float s = d / std::sqrt(x * x + y * y + 1.0f);
        cloud->push_back(pcl::PointXYZ(x * s, y * s, s));
      }
    }
    // 2. VoxelGrid.
    auto voxels = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    grid.setLeafSize(f.leaf, f.leaf, f.leaf);
    grid.filter(*voxels);
    // 3. Radius outlier removal.
    auto inliers = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror;
    ror.setInputCloud(voxels);
    ror.setRadiusSearch(2.0 * f.leaf);
    ror.setMinNeighborsInRadius(3);
    ror.filter(*inliers);
    // 4. Euclidean clusters; keep the points of clusters with ≥ 10 points.
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(inliers);
    std::vector<pcl::PointIndices> clusters;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ece;
    ece.setClusterTolerance(2.0 * f.leaf);
    ece.setMinClusterSize(10);
    ece.setMaxClusterSize(std::numeric_limits<int>::max());
    ece.setSearchMethod(tree);
    ece.setInputCloud(inliers);
    ece.extract(clusters);
    pcl::PointCloud<pcl::PointXYZ> kept;
    for (const auto& cl : clusters)
      for (const auto i : cl.indices) kept.push_back((*inliers)[static_cast<std::size_t>(i)]);
    // 5. To the world frame.
    pcl::PointCloud<pcl::PointXYZ> world;
    pcl::transformPointCloud(kept, world, T_world_sensor);
    points = world.size();
    benchmark::DoNotOptimize(world.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) == 0 ? "long_throw 320x288" : "ahat 512x512");
  state.counters["points"] = static_cast<double>(points);
}

BENCHMARK(BM_MothDepthToCloud)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PclPipeline)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
