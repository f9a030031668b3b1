// Quick start: moth's voxel pipeline fed frame by frame from your own depth camera.
#include <cstdio>
#include <moth/pipeline/voxel_motion_presets.hpp>
#include <moth/sim/depth_camera.hpp>
#include <moth/sim/scenarios.hpp>

int main() {
  // Your depth source: a z-depth image (float metres or uint16 millimetres), the camera's pose in
  // a z-up world frame, the time. Here: a simulated Kinect-class camera watching three people walk.
  const auto room = moth::sim::multi_person_room({.people = 3, .duration = 30.0});
  const moth::sim::DepthCamera kinect(moth::sim::kinect_like());
  moth::sim::Rng rng(1);
  auto next_frame = [&](moth::Timestamp t) { return kinect.render(room.world.snapshot(t), room.rig("static").pose(t), rng); };

  // The RGB-D preset from the depth camera's intrinsics (width, height, fx, fy, cx, cy).
  moth::VoxelMotionPipeline pipeline(moth::presets::rgbd_z_depth({640, 480, 525.0, 525.0, 319.5, 239.5}));
  for (int i = 0; i < 300; ++i) {  // 30 s at 10 Hz
    const auto t = moth::Timestamp::from_seconds(0.1 * i);
    const moth::sim::DepthFrame f = next_frame(t);
    for (const auto& track : pipeline.step(f.depth.view(), f.T_world_sensor, t).tracks)
      std::printf("%5.1f s  person #%lld at x %.2f m, y %.2f m\n", t.seconds(), static_cast<long long>(track.id),
                  track.state(0), track.state(1));
  }
}
