#pragma once
/// \file
/// Deterministic random numbers for the simulator. Same seed → the same sequence on every
/// platform and standard library: the generator is xoshiro256** (Blackman & Vigna) seeded through
/// splitmix64, and every distribution is written here (Box–Muller for normals) instead of using
/// `std::normal_distribution` or `std::uniform_real_distribution`, whose outputs are
/// implementation-defined. The only platform dependence left is the last-ulp accuracy of
/// `std::log`, `std::sqrt` and `std::cos` in the normal sampler (IEEE sqrt is exact; glibc's log
/// and cos are correctly rounded in practice).

#include <cmath>
#include <cstdint>
#include <limits>

#include "moth/core/error.hpp"

namespace moth::sim {

/// A seeded pseudo-random generator with the distributions the simulator needs.
/// Satisfies `std::uniform_random_bit_generator`. Copying an `Rng` copies its state.
class Rng {
 public:
  using result_type = std::uint64_t;

  /// Seeds the four state words from `seed` through splitmix64 (any seed is valid, 0 included).
  explicit Rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  /// Restarts the sequence from `seed`.
  void reseed(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& s : s_) s = splitmix64(x);
    has_spare_ = false;
  }

  /// An independent generator for sub-stream `stream` (e.g. one per actor), derived from this
  /// generator's seed material without advancing it.
  [[nodiscard]] Rng fork(std::uint64_t stream) const noexcept {
    std::uint64_t x = s_[0] ^ (s_[3] << 1) ^ (stream * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
    return Rng(splitmix64(x));
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }

  /// The next 64 random bits (xoshiro256**).
  result_type operator()() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 random bits.
  [[nodiscard]] double uniform() noexcept {
    return static_cast<double>((*this)() >> 11) * 0x1.0p-53;
  }
  /// Uniform in [lo, hi).
  [[nodiscard]] double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n); `n` must be > 0 (throws `InvalidArgument` otherwise).
  /// Rejection of the low `2^64 mod n` values keeps it unbiased and portable.
  [[nodiscard]] std::uint64_t uniform_index(std::uint64_t n) {
    if (n == 0) raise_invalid("Rng::uniform_index: n = 0 must be > 0");
    const std::uint64_t threshold = (0 - n) % n;
    for (;;) {
      const std::uint64_t x = (*this)();
      if (x >= threshold) return x % n;
    }
  }
  /// True with probability `p` (clamped to [0, 1]).
  [[nodiscard]] bool bernoulli(double p) noexcept { return uniform() < p; }
  /// Standard normal N(0, 1) by the Box–Muller transform (pairs; the second value is cached).
  [[nodiscard]] double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    constexpr double kTwoPi = 6.283185307179586476925;
    const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return r * std::cos(kTwoPi * u2);
  }
  /// Normal with mean `mean` and standard deviation `sigma` (sigma ≥ 0).
  [[nodiscard]] double normal(double mean, double sigma) noexcept { return mean + sigma * normal(); }

  /// Equal when the two generators will produce the same future sequence.
  friend bool operator==(const Rng& a, const Rng& b) noexcept {
    return a.s_[0] == b.s_[0] && a.s_[1] == b.s_[1] && a.s_[2] == b.s_[2] && a.s_[3] == b.s_[3] &&
           a.has_spare_ == b.has_spare_ && (!a.has_spare_ || a.spare_ == b.spare_);
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  static constexpr std::uint64_t splitmix64(std::uint64_t& x) noexcept {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace moth::sim
