#pragma once
/// \file
/// Cholesky factorisation `A = L Lᵀ` of small fixed-size SPD matrices, with solves and the log
/// determinant (internal). Filters factor innovation covariances (2–7) and state covariances
/// (4–10) at every step; Eigen's `LLT` instantiates its blocked dynamic-size path even for fixed
/// sizes, which made every filter translation unit cost seconds of compile time per matrix size.
/// This plain loop version compiles in a fraction of that and is at least as fast at these sizes.

#include <Eigen/Core>
#include <cmath>

namespace moth::detail {

/// `A = L Lᵀ` for a symmetric `N x N` matrix; only the lower triangle of `A` is read.
template <int N>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;

  /// Factors `A`; `ok()` is false when `A` is not (numerically) positive definite or not finite.
  explicit SmallCholesky(const Matrix& A) : L_(Matrix::Zero()) {
    for (int j = 0; j < N; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > 0.0) || !std::isfinite(d)) {
        ok_ = false;
        return;
      }
      const double ljj = std::sqrt(d);
      L_(j, j) = ljj;
      for (int i = j + 1; i < N; ++i) {
        double s = A(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s / ljj;
      }
    }
    ok_ = true;
  }

  /// True when the factorisation succeeded.
  [[nodiscard]] bool ok() const noexcept { return ok_; }
  /// The lower-triangular factor (zero above the diagonal).
  [[nodiscard]] const Matrix& matrix_l() const noexcept { return L_; }

  /// `L⁻¹ B` (forward substitution), column by column.
  template <int K>
  [[nodiscard]] Eigen::Matrix<double, N, K> solve_lower(const Eigen::Matrix<double, N, K>& B) const {
    Eigen::Matrix<double, N, K> X = B;
    for (int c = 0; c < K; ++c) {
      for (int i = 0; i < N; ++i) {
        double s = X(i, c);
        for (int k = 0; k < i; ++k) s -= L_(i, k) * X(k, c);
        X(i, c) = s / L_(i, i);
      }
    }
    return X;
  }

  /// `A⁻¹ B` (forward then backward substitution).
  template <int K>
  [[nodiscard]] Eigen::Matrix<double, N, K> solve(const Eigen::Matrix<double, N, K>& B) const {
    Eigen::Matrix<double, N, K> X = solve_lower(B);
    for (int c = 0; c < K; ++c) {
      for (int i = N - 1; i >= 0; --i) {
        double s = X(i, c);
        for (int k = i + 1; k < N; ++k) s -= L_(k, i) * X(k, c);
        X(i, c) = s / L_(i, i);
      }
    }
    return X;
  }

  /// `log det A = 2 Σ log Lᵢᵢ`.
  [[nodiscard]] double log_determinant() const {
    double s = 0.0;
    for (int i = 0; i < N; ++i) s += std::log(L_(i, i));
    return 2.0 * s;
  }

 private:
  Matrix L_;
  bool ok_ = false;
};

}  // namespace moth::detail
