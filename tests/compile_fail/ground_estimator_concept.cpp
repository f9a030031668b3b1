// A ground estimator whose member is not called estimate() used where a GroundEstimator is
// required: the error names the concept, for this type, and the expression it lacks. Compiled
// with -DMOTH_GOOD_TWIN the type has estimate() and the same file compiles.
// expect: satisfaction of [^ ]*GroundEstimator<G, .*\[with G = BadGround\].*required expression [^ ]*g\.estimate\(cloud\)[^ ]* is invalid
#include <moth/segment/ground_estimator.hpp>

struct BadGround {
  // Nothing is ground.
  moth::GroundSegmentation segment(const moth::Cloud3f& c) const {
    moth::GroundSegmentation g;
    g.is_ground.assign(c.size(), 0);
    return g;
  }
#ifdef MOTH_GOOD_TWIN
  moth::GroundSegmentation estimate(const moth::Cloud3f& c) const { return segment(c); }
#endif
};

template <class G>
requires moth::GroundEstimator<G> std::size_t count_ground(const G& g, const moth::Cloud3f& cloud) {
  return g.estimate(cloud).ground_points;
}

int main() { return static_cast<int>(count_ground(BadGround{}, moth::Cloud3f{})); }
