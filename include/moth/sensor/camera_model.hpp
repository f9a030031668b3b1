#pragma once
/// \file
/// The `CameraModel` concept: how moth's sensor stages turn pixels into rays and points into
/// pixels, whatever the lens. Models: `moth::PinholeCamera` (Brown–Conrady distortion) and
/// `moth::RayMapCamera` (a per-pixel table, e.g. HoloLens 2 research mode's
/// `MapImagePointToCameraUnitPlane`).
///
/// Sensor frame: optical (x right, y down, z forward), metres. Pixel coordinates follow OpenCV:
/// integer coordinates are pixel centres, column u to the right, row v down.

#include <Eigen/Core>
#include <concepts>
#include <optional>

namespace moth {

/// A camera model over a `width() × height()` pixel grid. A type `C` models it when, for a
/// `const C& c`:
/// - `c.width()`, `c.height()` give the image size in pixels (convertible to `int`);
/// - `c.ray(int u, int v)` gives the unit ray of pixel (u, v) in the sensor frame (convertible to
///   `Eigen::Vector3f`), or the zero vector when the pixel has no ray (no calibration, or outside
///   the image). Stages call it at construction to build their own ray tables, so it need not be
///   fast;
/// - `c.project(const Eigen::Vector3f& p_sensor)` gives the pixel coordinates of a sensor-frame
///   point (convertible to `std::optional<Eigen::Vector2f>`), `std::nullopt` when the point is
///   behind the camera or outside the region the model describes.
/// If a stage rejects your type with this concept, check those four members (all `const`) and
/// their return types; `static_assert(moth::CameraModel<YourCamera>)` next to your class reports
/// the first missing one.
template <class C>
concept CameraModel = requires(const C& c, int u, int v, const Eigen::Vector3f& p_sensor) {
  { c.width() } -> std::convertible_to<int>;
  { c.height() } -> std::convertible_to<int>;
  { c.ray(u, v) } -> std::convertible_to<Eigen::Vector3f>;
  { c.project(p_sensor) } -> std::convertible_to<std::optional<Eigen::Vector2f>>;
};

/// The linear map of a pinhole camera without lens distortion: pixel (u, v) looks along
/// ((u − cx)/fx, (v − cy)/fy, 1), i.e. u = fx·X/Z + cx, v = fy·Y/Z + cy. Pixels; fx, fy > 0.
struct LinearPinhole {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  bool operator==(const LinearPinhole&) const = default;
};

/// An optional capability of a `CameraModel`: `c.linear_pinhole()` (const) gives
/// `std::optional<LinearPinhole>`, set only when every pixel's `ray(u, v)` is the normalised
/// ((u − cx)/fx, (v − cy)/fy, 1) (a distortion-free pinhole), so a stage may compute a point's
/// x and y in closed form (x = z·(u − cx)/fx) instead of reading the ray table. Cameras without
/// the member, or returning nullopt (a distorted lens, a ray map), keep the table path.
template <class C>
concept ReportsLinearPinhole = requires(const C& c) {
  { c.linear_pinhole() } -> std::convertible_to<std::optional<LinearPinhole>>;
};

/// An optional capability of a `CameraModel`: `c.ray_row(v)` (const, 0 ≤ v < height()) points
/// to row v's `width()` rays, stored as the table `ray` reads (`c.ray_row(v)[u]` == `c.ray(u,
/// v)` bit for bit), so a stage may read a row's rays in lanes instead of one call a pixel.
template <class C>
concept ExposesRayRows = requires(const C& c, int v) {
  { c.ray_row(v) } -> std::convertible_to<const Eigen::Vector3f*>;
};

/// `c.linear_pinhole()` where the camera reports it, nullopt otherwise.
template <class C>
[[nodiscard]] std::optional<LinearPinhole> linear_pinhole_of(const C& c) {
  if constexpr (ReportsLinearPinhole<C>) {
    return c.linear_pinhole();
  } else {
    return std::nullopt;
  }
}

/// `true` for a `CameraModel`; otherwise fails to compile with one readable message. Use as
/// `static_assert(moth::check_camera_model<MyCamera>())` to get that message at your class.
template <class C>
consteval bool check_camera_model() {
  static_assert(CameraModel<C>,
                "moth::CameraModel: the type needs const members width() -> int, height() -> int, "
                "ray(int u, int v) -> Eigen::Vector3f (unit, sensor frame; zero = no ray) and "
                "project(const Eigen::Vector3f&) -> std::optional<Eigen::Vector2f> (see "
                "moth/sensor/camera_model.hpp)");
  return true;
}

}  // namespace moth
