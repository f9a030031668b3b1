// Quick start: moth's tracker on your own 3D detections.
#include <cstdio>
#include <vector>
#include <moth/track/constant_velocity_tracker.hpp>

int main() {
  // Constant-velocity Kalman filter on x, y, z; χ² gate; Hungarian assignment; confirmed after
  // 2 hits in 3 frames, dropped after 15 misses.
  auto tracker = moth::make_constant_velocity_tracker<3>();
  for (int frame = 0; frame < 30; ++frame) {
    const auto t = moth::Timestamp::from_seconds(0.1 * frame);
    // Your detector's output for this frame (metres, in your world frame): here two objects.
    std::vector<moth::Detection3> detections(2);
    detections[0].position = {1.0 + 0.05 * frame, 2.0, 1.0};
    detections[1].position = {4.0, 1.0 - 0.03 * frame, 1.5};
    for (auto& d : detections) d.covariance = Eigen::Matrix3d::Identity() * 0.05 * 0.05;  // σ 5 cm
    for (const auto& track : tracker.step(detections, t))
      std::printf("%4.1f s  track #%lld at (%.2f, %.2f, %.2f), speed %.2f m/s\n", t.seconds(),
                  static_cast<long long>(track.id), track.state(0), track.state(1), track.state(2),
                  track.state.tail<3>().norm());
  }
}
