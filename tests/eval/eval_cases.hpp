#pragma once
// Shared builders for the metric tests: small hand-written sequences and random ones with a
// forced matching (similarity 1 on a random partial bijection, 0 elsewhere).
#include <Eigen/Core>

#include <cstdint>
#include <initializer_list>
#include <random>
#include <vector>

#include "moth/eval/sequence.hpp"

namespace moth::test {

/// A frame from id lists and row-major similarity values.
inline EvalFrame frame(std::vector<std::int64_t> gt, std::vector<std::int64_t> tr,
                       std::initializer_list<double> sim = {}) {
  EvalFrame f;
  f.gt_ids = std::move(gt);
  f.tracker_ids = std::move(tr);
  f.similarity.resize(static_cast<Eigen::Index>(f.gt_ids.size()),
                      static_cast<Eigen::Index>(f.tracker_ids.size()));
  auto it = sim.begin();
  for (Eigen::Index i = 0; i < f.similarity.rows(); ++i) {
    for (Eigen::Index j = 0; j < f.similarity.cols(); ++j) {
      f.similarity(i, j) = it != sim.end() ? *it++ : 0.0;
    }
  }
  return f;
}

/// One gt object and one tracker id per frame with the given similarities.
inline EvalSequence single_pair(std::int64_t gt, const std::vector<std::int64_t>& tracker_ids,
                                const std::vector<double>& sims) {
  EvalSequence s;
  for (std::size_t k = 0; k < sims.size(); ++k) {
    s.frames.push_back(frame({gt}, {tracker_ids[k]}, {sims[k]}));
  }
  return s;
}

/// A random sequence in which the positive similarities form a matching in every frame, so the
/// optimal matching is forced and the metrics can be recomputed from their definitions.
/// `matched[f]` lists the (row, column) pairs with similarity 1.
struct ForcedSequence {
  EvalSequence sequence;
  std::vector<std::vector<std::pair<int, int>>> matched;
};

inline ForcedSequence random_forced_sequence(std::mt19937& rng, int frames, int gt_ids,
                                             int tracker_ids) {
  ForcedSequence out;
  std::bernoulli_distribution present(0.7), pair(0.75);
  for (int f = 0; f < frames; ++f) {
    EvalFrame fr;
    for (int g = 0; g < gt_ids; ++g) {
      if (present(rng)) fr.gt_ids.push_back(100 + g);
    }
    for (int t = 0; t < tracker_ids; ++t) {
      if (present(rng)) fr.tracker_ids.push_back(7 * t - 3);  // arbitrary, some negative
    }
    std::shuffle(fr.tracker_ids.begin(), fr.tracker_ids.end(), rng);
    fr.similarity = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(fr.gt_ids.size()),
                                          static_cast<Eigen::Index>(fr.tracker_ids.size()));
    std::vector<std::pair<int, int>> m;
    const int k = static_cast<int>(std::min(fr.gt_ids.size(), fr.tracker_ids.size()));
    for (int i = 0; i < k; ++i) {
      if (pair(rng)) {
        fr.similarity(i, i) = 1.0;
        m.emplace_back(i, i);
      }
    }
    out.sequence.frames.push_back(std::move(fr));
    out.matched.push_back(std::move(m));
  }
  return out;
}

}  // namespace moth::test
