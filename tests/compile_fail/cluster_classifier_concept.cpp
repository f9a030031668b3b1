// A cluster classifier whose member is not called classify() given to the voxel motion
// pipeline: the error names the ClusterClassifier concept, for this type, and the expression it
// lacks. Compiled with -DMOTH_GOOD_TWIN the type has classify() and the same file compiles.
// expect: satisfaction of [^ ]*ClusterClassifier<Classifier>[^ ]* \[with Classifier = BadClassifier\].*required expression [^ ]*c\.classify\(cluster, floor_z\)[^ ]* is invalid
#include <moth/map/hashed_occupancy_map.hpp>
#include <moth/pipeline/voxel_motion_pipeline.hpp>
#include <moth/segment/voxel_regions.hpp>
#include <moth/sensor/pinhole_camera.hpp>

struct BadClassifier {
  // Everything is a person.
  moth::ClassId label(const moth::VoxelCluster&, float) const { return moth::classes::kPerson; }
#ifdef MOTH_GOOD_TWIN
  moth::ClassId classify(const moth::VoxelCluster& c, float floor_z) const { return label(c, floor_z); }
#endif
};

int main() {
  const moth::PinholeCamera camera(
      moth::PinholeIntrinsics{.width = 4, .height = 4, .fx = 2, .fy = 2, .cx = 2, .cy = 2});
  moth::VoxelMotionPipeline<moth::PinholeCamera, moth::HashedOccupancyMap, BadClassifier> pipeline(
      camera, moth::HashedOccupancyMap{});
  (void)pipeline;
}
