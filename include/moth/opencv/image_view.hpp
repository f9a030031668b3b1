#pragma once
/// \file
/// `cv::Mat` as moth image views, without copying. The element type must match the matrix type
/// exactly (`CV_16UC1` ↔ `std::uint16_t`, `CV_32FC1` ↔ `float`, ...): a mismatch throws
/// `moth::InvalidArgument` naming both, instead of silently reinterpreting bytes.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/traits.hpp>

#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"

namespace moth {

/// Name of an OpenCV matrix type such as "CV_16UC1", for error messages.
[[nodiscard]] inline std::string cv_type_name(int type) {
  static constexpr const char* kDepth[] = {"CV_8U", "CV_8S", "CV_16U", "CV_16S",
                                           "CV_32S", "CV_32F", "CV_64F", "CV_16F"};
  return detail::concat(kDepth[CV_MAT_DEPTH(type)], "C", CV_MAT_CN(type));
}

/// A view of single-channel `mat` as `ImageView<const T>`. `mat` must outlive the view and must
/// be 2-dimensional with type `cv::DataType<T>::type`; non-contiguous (ROI) matrices are fine.
template <class T>
[[nodiscard]] ImageView<const T> image_view(const cv::Mat& mat) {
  constexpr int kExpected = cv::DataType<T>::type;
  if (mat.dims != 2) raise_invalid("image_view: cv::Mat has ", mat.dims, " dimensions; expected 2");
  if (mat.type() != kExpected) {
    raise_invalid("image_view: cv::Mat has type ", cv_type_name(mat.type()), "; expected ",
                  cv_type_name(kExpected));
  }
  return ImageView<const T>(mat.ptr<T>(0), mat.cols, mat.rows, mat.step[0]);
}

/// A `cv::Mat` header over an owning moth image (no copy); valid while `image` lives.
template <class T>
[[nodiscard]] cv::Mat as_mat(const Image<T>& image) {
  return cv::Mat(image.height(), image.width(), cv::DataType<T>::type,
                 const_cast<T*>(image.data()));
}

}  // namespace moth
