#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness/generators.hpp"
#include "harness/ops.hpp"

using namespace qc::harness;

TEST(Generators, Deterministic) {
  for (const auto& s : op_table)
    for (InputClass c : classes_for(s.op)) {
      Rng a = rng_for(7, s.op, c, 3, 11), b = rng_for(7, s.op, c, 3, 11);
      const Call x = generate(s.op, c, Precision::f32, a, 3), y = generate(s.op, c, Precision::f32, b, 3);
      ASSERT_EQ(x.in.n, y.in.n);
      for (int i = 0; i < x.in.n; ++i)
        if (!std::isnan(x.in[i])) {
          EXPECT_EQ(x.in[i], y.in[i]);
        }
    }
}

TEST(Generators, WidthsAndExactFloats) {
  for (const auto& s : op_table)
    for (InputClass c : classes_for(s.op))
      for (std::uint64_t k = 0; k < 50; ++k) {
        Rng r = rng_for(1, s.op, c, static_cast<int>(k % 24), k);
        const Call call = generate(s.op, c, Precision::f32, r, static_cast<int>(k % 24));
        ASSERT_EQ(call.in.n, input_width(s)) << s.name << " " << class_name(c);
        for (int i = 0; i < call.in.n; ++i)
          if (!std::isnan(call.in[i])) {
            EXPECT_EQ(call.in[i], double(float(call.in[i]))) << s.name << " " << class_name(c);
          }
        if (c != InputClass::adversarial) {
          for (int i = 0; i < call.in.n; ++i) {
            EXPECT_TRUE(std::isfinite(call.in[i])) << s.name << " " << class_name(c);
          }
        }
      }
}

TEST(Generators, ApplicabilityIsSensible) {
  EXPECT_TRUE(applies(Op::from_euler, InputClass::gimbal));
  EXPECT_FALSE(applies(Op::mul, InputClass::gimbal));
  EXPECT_TRUE(applies(Op::from_two_vectors, InputClass::antiparallel));
  EXPECT_FALSE(applies(Op::slerp, InputClass::antiparallel));
  EXPECT_TRUE(applies(Op::from_matrix, InputClass::branch_tie));
  EXPECT_TRUE(applies(Op::normalize, InputClass::scaled));
  EXPECT_FALSE(applies(Op::rotate, InputClass::scaled));
  for (const auto& s : op_table) EXPECT_TRUE(applies(s.op, InputClass::adversarial));
}

TEST(Generators, FeaturesMatchClasses) {
  for (std::uint64_t k = 0; k < 200; ++k) {
    Rng r = rng_for(3, Op::from_matrix, InputClass::near_half_turn, 0, k);
    const double a = feature(generate(Op::from_matrix, InputClass::near_half_turn, Precision::f64, r));
    EXPECT_GE(a, std::numbers::pi - 0x1p-5 - 1e-9);
    Rng g = rng_for(3, Op::from_euler, InputClass::gimbal, int(k % 24), k);
    const double gd = feature(generate(Op::from_euler, InputClass::gimbal, Precision::f64, g, int(k % 24)));
    EXPECT_LE(gd, 0x1p-5 + 1e-9);
    Rng n = rng_for(3, Op::normalize, InputClass::near_identity, 0, k);
    const double ni = feature(generate(Op::normalize, InputClass::near_identity, Precision::f64, n));
    EXPECT_LE(ni, 0x1p-5 + 1e-9);
    Rng h = rng_for(3, Op::to_matrix, InputClass::half_turn, 0, k);
    EXPECT_NEAR(feature(generate(Op::to_matrix, InputClass::half_turn, Precision::f64, h)), std::numbers::pi, 1e-7);
  }
}
