#pragma once
/// \file
/// The `Lifter` concept: a 2D detection box (pixels) and a depth or disparity image of the same
/// camera → the object's 3D position, its axis-aligned 3D box and the pixels it was made of.
/// The three lifting methods of the UAV study, "Vision Based Object Detection for UAV
/// Applications" (its text names no authors and no year; its latest cited access date is June
/// 2025), section 2.3, are models: `MadLifter` (YOLO-MAD, eqs. 1–2, moth/sensor/mad_lifter.hpp)
/// and `UDisparityLifter` (YOLO & U-disparity, and U-disparity alone through its
/// `obstacles`, moth/sensor/u_disparity.hpp).
///
/// Frames and units: results are in the camera's optical frame (x right, y down, z forward),
/// metres. Pixels follow `CameraModel`: integer coordinates are pixel centres; a box covers
/// the pixels whose centres (u, v) satisfy x1 ≤ u ≤ x2 and y1 ≤ v ≤ y2 (so (0, 0, w − 1,
/// h − 1) is the whole image), clipped to the image.
///
/// Inputs are `DepthOrDisparity`s, views that say what their pixels measure: z-depth (`float`, or
/// `uint16_t` with a scale such as 0.001 m per unit) or disparity (`float` pixels, with the
/// rig's baseline and focal length). Depth values that are 0, negative, NaN or infinite and
/// disparities ≤ 0 or NaN are invalid and skipped.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "moth/core/box.hpp"
#include "moth/core/error.hpp"
#include "moth/core/image_view.hpp"
#include "moth/sensor/camera_model.hpp"
#include "moth/sensor/disparity.hpp"

namespace moth {

/// What a `DepthOrDisparity`'s pixels measure.
enum class DepthOrDisparityKind : std::uint8_t {
  kDepthFloat,      ///< `float` z-depth × `metres_per_unit`.
  kDepthU16,        ///< `uint16_t` z-depth × `metres_per_unit` (0 = none).
  kDisparityFloat,  ///< `float` disparity, pixels, with a `StereoRig`.
};

/// A non-owning view of a depth or disparity image and how to read it (see the file comment).
/// Cheap to copy; the pixels must outlive it.
class DepthOrDisparity {
 public:
  /// z-depth in `float`, `metres_per_unit` metres per unit (1 for metres). Throws
  /// `InvalidArgument` for a scale that is not finite and > 0.
  [[nodiscard]] static DepthOrDisparity depth(ImageView<const float> z,
                                              double metres_per_unit = 1.0) {
    require_positive("DepthOrDisparity::depth: metres_per_unit", metres_per_unit);
    DepthOrDisparity r(DepthOrDisparityKind::kDepthFloat, z.width(), z.height());
    r.f32_ = z;
    r.scale_ = static_cast<float>(metres_per_unit);
    return r;
  }
  /// z-depth in `uint16_t`, `metres_per_unit` metres per unit (no default: 0.001 for
  /// millimetres, 0.0002 for some sensors). Throws `InvalidArgument` for a bad scale.
  [[nodiscard]] static DepthOrDisparity depth(ImageView<const std::uint16_t> z,
                                              double metres_per_unit) {
    require_positive("DepthOrDisparity::depth: metres_per_unit", metres_per_unit);
    DepthOrDisparity r(DepthOrDisparityKind::kDepthU16, z.width(), z.height());
    r.u16_ = z;
    r.scale_ = static_cast<float>(metres_per_unit);
    return r;
  }
  /// Disparity in pixels of the rectified rig `rig`. Throws `InvalidArgument` for a bad rig.
  [[nodiscard]] static DepthOrDisparity disparity(ImageView<const float> d, const StereoRig& rig) {
    rig.validate();
    DepthOrDisparity r(DepthOrDisparityKind::kDisparityFloat, d.width(), d.height());
    r.f32_ = d;
    r.rig_ = rig;
    r.scale_ = static_cast<float>(rig.fb());
    return r;
  }

  [[nodiscard]] DepthOrDisparityKind kind() const noexcept { return kind_; }
  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  /// The rig of a disparity image (unset for depth images).
  [[nodiscard]] std::optional<StereoRig> rig() const noexcept {
    return kind_ == DepthOrDisparityKind::kDisparityFloat ? std::optional<StereoRig>(rig_)
                                                          : std::nullopt;
  }

  /// Calls `f(view, decode)` with the typed view and a decoder `float decode(pixel)` giving the
  /// z-depth in metres, or 0 for an invalid pixel; the kind is dispatched once, so `f`'s loops
  /// run on one pixel type.
  template <class F>
  decltype(auto) visit(F&& f) const {
    constexpr float kMax = std::numeric_limits<float>::max();
    const float s = scale_;
    switch (kind_) {
      case DepthOrDisparityKind::kDepthU16:
        return f(u16_, [s](std::uint16_t raw) { return static_cast<float>(raw) * s; });
      case DepthOrDisparityKind::kDisparityFloat:
        return f(f32_, [s](float d) {
          const float z = s / d;  // d ≤ 0 gives ≤ 0 or -inf, NaN stays NaN: all rejected
          return d > 0.0f && z <= kMax ? z : 0.0f;
        });
      case DepthOrDisparityKind::kDepthFloat:
      default:
        return f(f32_, [s](float raw) {
          const float z = raw * s;
          return z > 0.0f && z <= kMax ? z : 0.0f;
        });
    }
  }

  /// As `visit`, with a decoder giving disparity in pixels of a rig with `f·B` = `fb`
  /// (pixel·metres), or 0 for an invalid pixel: a disparity image's own values when its rig has
  /// the same `f·B` (no round trip through depth), `fb / z` otherwise.
  template <class F>
  decltype(auto) visit_disparity(double fb, F&& f) const {
    constexpr float kMax = std::numeric_limits<float>::max();
    if (kind_ == DepthOrDisparityKind::kDisparityFloat && fb == rig_.fb()) {
      return f(f32_, [](float d) { return d > 0.0f && d <= kMax ? d : 0.0f; });
    }
    const float target = static_cast<float>(fb);
    return visit([&](const auto& view, const auto& decode) {
      return f(view, [decode, target](auto raw) {
        const float z = decode(raw);
        return z > 0.0f ? target / z : 0.0f;
      });
    });
  }

  /// z-depth (metres) at pixel (u, v), 0 when invalid (a convenience; loops use `visit`).
  [[nodiscard]] float depth_at(int u, int v) const {
    return visit([u, v](const auto& view, const auto& decode) { return decode(view(u, v)); });
  }

 private:
  DepthOrDisparity(DepthOrDisparityKind kind, int width, int height)
      : kind_(kind), width_(width), height_(height) {}

  DepthOrDisparityKind kind_ = DepthOrDisparityKind::kDepthFloat;
  int width_ = 0;
  int height_ = 0;
  ImageView<const float> f32_;
  ImageView<const std::uint16_t> u16_;
  StereoRig rig_{};
  float scale_ = 1.0f;  // metres per unit, or f·B for disparity
};

/// One lifted object, camera frame (x right, y down, z forward), metres.
struct LiftResult {
  /// Per-axis median of the kept points (robust to the box's background and stragglers).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Axis-aligned extent of the kept points in the camera frame (`yaw` = 0).
  Box3 box;
  /// Sample covariance of the kept points about their mean, metres² (their spread; a front end
  /// turns it into a measurement covariance).
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  int pixels_valid = 0;  ///< Pixels of the (clipped) box with a valid depth.
  int pixels_used = 0;   ///< Pixels kept as the object's (= `points.size()` when stored).
  /// Row-major indices `v · width + u` of the kept pixels (empty unless the lifter stores them).
  std::vector<std::int32_t> pixels;
  /// The kept pixels' points, camera frame, in the order of `pixels` (stored with them).
  std::vector<Eigen::Vector3f> points;
};

/// A lifter for camera model `Camera`. Required, for `L& l`:
/// `l.lift(const Box2& box, const DepthOrDisparity& range, const Camera& camera)` →
/// `std::optional<LiftResult>`: nullopt is the documented empty result (the box is outside the
/// image or empty after clipping, holds no valid depth, or the method finds no object in it);
/// throws `InvalidArgument` when the range image's size differs from the camera's or the box has
/// non-finite coordinates. `lift` may reuse scratch buffers (hence non-const).
template <class L, class Camera>
concept Lifter = CameraModel<Camera> &&
    requires(L& l, const Box2& box, const DepthOrDisparity& range, const Camera& camera) {
  { l.lift(box, range, camera) } -> std::convertible_to<std::optional<LiftResult>>;
};

/// A box clipped to an image: the inclusive pixel ranges [u0, u1] × [v0, v1].
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;
  [[nodiscard]] bool empty() const noexcept { return u1 < u0 || v1 < v0; }
  [[nodiscard]] int width() const noexcept { return empty() ? 0 : u1 - u0 + 1; }
  [[nodiscard]] int height() const noexcept { return empty() ? 0 : v1 - v0 + 1; }
};

/// The pixels of `box` (centres inside it, see the file comment) inside a `width × height`
/// image; empty when none. Throws `InvalidArgument` for non-finite coordinates.
[[nodiscard]] inline PixelRect clip_box(const Box2& box, int width, int height) {
  if (!box.all_finite()) {
    raise_invalid("clip_box: box (", box.min.x(), ", ", box.min.y(), ", ", box.max.x(), ", ",
                  box.max.y(), ") has a non-finite coordinate");
  }
  PixelRect r;
  // Clamp before converting, so far-away boxes cannot overflow int.
  const auto lo = [](double x, int n) {
    return static_cast<int>(std::clamp(std::ceil(x), -1.0, double(n)));
  };
  const auto hi = [](double x, int n) {
    return static_cast<int>(std::clamp(std::floor(x), -1.0, double(n)));
  };
  r.u0 = std::max(0, lo(box.min.x(), width));
  r.v0 = std::max(0, lo(box.min.y(), height));
  r.u1 = std::min(width - 1, hi(box.max.x(), width));
  r.v1 = std::min(height - 1, hi(box.max.y(), height));
  return r;
}

namespace detail {

/// Throws unless the range image and the camera have the same size.
template <class Camera>
void require_same_size(const char* who, const DepthOrDisparity& range, const Camera& camera) {
  if (range.width() != static_cast<int>(camera.width()) ||
      range.height() != static_cast<int>(camera.height())) {
    raise_invalid(who, ": the range image is ", range.width(), "x", range.height(),
                  " pixels but the camera is ", camera.width(), "x", camera.height());
  }
}

/// Median of `v[0, n)` (the mean of the two middle values for even `n`, in float), reordering
/// `v`; `n` > 0. Linear time: `nth_element`, then the largest value of the lower part.
[[nodiscard]] inline float select_median(float* v, std::size_t n) {
  const std::size_t k = n / 2;
  std::nth_element(v, v + k, v + n);
  const float upper = v[k];
  if (n % 2 == 1) return upper;
  const float lower = *std::max_element(v, v + k);
  return 0.5f * (lower + upper);
}

/// Per-axis median, extent and covariance of `points` (at least one) into `out`.
inline void summarise_points(const std::vector<Eigen::Vector3f>& points,
                             std::vector<float>& scratch, LiftResult& out) {
  const std::size_t n = points.size();
  Eigen::Vector3f lo = points.front(), hi = points.front();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    const Eigen::Vector3d q = p.cast<double>();
    sum += q;
    sq.noalias() += q * q.transpose();
  }
  const Eigen::Vector3d mean = sum / double(n);
  out.spread = sq / double(n) - mean * mean.transpose();
  out.spread = 0.5 * (out.spread + out.spread.transpose());
  for (int a = 0; a < 3; ++a) out.spread(a, a) = std::max(0.0, out.spread(a, a));
  scratch.resize(n);
  for (int a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < n; ++i) scratch[i] = points[i][a];
    out.position[a] = select_median(scratch.data(), n);
  }
  const Eigen::Vector3d l = lo.cast<double>(), h = hi.cast<double>();
  out.box = Box3{0.5 * (l + h), h - l, 0.0};
}

}  // namespace detail
}  // namespace moth
