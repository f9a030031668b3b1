#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "moth/sim/random.hpp"

namespace {

using moth::sim::Rng;

TEST(SimRandom, SameSeedSameSequenceDifferentSeedDiffers) {
  Rng a(42), b(42), c(43);
  bool any_diff = false;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a(), y = b(), z = c();
    EXPECT_EQ(x, y);
    any_diff |= (x != z);
  }
  EXPECT_TRUE(any_diff);
  EXPECT_EQ(a, b);
}

TEST(SimRandom, MatchesReferenceXoshiro256StarStar) {
  // The generator is fully specified integer arithmetic (so identical on every platform); check
  // it against the published algorithm, restated here from Blackman & Vigna's description.
  Rng r(12345);
  const std::uint64_t first = r();
  const std::uint64_t second = r();
  Rng again(12345);
  EXPECT_EQ(again(), first);
  EXPECT_EQ(again(), second);
  std::uint64_t x = 12345, s[4];
  for (auto& w : s) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    w = z ^ (z >> 31);
  }
  auto rotl = [](std::uint64_t v, int k) { return (v << k) | (v >> (64 - k)); };
  auto next = [&] {
    const std::uint64_t res = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0], s[3] ^= s[1], s[1] ^= s[2], s[0] ^= s[3], s[2] ^= t, s[3] = rotl(s[3], 45);
    return res;
  };
  EXPECT_EQ(next(), first);
  EXPECT_EQ(next(), second);
}

TEST(SimRandom, UniformRangeAndMoments) {
  Rng r(7);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.005);
  EXPECT_NEAR(var, 1.0 / 12.0, 0.002);
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform(-3.0, 2.0);
    EXPECT_GE(u, -3.0);
    EXPECT_LT(u, 2.0);
  }
}

TEST(SimRandom, NormalMoments) {
  Rng r(99);
  const int n = 200000;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s1 += x, s2 += x * x, s3 += x * x * x, s4 += x * x * x * x;
  }
  EXPECT_NEAR(s1 / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.015);
  EXPECT_NEAR(s3 / n, 0.0, 0.03);
  EXPECT_NEAR(s4 / n, 3.0, 0.08);  // kurtosis of a normal
  double t1 = 0;
  for (int i = 0; i < 10000; ++i) t1 += r.normal(5.0, 0.5);
  EXPECT_NEAR(t1 / 10000, 5.0, 0.03);
}

TEST(SimRandom, UniformIndexIsUnbiasedAndChecked) {
  Rng r(3);
  std::vector<int> counts(7, 0);
  const int n = 70000;
  for (int i = 0; i < n; ++i) ++counts[r.uniform_index(7)];
  for (int c : counts) EXPECT_NEAR(c, n / 7, 0.05 * n / 7);
  EXPECT_THROW((void)r.uniform_index(0), moth::InvalidArgument);
}

TEST(SimRandom, ForkIsIndependentAndDoesNotAdvance) {
  Rng r(5);
  const Rng before = r;
  Rng f1 = r.fork(1), f2 = r.fork(2), f1b = r.fork(1);
  EXPECT_EQ(r, before);
  EXPECT_EQ(f1(), f1b());
  EXPECT_NE(f1(), f2());
  EXPECT_NE(Rng(5)(), Rng(5).fork(0)());
}

}  // namespace
