#pragma once
/// \file
/// `HogPeopleDetector`: OpenCV's HOG + linear SVM people detector (Dalal & Triggs, "Histograms
/// of Oriented Gradients for Human Detection", CVPR 2005; the SVM of
/// `cv::HOGDescriptor::getDefaultPeopleDetector`, a 64 × 128 window), a `Detector2D` over
/// `cv::Mat`. It works offline with no model file: the default people detector on RGB images of
/// the lifting pipeline (moth/pipeline/box_lift_pipeline.hpp), where the UAV study, "Vision
/// Based Object Detection for UAV Applications" (its text names no authors and no year; its
/// latest cited access date is June 2025), runs YOLOv8.
///
/// Boxes are in pixels of the image given (x right, y down, integer coordinates at pixel
/// centres: OpenCV's `cv::Rect(x, y, w, h)` becomes (x, y) – (x + w − 1, y + h − 1)), labelled
/// `classes::kPerson`, scored by the SVM's margin (its grouped weight; higher is surer). The
/// detector finds upright, whole people at least 128 pixels tall (smaller ones after
/// `upscale`); people cut off by the image border are usually missed.

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <vector>

#include "moth/core/error.hpp"
#include "moth/core/types.hpp"
#include "moth/opencv/image_view.hpp"
#include "moth/sensor/detector_2d.hpp"

namespace moth {

/// Parameters of `HogPeopleDetector` (OpenCV's `detectMultiScale` arguments).
struct HogPeopleParams {
  double hit_threshold = 0.0;  ///< SVM margin a window needs, finite (OpenCV's hitThreshold).
  int win_stride = 8;          ///< Window step, pixels, in [1, 64] (a multiple of 8 is fastest).
  int padding = 8;             ///< Image padding, pixels, in [0, 64].
  double scale = 1.05;         ///< Pyramid scale step, in (1, 2].
  int group_threshold = 2;     ///< Overlapping windows needed to keep a group, in [0, 100].
  double min_score = 0.0;      ///< Detections with a lower grouped weight are dropped, finite.
  /// Image magnification before detection, in [1, 4]: 2 finds people 64 pixels tall (boxes are
  /// reported in the input's pixels).
  double upscale = 1.0;

  /// Throws `InvalidArgument` naming the first field out of range.
  void validate() const {
    require_finite("HogPeopleParams.hit_threshold", hit_threshold);
    require_in_range("HogPeopleParams.win_stride", win_stride, 1, 64);
    require_in_range("HogPeopleParams.padding", padding, 0, 64);
    if (!(scale > 1.0 && scale <= 2.0)) {
      raise_invalid("HogPeopleParams.scale = ", scale, " must be in (1, 2]");
    }
    require_in_range("HogPeopleParams.group_threshold", group_threshold, 0, 100);
    require_finite("HogPeopleParams.min_score", min_score);
    require_in_range("HogPeopleParams.upscale", upscale, 1.0, 4.0);
  }
};

/// The HOG people detector (see the file comment). Holds the descriptor and scratch images: one
/// detector per thread.
class HogPeopleDetector {
 public:
  /// Validates `params` (throws `InvalidArgument`) and loads OpenCV's default people SVM.
  explicit HogPeopleDetector(HogPeopleParams params = {}) : p_(params) {
    p_.validate();
    hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  }

  [[nodiscard]] const HogPeopleParams& params() const noexcept { return p_; }

  /// People in `image`: 8-bit grey (`CV_8UC1`), BGR (`CV_8UC3`) or BGRA (`CV_8UC4`). `frame` is
  /// not used. Throws `InvalidArgument` for an empty image or another type.
  [[nodiscard]] std::vector<Detection2D> detect(const cv::Mat& image, std::int64_t /*frame*/ = 0) {
    if (image.empty()) raise_invalid("HogPeopleDetector::detect: the image is empty");
    if (image.depth() != CV_8U ||
        (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
      raise_invalid("HogPeopleDetector::detect: image type ", cv_type_name(image.type()),
                    "; expected CV_8UC1, CV_8UC3 (BGR) or CV_8UC4 (BGRA)");
    }
    const cv::Mat* input = &image;
    if (image.channels() == 4) {
      cv::cvtColor(image, bgr_, cv::COLOR_BGRA2BGR);
      input = &bgr_;
    }
    if (p_.upscale > 1.0) {
      cv::resize(*input, scaled_, cv::Size(), p_.upscale, p_.upscale, cv::INTER_LINEAR);
      input = &scaled_;
    }
    found_.clear();
    weights_.clear();
    hog_.detectMultiScale(*input, found_, weights_, p_.hit_threshold,
                          cv::Size(p_.win_stride, p_.win_stride), cv::Size(p_.padding, p_.padding),
                          p_.scale, static_cast<double>(p_.group_threshold));
    std::vector<Detection2D> out;
    const double inv = 1.0 / p_.upscale;
    for (std::size_t i = 0; i < found_.size(); ++i) {
      const double score = i < weights_.size() ? weights_[i] : 0.0;
      if (score < p_.min_score) continue;
      const cv::Rect& r = found_[i];
      Detection2D d;
      d.box = Box2::from_corners(r.x * inv, r.y * inv, (r.x + r.width) * inv - 1.0,
                                 (r.y + r.height) * inv - 1.0);
      d.label = classes::kPerson;
      d.score = score;
      out.push_back(d);
    }
    return out;
  }

 private:
  HogPeopleParams p_;
  cv::HOGDescriptor hog_;
  cv::Mat bgr_, scaled_;
  std::vector<cv::Rect> found_;
  std::vector<double> weights_;
};

static_assert(Detector2D<HogPeopleDetector, cv::Mat>);

}  // namespace moth
