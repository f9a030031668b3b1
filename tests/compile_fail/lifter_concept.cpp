// A type whose lift() returns the wrong type used where a moth::Lifter is required: the error
// names the concept, for this type, and the expression it lacks. With -DMOTH_GOOD_TWIN it fits.
// expect: satisfaction of [^ ]*Lifter<L, Camera>[^ ]* \[with L = BadLifter; Camera = moth::PinholeCamera\]
#include <moth/sensor/lifter.hpp>
#include <moth/sensor/pinhole_camera.hpp>

#include <optional>

struct BadLifter {
#ifdef MOTH_GOOD_TWIN
  std::optional<moth::LiftResult> lift(const moth::Box2&, const moth::DepthOrDisparity&, const moth::PinholeCamera&) {
    return std::nullopt;
  }
#else
  int lift(const moth::Box2&, const moth::DepthOrDisparity&, const moth::PinholeCamera&) { return 0; }
#endif
};

template <class Camera, moth::Lifter<Camera> L>
bool found(L& lifter, const moth::Box2& box, const moth::DepthOrDisparity& range, const Camera& camera) {
  return lifter.lift(box, range, camera).has_value();
}

int main() {
  BadLifter l;
  const moth::PinholeCamera camera(moth::PinholeIntrinsics{4, 4, 2.0, 2.0, 2.0, 2.0});
  const moth::DepthOrDisparity* range = nullptr;
  return found(l, moth::Box2{}, *range, camera) ? 1 : 0;
}
