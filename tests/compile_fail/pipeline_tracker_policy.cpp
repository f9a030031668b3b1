// A tracker without DetectionType/TrackType plugged into VoxelMotionPipeline: the error names the
// concept and its members.
// expect: TrackerT must model moth::MultiObjectTracker
#include <moth/pipeline/voxel_motion_presets.hpp>

struct NoTypes {
  int step(int, double) { return 0; }
#ifdef MOTH_GOOD_TWIN
  using DetectionType = moth::Detection2;
  using TrackType = moth::Track<4>;
  const std::vector<TrackType>& step(std::span<const DetectionType>, moth::Timestamp) { return out; }
  std::vector<TrackType> out;
#endif
};

int main() {
  auto p = moth::VoxelMotionPipeline(moth::presets::rgbd_z_depth({64, 48, 50, 50, 31.5, 23.5}))
               .with_tracker(NoTypes{});
  (void)p;
}
