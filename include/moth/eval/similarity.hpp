#pragma once
/// \file
/// Similarity matrices between ground truth and tracker outputs, for `EvalFrame::similarity`.
/// The box and distance formulas are TrackEval's (`_BaseDataset._calculate_box_ious` and
/// `_calculate_euclidean_similarity`), including its epsilon guards, so that the metrics computed
/// from them reproduce TrackEval's.

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "moth/geometry/box2.hpp"
#include "moth/geometry/box3.hpp"

namespace moth {

/// The similarity matrix `s(g, t) = similarity(gt[g], tracker[t])` for any callable returning a
/// value convertible to double (expected in [0, 1]).
template <class Gt, class Tracker, class Similarity>
[[nodiscard]] Eigen::MatrixXd similarity_matrix(const std::vector<Gt>& gt,
                                                const std::vector<Tracker>& tracker,
                                                Similarity&& similarity) {
  Eigen::MatrixXd s(static_cast<Eigen::Index>(gt.size()),
                    static_cast<Eigen::Index>(tracker.size()));
  for (std::size_t g = 0; g < gt.size(); ++g) {
    for (std::size_t t = 0; t < tracker.size(); ++t) {
      s(static_cast<Eigen::Index>(g), static_cast<Eigen::Index>(t)) =
          static_cast<double>(similarity(gt[g], tracker[t]));
    }
  }
  return s;
}

/// IoU of image boxes exactly as TrackEval computes it for `x0y0x1y1` boxes (no +1 pixel):
/// the intersection is zeroed when either box has area `<= eps` or the union is `<= eps`
/// (eps = 2.22e-16, NumPy's float64 epsilon), and a union `<= eps` is replaced by 1.
[[nodiscard]] double trackeval_box_iou(const Box2& a, const Box2& b);

/// Intersection of `a` over the area of `a` (TrackEval's `do_ioa`, used for crowd / DontCare
/// regions): 0 when `a` has area `<= eps`.
[[nodiscard]] double trackeval_box_ioa(const Box2& a, const Box2& region);

/// `trackeval_box_iou` for every pair: rows are `gt`, columns `tracker`. Boxes must be finite.
[[nodiscard]] Eigen::MatrixXd box2_iou_similarity(const std::vector<Box2>& gt,
                                                  const std::vector<Box2>& tracker);

/// Exact 3D IoU of yawed boxes (`moth::iou(Box3, Box3)`) for every pair. Boxes must be finite.
[[nodiscard]] Eigen::MatrixXd box3_iou_similarity(const std::vector<Box3>& gt,
                                                  const std::vector<Box3>& tracker);

/// Bird's-eye-view IoU of yawed boxes (`moth::iou_bev`) for every pair.
[[nodiscard]] Eigen::MatrixXd box3_bev_iou_similarity(const std::vector<Box3>& gt,
                                                      const std::vector<Box3>& tracker);

/// Distance-based similarity `max(0, 1 - |p_g - p_t| / zero_distance)` (TrackEval's euclidean
/// similarity; metres). With the default `zero_distance = 2` m, the 0.5 threshold of CLEAR and
/// Identity means "within 1 m". `zero_distance` must be finite and > 0.
[[nodiscard]] Eigen::MatrixXd euclidean_similarity(const std::vector<Eigen::Vector3d>& gt,
                                                   const std::vector<Eigen::Vector3d>& tracker,
                                                   double zero_distance = 2.0);

}  // namespace moth
