// A map type without the observe/commit interface used as a pipeline's map: the error names the concept.
// expect: OccupancyMap
#include <moth/map/motion_differencer.hpp>

struct NotAMap {
  float resolution() const { return 0.1f; }
};

int main() {
  moth::MotionDifferencer d;
  d.update(NotAMap{});
}
