// A camera type without ray()/project() given to the depth-to-cloud stage: the error names the concept.
// expect: CameraModel
#include <moth/sensor/depth_to_cloud.hpp>

struct NotACamera {
  int width() const { return 4; }
  int height() const { return 4; }
};

int main() {
  moth::DepthToCloud<NotACamera> stage(NotACamera{}, moth::DepthToCloudParams{});
  (void)stage;
}
