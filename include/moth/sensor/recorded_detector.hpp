#pragma once
/// \file
/// `RecordedDetector`: a `Detector2D` that replays recorded boxes per frame number — boxes from
/// a file (moth/io/boxes_2d.hpp reads the one-line-per-box format) or from any external
/// detector, so that one plugs into the lifting pipeline without moth linking it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/sensor/detector_2d.hpp"

namespace moth {

/// Replays `FrameDetection2D`s (see the file comment). Immutable after construction.
class RecordedDetector {
 public:
  RecordedDetector() = default;
  /// Takes `detections` in any order (within a frame their order is kept). Throws
  /// `InvalidArgument` for a negative frame number or a non-finite box or score.
  explicit RecordedDetector(std::vector<FrameDetection2D> detections)
      : all_(std::move(detections)) {
    for (const FrameDetection2D& d : all_) {
      if (d.frame < 0) raise_invalid("RecordedDetector: frame = ", d.frame, " must be >= 0");
      if (!d.detection.box.all_finite() || !std::isfinite(d.detection.score)) {
        raise_invalid("RecordedDetector: frame ", d.frame, " has a non-finite box or score");
      }
    }
    std::stable_sort(all_.begin(), all_.end(),
                     [](const auto& a, const auto& b) { return a.frame < b.frame; });
  }

  /// The detections of `frame` (none for a frame without any); the image is not read.
  template <class Image>
  [[nodiscard]] std::vector<Detection2D> detect(const Image& /*image*/, std::int64_t frame) const {
    const auto lo =
        std::lower_bound(all_.begin(), all_.end(), frame,
                         [](const FrameDetection2D& d, std::int64_t f) { return d.frame < f; });
    std::vector<Detection2D> out;
    for (auto it = lo; it != all_.end() && it->frame == frame; ++it) out.push_back(it->detection);
    return out;
  }

  /// Every recorded detection, by frame.
  [[nodiscard]] std::span<const FrameDetection2D> all() const noexcept { return all_; }

 private:
  std::vector<FrameDetection2D> all_;
};

}  // namespace moth
