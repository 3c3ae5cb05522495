// Bad-input contract: any NaN or +-Inf in any input -> every output component NaN.
#include "test_common.hpp"

#include <cfenv>
#include <cstdio>
#include <cmath>
#include <limits>

using namespace qct;

template <class T>
class Contract : public ::testing::Test {};
TYPED_TEST_SUITE(Contract, Types);

TYPED_TEST(Contract, NonFiniteInputsGiveAllNaN) {
  using T = TypeParam;
  const T bad[] = {std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity(),
                   -std::numeric_limits<T>::infinity()};
  const qc::Quat<T> good{T(0.5), T(0.5), T(0.5), T(0.5)};
  const qc::Vec3<T> gv{1, 2, 3};
  for (T b : bad) {
    for (int i = 0; i < 4; ++i) {
      qc::Quat<T> q = good;
      (i == 0 ? q.x : i == 1 ? q.y : i == 2 ? q.z : q.w) = b;
      EXPECT_TRUE(all_nan(qc::mul(q, good)));
      EXPECT_TRUE(all_nan(qc::mul(good, q)));
      EXPECT_TRUE(all_nan(qc::conjugate(q)));
      EXPECT_TRUE(all_nan(qc::inverse(q)));
      EXPECT_TRUE(std::isnan(qc::norm(q)));
      EXPECT_TRUE(all_nan(qc::normalize(q)));
      EXPECT_TRUE(std::isnan(qc::dot(q, good)));
      EXPECT_TRUE(std::isnan(qc::dot(good, q)));
      EXPECT_TRUE(all_nan(qc::rotate(q, gv)));
      EXPECT_TRUE(all_nan(qc::to_matrix(q)));
      EXPECT_TRUE(all_nan(qc::to_matrix4(q)));
      const auto aa = qc::to_axis_angle(q);
      EXPECT_TRUE(all_nan(aa.axis));
      EXPECT_TRUE(std::isnan(aa.angle));
      for (int o = 0; o < qc::euler_order_count; ++o) EXPECT_TRUE(all_nan(qc::to_euler(q, qc::euler_order(o))));
      EXPECT_TRUE(all_nan(qc::nlerp(q, good, T(0.5))));
      EXPECT_TRUE(all_nan(qc::nlerp(good, q, T(0.5))));
      EXPECT_TRUE(all_nan(qc::slerp(q, good, T(0.5))));
      EXPECT_TRUE(all_nan(qc::slerp(good, q, T(0.5))));
      EXPECT_TRUE(all_nan(qc::forward(q)));
      EXPECT_TRUE(all_nan(qc::up(q)));
      EXPECT_TRUE(all_nan(qc::right(q)));
    }
    for (int i = 0; i < 3; ++i) {
      qc::Vec3<T> v = gv;
      (i == 0 ? v.x : i == 1 ? v.y : v.z) = b;
      EXPECT_TRUE(all_nan(qc::rotate(good, v)));
      EXPECT_TRUE(all_nan(qc::from_axis_angle(v, T(1))));
      EXPECT_TRUE(all_nan(qc::from_two_vectors(v, gv)));
      EXPECT_TRUE(all_nan(qc::from_two_vectors(gv, v)));
      EXPECT_TRUE(all_nan(qc::from_two_vectors(v, qc::Vec3<T>{})));  // NaN wins over zero
      EXPECT_TRUE(all_nan(qc::look_rotation(v, gv)));
      EXPECT_TRUE(all_nan(qc::look_rotation(gv, v)));
      EXPECT_TRUE(all_nan(qc::look_rotation(qc::Vec3<T>{}, v)));
      for (int o = 0; o < qc::euler_order_count; ++o) {
        EXPECT_TRUE(all_nan(qc::from_euler(v, qc::euler_order(o))));
        EXPECT_TRUE(all_nan(qc::euler_to_matrix(v, qc::euler_order(o))));
      }
    }
    EXPECT_TRUE(all_nan(qc::from_axis_angle(gv, b)));
    EXPECT_TRUE(all_nan(qc::from_axis_angle(qc::Vec3<T>{}, b)));
    EXPECT_TRUE(all_nan(qc::nlerp(good, good, b)));
    EXPECT_TRUE(all_nan(qc::slerp(good, good, b)));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        auto m = qc::Mat3<T>::identity();
        m(r, c) = b;
        EXPECT_TRUE(all_nan(qc::from_matrix(m)));
      }
  }
}

TYPED_TEST(Contract, ZeroQuaternion) {
  using T = TypeParam;
  const qc::Quat<T> z{};
  EXPECT_EQ(qc::normalize(z), qc::Quat<T>::identity());
  EXPECT_TRUE(all_nan(qc::inverse(z)));
  EXPECT_EQ(qc::norm(z), T(0));
  const auto aa = qc::to_axis_angle(z);
  EXPECT_EQ(aa.axis, (qc::Vec3<T>{1, 0, 0}));
  EXPECT_EQ(aa.angle, T(0));
  EXPECT_EQ(qc::to_matrix(z), qc::Mat3<T>::identity());
  EXPECT_EQ(qc::rotate(z, qc::Vec3<T>{1, 2, 3}), (qc::Vec3<T>{1, 2, 3}));
  EXPECT_EQ(qc::forward(z), (qc::Vec3<T>{0, 0, 1}));
  EXPECT_EQ(qc::nlerp(z, z, T(0.5)), qc::Quat<T>::identity());
  // Signed zeros: -0 components are still the zero quaternion.
  EXPECT_EQ(qc::normalize(qc::Quat<T>{T(-0.0), 0, T(-0.0), 0}), qc::Quat<T>::identity());
}

TYPED_TEST(Contract, ExtremeMagnitudesStayFinite) {
  using T = TypeParam;
  const T big = std::is_same_v<T, float> ? T(1e38f) : T(1e308);
  const T small = std::is_same_v<T, float> ? T(1e-44f) : T(1e-320);
  for (T c : {big, small}) {
    const qc::Quat<T> q{c, 0, 0, c};
    const T n = qc::norm(q);
    ASSERT_TRUE(std::isfinite(n) && n > T(0)) << c;
    const LD e = LD(c) * std::sqrt(2.0L);
    EXPECT_LE(std::abs(LD(n) - e) / ulp_of<T>(e), 1.0L) << c;
    EXPECT_LE(qerr(qc::normalize(q), QL{std::sqrt(0.5L), 0, 0, std::sqrt(0.5L)}), 1.0L) << c;
    const auto aa = qc::to_axis_angle(q);
    EXPECT_EQ(aa.axis, (qc::Vec3<T>{1, 0, 0}));
    EXPECT_LE(std::abs(LD(aa.angle) - pi_l() / 2), LD(std::numeric_limits<T>::epsilon()));
    const auto m = qc::to_matrix(q);
    EXPECT_NEAR(m(2, 1), T(1), 2 * std::numeric_limits<T>::epsilon());
  }
}

// detail::finite on doubles (the check of the double ops' scalar paths
// and of finite(Quat/Vec3/Mat3)): true exactly when every argument is
// finite, and no flag on any argument -- +-Inf, quiet NaN, +-DBL_MAX
// beside them. Called out of line on inputs the compiler cannot see
// through, so that no part of it moves across the flag tests. The x - x
// form fails it, by FE_INVALID on an Inf (18 of 108 calls, GCC and
// clang-14 builds). Its clang-14 FE_OVERFLOW beside DBL_MAX (a vectorised
// tree adding a raw entry to itself, inlined into from_matrix) does not
// show here, where clang vectorises the calls differently (0 of 108): that
// one fails subjects.Flags.QuietNaNRaisesNoFlagInAnyQcEntry, in a clang
// build (CI builds the tests with GCC).
// Bit 0: finite(m) of x[0..8]; bit 1: finite(q, p) of x[0..7]; bit 2:
// finite(q) of x[0..3].
[[gnu::noinline]] int finite_of(const double* x) {
  qc::Mat3<double> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = x[3 * r + c];
  const qc::Quat<double> q{x[0], x[1], x[2], x[3]}, p{x[4], x[5], x[6], x[7]};
  return int(qc::detail::finite(m)) | int(qc::detail::finite(q, p)) << 1 | int(qc::detail::finite(q)) << 2;
}
TEST(Contract, DoubleFinitenessCheckIsExactAndRaisesNoFlag) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN(),
               big = std::numeric_limits<double>::max(), tiny = std::numeric_limits<double>::denorm_min();
  const double values[] = {0.0, -0.0, tiny, -tiny, 1.0, -0x1.fffffffffffffp-1, big, -big, inf, -inf, nan, -nan};
  long wrong = 0, raised = 0, overflowed = 0, checks = 0;
  for (const double a : values)
    for (int slot = 0; slot < 9; ++slot) {
      // a in one slot of nine, +-DBL_MAX in the others (alternating).
      volatile double x[9];
      for (int k = 0; k < 9; ++k) x[k] = k == slot ? a : (k % 2 ? -big : big);
      double y[9];
      for (int k = 0; k < 9; ++k) y[k] = x[k];
      std::feclearexcept(FE_ALL_EXCEPT);
      const int f = finite_of(y);
      raised += std::fetestexcept(FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO) != 0;
      overflowed += std::fetestexcept(FE_OVERFLOW) != 0;
      const bool fin = std::isfinite(a);
      wrong += f != (int(fin) | int(fin || slot == 8) << 1 | int(fin || slot >= 4) << 2);
      ++checks;
    }
  std::printf("finite on doubles: %ld calls, %ld wrong, %ld raised a flag (%ld FE_OVERFLOW)\n", checks, wrong, raised,
              overflowed);
  EXPECT_EQ(checks, 12 * 9);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(raised, 0);
}

// The float ops' finiteness check (qc/simd.hpp finite_ps) compares the
// magnitude's bits as integers, so it raises no flag on an Inf (the x - x
// form raised FE_INVALID); the ops that do nothing else with a non-finite
// input -- conjugate, norm, normalize, inverse, dot -- raise nothing either.
// (Others may still: column_ps's products meet Inf times 0.)
TEST(Contract, FloatFinitenessCheckRaisesNoFlagOnInf) {
#if defined(__SSE2__)
  const float inf = std::numeric_limits<float>::infinity();
  const qc::Quat<float> good{0.5f, 0.5f, 0.5f, 0.5f};
  long raised = 0, checks = 0;
  for (float b : {inf, -inf}) {
    for (int i = 0; i < 4; ++i) {
      qc::Quat<float> q = good;
      (i == 0 ? q.x : i == 1 ? q.y : i == 2 ? q.z : q.w) = b;
      std::feclearexcept(FE_ALL_EXCEPT);
      const bool all = all_nan(qc::conjugate(q)) && std::isnan(qc::norm(q)) && all_nan(qc::normalize(q)) &&
                       all_nan(qc::inverse(q)) && std::isnan(qc::dot(q, good)) && std::isnan(qc::dot(good, q));
      EXPECT_TRUE(all);
      raised += std::fetestexcept(FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO) != 0;
      ++checks;
    }
  }
  EXPECT_EQ(checks, 8);
  EXPECT_EQ(raised, 0);
#else
  GTEST_SKIP() << "without SSE2 the scalar x - x check runs (FE_INVALID on an Inf)";
#endif
}
