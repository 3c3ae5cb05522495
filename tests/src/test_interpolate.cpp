#include "test_common.hpp"

#include <cfenv>
#include <cstdio>
#include <cstring>
#include <functional>

using namespace qct;

template <class T>
class Interp : public ::testing::Test {};
TYPED_TEST_SUITE(Interp, Types);

namespace {
// Reference slerp in long double (angle by atan2, shorter arc).
// slerp of the normalized inputs (the reference semantics: slerp is defined on q/|q|).
QL slerp_l(QL a, QL b, LD t) {
  auto unit = [](QL q) {
    const LD n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    return QL{q.x / n, q.y / n, q.z / n, q.w / n};
  };
  a = unit(a);
  b = unit(b);
  if (a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w < 0) b = {-b.x, -b.y, -b.z, -b.w};
  const QL d{a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w}, s{a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
  const LD th = 2 * std::atan2(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z + d.w * d.w),
                               std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z + s.w * s.w));
  LD c0 = 1 - t, c1 = t;
  if (th != 0) {
    c0 = std::sin((1 - t) * th) / std::sin(th);
    c1 = std::sin(t * th) / std::sin(th);
  }
  return {c0 * a.x + c1 * b.x, c0 * a.y + c1 * b.y, c0 * a.z + c1 * b.z, c0 * a.w + c1 * b.w};
}
}  // namespace

TYPED_TEST(Interp, SlerpEndpointsExact) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 500; ++n) {
    const auto a = rng.quat<T>(), b = rng.quat<T>();
    const bool flip = qc::dot(a, b) < T(0);
    const qc::Quat<T> b1 = flip ? qc::Quat<T>{-b.x, -b.y, -b.z, -b.w} : b;
    // Endpoints are the normalized inputs, bit for bit (slerp is defined on
    // q/|q|; a rounded unit quaternion is off unit by up to ~2 eps).
    EXPECT_EQ(qc::slerp(a, b, T(0)), qc::normalize(a));
    EXPECT_EQ(qc::slerp(a, b, T(1)), qc::normalize(b1));
  }
}

TYPED_TEST(Interp, SlerpMidpointOf90) {
  using T = TypeParam;
  const T h = T(0.70710678118654752440084436210484903L);
  const auto m = qc::slerp(qc::Quat<T>::identity(), qc::Quat<T>{0, 0, h, h}, T(0.5));
  EXPECT_LE(qerr(m, QL{0, 0, std::sin(pi_l() / 8), std::cos(pi_l() / 8)}), 1.0L);
  // nlerp agrees at the symmetric midpoint.
  const auto nm = qc::nlerp(qc::Quat<T>::identity(), qc::Quat<T>{0, 0, h, h}, T(0.5));
  EXPECT_LE(qerr(nm, QL{0, 0, std::sin(pi_l() / 8), std::cos(pi_l() / 8)}), 1.0L);
  // Extrapolation t = 2 continues along the great circle to 180 degrees.
  const auto e = qc::slerp(qc::Quat<T>::identity(), qc::Quat<T>{0, 0, h, h}, T(2));
  EXPECT_LE(qerr(e, QL{0, 0, 1, 0}), 2.0L);
  const auto e2 = qc::slerp(qc::Quat<T>::identity(), qc::Quat<T>{0, 0, h, h}, T(-1));
  EXPECT_LE(qerr(e2, QL{0, 0, -h, h}), 2.0L);
}

TYPED_TEST(Interp, AntipodalAndShorterArc) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 100; ++n) {
    const auto a = rng.quat<T>();
    const qc::Quat<T> na{-a.x, -a.y, -a.z, -a.w};
    EXPECT_EQ(qc::slerp(a, na, T(0.3)), qc::normalize(a));
    EXPECT_LE(qerr(qc::nlerp(a, na, T(0.3)), qnormalize(ld(a))), 1.0L);
  }
  // Shorter arc: interpolating towards -q1 equals towards q1.
  const auto a = rng.quat<T>(), b = rng.quat<T>();
  const qc::Quat<T> nb{-b.x, -b.y, -b.z, -b.w};
  EXPECT_EQ(qc::slerp(a, b, T(0.25)), qc::slerp(a, nb, T(0.25)));
  EXPECT_EQ(qc::nlerp(a, b, T(0.25)), qc::nlerp(a, nb, T(0.25)));
}

TYPED_TEST(Interp, SlerpAccurateIncludingNearParallel) {
  using T = TypeParam;
  Rng rng;
  for (LD d : {1.0L, 1e-3L, 1e-6L, 1e-12L}) {
    for (int n = 0; n < 400; ++n) {
      const QL a = rng.quat_l();
      const VL ax = rng.unit_l();
      const LD th = d * rng.uni(0, 1);
      const QL r{ax.x * std::sin(th / 2), ax.y * std::sin(th / 2), ax.z * std::sin(th / 2), std::cos(th / 2)};
      const QL b = qmul(r, a);
      const qc::Quat<T> qa{T(a.x), T(a.y), T(a.z), T(a.w)}, qb{T(b.x), T(b.y), T(b.z), T(b.w)};
      for (LD t : {0.5L, 0.1L, 0.9L, 1.5L}) {
        EXPECT_LE(qerr(qc::slerp(qa, qb, T(t)), slerp_l(ld(qa), ld(qb), LD(T(t)))), 1.0L) << double(d);
      }
      const auto m = qc::slerp(qa, qb, T(0.5));
      EXPECT_FALSE(std::isnan(m.x));
    }
  }
}

TYPED_TEST(Interp, NlerpAccurate) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 1000; ++n) {
    const auto a = rng.quat<T>(), b = rng.quat<T>();
    const T t = T(rng.uni(-0.5, 1.5));
    QL x = ld(a), y = ld(b);
    if (x.x * y.x + x.y * y.y + x.z * y.z + x.w * y.w < 0) y = {-y.x, -y.y, -y.z, -y.w};
    const LD s = 1 - LD(t);
    const QL e = qnormalize({s * x.x + t * y.x, s * x.y + t * y.y, s * x.z + t * y.z, s * x.w + t * y.w});
    EXPECT_LE(qerr(qc::nlerp(a, b, t), e), 1.0L);
  }
}

// The shorter-arc choice uses the exact sign of dot(q0, q1) (fuzz finding
// interpolate/nlerp-qc-double-shorter-arc-sign-6d5df11b): here q0.x q1.x and
// q0.z q1.z cancel exactly and the tiny q0.y q1.y < 0 decides; a rounded dot
// cancels to 0, keeps q1 and answers a rotation a half turn away.
TEST(InterpShorterArc, ExactSignOfTinyDot) {
  const double a = 0x1.6a09e667f3bcdp-1, b = 0x1.279a745b48872p-1;
  const qc::Quat<double> q0{a, 0x1p-337, a, 0}, q1{-b, -b, b, 0};
  const qc::Quat<double> flipped{-q1.x, -q1.y, -q1.z, -q1.w};
  for (double t : {0.25, 0.5, 0.75}) {
    const auto n = qc::nlerp(q0, q1, t), nf = qc::nlerp(q0, flipped, t);
    EXPECT_EQ(n, nf) << t;  // dot(q0, q1) < 0, dot(q0, -q1) > 0: the same blend
    const auto s = qc::slerp(q0, q1, t), sf = qc::slerp(q0, flipped, t);
    EXPECT_EQ(s, sf) << t;
  }
  // float: the products' sum underflows float entirely (2^-140 * 2^-140).
  const qc::Quat<float> f0{0.5f, 0x1p-140f, 0.5f, 0}, f1{-0.5f, -0x1p-140f, 0.5f, 0};
  const qc::Quat<float> f1n{0.5f, 0x1p-140f, -0.5f, 0};
  EXPECT_EQ(qc::nlerp(f0, f1, 0.5f), qc::nlerp(f0, f1n, 0.5f));
}

// slerp's fast-path bound (detail::slerp_wide) must hold for any t,
// extrapolation included: against the same formula in __float128 (where the
// error is ~2^60 times smaller than the bound), |r_i - X_i| <= err_i. For
// large |t| the angle's error times |t| dominates (slerp_angle_err_eps; an
// independent review found the bound 23 times too small at t ~ 2^19).
// angle_term false: the bound without that term (negative control).
template <class T>
long slerp_bound_violations(bool angle_term) {
  using X = qc::detail::float128_t;
  if constexpr (std::is_same_v<X, long double> && std::is_same_v<T, double>)
    return -1;  // no truth wider than the wide type here (no __float128)
  Rng rng;
  std::uniform_real_distribution<double> e(-2, 20);
  long bad = 0;
  for (int n = 0; n < 20000; ++n) {
    const auto q0 = rng.quat<T>(), q1 = rng.quat<T>();
    const T t = T((n & 1 ? 1 : -1) * std::exp2(e(rng.g)));
    std::array<qc::detail::wide_t<T>, 4> r, err;
    qc::detail::slerp_wide(q0, q1, t, r, err);
    X c0, c1;
    qc::detail::QuatW<X> a, b;
    const auto x = qc::detail::slerp_x<X>(q0, q1, t, c0, c1, a, b);
    const X xv[4] = {x.x, x.y, x.z, x.w}, av[4] = {a.x, a.y, a.z, a.w}, bv[4] = {b.x, b.y, b.z, b.w};
    for (int i = 0; i < 4; ++i) {
      X bound = X(err[i]);
      if (!angle_term) {  // what the bound was without the angle term
        const auto ab = qc::detail::abs_x<X>;
        const X eps = X(std::numeric_limits<qc::detail::wide_t<T>>::epsilon());
        bound -= X(qc::detail::slerp_angle_err_eps) * eps * (ab(X(1) - X(t)) * ab(av[i]) + ab(X(t)) * ab(bv[i]));
      }
      const X d = X(r[i]) - xv[i];
      bad += qc::detail::abs_x(d) > bound;
    }
  }
  return bad;
}

TYPED_TEST(Interp, SlerpBoundHoldsForAnyT) {
  const long bad = slerp_bound_violations<TypeParam>(true);
  if (bad < 0) GTEST_SKIP() << "no type wider than long double here";
  EXPECT_EQ(bad, 0);
}
TYPED_TEST(Interp, SlerpBoundNegativeControl) {
  const long bad = slerp_bound_violations<TypeParam>(false);
  if (bad < 0) GTEST_SKIP() << "no type wider than long double here";
  EXPECT_GT(bad, 0);
}

// The AVX2 kernel of qc<float> nlerp (qc/simd_interpolate.hpp) does
// nlerp_x<double>'s arithmetic lane for lane and leaves what it cannot
// decide to the scalar path, so with the kernels on and off the results
// agree bit for bit (all NaN both ways for NaN/Inf) -- on hard inputs: zeros
// of both signs, small integers, wide exponents, near-parallel and
// near-antipodal pairs (the shorter arc's sign), t in [0, 1], far outside it,
// 0, 1, tiny; zero blends (t = 2 with q1 = q0 / 2), which it must decline;
// pairs orthogonal up to a tiny term of the dot; and structured pairs (the
// identity, axis turns, the (+-1/2, ...) family, sparse ones) at t = 0,
// 1/4, 1/2, 3/4, 1, 1/3 -- orthogonal pairs, whose dot is an exact zero,
// and exact zeros in the blend, which it decides by an exact sum and the
// normwise decision. Counts disagreements; `edit` may alter the
// kernel-path result (negative control). decided / declined: how often the
// kernel answered.
namespace {
struct NlerpCount {
  long bad = 0, decided = 0, declined = 0, structured_decided = 0;
};
NlerpCount nlerp_kernel_disagreements(const std::function<void(qc::Quat<float>&)>& edit = {}) {
  qct::HardValues<float> val(29);
  std::mt19937 g(31);
  std::uniform_real_distribution<float> unit(0, 1), tiny(-1e-6f, 1e-6f);
  NlerpCount c;
  auto compare = [&](const qc::Quat<float>& q0, const qc::Quat<float>& q1, float t) {
    qc::Quat<float> k;
    const bool decided = qc::detail::nlerp_avx2(q0, q1, t, k);
    ++(decided ? c.decided : c.declined);
    qc::Quat<float> on = qc::nlerp(q0, q1, t);
    qc::detail::fma_kernels_switch() = false;
    const qc::Quat<float> off = qc::nlerp(q0, q1, t);
    qc::detail::fma_kernels_switch() = true;
    if (edit) edit(on);
    const bool nan = std::isnan(on.x) && std::isnan(on.y) && std::isnan(on.z) && std::isnan(on.w) &&
                     std::isnan(off.x) && std::isnan(off.y) && std::isnan(off.z) && std::isnan(off.w);
    c.bad += !(nan || std::memcmp(&on, &off, sizeof on) == 0);
    return decided;
  };
  for (int i = 0; i < 200000; ++i) {
    qc::Quat<float> q0{val(), val(), val(), val()}, q1{val(), val(), val(), val()};
    if (i % 4 == 1) q1 = {q0.x + tiny(g), q0.y, q0.z - tiny(g), q0.w};      // near parallel
    if (i % 4 == 2) q1 = {-q0.x, -q0.y + tiny(g), -q0.z, -q0.w + tiny(g)};  // near antipodal
    const float ts[] = {unit(g), val(), 0.0f, 1.0f, 0x1p-30f};
    float t = ts[i % 5];
    if (i % 1000 == 0) q0.y = std::numeric_limits<float>::infinity();
    if (i % 1777 == 0) q1.w = std::numeric_limits<float>::quiet_NaN();
    if (i % 113 == 7) q0 = {1.0f, -0.5f, 0.25f, 3.0f}, q1 = {0.5f, -0.25f, 0.125f, 1.5f}, t = 2.0f;  // zero blend
    compare(q0, q1, t);
  }
  // Orthogonal up to a tiny term: products 1, -2^-2k, -1, 0 (the dot -2^-2k
  // exactly), which the pairwise sum keeps for 2k <= 52 and loses beyond --
  // there only the exact sign may flip q1.
  for (int k = 20; k <= 40; ++k)
    for (const float t : {0.25f, 0.5f, 0.75f})
      compare({1.0f, std::ldexp(1.0f, -k), 1.0f, 0.75f}, {1.0f, -std::ldexp(1.0f, -k), -1.0f, 0.0f}, t);
  std::mt19937_64 g64(43);
  const auto qs = qct::structured_quats<float>(g64, 30);
  for (const auto& q0 : qs)
    for (const auto& q1 : qs)
      for (const float t : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f, 1.0f / 3})
        c.structured_decided += compare(q0, q1, t);
  return c;
}
}  // namespace

// qc<double>'s nlerp kernel (nlerp_fma: double-double, qc/simd_interpolate.hpp)
// rounds every component it decides correctly -- componentwise, which the
// scalar path's normwise acceptance of small components need not be, so the
// two may differ there by an ulp of the small component (both within half
// an ulp normwise). Checked exactly: each decided component k must be what
// round_by_sign picks between k's neighbours with the exact blend's sign
// test (qc/exact.hpp), on the hard inputs above plus exact zeros and
// extreme magnitudes (which it must leave to the scalar path); decided and
// declined counts as above; `edit` alters the kernel's result (negative
// control).
namespace {
NlerpCount nlerp_fma_misroundings(const std::function<void(qc::Quat<double>&)>& edit = {}) {
  using qc::detail::exact_t;
  qct::HardValues<double> val(37);
  std::mt19937 g(41);
  std::uniform_real_distribution<double> unit(0, 1), tiny(-1e-9, 1e-9);
  NlerpCount c;
  for (int i = 0; i < 200000; ++i) {
    qc::Quat<double> q0{val(), val(), val(), val()}, q1{val(), val(), val(), val()};
    if (i % 4 == 1) q1 = {q0.x + tiny(g), q0.y, q0.z - tiny(g), q0.w};      // near parallel
    if (i % 4 == 2) q1 = {-q0.x, -q0.y + tiny(g), -q0.z, -q0.w + tiny(g)};  // near antipodal
    if (i % 7 == 3) q1 = {q0.x, -q0.y, q0.z, unit(g)};                      // exact zeros in the blend at t = 1/2
    if (i % 11 == 5) q0 = {std::ldexp(q0.x, 900), q0.y, q0.z, q0.w};      // beyond the kernel's range
    if (i % 13 == 6) {  // nearly perpendicular: the rounded dot's sign is noise (the kernel must not take it)
      const double inf = std::numeric_limits<double>::infinity(), dir = unit(g) < 0.5 ? inf : -inf;
      q1 = {std::nextafter(-q0.y, dir), q0.x, -q0.w, std::nextafter(q0.z, unit(g) < 0.5 ? inf : -inf)};
    }
    if (i % 23 == 10) {  // the dot's products underflow: its rounded sign can be wrong (found by review)
      const double f = std::ldexp(1.0, -774);
      q0 = {0x1p-300, 0x1p-300, 0x1p-300, 0.0};
      q1 = {0.6 * f * (1 + unit(g) * 0x1p-30), -0.45 * f, -0.45 * f, f};
    }
    const bool underflowing_dot = i % 23 == 10;
    const double ts[] = {unit(g), val(), 0.0, 1.0, 0x1p-30, 0.5, -0x1p-1074};
    const double t = underflowing_dot ? 0x1p200 : i % 19 == 9 ? unit(g) : ts[i % 7];
    if (i % 19 == 9)  // x cancels in the blend to ~u |(1 - t) x|: d_j's bound decides
      q1 = {-((1 - t) * q0.x) / t, q0.y, q0.z, q0.w};
    if (i % 17 == 8)  // tiny: |c|^2 below the kernel's range (1/|c|^2 overflows)
      for (auto* q : {&q0, &q1}) *q = {std::ldexp(q->x, -515), std::ldexp(q->y, -515), std::ldexp(q->z, -515), std::ldexp(q->w, -515)};
    if (i % 1000 == 0) q0.y = std::numeric_limits<double>::infinity();
    if (i % 1777 == 0) q1.w = std::numeric_limits<double>::quiet_NaN();
    qc::Quat<double> k;
    if (!qc::detail::nlerp_fma(q0, q1, t, k)) {
      ++c.declined;
      continue;
    }
    ++c.decided;
    if (edit) edit(k);
    const auto e = qc::detail::nlerp_exact_blend(q0, q1, t);
    const auto d = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3];
    const double got[4] = {k.x, k.y, k.z, k.w};
    qc::detail::fma_kernels_switch() = false;
    const auto x87 = qc::nlerp(q0, q1, t);
    qc::detail::fma_kernels_switch() = true;
    bool ok = true;
    for (std::size_t j = 0; j < 4; ++j) {
      const double lo = std::nextafter(got[j], -std::numeric_limits<double>::infinity()),
                   hi = std::nextafter(got[j], std::numeric_limits<double>::infinity());
      const double want = qc::detail::round_by_sign(
          lo, hi, [&](exact_t m) { return qc::detail::sign_sqrt_quotient_minus(e[j], d, m); });
      // An exact zero: the sign oracle cannot tell its sign; it must be the
      // x87 path's where that gives a zero too (its normwise acceptance may
      // keep a tiny nonzero value instead).
      if (qc::detail::sign(e[j]) == 0)
        ok &= got[j] == 0 && (qc::detail::at(x87, j) != 0 || std::signbit(qc::detail::at(x87, j)) == std::signbit(got[j]));
      else
        ok &= std::memcmp(&want, &got[j], sizeof want) == 0;
    }
    c.bad += !ok;
  }
  return c;
}
}  // namespace

TEST(InterpKernels, NlerpFmaRoundsEveryComponentCorrectly) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  const auto c = nlerp_fma_misroundings();
  EXPECT_EQ(c.bad, 0);
  EXPECT_GT(c.decided, 50000);
  EXPECT_GT(c.declined, 10000);
  std::printf("nlerp_fma decided %ld, left %ld to the scalar path\n", c.decided, c.declined);
}

TEST(InterpKernels, NlerpFmaCheckNegativeControl) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  int n = 0;  // one result in 1000 one ulp off in z
  EXPECT_GE(nlerp_fma_misroundings([&n](qc::Quat<double>& r) {
              if (++n % 1000 == 0) r.z = std::nextafter(r.z, std::numeric_limits<double>::infinity());
            }).bad,
            50);
}

TEST(InterpKernels, NlerpEqualsThePathWithoutItBitwise) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 on this CPU: only one path";
  const auto c = nlerp_kernel_disagreements();
  EXPECT_EQ(c.bad, 0);
  EXPECT_GT(c.decided, 50000);
  EXPECT_GT(c.declined, 1000);
  EXPECT_GT(c.structured_decided, 13500);  // (of 13,824; without the exact-dot path 10,740, without normwise 3,746)
  std::printf("nlerp kernel decided %ld (%ld structured), left %ld to the scalar path\n", c.decided,
              c.structured_decided, c.declined);
}

TEST(InterpKernels, NlerpComparisonNegativeControl) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 on this CPU: only one path";
  int n = 0;  // one result in 1000 one ulp off in z
  EXPECT_GE(nlerp_kernel_disagreements([&n](qc::Quat<float>& r) {
              if (++n % 1000 == 0) r.z = std::nextafter(r.z, std::numeric_limits<float>::infinity());
            }).bad,
            150);
}

// nlerp_fma on structured pairs (the identity, axis turns, the (+-1/2, ...)
// family, sparse ones) at dyadic and other t: orthogonal pairs, whose
// rounded dot has no sign (dot_fma decides it), and exact zeros in the
// blend, which no bound decides. All decided; each component correctly
// rounded (the exact blend's sign test), an exact zero with the x87 path's
// sign where that path gives a zero.
TEST(InterpKernels, NlerpFmaDecidesStructuredPairs) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  using qc::detail::exact_t;
  std::mt19937_64 g(61);
  const auto qs = qct::structured_quats<double>(g, 30);
  long declined = 0, wrong = 0, calls = 0, zeros = 0;
  for (const auto& q0 : qs)
    for (const auto& q1 : qs)
      for (const double t : {0.0, 0.125, 0.25, 0.5, 0.75, 1.0, 1.0 / 3}) {
        ++calls;
        qc::Quat<double> k;
        if (!qc::detail::nlerp_fma(q0, q1, t, k)) {
          ++declined;
          continue;
        }
        qc::detail::fma_kernels_switch() = false;
        const auto x87 = qc::nlerp(q0, q1, t);
        qc::detail::fma_kernels_switch() = true;
        const auto e = qc::detail::nlerp_exact_blend(q0, q1, t);
        const auto d = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3];
        for (std::size_t j = 0; j < 4; ++j) {
          const double got = qc::detail::at(k, j), x = qc::detail::at(x87, j);
          if (qc::detail::sign(e[j]) == 0) {
            ++zeros;
            wrong += !(got == 0 && (x != 0 || std::signbit(x) == std::signbit(got)));
            continue;
          }
          const double lo = std::nextafter(got, -HUGE_VAL), hi = std::nextafter(got, HUGE_VAL);
          const double want = qc::detail::round_by_sign(
              lo, hi, [&](exact_t m) { return qc::detail::sign_sqrt_quotient_minus(e[j], d, m); });
          wrong += std::memcmp(&want, &got, sizeof want) != 0;
        }
      }
  std::printf("nlerp_fma on %ld structured calls: %ld declined, %ld components not correctly rounded (%ld exact "
              "zeros)\n",
              calls, declined, wrong, zeros);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(declined, 0);
  EXPECT_GT(zeros, calls);
}

// The independent review's cases for d053024: an exact zero at t outside
// [0, 1] whose sign the x87 path's exact stage decides (+0; the kernel's
// IEEE -0 differed), so nlerp<double> must give the x87 path's zeros; and
// products that overflow (finite inputs), where dot_fma's TwoSums raised
// FE_INVALID: nlerp_fma declines them without raising it.
TEST(InterpKernels, NlerpFmaReviewCases) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  const qc::Quat<double> q0{1, 0, 0, 0}, q1{0.5, -0.0, 0x1p-30, 0x1.8p-499};
  const auto on = qc::nlerp(q0, q1, 2.0);
  qc::detail::fma_kernels_switch() = false;
  const auto off = qc::nlerp(q0, q1, 2.0);
  qc::detail::fma_kernels_switch() = true;
  EXPECT_EQ(std::memcmp(&on.y, &off.y, sizeof on.y), 0) << on.y << " vs " << off.y;
  const double r = 0x1.6a09e667f3bcdp-1;
  const qc::Quat<double> big0{0, 0, -std::ldexp(r, 858), std::ldexp(r, 858)},
      big1{0, 0, -std::ldexp(r, 458), std::ldexp(r, 458)};
  std::feclearexcept(FE_INVALID);
  qc::Quat<double> k;
  EXPECT_FALSE(qc::detail::nlerp_fma(big0, big1, -0.75, k));
  EXPECT_FALSE(std::fetestexcept(FE_INVALID));
}

// qc<double>'s slerp kernel (slerp_dd: double-double, qc/simd_interpolate.hpp)
// rounds every component it decides correctly componentwise; the x87 path
// behind it accepts components below half the largest within a quarter ulp
// of the largest (exact.hpp round_normwise), which can be thousands of
// their own ulps. So with the kernels on and off, slerp<double> agrees bit
// for bit in every component at least half the largest, and within half an
// ulp of the largest in the others (both within half an ulp normwise;
// tests/harness/test_certified_bounds.cpp checks the kernel's roundings
// against MPFR). "Off" also switches off the trig kernels, which leaves
// the x87 path correctly rounded all the same. Inputs: hard values (zeros
// of both signs, small integers, wide exponents), ordinary, near-parallel,
// near-antipodal and antipodal pairs, rotations about z (x, y zero in both
// inputs: the kernel's exact zeros, whose signs must be the x87 path's), t
// in [0, 1], 0, -0, 1, tiny, and outside [0, 1] (declined), NaN and Inf.
// `edit` alters the kernel-on result (negative control).
namespace {
NlerpCount slerp_kernel_disagreements(const std::function<void(qc::Quat<double>&)>& edit = {}) {
  qct::HardValues<double> val(43);
  std::mt19937 g(47);
  std::uniform_real_distribution<double> unit(0, 1), tiny(-1e-9, 1e-9);
  NlerpCount c;
  for (int i = 0; i < 100000; ++i) {
    qc::Quat<double> q0{val(), val(), val(), val()}, q1{val(), val(), val(), val()};
    if (i % 8 < 3) {  // ordinary pairs (the hard values alone are mostly declined)
      q0 = {unit(g) - 0.5, unit(g) - 0.5, unit(g) - 0.5, unit(g) - 0.5};
      q1 = {unit(g) - 0.5, unit(g) - 0.5, unit(g) - 0.5, unit(g) - 0.5};
    }
    if (i % 8 == 3) q1 = {q0.x + tiny(g), q0.y, q0.z - tiny(g), q0.w};      // near parallel
    if (i % 8 == 4) q1 = {-q0.x, -q0.y + tiny(g), -q0.z, -q0.w + tiny(g)};  // near antipodal
    if (i % 8 == 5) q1 = {-q0.x, -q0.y, -q0.z, -q0.w};                      // antipodal
    if (i % 8 == 7) {  // rotations about z: x and y zero in both, of either sign
      const double z0 = unit(g) - 0.5, z1 = unit(g) - 0.5;
      q0 = {i & 8 ? -0.0 : 0.0, i & 16 ? -0.0 : 0.0, z0, std::sqrt(1 - z0 * z0)};
      q1 = {i & 32 ? -0.0 : 0.0, i & 64 ? -0.0 : 0.0, z1, (i & 128 ? -1 : 1) * std::sqrt(1 - z1 * z1)};
    }
    const double ts[] = {unit(g), unit(g), 0.0, 1.0, 0x1p-30, 1 - 0x1p-40, -0.25, 3.5};
    // (The rotations about z get t at 0, -0 -- whose sin(-0 ang) = -0 flips
    // an exact zero's sign in the x87 path: a review finding -- and 1 too.)
    const double tz[] = {unit(g), 0.0, -0.0, 1.0, 1 - 0x1p-53};
    const double t = i % 8 == 7 ? tz[i / 8 % 5] : ts[i % 8 == 6 ? i / 8 % 8 : i % 2];
    if (i % 1000 == 0) q0.y = std::numeric_limits<double>::infinity();
    if (i % 1777 == 0) q1.w = std::numeric_limits<double>::quiet_NaN();
    qc::Quat<double> k;
    const qc::Quat<double> b = qc::detail::dot_sign(q0, q1) < 0 ? qc::Quat<double>{-q1.x, -q1.y, -q1.z, -q1.w} : q1;
    const bool finite = std::isfinite(q0.x + q0.y + q0.z + q0.w + q1.x + q1.y + q1.z + q1.w);
    ++(finite && qc::detail::slerp_dd(q0, b, t, k) ? c.decided : c.declined);
    qc::Quat<double> on = qc::slerp(q0, q1, t);
    qc::detail::fma_kernels_switch() = false;
    const qc::Quat<double> off = qc::slerp(q0, q1, t);
    qc::detail::fma_kernels_switch() = true;
    if (edit) edit(on);
    if (qct::all_nan(on) && qct::all_nan(off)) continue;
    const double a[4] = {on.x, on.y, on.z, on.w}, o[4] = {off.x, off.y, off.z, off.w};
    const double big = std::max({std::abs(o[0]), std::abs(o[1]), std::abs(o[2]), std::abs(o[3])});
    const double half_ulp_big = (std::nextafter(big, INFINITY) - big) / 2;
    bool ok = true;
    for (int j = 0; j < 4; ++j)
      ok &= std::abs(o[j]) >= big / 2 || (o[j] == 0 && a[j] == 0)  // zeros: their signs too
                ? std::memcmp(&a[j], &o[j], sizeof a[j]) == 0
                : std::abs(a[j] - o[j]) <= half_ulp_big;
    c.bad += !ok;
  }
  return c;
}
}  // namespace

TEST(InterpKernels, SlerpDoubleAgreesWithThePathWithoutIt) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  const auto c = slerp_kernel_disagreements();
  EXPECT_EQ(c.bad, 0);
  EXPECT_GT(c.decided, 30000);
  EXPECT_GT(c.declined, 10000);
  std::printf("slerp<double> kernel decided %ld, left %ld to the x87 path\n", c.decided, c.declined);
}

TEST(InterpKernels, SlerpDoubleComparisonNegativeControl) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  int n = 0;  // one result in 1000 one ulp off in w
  EXPECT_GE(slerp_kernel_disagreements([&n](qc::Quat<double>& r) {
              if (++n % 1000 == 0) r.w = std::nextafter(r.w, std::numeric_limits<double>::infinity());
            }).bad,
            30);
}
