#pragma once
/// \file
/// Time points and durations as signed 64-bit nanoseconds, the resolution sensors stamp with
/// (ROS, HoloLens research mode, KITTI). Integer time keeps ordering and equality exact, unlike
/// floating-point seconds over long recordings.

#include <compare>
#include <cstdint>
#include <ostream>

namespace moth {

/// A signed span of time in nanoseconds.
class Duration {
 public:
  constexpr Duration() noexcept = default;
  [[nodiscard]] static constexpr Duration from_ns(std::int64_t ns) noexcept { return Duration(ns); }
  /// Rounds to the nearest nanosecond.
  [[nodiscard]] static constexpr Duration from_seconds(double s) noexcept {
    return Duration(static_cast<std::int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)));
  }
  [[nodiscard]] constexpr std::int64_t ns() const noexcept { return ns_; }
  /// Length in seconds.
  [[nodiscard]] constexpr double seconds() const noexcept { return static_cast<double>(ns_) * 1e-9; }
  constexpr auto operator<=>(const Duration&) const noexcept = default;
  constexpr Duration operator+(Duration o) const noexcept { return Duration(ns_ + o.ns_); }
  constexpr Duration operator-(Duration o) const noexcept { return Duration(ns_ - o.ns_); }
  constexpr Duration operator-() const noexcept { return Duration(-ns_); }

 private:
  constexpr explicit Duration(std::int64_t ns) noexcept : ns_(ns) {}
  std::int64_t ns_ = 0;
};

/// A point in time: nanoseconds since an arbitrary, per-stream epoch.
class Timestamp {
 public:
  constexpr Timestamp() noexcept = default;
  [[nodiscard]] static constexpr Timestamp from_ns(std::int64_t ns) noexcept { return Timestamp(ns); }
  /// Rounds to the nearest nanosecond.
  [[nodiscard]] static constexpr Timestamp from_seconds(double s) noexcept {
    return Timestamp(Duration::from_seconds(s).ns());
  }
  [[nodiscard]] constexpr std::int64_t ns() const noexcept { return ns_; }
  /// Seconds since the epoch.
  [[nodiscard]] constexpr double seconds() const noexcept { return static_cast<double>(ns_) * 1e-9; }
  constexpr auto operator<=>(const Timestamp&) const noexcept = default;
  constexpr Duration operator-(Timestamp o) const noexcept { return Duration::from_ns(ns_ - o.ns_); }
  constexpr Timestamp operator+(Duration d) const noexcept { return Timestamp(ns_ + d.ns()); }
  constexpr Timestamp operator-(Duration d) const noexcept { return Timestamp(ns_ - d.ns()); }

 private:
  constexpr explicit Timestamp(std::int64_t ns) noexcept : ns_(ns) {}
  std::int64_t ns_ = 0;
};

inline std::ostream& operator<<(std::ostream& os, Duration d) { return os << d.seconds() << " s"; }
inline std::ostream& operator<<(std::ostream& os, Timestamp t) { return os << t.ns() << " ns"; }

}  // namespace moth
