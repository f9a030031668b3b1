#pragma once
/// \file
/// Input checks and small numerical helpers shared by moth's filters (internal).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include "moth/core/error.hpp"
#include "moth/core/timestamp.hpp"
#include "moth/filter/impl/small_cholesky.hpp"

namespace moth::detail {

/// Throws `InvalidArgument` naming `what` and the first non-finite coefficient of `m`.
template <class Derived>
void require_all_finite(std::string_view what, const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (!std::isfinite(m(r, c))) {
        if (m.cols() == 1) {
          raise_invalid(what, "(", r, ") = ", m(r, c), " must be finite");
        } else {
          raise_invalid(what, "(", r, ", ", c, ") = ", m(r, c), " must be finite");
        }
      }
    }
  }
}

/// Throws `InvalidArgument` unless square `m` is symmetric to a relative tolerance of 1e-9.
template <class Derived>
void require_symmetric(std::string_view what, const Eigen::MatrixBase<Derived>& m) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = c + 1; r < m.rows(); ++r) {
      if (!(std::abs(m(r, c) - m(c, r)) <= 1e-9 * scale)) {
        raise_invalid(what, " must be symmetric; (", r, ", ", c, ") = ", m(r, c), " but (", c,
                      ", ", r, ") = ", m(c, r));
      }
    }
  }
}

/// Throws `InvalidArgument` unless `t >= stamp`: filters never run backwards in time.
inline void require_not_earlier(std::string_view what, Timestamp t, Timestamp stamp) {
  if (t < stamp) {
    raise_invalid(what, ": t = ", t, " is earlier than the filter's time ", stamp,
                  "; allowed t >= ", stamp, " (filters do not predict backwards)");
  }
}

/// `a b` evaluated coefficient by coefficient into a fixed-size matrix. Filter matrices are small
/// (<= 10): Eigen's default product switches to its blocked GEMM kernels above 20 summed
/// dimensions, which is slower at these sizes and very expensive to compile.
template <class A, class B>
[[nodiscard]] Eigen::Matrix<double, A::RowsAtCompileTime, B::ColsAtCompileTime> mul(
    const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.lazyProduct(b);
}

/// `a b aᵀ`, the congruence every covariance propagation needs.
template <class A, class B>
[[nodiscard]] Eigen::Matrix<double, A::RowsAtCompileTime, A::RowsAtCompileTime> congruence(
    const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  const Eigen::Matrix<double, A::RowsAtCompileTime, B::ColsAtCompileTime> ab = a.lazyProduct(b);
  return ab.lazyProduct(a.transpose());
}

/// `0.5 (P + Pᵀ)`: exactly symmetric afterwards (floating-point addition commutes).
template <class Matrix>
void symmetrize(Matrix& P) {
  const Matrix S = 0.5 * (P + P.transpose());
  P = S;
}

/// Squared Mahalanobis distance `yᵀ S⁻¹ y` from the Cholesky factor of S.
template <int M>
[[nodiscard]] double mahalanobis_from_cholesky(const SmallCholesky<M>& chol,
                                               const Eigen::Matrix<double, M, 1>& y) {
  return chol.solve_lower(y).squaredNorm();
}

/// Gaussian log-density `-(d² + log det S + m log 2π) / 2` from the Cholesky factor of S.
template <int M>
[[nodiscard]] double log_likelihood_from_cholesky(const SmallCholesky<M>& chol,
                                                  const Eigen::Matrix<double, M, 1>& y) {
  const double d2 = mahalanobis_from_cholesky(chol, y);
  return -0.5 * (d2 + chol.log_determinant() +
                 static_cast<double>(M) * std::log(2.0 * std::numbers::pi));
}

}  // namespace moth::detail
