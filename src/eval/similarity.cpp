// Similarity matrices with TrackEval's formulas.
#include "moth/eval/similarity.hpp"

#include <algorithm>
#include <cmath>

#include "moth/core/error.hpp"
#include "moth/eval/matching.hpp"

namespace moth {

namespace {

// TrackEval's box area: (x1 - x0) * (y1 - y0), negative for inverted boxes (not clamped).
double raw_area(const Box2& b) { return (b.max.x() - b.min.x()) * (b.max.y() - b.min.y()); }

double raw_intersection(const Box2& a, const Box2& b) {
  const double w = std::max(std::min(a.max.x(), b.max.x()) - std::max(a.min.x(), b.min.x()), 0.0);
  const double h = std::max(std::min(a.max.y(), b.max.y()) - std::max(a.min.y(), b.min.y()), 0.0);
  return w * h;
}

template <class Box>
void require_finite_boxes(const std::vector<Box>& boxes, const char* name) {
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!boxes[i].all_finite()) raise_invalid(name, "[", i, "] is not finite");
  }
}

}  // namespace

double trackeval_box_iou(const Box2& a, const Box2& b) {
  const double area_a = raw_area(a), area_b = raw_area(b);
  double inter = raw_intersection(a, b);
  double uni = area_a + area_b - inter;
  if (area_a <= kTrackEvalEps || area_b <= kTrackEvalEps || uni <= kTrackEvalEps) inter = 0.0;
  if (uni <= kTrackEvalEps) uni = 1.0;
  return inter / uni;
}

double trackeval_box_ioa(const Box2& a, const Box2& region) {
  const double area_a = raw_area(a);
  if (!(area_a > kTrackEvalEps)) return 0.0;
  return raw_intersection(a, region) / area_a;
}

Eigen::MatrixXd box2_iou_similarity(const std::vector<Box2>& gt, const std::vector<Box2>& tracker) {
  require_finite_boxes(gt, "box2_iou_similarity: gt");
  require_finite_boxes(tracker, "box2_iou_similarity: tracker");
  return similarity_matrix(gt, tracker, [](const Box2& a, const Box2& b) {
    return trackeval_box_iou(a, b);
  });
}

Eigen::MatrixXd box3_iou_similarity(const std::vector<Box3>& gt, const std::vector<Box3>& tracker) {
  require_finite_boxes(gt, "box3_iou_similarity: gt");
  require_finite_boxes(tracker, "box3_iou_similarity: tracker");
  return similarity_matrix(gt, tracker, [](const Box3& a, const Box3& b) {
    return std::clamp(iou(a, b), 0.0, 1.0);
  });
}

Eigen::MatrixXd box3_bev_iou_similarity(const std::vector<Box3>& gt,
                                        const std::vector<Box3>& tracker) {
  require_finite_boxes(gt, "box3_bev_iou_similarity: gt");
  require_finite_boxes(tracker, "box3_bev_iou_similarity: tracker");
  return similarity_matrix(gt, tracker, [](const Box3& a, const Box3& b) {
    return std::clamp(iou_bev(a, b), 0.0, 1.0);
  });
}

Eigen::MatrixXd euclidean_similarity(const std::vector<Eigen::Vector3d>& gt,
                                     const std::vector<Eigen::Vector3d>& tracker,
                                     double zero_distance) {
  require_positive("euclidean_similarity: zero_distance", zero_distance);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    if (!gt[i].allFinite()) raise_invalid("euclidean_similarity: gt[", i, "] is not finite");
  }
  for (std::size_t i = 0; i < tracker.size(); ++i) {
    if (!tracker[i].allFinite()) {
      raise_invalid("euclidean_similarity: tracker[", i, "] is not finite");
    }
  }
  return similarity_matrix(gt, tracker, [zero_distance](const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b) {
    return std::max(0.0, 1.0 - (a - b).norm() / zero_distance);
  });
}

}  // namespace moth
