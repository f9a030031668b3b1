#pragma once
/// \file
/// moth's error model (STYLE rules 15–17).
///
/// - Bad configuration or input throws `moth::InvalidArgument`, raised from a cold, out-of-line
///   helper so that the happy path stays small, with a message naming the parameter, the value and
///   the allowed range.
/// - Numerical failure is not exceptional: functions return `moth::Status` or `std::optional`.
/// - Programming errors use `MOTH_ASSERT` (see `moth/core/assert.hpp`).

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace moth {

/// Thrown for invalid configuration or input data (wrong sizes, non-finite values, out-of-range
/// parameters, malformed files). The message names what was wrong and what is allowed.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Outcome of a numerical operation that may fail without the input being wrong.
enum class Status {
  kOk,                 ///< Succeeded.
  kNotPositiveDefinite,///< A matrix that must be SPD was not (e.g. an innovation covariance).
  kInfeasible,         ///< No feasible solution exists (e.g. an assignment with all pairs gated).
  kNotFinite,          ///< A result would contain NaN or infinity; nothing was changed.
};

/// Human-readable name of a status, for messages and logs.
[[nodiscard]] constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kNotPositiveDefinite: return "not positive definite";
    case Status::kInfeasible: return "infeasible";
    case Status::kNotFinite: return "not finite";
  }
  return "unknown";
}

namespace detail {

/// Cold raise helper: keeps the throw machinery out of hot inlined code.
[[noreturn, gnu::cold, gnu::noinline]] inline void raise_invalid_argument(const std::string& what) {
  throw InvalidArgument(what);
}

/// Concatenates streamable parts into one message.
template <class... Parts>
[[nodiscard]] std::string concat(const Parts&... parts) {
  std::ostringstream os;
  os.precision(9);
  (os << ... << parts);
  return os.str();
}

}  // namespace detail

/// Throws `InvalidArgument` with the concatenation of `parts`.
template <class... Parts>
[[noreturn, gnu::cold]] void raise_invalid(const Parts&... parts) {
  detail::raise_invalid_argument(detail::concat(parts...));
}

/// Throws unless `lo <= value <= hi`; the message names `name`, `value` and the range.
template <class T>
void require_in_range(std::string_view name, const T& value, const T& lo, const T& hi) {
  if (!(value >= lo && value <= hi)) {
    raise_invalid(name, " = ", value, " is out of range; allowed [", lo, ", ", hi, "]");
  }
}

/// Throws unless `value > 0` (and finite for floating-point types).
template <class T>
void require_positive(std::string_view name, const T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!(std::isfinite(value) && value > T(0))) {
      raise_invalid(name, " = ", value, " must be finite and > 0");
    }
  } else if (!(value > T(0))) {
    raise_invalid(name, " = ", value, " must be > 0");
  }
}

/// Throws unless `value` is finite.
template <class T>
void require_finite(std::string_view name, const T& value) {
  if (!std::isfinite(value)) raise_invalid(name, " = ", value, " must be finite");
}

}  // namespace moth
