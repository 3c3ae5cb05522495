#include "test_common.hpp"

#include <cstring>
#include <functional>

using namespace qct;

template <class T>
class Algebra : public ::testing::Test {};
TYPED_TEST_SUITE(Algebra, Types);

TYPED_TEST(Algebra, BasisProducts) {
  using T = TypeParam;
  const qc::Quat<T> i{1, 0, 0, 0}, j{0, 1, 0, 0}, k{0, 0, 1, 0}, one = qc::Quat<T>::identity();
  EXPECT_EQ(qc::mul(i, j), k);
  EXPECT_EQ(qc::mul(j, k), i);
  EXPECT_EQ(qc::mul(k, i), j);
  EXPECT_EQ(qc::mul(j, i), (qc::Quat<T>{0, 0, -1, 0}));
  EXPECT_EQ(qc::mul(i, i), (qc::Quat<T>{0, 0, 0, -1}));
  EXPECT_EQ(qc::mul(one, i), i);
  EXPECT_EQ(qc::mul(i, one), i);
}

TYPED_TEST(Algebra, MulMatchesWideReference) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 2000; ++n) {
    const auto p = rng.quat<T>(), q = rng.quat<T>();
    EXPECT_LE(qerr(qc::mul(p, q), qmul(ld(p), ld(q))), 1.0L);
  }
}

TYPED_TEST(Algebra, MulComposesRotations) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 200; ++n) {
    const auto p = rng.quat<T>(), q = rng.quat<T>();
    const auto v = rng.vec<T>();
    // rotate(p*q, v) == rotate(p, rotate(q, v)): "q, then p".
    const auto a = qc::rotate(qc::mul(p, q), v), b = qc::rotate(p, qc::rotate(q, v));
    const T tol = 8 * std::numeric_limits<T>::epsilon();
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
  }
}

TYPED_TEST(Algebra, ConjugateInverseDot) {
  using T = TypeParam;
  const qc::Quat<T> q{1, 2, 3, 4};
  EXPECT_EQ(qc::conjugate(q), (qc::Quat<T>{-1, -2, -3, 4}));
  EXPECT_EQ(qc::dot(q, q), T(30));
  const qc::Quat<T> two{0, 2, 0, 0};
  EXPECT_EQ(qc::inverse(two), (qc::Quat<T>{0, T(-0.5), 0, 0}));
  Rng rng;
  for (int n = 0; n < 500; ++n) {
    qc::Quat<T> r = rng.quat<T>();
    r = {r.x * T(3), r.y * T(3), r.z * T(3), r.w * T(3)};
    const QL e = ld(r);
    const LD n2 = e.x * e.x + e.y * e.y + e.z * e.z + e.w * e.w;
    EXPECT_LE(qerr(qc::inverse(r), QL{-e.x / n2, -e.y / n2, -e.z / n2, e.w / n2}), 1.0L);
    const auto one = qc::mul(qc::inverse(r), r);
    EXPECT_NEAR(one.w, T(1), 4 * std::numeric_limits<T>::epsilon());
    EXPECT_NEAR(one.x, T(0), 4 * std::numeric_limits<T>::epsilon());
  }
}

TYPED_TEST(Algebra, NormNormalizeAccurate) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 1000; ++n) {
    const auto q = rng.quat<T>();
    const qc::Quat<T> s{q.x * T(7), q.y * T(7), q.z * T(7), q.w * T(7)};
    const QL e = ld(s);
    const LD nn = std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z + e.w * e.w);
    EXPECT_LE(std::abs(LD(qc::norm(s)) - nn) / ulp_of<T>(nn), 0.51L);
    EXPECT_LE(qerr(qc::normalize(s), QL{e.x / nn, e.y / nn, e.z / nn, e.w / nn}), 1.0L);
  }
}

template <class T>
void check_extreme(T c) {
  // All four components c: |q| = 2c exactly, normalize = 0.5 each.
  const qc::Quat<T> q{c, c, c, c};
  if (LD(c) <= LD(std::numeric_limits<T>::max()) / 2) {  // else |q| = 2c overflows T
    const T n = qc::norm(q);
    ASSERT_TRUE(std::isfinite(n));
    EXPECT_LE(std::abs(LD(n) - 2 * LD(c)) / ulp_of<T>(2 * LD(c)), 1.0L) << c;
  }
  EXPECT_EQ(qc::normalize(q), (qc::Quat<T>{T(0.5), T(0.5), T(0.5), T(0.5)})) << c;
  // Mixed magnitudes: (c, -c/2, 0, c/4) -> |q| = c * sqrt(21)/4.
  const qc::Quat<T> m{c, -c / 2, 0, c / 4};
  const LD e = LD(c) * std::sqrt(21.0L) / 4;
  EXPECT_LE(std::abs(LD(qc::norm(m)) - e) / ulp_of<T>(e), c < 1 ? 2.0L : 1.0L) << c;  // c/2, c/4 may round when subnormal
  const auto u = qc::normalize(m);
  // Subnormal inputs are themselves inexact (c/2, c/4 may round), so measure
  // against the exact values of the actual inputs.
  const QL e4 = ld(m);
  const LD en = std::sqrt(e4.x * e4.x + e4.y * e4.y + e4.z * e4.z + e4.w * e4.w);
  EXPECT_LE(qerr(u, QL{e4.x / en, e4.y / en, e4.z / en, e4.w / en}), 1.0L) << c;
}

TYPED_TEST(Algebra, NormNoOverflowUnderflow) {
  using T = TypeParam;
  if constexpr (std::is_same_v<T, float>) {
    check_extreme<T>(1e38f);
    check_extreme<T>(std::numeric_limits<T>::max() / 2);
    check_extreme<T>(1e-44f);
    check_extreme<T>(1e-30f);
  } else {
    check_extreme<T>(1e308);
    check_extreme<T>(std::numeric_limits<T>::max() / 2);
    check_extreme<T>(1e-320);
    check_extreme<T>(1e-300);
  }
  // The inverse of a huge quaternion is tiny but finite and correct.
  const T big = std::is_same_v<T, float> ? T(1e38f) : T(1e308);
  const auto inv = qc::inverse(qc::Quat<T>{0, 0, 0, big});
  EXPECT_LE(std::abs(LD(inv.w) - 1 / LD(big)) / ulp_of<T>(1 / LD(big)), 1.0L);
}

TYPED_TEST(Algebra, ZeroQuaternion) {
  using T = TypeParam;
  const qc::Quat<T> z{};
  EXPECT_EQ(qc::norm(z), T(0));
  EXPECT_EQ(qc::normalize(z), qc::Quat<T>::identity());
  EXPECT_TRUE(all_nan(qc::inverse(z)));
}

// dot under cancellation (fuzz findings algebra/crash-e608d362, algebra/dot-qc-double-
// cancellation-d13a88b0): correctly rounded, also when the result is tiny.
TEST(AlgebraDot, CancellationFindings) {
  const qc::Quat<float> pf{0x1.279a74p-1f, 0x1.279a74p-1f, 0x1.279a74p-1f, 0x0p+0f};
  const qc::Quat<float> qf{0x1.6a09e6p-1f, 0x1.210a3p-127f, -0x1.6a09e6p-1f, -0x1.84082p-129f};
  EXPECT_EQ(qc::dot(pf, qf), 0x1.4dc12p-128f);
  const qc::Quat<double> pd{0x1.1fb54442d183ap-877, 0x1.3cd3a3f13004p-14, 0x0.000003f12cd3ap-1022,
                            -0x1.3cd3abf13cd3ap-14};
  const qc::Quat<double> qd{-0x1.fafafaf13cd3ap-261, -0x1.fafafafafafafp-261, -0x1.fafafafafafafp-261,
                            -0x1.fafafafafafafp-261};
  EXPECT_EQ(qc::dot(pd, qd), 0x1.fafe26d92d2d2p-296);
  // Exact cancellation down to a subnormal: (1 + 2^-52)(1 - 2^-52) - 1 + tiny = -2^-104 + tiny.
  const double e = 0x1p-52;
  EXPECT_EQ(qc::dot(qc::Quat<double>{1 + e, 1, 0x1p-1074, 0}, qc::Quat<double>{1 - e, -1, 1, 0}),
            -0x1p-104 + 0x1p-1074);
}

// dot whose exact value lies just inside a subnormal rounding midpoint, by less
// than the wide type resolves (fuzz finding algebra/dot-qc-float-subnormal-
// midpoint-4e6e92b9): rounding the wide sum to T would round twice and land on
// the even neighbour; detail::round_exact_sum decides from the exact expansion.
TEST(AlgebraDot, SubnormalMidpointCorrectlyRounded) {
  // float: -0x1.fep-143 (a midpoint of float subnormals) + 2^-63 * 2^-134 (lost in double).
  EXPECT_EQ(qc::dot(qc::Quat<float>{0x1.0004p-63f, 0, 0, -0x1.fep-142f}, qc::Quat<float>{0x1.00fep-134f, 0.5f, 0, 0.5f}),
            -0x1.fcp-143f);
  // double: -(2^-1060 - 2^-1075) (a midpoint of double subnormals) + 2^-1130
  // (below long double's resolution there): toward zero, to the odd neighbour.
  const double w = -(1 - 0x1p-15) * 0x1p-1059;
  EXPECT_EQ(qc::dot(qc::Quat<double>{0x1p-565, 0, 0, w}, qc::Quat<double>{0x1p-565, 0, 0, 0.5}), -(0x1p-1060 - 0x1p-1074));
  EXPECT_EQ(qc::dot(qc::Quat<double>{-0x1p-565, 0, 0, w}, qc::Quat<double>{0x1p-565, 0, 0, 0.5}), -0x1p-1060);
  // An exact tie goes to even.
  EXPECT_EQ(qc::dot(qc::Quat<double>{0, 0, 0, w}, qc::Quat<double>{0, 0, 0, 0.5}), -0x1p-1060);
}

// Just below the overflow threshold max + ulp(max)/2 the wide sum rounds to
// Inf; the exact sum says max (review finding on round_exact_sum).
TEST(AlgebraDot, JustBelowOverflowThreshold) {
  // float: 18631 * 1801 * 2^103 - 2^-10 = 2^128 - 2^103 - 2^-10.
  EXPECT_EQ(qc::dot(qc::Quat<float>{18631 * 0x1p40f, -0x1p-5f, 0, 0}, qc::Quat<float>{1801 * 0x1p63f, 0x1p-5f, 0, 0}),
            0x1.fffffep+127f);
  // ... and exactly at it (a tie) or above: Inf.
  EXPECT_EQ(qc::dot(qc::Quat<float>{18631 * 0x1p40f, 0, 0, 0}, qc::Quat<float>{1801 * 0x1p63f, 0, 0, 0}),
            std::numeric_limits<float>::infinity());
  const double a = (0x1p27 - 1) * 0x1p485, b = (0x1p27 + 1) * 0x1p485;
  EXPECT_EQ(qc::dot(qc::Quat<double>{a, -0x1p-5, 0, 0}, qc::Quat<double>{b, 0x1p-5, 0, 0}), 0x1.fffffffffffffp+1023);
  EXPECT_EQ(qc::dot(qc::Quat<double>{-a, 0x1p-5, 0, 0}, qc::Quat<double>{b, 0x1p-5, 0, 0}), -0x1.fffffffffffffp+1023);
}

// norm with a subnormal result just above a rounding midpoint (fuzz finding
// norm/crash-11fcd3f1): correctly rounded (was 1 ulp: long double then double).
TEST(AlgebraNorm, SubnormalResultCorrectlyRounded) {
  const qc::Quat<double> q{0x0.0000001p-1022, 0, 0, 0x0.0ffff00008p-1022};
  EXPECT_EQ(qc::norm(q), 0x0.0ffff00008001p-1022);
  // Exact results stay exact, at every scale.
  for (int k : {-1074, -1060, -1000, 0, 900}) {
    const double t = std::ldexp(1.0, k);
    EXPECT_EQ(qc::norm(qc::Quat<double>{3 * t, 0, 4 * t, 0}), 5 * t) << k;
  }
  for (int k : {-149, -140, -100, 0, 100}) {
    const float t = std::ldexp(1.0f, k);
    EXPECT_EQ(qc::norm(qc::Quat<float>{3 * t, 0, 4 * t, 0}), 5 * t) << k;
  }
  EXPECT_EQ(qc::norm(qc::Quat<double>{0x1p-1074, 0, 0, 0}), 0x1p-1074);
}

// The AVX2+FMA kernels against the paths taken without them (the SSE2 and
// scalar certified ones), on inputs that make them hard: exact zeros of both
// signs, small integers (exact cancellations), wide exponents, NaN and Inf.
// The kernels round every component correctly; the paths without them do
// too, except that a component below half the largest may be rounded
// normwise (qc/exact.hpp, Rounded: within a quarter ulp of the largest
// component). So the two agree bit for bit but in such small components,
// where they may differ by up to half an ulp of the largest; mul must also
// agree so with the certified product (in value). Returns the number of disagreements; `edit` may
// alter the kernel-path result before the comparison (negative control).
template <class T>
long kernel_disagreements(const std::function<void(qc::Quat<T>&)>& edit = {}) {
  qct::HardValues<T> val(3);
  // values: equal values suffice (the certified product's zeros may differ
  // in sign from the kernels', which follow IEEE sums of the products).
  auto same = [](const qc::Quat<T>& a, const qc::Quat<T>& b, bool values = false) {
    if (std::isnan(a.x) && std::isnan(b.x)) return true;  // the NaN contract: all NaN
    const T av[4] = {a.x, a.y, a.z, a.w}, bv[4] = {b.x, b.y, b.z, b.w};
    T big = 0;
    for (T v : bv) big = std::max(big, std::abs(v));
    for (int i = 0; i < 4; ++i) {
      if (std::memcmp(&av[i], &bv[i], sizeof(T)) == 0 || (values && av[i] == bv[i])) continue;
      const T half_ulp_big = (std::nextafter(big, std::numeric_limits<T>::infinity()) - big) / 2;
      if (!(std::abs(bv[i]) < big / 2 && std::abs(av[i] - bv[i]) <= half_ulp_big)) return false;
    }
    return true;
  };
  long bad = 0;
  for (int i = 0; i < 200000; ++i) {
    qc::Quat<T> p{val(), val(), val(), val()}, q{val(), val(), val(), val()};
    if (i % 1000 == 0) p.x = std::numeric_limits<T>::infinity();
    if (i % 1777 == 0) q.y = std::numeric_limits<T>::quiet_NaN();
    qc::Quat<T> on[3] = {qc::mul(p, q), qc::normalize(q), qc::inverse(q)};
    qc::detail::fma_kernels_switch() = false;
    const qc::Quat<T> off[3] = {qc::mul(p, q), qc::normalize(q), qc::inverse(q)};
    qc::detail::fma_kernels_switch() = true;
    for (int k = 0; k < 3; ++k) {
      if (edit) edit(on[k]);
      bad += !same(on[k], off[k]);
    }
    if (qc::detail::finite(p, q)) bad += !same(on[0], qc::detail::mul_certified(p, q), true);
  }
  return bad;
}

TYPED_TEST(Algebra, KernelsAgreeWithThePathsWithoutThem) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  EXPECT_EQ(kernel_disagreements<TypeParam>(), 0);
}

// mul<float>'s kernel decides structured products itself (qc/simd.hpp
// mul_avx2 and, for what its test leaves open, mul_avx2_open: exact
// components by the exactness of its FMA chain, exact zeros normwise), where
// it had left them to mul_certified: every pair of
// structured and sparse quaternions but a zero product is decided, with
// mul_certified's values. And a component just above a tie, whose chain
// rounds onto the tie, is not taken as exact: w = (1 + 2^-12)^2 + 2^-80 =
// 1 + 2^-11 + 2^-24 + 2^-80 rounds up to 1 + 2^-11 + 2^-23 (r4 sits on the
// tie, which rounds to the even 1 + 2^-11).
TEST(AlgebraKernels, MulFloatDecidesStructuredProducts) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU";
  std::mt19937_64 g(37);
  const auto qs = qct::structured_quats<float>(g, 100);
  int declined = 0, wrong = 0;
  for (const auto& p : qs)
    for (const auto& q : qs) {
      qc::Quat<float> r;
      const int k = qc::detail::mul_avx2(p, q, r);
      if (!(k == 1 || (k == 0 && qc::detail::mul_avx2_open(p, q, r)))) {
        ++declined;
        continue;
      }
      const auto c = qc::detail::mul_certified(p, q);
      wrong += !(r.x == c.x && r.y == c.y && r.z == c.z && r.w == c.w);
    }
  std::printf("mul_avx2 on %zu structured products: %d declined, %d not mul_certified's values\n",
              qs.size() * qs.size(), declined, wrong);
  EXPECT_EQ(declined, 0);
  EXPECT_EQ(wrong, 0);
  const float a = 1 + 0x1p-12f, t = 0x1p-40f;
  const qc::Quat<float> p{t, 0, 0, a}, q{-t, 0, 0, a};
  qc::Quat<float> r;
  const int k = qc::detail::mul_avx2(p, q, r);
  if (k == 1 || (k == 0 && qc::detail::mul_avx2_open(p, q, r))) {
    EXPECT_EQ(r.w, 1 + 0x1p-11f + 0x1p-23f);
  }
  EXPECT_EQ(qc::mul(p, q).w, 1 + 0x1p-11f + 0x1p-23f);
}

TYPED_TEST(Algebra, KernelComparisonNegativeControl) {
  using T = TypeParam;
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  int n = 0;  // one result in 1000 one ulp off in w
  EXPECT_GT(kernel_disagreements<T>([&n](qc::Quat<T>& r) {
              if (++n % 1000 == 0) r.w = std::nextafter(r.w, std::numeric_limits<T>::infinity());
            }),
            0);
}
