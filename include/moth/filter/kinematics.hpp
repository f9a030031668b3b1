#pragma once
/// \file
/// Transition and process-noise matrices of the kinematic chain models (constant velocity,
/// constant acceleration) in closed form, for any number of axes and any time step.
///
/// State layout ("block" layout, as in the UAV study's eq. (5)): for `Dim` axes and `Order`
/// derivatives the state is `[p(Dim); v(Dim); a(Dim) ...]`, i.e. entry `j * Dim + i` is the
/// `j`-th time derivative of axis `i`.
///
/// Process noise is the continuous white-noise model on the highest derivative, discretised
/// exactly (Bar-Shalom, Li & Kirubarajan, "Estimation with Applications to Tracking and
/// Navigation", §6.2): with spectral density `q`, per axis
/// `Q_jl = q · dt^(m_j + m_l + 1) / ((m_j + m_l + 1) · m_j! · m_l!)`, `m_j = Order - 1 - j`.
/// For constant velocity this is `q·[[dt³/3, dt²/2], [dt²/2, dt]]`. Because the model is the
/// exact discretisation of a continuous one, `Q(dt1 + dt2) = F(dt2) Q(dt1) F(dt2)ᵀ + Q(dt2)`.

#include <Eigen/Core>

namespace moth {

namespace detail {

/// n! for the small n used by kinematic chains.
[[nodiscard]] constexpr double factorial(int n) noexcept {
  double f = 1.0;
  for (int k = 2; k <= n; ++k) f *= static_cast<double>(k);
  return f;
}

/// dt^n for small non-negative n (exact repeated multiplication, no std::pow).
[[nodiscard]] constexpr double power(double dt, int n) noexcept {
  double r = 1.0;
  for (int k = 0; k < n; ++k) r *= dt;
  return r;
}

}  // namespace detail

/// Transition matrix `F(dt)` of a kinematic chain with `Dim` axes and `Order` derivatives
/// (`Order = 2`: constant velocity, `3`: constant acceleration). `dt` in seconds, any sign.
template <int Dim, int Order>
[[nodiscard]] Eigen::Matrix<double, Dim * Order, Dim * Order> kinematic_transition(double dt) {
  static_assert(Dim >= 1 && Order >= 1, "kinematic_transition: Dim and Order must be >= 1");
  Eigen::Matrix<double, Dim * Order, Dim * Order> F =
      Eigen::Matrix<double, Dim * Order, Dim * Order>::Zero();
  for (int j = 0; j < Order; ++j) {
    for (int l = j; l < Order; ++l) {
      const double c = detail::power(dt, l - j) / detail::factorial(l - j);
      for (int i = 0; i < Dim; ++i) F(j * Dim + i, l * Dim + i) = c;
    }
  }
  return F;
}

/// Exact discrete process noise `Q(dt)` of a kinematic chain driven by continuous white noise on
/// its highest derivative, with per-axis spectral densities `psd` (for constant velocity:
/// acceleration PSD in m²/s³; for constant acceleration: jerk PSD in m²/s⁵). `dt >= 0` seconds.
template <int Dim, int Order>
[[nodiscard]] Eigen::Matrix<double, Dim * Order, Dim * Order> kinematic_process_noise(
    double dt, const Eigen::Matrix<double, Dim, 1>& psd) {
  static_assert(Dim >= 1 && Order >= 1, "kinematic_process_noise: Dim and Order must be >= 1");
  Eigen::Matrix<double, Dim * Order, Dim * Order> Q =
      Eigen::Matrix<double, Dim * Order, Dim * Order>::Zero();
  for (int j = 0; j < Order; ++j) {
    for (int l = 0; l < Order; ++l) {
      const int mj = Order - 1 - j;
      const int ml = Order - 1 - l;
      const int e = mj + ml + 1;
      const double c = detail::power(dt, e) /
                       (static_cast<double>(e) * detail::factorial(mj) * detail::factorial(ml));
      for (int i = 0; i < Dim; ++i) Q(j * Dim + i, l * Dim + i) = psd(i) * c;
    }
  }
  return Q;
}

}  // namespace moth
