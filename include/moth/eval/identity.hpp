#pragma once
/// \file
/// Identity metrics IDF1, IDP, IDR (Ristani et al., "Performance measures and a data set for
/// multi-target, multi-camera tracking", ECCV workshops 2016) exactly as TrackEval computes them
/// (`trackeval/metrics/identity.py`).
///
/// A ground-truth id and a tracker id "co-occur" in a frame when their similarity is
/// `>= threshold` (no epsilon here, as in TrackEval). One global bipartite matching of ids
/// minimises IDFN + IDFP, where matching ids g and t leaves count(g) - co(g, t) ground-truth
/// detections and count(t) - co(g, t) tracker detections unexplained, and an unmatched id
/// leaves all of its detections unexplained. IDTP = ground-truth detections - IDFN.

#include <cstdint>
#include <vector>

#include "moth/eval/sequence.hpp"

namespace moth {

/// Parameters of the identity evaluation.
struct IdentityParams {
  /// Minimum similarity for two detections to co-occur (TrackEval's `THRESHOLD`, 0.5), [0, 1].
  double threshold = 0.5;
  /// Throws `InvalidArgument` unless `threshold` is in [0, 1].
  void validate() const;
};

/// Identity results; counts are summed by `combine_identity`.
struct IdentityMetrics {
  std::int64_t idtp = 0;  ///< Ground-truth detections explained by their matched tracker id.
  std::int64_t idfn = 0;  ///< Ground-truth detections not explained.
  std::int64_t idfp = 0;  ///< Tracker detections not explained.
  double idf1 = 0.0;      ///< IDTP / max(1, IDTP + IDFN/2 + IDFP/2).
  double idp = 0.0;       ///< IDTP / max(1, IDTP + IDFP).
  double idr = 0.0;       ///< IDTP / max(1, IDTP + IDFN).
};

/// Identity metrics of one sequence (TrackEval's `Identity.eval_sequence`). Validates the input.
[[nodiscard]] IdentityMetrics evaluate_identity(const EvalSequence& sequence,
                                                const IdentityParams& params = {});

/// Combines per-sequence results: sums the counts, recomputes the ratios.
[[nodiscard]] IdentityMetrics combine_identity(const std::vector<IdentityMetrics>& per_sequence);

}  // namespace moth
