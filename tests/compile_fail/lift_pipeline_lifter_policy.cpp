// A lifter without lift(box, range, camera) plugged into BoxLiftPipeline: the error names the
// stage, the concept and its member. With -DMOTH_GOOD_TWIN the lifter has it and the file compiles.
// expect: LifterT must model moth::Lifter<Camera>
#include <moth/pipeline/box_lift_pipeline.hpp>
#include <moth/sensor/pinhole_camera.hpp>

#include <optional>
#include <vector>

struct NotALifter {
  int lift(int box) { return box; }  // wrong signature
#ifdef MOTH_GOOD_TWIN
  std::optional<moth::LiftResult> lift(const moth::Box2&, const moth::DepthOrDisparity&, const moth::PinholeCamera&) {
    return std::nullopt;
  }
#endif
};

struct NoBoxes {
  std::vector<moth::Detection2D> detect(int, std::int64_t) { return {}; }
};

int main() {
  moth::BoxLiftPipeline<moth::PinholeCamera, NoBoxes> p(
      moth::PinholeCamera(moth::PinholeIntrinsics{64, 48, 50.0, 50.0, 31.5, 23.5}), NoBoxes{});
  auto q = std::move(p).with_lifter(NotALifter{});
  (void)q;
}
