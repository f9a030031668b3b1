// A motion detector without holds(key) plugged into VoxelMotionPipeline: the error names the
// concept and its members.
// expect: Detector must model moth::MotionDetector<Map>
#include <moth/pipeline/voxel_motion_presets.hpp>

#include <optional>
#include <vector>

struct NoHolds {
  template <class M>
  void update(const M&) {}
  const std::vector<moth::VoxelKey>& dynamic_voxels() const { return keys; }
  std::optional<std::int32_t> floor_level() const { return std::nullopt; }
  std::vector<moth::VoxelKey> keys;
#ifdef MOTH_GOOD_TWIN
  bool holds(const moth::VoxelKey&) const { return false; }
#endif
};

int main() {
  auto p = moth::VoxelMotionPipeline(moth::presets::rgbd_z_depth({64, 48, 50, 50, 31.5, 23.5}))
               .with_detector(NoHolds{});
  (void)p;
}
