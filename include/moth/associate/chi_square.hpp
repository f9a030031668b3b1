#pragma once
/// \file
/// χ² distribution functions for Mahalanobis gating: a measurement of dimension k whose
/// squared Mahalanobis distance to a track's prediction exceeds `chi_square_quantile(k, p)`
/// falls outside the track's gate of probability p (Bar-Shalom, Li & Kirubarajan, §3.7).

#include <cmath>
#include <limits>

#include "moth/core/error.hpp"

namespace moth {

namespace detail {

/// Regularised lower incomplete gamma function P(a, x), a > 0, x >= 0: by its power series for
/// x < a + 1 and by the Lentz continued fraction of Q = 1 - P otherwise (both converge fast in
/// those regions).
[[nodiscard]] inline double regularized_gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return std::min(1.0, sum * std::exp(log_prefix));
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::max(0.0, 1.0 - std::exp(log_prefix) * h);
}

}  // namespace detail

/// Cumulative distribution of χ² with `dof` degrees of freedom at `x` (x >= 0).
[[nodiscard]] inline double chi_square_cdf(int dof, double x) {
  if (dof < 1) raise_invalid("chi_square_cdf: dof = ", dof, " must be >= 1");
  if (std::isnan(x)) raise_invalid("chi_square_cdf: x is NaN");
  return detail::regularized_gamma_p(0.5 * dof, 0.5 * std::max(0.0, x));
}

/// The `p`-quantile of χ² with `dof` degrees of freedom: the gate radius² that contains a
/// correct measurement with probability `p` (e.g. dof 2, p 0.99 → 9.21). `p` in (0, 1).
[[nodiscard]] inline double chi_square_quantile(int dof, double p) {
  if (dof < 1) raise_invalid("chi_square_quantile: dof = ", dof, " must be >= 1");
  if (!(p > 0.0 && p < 1.0)) raise_invalid("chi_square_quantile: p = ", p, " must be in (0, 1)");
  // Bracket, then bisect: the CDF is monotone, and 200 halvings reach double precision.
  double lo = 0.0, hi = std::max(1.0, 2.0 * dof);
  while (chi_square_cdf(dof, hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(dof, mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace moth
