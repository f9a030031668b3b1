#pragma once
/// \file
/// Box-overlap costs: 1 − IoU and 1 − GIoU of yawed 3D boxes (exact, `moth/geometry/box3.hpp`),
/// bird's-eye-view IoU, and 1 − IoU of image boxes. The track's box is its predicted box
/// (`track.predicted_box()`); the detection's is `det.box` / `det.image_box`. A pair where either
/// side has no box is gated out.

#include <optional>

#include "moth/core/error.hpp"
#include "moth/geometry/box2.hpp"
#include "moth/geometry/box3.hpp"

namespace moth {

/// Which overlap measure a `BoxOverlapCost` uses.
enum class BoxOverlap {
  kIou3d,   ///< 3D IoU, cost 1 − IoU in [0, 1].
  kGiou3d,  ///< 3D generalised IoU, cost 1 − GIoU in [0, 2] (AB3DMOT's `giou_3d`).
  kIouBev,  ///< Bird's-eye-view IoU, cost 1 − IoU.
  kIou2d,   ///< Image-box IoU, cost 1 − IoU (the track's last image box against the detection's).
};

/// `1 − overlap(track box, detection box)`, gated out when the overlap is below `min_overlap`
/// (e.g. AB3DMOT's Car setting is GIoU 3D with `min_overlap = -0.2`).
class BoxOverlapCost {
 public:
  struct Params {
    BoxOverlap overlap = BoxOverlap::kIou3d;
    /// Pairs whose overlap is below this are gated out; in [-1, 1].
    double min_overlap = 0.0;
    void validate() const { require_in_range("BoxOverlapCost: min_overlap", min_overlap, -1.0, 1.0); }
  };
  BoxOverlapCost() = default;
  explicit BoxOverlapCost(const Params& p) : params_(p) { params_.validate(); }
  BoxOverlapCost(BoxOverlap overlap, double min_overlap) : BoxOverlapCost(Params{overlap, min_overlap}) {}

  /// The largest cost a pair can have, 1 − `min_overlap` (the tracker's default threshold).
  [[nodiscard]] double max_cost(int /*measurement_dim*/) const noexcept {
    return 1.0 - params_.min_overlap;
  }

  template <class View, class Det>
  [[nodiscard]] std::optional<double> operator()(const View& v, const Det& d) const {
    double overlap = 0.0;
    if (params_.overlap == BoxOverlap::kIou2d) {
      const std::optional<Box2>& a = v.record().image_box;
      if (!a || !d.image_box) return std::nullopt;
      overlap = iou(*a, *d.image_box);
    } else {
      const std::optional<Box3> a = v.predicted_box();
      if (!a || !d.box) return std::nullopt;
      switch (params_.overlap) {
        case BoxOverlap::kIou3d: overlap = iou(*a, *d.box); break;
        case BoxOverlap::kGiou3d: overlap = giou(*a, *d.box); break;
        default: overlap = iou_bev(*a, *d.box); break;
      }
    }
    if (!(overlap >= params_.min_overlap)) return std::nullopt;
    return 1.0 - overlap;
  }

 private:
  Params params_{};
};

}  // namespace moth
