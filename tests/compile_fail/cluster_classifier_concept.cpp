// A cluster classifier whose member is not called classify() used where a ClusterClassifier is
// required: the error names the concept, for this type, and the expression it lacks. Compiled
// with -DMOTH_GOOD_TWIN the type has classify() and the same file compiles. (The pipeline's own
// message for this stage: pipeline_classifier_policy.cpp.)
// expect: satisfaction of [^ ]*ClusterClassifier<C>[^ ]* \[with C = BadClassifier\].*required expression [^ ]*c\.classify\(observation\)[^ ]* is invalid
#include <moth/classify/cluster_classifier.hpp>

struct BadClassifier {
  // Everything is a person.
  moth::ClassId label(const moth::ClusterObservation&) const { return moth::classes::kPerson; }
#ifdef MOTH_GOOD_TWIN
  moth::ClassId classify(const moth::ClusterObservation& o) const { return label(o); }
#endif
};

template <moth::ClusterClassifier C>
moth::ClassId name_cluster(C& classifier, const moth::ClusterObservation& observation) {
  return classifier.classify(observation);
}

int main() {
  const moth::VoxelCluster cluster;
  BadClassifier classifier;
  return static_cast<int>(name_cluster(classifier, moth::ClusterObservation{cluster, {}, 0.0f, 0.1f}));
}
