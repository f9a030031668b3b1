// A clusterer without cluster(voxels, resolution) plugged into VoxelMotionPipeline: the error says
// which concept the stage must model and what it requires.
// expect: Clusterer must model moth::VoxelClusterer
#include <moth/pipeline/voxel_motion_presets.hpp>

struct NotAClusterer {
  int cluster(int voxels) const { return voxels; }  // wrong signature
#ifdef MOTH_GOOD_TWIN
  std::vector<moth::VoxelCluster> cluster(std::span<const moth::VoxelKey>, float) const { return {}; }
#endif
};

int main() {
  auto p = moth::VoxelMotionPipeline(moth::presets::rgbd_z_depth({64, 48, 50, 50, 31.5, 23.5}))
               .with_clusterer(NotAClusterer{});
  (void)p;
}
