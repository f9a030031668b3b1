#pragma once
/// \file
/// Point clouds through traits (STYLE rule 6): moth never asks for a particular cloud type; it
/// reads and writes clouds through `moth::traits::Traits<C>`, specialised here for
/// `std::vector<Eigen::Vector3f>` (and `Vector3d`) and `Eigen::Matrix3Xf`, and in
/// `moth/pcl/point_cloud.hpp` for `pcl::PointCloud<P>` with xyz fields. To use your own type,
/// specialise `Traits` with `size`, `point` (and `resize`, `set_point` to be writable).

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <concepts>
#include <cstddef>
#include <vector>

namespace moth {
namespace traits {

/// Specialise for a cloud type `C`:
/// - `static std::size_t size(const C&)`
/// - `static Eigen::Vector3f point(const C&, std::size_t i)` (metres)
/// - optionally `static void resize(C&, std::size_t)` and
///   `static void set_point(C&, std::size_t, const Eigen::Vector3f&)` for output clouds.
template <class C>
struct Traits;

template <class Scalar, class Alloc>
struct Traits<std::vector<Eigen::Matrix<Scalar, 3, 1>, Alloc>> {
  using Cloud = std::vector<Eigen::Matrix<Scalar, 3, 1>, Alloc>;
  static std::size_t size(const Cloud& c) { return c.size(); }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) { return c[i].template cast<float>(); }
  static void resize(Cloud& c, std::size_t n) { c.resize(n); }
  static void set_point(Cloud& c, std::size_t i, const Eigen::Vector3f& p) {
    c[i] = p.cast<Scalar>();
  }
};

template <class Scalar>
struct Traits<Eigen::Matrix<Scalar, 3, Eigen::Dynamic>> {
  using Cloud = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
  static std::size_t size(const Cloud& c) { return static_cast<std::size_t>(c.cols()); }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) {
    return c.col(static_cast<Eigen::Index>(i)).template cast<float>();
  }
  static void resize(Cloud& c, std::size_t n) {
    c.conservativeResize(3, static_cast<Eigen::Index>(n));
  }
  static void set_point(Cloud& c, std::size_t i, const Eigen::Vector3f& p) {
    c.col(static_cast<Eigen::Index>(i)) = p.cast<Scalar>();
  }
};

/// Number of points in `c`.
template <class C>
[[nodiscard]] std::size_t size(const C& c) {
  return Traits<C>::size(c);
}
/// The `i`-th point of `c`, metres.
template <class C>
[[nodiscard]] Eigen::Vector3f point(const C& c, std::size_t i) {
  return Traits<C>::point(c, i);
}
/// Resizes an output cloud to `n` points.
template <class C>
void resize(C& c, std::size_t n) {
  Traits<C>::resize(c, n);
}
/// Writes the `i`-th point of an output cloud.
template <class C>
void set_point(C& c, std::size_t i, const Eigen::Vector3f& p) {
  Traits<C>::set_point(c, i, p);
}

}  // namespace traits

/// A readable point cloud: `moth::traits::Traits<C>` is specialised with `size` and `point`.
/// If this fails for your type, specialise `moth::traits::Traits<YourCloud>` (see
/// `moth/core/point_cloud.hpp`) or include the adapter header (`moth/pcl/point_cloud.hpp`).
template <class C>
concept PointCloud = requires(const C& c, std::size_t i) {
  { traits::Traits<C>::size(c) } -> std::convertible_to<std::size_t>;
  { traits::Traits<C>::point(c, i) } -> std::convertible_to<Eigen::Vector3f>;
};

/// A writable point cloud: a `PointCloud` whose traits also provide `resize` and `set_point`.
template <class C>
concept MutablePointCloud = PointCloud<C> && requires(C& c, std::size_t i, const Eigen::Vector3f& p) {
  traits::Traits<C>::resize(c, i);
  traits::Traits<C>::set_point(c, i, p);
};

/// moth's default cloud type.
using Cloud3f = std::vector<Eigen::Vector3f>;

}  // namespace moth
