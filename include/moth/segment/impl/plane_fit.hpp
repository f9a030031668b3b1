#pragma once
/// \file
/// Shared helpers of the ground models: a total-least-squares plane fit and a small seeded RNG.
/// Not a public header (see moth/segment/ground_estimator.hpp).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <optional>

#include "moth/segment/ground_estimator.hpp"

namespace moth::detail {

/// Running sums for a least-squares plane: accumulate in double around a reference point so
/// that clouds far from the origin keep their precision.
class PlaneAccumulator {
 public:
  explicit PlaneAccumulator(const Eigen::Vector3f& reference = Eigen::Vector3f::Zero())
      : ref_(reference.cast<double>()) {}
  void add(const Eigen::Vector3f& p) {
    const double x = p.x() - ref_.x(), y = p.y() - ref_.y(), z = p.z() - ref_.z();
    sx_ += x, sy_ += y, sz_ += z;
    sxx_ += x * x, sxy_ += x * y, sxz_ += x * z, syy_ += y * y, syz_ += y * z, szz_ += z * z;
    ++n_;
  }
  /// `add(point(k))` for k = 0 … count − 1 in order (the same sums, bit for bit), with the
  /// sums held in locals through the loop: a loop of `add` calls between opaque calls keeps
  /// them in memory, one load–add–store chain per point.
  template <class PointAt>
  void add_each(std::size_t count, PointAt&& point) {
    double sx = sx_, sy = sy_, sz = sz_, sxx = sxx_, sxy = sxy_, sxz = sxz_, syy = syy_,
           syz = syz_, szz = szz_;
    const double rx = ref_.x(), ry = ref_.y(), rz = ref_.z();
    for (std::size_t k = 0; k < count; ++k) {
      const Eigen::Vector3f p = point(k);
      const double x = p.x() - rx, y = p.y() - ry, z = p.z() - rz;
      sx += x, sy += y, sz += z;
      sxx += x * x, sxy += x * y, sxz += x * z, syy += y * y, syz += y * z, szz += z * z;
    }
    sx_ = sx, sy_ = sy, sz_ = sz, sxx_ = sxx, sxy_ = sxy, sxz_ = sxz, syy_ = syy, syz_ = syz,
    szz_ = szz;
    n_ += count;
  }
  [[nodiscard]] std::size_t count() const noexcept { return n_; }
  /// The plane minimising the sum of squared orthogonal distances (normal = eigenvector of the
  /// smallest eigenvalue of the scatter matrix), oriented up; nullopt for fewer than 3 points
  /// or a degenerate (collinear) set.
  [[nodiscard]] std::optional<GroundPlane> fit() const {
    if (n_ < 3) return std::nullopt;
    const double n = static_cast<double>(n_);
    const Eigen::Vector3d mean = Eigen::Vector3d(sx_, sy_, sz_) / n;
    Eigen::Matrix3d outer;
    outer << sxx_, sxy_, sxz_, sxy_, syy_, syz_, sxz_, syz_, szz_;
    const Eigen::Matrix3d cov = outer / n - mean * mean.transpose();
    // Eigen's closed form for 3x3: the plane's normal is the well-separated smallest eigenvalue's
    // vector, which it computes accurately, and it is much cheaper to compile and run than the
    // iterative solver. Non-finite moments give NaN eigenvalues, rejected by the test below.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    // Collinear points: the two smallest eigenvalues vanish and the normal is arbitrary.
    if (!(es.eigenvalues()(1) > 1e-12 * std::max(1.0, es.eigenvalues()(2)))) return std::nullopt;
    Eigen::Vector3d normal = es.eigenvectors().col(0).normalized();
    if (normal.z() < 0.0) normal = -normal;
    GroundPlane plane;
    plane.normal = normal.cast<float>();
    plane.offset = static_cast<float>(-normal.dot(mean + ref_));
    return plane;
  }

 private:
  Eigen::Vector3d ref_;
  double sx_ = 0, sy_ = 0, sz_ = 0;                                   // first moments
  double sxx_ = 0, sxy_ = 0, sxz_ = 0, syy_ = 0, syz_ = 0, szz_ = 0;  // second moments
  std::size_t n_ = 0;
};

/// SplitMix64: a tiny seeded generator whose sequence is the same on every platform (the
/// standard distributions are not), so RANSAC results are reproducible everywhere.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, n), n > 0 (multiply-shift; bias below 2^-32 for n < 2^32).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }

 private:
  std::uint64_t state_;
};

}  // namespace moth::detail
