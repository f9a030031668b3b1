#pragma once
/// \file
/// HOTA, Higher Order Tracking Accuracy (Luiten et al., "HOTA: A Higher Order Metric for
/// Evaluating Multi-Object Tracking", IJCV 2020), exactly as TrackEval computes it
/// (`trackeval/metrics/hota.py`).
///
/// Definitions, for each localisation threshold α in {0.05, 0.10, ..., 0.95}:
///   DetA_α = |TP| / (|TP| + |FN| + |FP|),  AssA_α = (1/|TP|) Σ_{c ∈ TP} A(c),
///   A(c) = |TPA(c)| / (|TPA(c)| + |FNA(c)| + |FPA(c)|),  HOTA_α = sqrt(DetA_α · AssA_α).
/// TrackEval's matching, reproduced here: first a global alignment score between every
/// ground-truth id g and tracker id t, `S(g,t) = Σ_frames s'(g,t) / (count(g) + count(t) -
/// Σ_frames s'(g,t))`, where s' is the similarity divided by (row sum + column sum - itself)
/// (skipped when that denominator is `<= eps`). Then per frame one optimal assignment
/// maximising `S(g,t) · similarity(g,t)` (SciPy tie-breaking), shared by all α; a pair is a TP
/// at α when `similarity >= α - eps`. eps = `kTrackEvalEps`. The α values are computed as
/// NumPy's `arange(0.05, 0.99, 0.05)` does (`0.05 + k · 0.05`), so the gates agree bitwise.
/// Summary values are means over α (as TrackEval's tables print them).

#include <array>
#include <cstdint>
#include <vector>

#include "moth/eval/sequence.hpp"

namespace moth {

/// Number of localisation thresholds α.
inline constexpr int kHotaAlphaCount = 19;

/// One value per α, in increasing α order.
using HotaArray = std::array<double, kHotaAlphaCount>;

/// The α thresholds 0.05, 0.10, ..., 0.95 with NumPy's rounding (`0.05 + k * 0.05`).
[[nodiscard]] HotaArray hota_alphas();

/// Mean of the 19 per-α values: the number TrackEval reports as "HOTA", "DetA", ...
[[nodiscard]] double mean_over_alphas(const HotaArray& values);

/// HOTA results; `tp`, `fn`, `fp` are counts (stored as doubles, as in TrackEval).
struct HotaMetrics {
  HotaArray tp{};      ///< HOTA_TP(α): matched pairs with similarity >= α.
  HotaArray fn{};      ///< HOTA_FN(α): ground-truth detections not matched at α.
  HotaArray fp{};      ///< HOTA_FP(α): tracker detections not matched at α.
  HotaArray hota{};    ///< HOTA(α) = sqrt(DetA · AssA).
  HotaArray det_a{};   ///< DetA(α) = TP / max(1, TP + FN + FP).
  HotaArray ass_a{};   ///< AssA(α): TP-weighted mean of |TPA| / (|TPA| + |FNA| + |FPA|).
  HotaArray det_re{};  ///< DetRe(α) = TP / max(1, TP + FN).
  HotaArray det_pr{};  ///< DetPr(α) = TP / max(1, TP + FP).
  HotaArray ass_re{};  ///< AssRe(α): TP-weighted mean of |TPA| / |gt id count|.
  HotaArray ass_pr{};  ///< AssPr(α): TP-weighted mean of |TPA| / |tracker id count|.
  HotaArray loc_a{};   ///< LocA(α): mean similarity of the TPs (1 when there are none).
  HotaArray rhota{};   ///< RHOTA(α) = sqrt(DetRe · AssA).
  double hota_0 = 0.0;       ///< HOTA(0): HOTA at the lowest α (0.05).
  double loc_a_0 = 0.0;      ///< LocA(0): LocA at the lowest α.
  double hota_loc_a_0 = 0.0; ///< HOTALocA(0) = HOTA(0) · LocA(0).
};

/// HOTA of one sequence (TrackEval's `HOTA.eval_sequence`). Validates the input.
[[nodiscard]] HotaMetrics evaluate_hota(const EvalSequence& sequence);

/// Combines per-sequence results as TrackEval's `combine_sequences`: sums TP/FN/FP, averages
/// AssA/AssRe/AssPr weighted by TP (over max(1, ΣTP)) and LocA weighted by TP
/// (`max(1e-10, Σ LocA·TP) / max(1e-10, ΣTP)`), then recomputes the rest.
[[nodiscard]] HotaMetrics combine_hota(const std::vector<HotaMetrics>& per_sequence);

}  // namespace moth
