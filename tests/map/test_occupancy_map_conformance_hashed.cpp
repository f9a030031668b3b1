// HashedOccupancyMap, moth's own backend, through the OccupancyMap conformance suite (built with
// Eigen alone, so it runs whether or not OctoMap is installed; OctoMap's backend runs the same
// suite in tests/octomap).
#include <gtest/gtest.h>

#include "map/occupancy_map_conformance.hpp"
#include "moth/map/hashed_occupancy_map.hpp"

namespace {

/// moth's backend with the concept's beam model: one beam per point.
struct HashedEveryPoint {
  using Map = moth::HashedOccupancyMap;
  static Map make(const moth::OccupancyMapParams& p) {
    moth::HashedOccupancyMapParams hp;
    static_cast<moth::OccupancyMapParams&>(hp) = p;
    hp.beams = moth::BeamMode::kEveryPoint;
    return Map(hp);
  }
};

}  // namespace

// The suite's names live in moth::testing; the instantiation must see them unqualified.
namespace moth::testing {
using HashedBackends = ::testing::Types<HashedEveryPoint>;
INSTANTIATE_TYPED_TEST_SUITE_P(Hashed, OccupancyMapConformance, HashedBackends);
}  // namespace moth::testing
