#pragma once
/// \file
/// Non-owning views of organised (row-major, strided) images, such as depth images. The core
/// reads images only through `ImageView<T>`; `moth/opencv/image_view.hpp` makes one from a
/// `cv::Mat` without copying, and `moth::Image<T>` below owns its pixels for Eigen-only users
/// (the simulator renders into it).

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "moth/core/assert.hpp"
#include "moth/core/error.hpp"

namespace moth {

/// A read-only view of a `width × height` image of `T`, rows `stride_bytes` apart.
/// The viewed memory must outlive the view.
template <class T>
class ImageView {
 public:
  using value_type = std::remove_const_t<T>;

  constexpr ImageView() noexcept = default;
  /// Views `data` as `height` rows of `width` pixels, `stride_bytes` between row starts.
  /// Throws `InvalidArgument` on negative sizes or a stride shorter than a row.
  ImageView(const value_type* data, int width, int height, std::size_t stride_bytes)
      : data_(reinterpret_cast<const std::uint8_t*>(data)),
        width_(width),
        height_(height),
        stride_(stride_bytes) {
    if (width < 0 || height < 0) raise_invalid("ImageView: size ", width, "x", height, " is negative");
    if (stride_bytes < static_cast<std::size_t>(width) * sizeof(value_type)) {
      raise_invalid("ImageView: stride_bytes = ", stride_bytes, " is shorter than a row of ", width,
                    " pixels of ", sizeof(value_type), " bytes");
    }
    if (data == nullptr && width * height > 0) raise_invalid("ImageView: null data for a non-empty image");
  }
  /// A densely packed image (stride = width · sizeof(T)).
  ImageView(const value_type* data, int width, int height)
      : ImageView(data, width, height, static_cast<std::size_t>(width) * sizeof(value_type)) {}

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] bool empty() const noexcept { return width_ == 0 || height_ == 0; }
  [[nodiscard]] std::size_t stride_bytes() const noexcept { return stride_; }
  /// Pointer to the first pixel of row `v`.
  [[nodiscard]] const value_type* row(int v) const noexcept {
    MOTH_ASSERT(v >= 0 && v < height_, "row index out of range");
    return reinterpret_cast<const value_type*>(data_ + static_cast<std::size_t>(v) * stride_);
  }
  /// Pixel at column `u`, row `v`.
  [[nodiscard]] const value_type& operator()(int u, int v) const noexcept {
    MOTH_ASSERT(u >= 0 && u < width_, "column index out of range");
    return row(v)[u];
  }

 private:
  const std::uint8_t* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::size_t stride_ = 0;
};

/// An owning, densely packed image (row-major). Cheap to move; `view()` gives an `ImageView`.
template <class T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, T fill = T{}) : width_(width), height_(height) {
    if (width < 0 || height < 0) raise_invalid("Image: size ", width, "x", height, " is negative");
    pixels_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill);
  }
  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] T& operator()(int u, int v) noexcept {
    MOTH_ASSERT(u >= 0 && u < width_ && v >= 0 && v < height_, "pixel index out of range");
    return pixels_[static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u)];
  }
  [[nodiscard]] const T& operator()(int u, int v) const noexcept {
    MOTH_ASSERT(u >= 0 && u < width_ && v >= 0 && v < height_, "pixel index out of range");
    return pixels_[static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(u)];
  }
  [[nodiscard]] T* data() noexcept { return pixels_.data(); }
  [[nodiscard]] const T* data() const noexcept { return pixels_.data(); }
  [[nodiscard]] ImageView<const T> view() const { return ImageView<const T>(pixels_.data(), width_, height_); }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<T> pixels_;
};

}  // namespace moth
