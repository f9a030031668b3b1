// A depth converter that only takes float images plugged into VoxelMotionPipeline: the error names
// the concept and the two pixel types it requires.
// expect: Converter must model moth::DepthConverter
#include <moth/pipeline/voxel_motion_presets.hpp>

struct FloatOnly {
  void convert(moth::ImageView<const float>, const moth::Rigid3d&, moth::DepthCloud&) {}
#ifdef MOTH_GOOD_TWIN
  void convert(moth::ImageView<const std::uint16_t>, const moth::Rigid3d&, moth::DepthCloud&) {}
#endif
};

int main() {
  auto p = moth::VoxelMotionPipeline(moth::presets::rgbd_z_depth({64, 48, 50, 50, 31.5, 23.5}))
               .with_converter(FloatOnly{});
  (void)p;
}
