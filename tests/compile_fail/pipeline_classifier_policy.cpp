// A classifier with the old classify(cluster, floor_z) form only, plugged into VoxelMotionPipeline:
// the error names the concept and the member it requires.
// expect: Classifier must model moth::ClusterClassifier
#include <moth/pipeline/voxel_motion_presets.hpp>

struct OldForm {
  moth::ClassId classify(const moth::VoxelCluster&, float) const { return moth::kUnknownClass; }
#ifdef MOTH_GOOD_TWIN
  moth::ClassId classify(const moth::ClusterObservation&) const { return moth::kUnknownClass; }
#endif
};

int main() {
  auto p = moth::VoxelMotionPipeline(moth::presets::rgbd_z_depth({64, 48, 50, 50, 31.5, 23.5}))
               .with_classifier(OldForm{});
  (void)p;
}
