#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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
