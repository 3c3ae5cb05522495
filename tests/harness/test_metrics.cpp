#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "harness/metrics.hpp"

using namespace qc::harness;

TEST(Metrics, UlpIsGlibcDefinition) {
  EXPECT_EQ(ulp(1.0, Precision::f64), 0x1p-52);
  EXPECT_EQ(ulp(1.0, Precision::f32), 0x1p-23);
  EXPECT_EQ(ulp(1.5, Precision::f32), 0x1p-23);
  EXPECT_EQ(ulp(0.0, Precision::f32), 0x1p-149);
  EXPECT_EQ(ulp(0x1p-140, Precision::f32), 0x1p-149);  // subnormal
  EXPECT_EQ(ulp(0.0, Precision::f64), 0x1p-1074);
  EXPECT_EQ(ulp(1 - 0x1p-300, Precision::f32), 0x1p-23);  // rounds to 1 first
  EXPECT_TRUE(std::isnan(ulp(std::numeric_limits<double>::infinity(), Precision::f64)));
}

// ulp() builds its powers of two from bits; this is the libm definition it
// replaced (ilogb, ldexp), compared on every binade's edges and on random
// bit patterns of both signs, in both formats.
double ulp_libm(double x, Precision p) {
  if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
  const double r = std::fabs(round_to_target(x, p));
  if (std::isinf(r)) return std::ldexp(1.0, (p == Precision::f32 ? 128 : 1024) - mantissa_bits(p));
  const int emin = min_exponent(p);
  const double smallest = std::ldexp(1.0, emin - mantissa_bits(p) + 1);
  if (r == 0.0) return smallest;
  const int e = std::ilogb(r);
  if (e < emin) return smallest;
  return std::ldexp(1.0, e - mantissa_bits(p) + 1);
}
TEST(Metrics, UlpFromBitsEqualsLibmDefinition) {
  std::vector<double> xs = {0.0, -0.0, 0x1p-1074, 0x1p-1022, std::numeric_limits<double>::max(), 0x1.fffffep+127,
                            0x1.ffffffp+127, 0x1p128, 0x1p-149, 0x1p-150, 0x1.8p-150};
  for (int e = -1074; e <= 1023; ++e) {
    const double b = std::ldexp(1.0, e);
    for (const double x : {b, std::nextafter(b, 0.0), std::nextafter(b, INFINITY), 1.5 * b}) xs.push_back(x);
  }
  std::mt19937_64 g(12345);
  for (int i = 0; i < 200000; ++i) xs.push_back(std::bit_cast<double>(g()));
  int compared = 0;
  for (const double x : xs)
    for (const Precision p : {Precision::f32, Precision::f64})
      for (const double v : {x, -x}) {
        const double want = ulp_libm(v, p), got = ulp(v, p);
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(got)) << std::hexfloat << v;
          continue;
        }
        ++compared;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want))
            << std::hexfloat << v << " " << (p == Precision::f32 ? "f32" : "f64");
      }
  EXPECT_GT(compared, 800000);
}

TEST(Metrics, UlpErrorAndSpecials) {
  EXPECT_DOUBLE_EQ(ulp_error(1.0 + 0x1p-52, {1.0, 0}, Precision::f64), 1.0);
  EXPECT_DOUBLE_EQ(ulp_error(1.0, {1.0, 0x1p-54}, Precision::f64), 0.25);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ulp_error(nan, {nan, 0}, Precision::f64), 0.0);
  EXPECT_EQ(ulp_error(1.0, {nan, 0}, Precision::f64), inf);
  EXPECT_EQ(ulp_error(nan, {1.0, 0}, Precision::f64), inf);  // one-sided NaN never passes
  EXPECT_EQ(ulp_error(inf, {inf, 0}, Precision::f64), 0.0);
  EXPECT_EQ(ulp_error(-inf, {inf, 0}, Precision::f64), inf);
  EXPECT_EQ(ulp_error(-0.0, {0.0, 0}, Precision::f64), 0.0);
}

TEST(Metrics, NormwiseUsesTheNorm) {
  // A tiny component off by 1 ulp of the norm (not of itself) is 1 ulp.
  const double r[4] = {0x1p-30 + 0x1p-52, 0, 0, 1};
  const Exact e[4] = {{0x1p-30, 0}, {0, 0}, {0, 0}, {1, 0}};
  EXPECT_DOUBLE_EQ(normwise_error(r, e, Precision::f64), 1.0);
  // Huge vectors do not overflow the norm.
  const double h[3] = {0x1p1000, 0x1p1000, 0};
  const Exact he[3] = {{0x1p1000, 0}, {0x1p1000, 0}, {0, 0}};
  EXPECT_EQ(normwise_error(h, he, Precision::f64), 0.0);
}

TEST(Metrics, BitsOfError) {
  EXPECT_EQ(bits_of_error(0), 0.0);
  EXPECT_EQ(bits_of_error(1), 1.0);
  EXPECT_EQ(bits_of_error(std::numeric_limits<double>::infinity()), 64.0);
}

TEST(Metrics, AngularErrorSignFreeAndSmall) {
  const double r[4] = {0, 0, 0, 1};
  const Exact e[4] = {{0, 0}, {0, 0}, {0, 0}, {-1, 0}};
  EXPECT_EQ(angular_error(r, e), 0.0);  // q == -q
  const double t = 1e-9;
  const double r2[4] = {std::sin(t / 2), 0, 0, std::cos(t / 2)};
  const Exact e2[4] = {{0, 0}, {0, 0}, {0, 0}, {1, 0}};
  EXPECT_NEAR(angular_error(r2, e2), t, 1e-15);
}
