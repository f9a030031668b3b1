// A clusterer that takes no skip mask used where a PointClusterer is required: the error names
// the concept, for this type, and the expression it lacks. Compiled with -DMOTH_GOOD_TWIN the
// type also takes the mask and the same file compiles.
// expect: satisfaction of [^ ]*PointClusterer<C, .*\[with C = BadClusterer\].*required expression [^ ]*c\.cluster\(cloud, skip\)[^ ]* is invalid
#include <moth/segment/point_clusterer.hpp>

struct BadClusterer {
  // Every point its own cluster, but no way to skip the ground.
  moth::PointClusters cluster(const moth::Cloud3f& cloud) const {
    moth::PointClusters r;
    for (std::uint32_t i = 0; i < cloud.size(); ++i) r.clusters.push_back({i});
    return r;
  }
#ifdef MOTH_GOOD_TWIN
  moth::PointClusters cluster(const moth::Cloud3f& cloud, std::span<const std::uint8_t>) const {
    return cluster(cloud);
  }
#endif
};

template <class C>
requires moth::PointClusterer<C> std::size_t count_clusters(const C& c,
                                                            const moth::Cloud3f& cloud) {
  return c.cluster(cloud, {}).clusters.size();
}

int main() { return static_cast<int>(count_clusters(BadClusterer{}, moth::Cloud3f{})); }
