// Rounding of reference values to float and double: subnormals, ties to
// even, the subnormal/normal boundary, signed zeros, overflow; checked
// against hand values, the hardware's correctly rounded arithmetic and
// MPFR's own emin/emax + mpfr_subnormalize emulation.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "test_util.hpp"

namespace qc::reftest {
namespace {

using harness::Precision;
using harness::round_to;
using R = qc::ref::Format;
namespace ref = qc::ref;

const double inf = std::numeric_limits<double>::infinity();

// x = m * 2^e exactly (m an integer), at high precision.
struct Mp {
  mpfr_t v;
  Mp() { mpfr_init2(v, 600); }
  ~Mp() { mpfr_clear(v); }
  Mp(const Mp&) = delete;
  Mp& operator=(const Mp&) = delete;
};
double rnd(long m, long e, R f, long tiny_num = 0, long tiny_e = 0) {
  Mp x, t;
  mpfr_set_si_2exp(x.v, m, e, MPFR_RNDN);
  if (tiny_num != 0) {
    mpfr_set_si_2exp(t.v, tiny_num, tiny_e, MPFR_RNDN);
    mpfr_add(x.v, x.v, t.v, MPFR_RNDN);
  }
  return ref::round_to_format(x.v, f);
}
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

TEST(RefRound, DoubleSubnormalsAndBoundary) {
  const double q = std::numeric_limits<double>::denorm_min();  // 2^-1074
  EXPECT_TRUE(same(rnd(1, -1075, R::f64), 0.0));               // q/2: tie -> 0 (even)
  EXPECT_TRUE(same(rnd(-1, -1075, R::f64), -0.0));
  EXPECT_TRUE(same(rnd(1, -1075, R::f64, 1, -1300), q));       // just above q/2
  EXPECT_TRUE(same(rnd(1, -1075, R::f64, -1, -1300), 0.0));    // just below q/2
  EXPECT_TRUE(same(rnd(1, -1076, R::f64), 0.0));
  EXPECT_TRUE(same(rnd(3, -1075, R::f64), 2 * q));             // 1.5 q: tie -> 2q (even)
  EXPECT_TRUE(same(rnd(5, -1075, R::f64), 2 * q));             // 2.5 q: tie -> 2q
  EXPECT_TRUE(same(rnd(7, -1075, R::f64), 4 * q));             // 3.5 q: tie -> 4q
  EXPECT_TRUE(same(rnd(-3, -1075, R::f64), -2 * q));
  const double mn = DBL_MIN;  // 2^-1022
  EXPECT_TRUE(same(rnd(1, -1022, R::f64, -1, -1075), mn));        // half a quantum below: tie -> even (2^-1022)
  EXPECT_TRUE(same(rnd(1, -1022, R::f64, -1, -1076), mn));
  EXPECT_TRUE(same(rnd(1, -1022, R::f64, -3, -1075), mn - 2 * q));  // 1.5 quanta below: tie -> even
  EXPECT_TRUE(same(rnd(1, -1022, R::f64, 1, -1075), mn));          // half above: tie -> even
  EXPECT_TRUE(same(rnd(1, -1022, R::f64, 3, -1076), mn + q));  // 0.75 q above -> up
  EXPECT_TRUE(same(rnd(1, -1022, R::f64, 3, -1075), mn + 2 * q));  // 1.5 q above: tie -> even
  EXPECT_TRUE(same(rnd(1, -1022, R::f64, 1, -1200), mn));
  EXPECT_TRUE(same(rnd((1L << 52) - 1, -1074, R::f64), mn - q));  // largest subnormal, exact
}

TEST(RefRound, FloatSubnormalsAndBoundary) {
  const double q = std::ldexp(1.0, -149);
  EXPECT_TRUE(same(rnd(1, -150, R::f32), 0.0));
  EXPECT_TRUE(same(rnd(-1, -150, R::f32), -0.0));
  EXPECT_TRUE(same(rnd(1, -150, R::f32, 1, -400), q));
  EXPECT_TRUE(same(rnd(3, -150, R::f32), 2 * q));
  EXPECT_TRUE(same(rnd(5, -150, R::f32), 2 * q));
  const double mn = FLT_MIN;
  EXPECT_TRUE(same(rnd(1, -126, R::f32, -1, -150), mn));
  EXPECT_TRUE(same(rnd(1, -126, R::f32, -3, -150), mn - 2 * q));
  EXPECT_TRUE(same(rnd(1, -126, R::f32, 1, -150), mn));
  EXPECT_TRUE(same(rnd(1, -126, R::f32, 1, -149), mn + q));
  EXPECT_TRUE(same(rnd(1, -1074, R::f32), 0.0));  // a double subnormal is 0 in float
}

TEST(RefRound, TiesToEvenInTheNormalRange) {
  EXPECT_TRUE(same(rnd(1, 0, R::f64, 1, -53), 1.0));
  EXPECT_TRUE(same(rnd(1, 0, R::f64, 3, -53), 1.0 + 0x1p-51));
  EXPECT_TRUE(same(rnd(1, 0, R::f64, 1, -300), 1.0));
  EXPECT_TRUE(same(rnd(1, 0, R::f32, 1, -24), 1.0));
  EXPECT_TRUE(same(rnd(1, 0, R::f32, 3, -24), 1.0 + 0x1p-22));
  EXPECT_TRUE(same(round_to(1.0, 0x1p-53, Precision::f64), 1.0));
  EXPECT_TRUE(same(round_to(1.0 + 0x1p-52, 0x1p-53, Precision::f64), 1.0 + 0x1p-51));
  EXPECT_TRUE(same(round_to(1.0 + 0x1p-52, -0x1p-53, Precision::f64), 1.0));
  EXPECT_TRUE(same(round_to(1.0 + 0x1p-24, 0, Precision::f32), 1.0));
  EXPECT_TRUE(same(round_to(1.0 + 0x1p-24, 0x1p-80, Precision::f32), 1.0 + 0x1p-23));
  EXPECT_TRUE(same(round_to(1.0 + 0x1p-24, -0x1p-80, Precision::f32), 1.0));
}

TEST(RefRound, ZerosInfNanAndOverflow) {
  EXPECT_TRUE(same(round_to(0.0, 0.0, Precision::f64), 0.0));
  EXPECT_TRUE(same(round_to(-0.0, -0.0, Precision::f64), -0.0));
  EXPECT_TRUE(same(round_to(-0.0, 0.0, Precision::f32), 0.0));  // IEEE: -0 + +0 = +0
  EXPECT_TRUE(same(round_to(inf, 0, Precision::f32), inf));
  EXPECT_TRUE(same(round_to(-inf, 1, Precision::f64), -inf));
  EXPECT_TRUE(std::isnan(round_to(std::nan(""), 0, Precision::f64)));
  // double overflow: DBL_MAX + half an ulp is a tie, rounds to even = 2^1024 -> Inf
  EXPECT_TRUE(same(round_to(DBL_MAX, 0x1p970, Precision::f64), inf));
  EXPECT_TRUE(same(round_to(DBL_MAX, 0x1p969, Precision::f64), DBL_MAX));
  EXPECT_TRUE(same(round_to(-DBL_MAX, -DBL_MAX, Precision::f64), -inf));
  EXPECT_TRUE(same(rnd(1, 5000, R::f64), inf));
  EXPECT_TRUE(same(rnd(-1, 1024, R::f64), -inf));
  // float overflow
  EXPECT_TRUE(same(round_to(FLT_MAX, 0, Precision::f32), double(FLT_MAX)));
  EXPECT_TRUE(same(round_to(double(FLT_MAX) + 0x1p103, 0, Precision::f32), inf));  // tie -> even -> 2^128
  EXPECT_TRUE(same(round_to(double(FLT_MAX) + 0x1p102, 0, Precision::f32), double(FLT_MAX)));
  EXPECT_TRUE(same(round_to(1e300, 0, Precision::f32), inf));
  EXPECT_TRUE(same(round_to(-1e39, 0, Precision::f32), -inf));
}

// The hardware's double -> float conversion and float/double products and fmas
// are correctly rounded with subnormals (IEEE 754; no FTZ/DAZ in this build).
TEST(RefRound, AgreesWithHardwareRounding) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::uint64_t> bits;
  Mp x;
  for (int i = 0; i < 200000; ++i) {
    double d;
    std::uint64_t b = bits(rng);
    if (i % 2) {  // concentrate around float's subnormal and overflow ranges
      const int e = std::uniform_int_distribution<int>(-160, 130)(rng);
      d = std::ldexp(1.0 + double(b >> 12) * 0x1p-52, e) * ((b & 1) ? -1 : 1);
    } else {
      std::memcpy(&d, &b, sizeof d);
      if (!std::isfinite(d)) continue;
    }
    mpfr_set_d(x.v, d, MPFR_RNDN);
    ASSERT_TRUE(same(ref::round_to_format(x.v, R::f32), double(static_cast<float>(d)))) << std::hexfloat << d;
    ASSERT_TRUE(same(ref::round_to_format(x.v, R::f64), d));
    ASSERT_TRUE(same(round_to(d, 0, Precision::f32), double(static_cast<float>(d))));
  }
  // exact products and fmas landing in double's subnormal range
  std::uniform_real_distribution<double> u(1, 2);
  for (int i = 0; i < 200000; ++i) {
    const double a = std::ldexp(u(rng), -500 - int(rng() % 40)), b = std::ldexp(u(rng), -520 - int(rng() % 80));
    const double c = (i % 3 == 0) ? std::ldexp(u(rng), -1060 + int(rng() % 20)) * ((i & 8) ? -1 : 1) : 0.0;
    mpfr_set_d(x.v, a, MPFR_RNDN);
    mpfr_mul_d(x.v, x.v, b, MPFR_RNDN);  // exact at 600 bits
    mpfr_add_d(x.v, x.v, c, MPFR_RNDN);  // exact at 600 bits
    ASSERT_TRUE(same(ref::round_to_format(x.v, R::f64), std::fma(a, b, c))) << std::hexfloat << a << " " << b << " " << c;
    const float fa = static_cast<float>(std::ldexp(u(rng), -60 - int(rng() % 20)));
    const float fb = static_cast<float>(std::ldexp(u(rng), -60 - int(rng() % 20)));
    mpfr_set_d(x.v, fa, MPFR_RNDN);
    mpfr_mul_d(x.v, x.v, fb, MPFR_RNDN);
    const volatile float prod = fa * fb;
    ASSERT_TRUE(same(ref::round_to_format(x.v, R::f32), double(prod))) << std::hexfloat << fa << " " << fb;
  }
}

// Against MPFR's emulation of the target format: exponent range set to the
// format (emin/emax), the operation itself rounding into it, then
// mpfr_subnormalize with its ternary value; previous range restored.
double mpfr_emulated(mpfr_srcptr mant, long e, R f) {
  const mpfr_exp_t old_min = mpfr_get_emin(), old_max = mpfr_get_emax();
  const bool dbl = f == R::f64;
  mpfr_set_emin(dbl ? -1073 : -148);
  mpfr_set_emax(dbl ? 1024 : 128);
  mpfr_t y;
  mpfr_init2(y, dbl ? 53 : 24);
  int t = mpfr_mul_2si(y, mant, e, MPFR_RNDN);  // mant in [1/2, 1): inside any range
  t = mpfr_subnormalize(y, t, MPFR_RNDN);
  (void)t;
  const double r = mpfr_get_d(y, MPFR_RNDN);
  mpfr_clear(y);
  mpfr_set_emin(old_min);
  mpfr_set_emax(old_max);
  return r;
}

TEST(RefRound, AgreesWithMpfrSubnormalizeEmulation) {
  std::mt19937_64 rng(11);
  gmp_randstate_t st;
  gmp_randinit_default(st);
  gmp_randseed_ui(st, 99);
  Mp mant, x;
  for (int i = 0; i < 100000; ++i) {
    const R f = i % 2 ? R::f32 : R::f64;
    const long lo = f == R::f64 ? -1080 : -155, hi = f == R::f64 ? -1015 : -120;
    const long e = lo + long(rng() % std::uint64_t(hi - lo));
    mpfr_urandomb(mant.v, st);  // [0, 1), 600 bits
    if (i % 5 == 0) mpfr_set_d(mant.v, 0.5 + double(rng() % 8) / 16, MPFR_RNDN);  // ties and near ties
    if (mpfr_cmp_d(mant.v, 0.5) < 0) mpfr_add_d(mant.v, mant.v, 0.5, MPFR_RNDN);
    if (mpfr_cmp_ui(mant.v, 1) >= 0) continue;
    mpfr_mul_2si(x.v, mant.v, e, MPFR_RNDN);
    ASSERT_TRUE(same(ref::round_to_format(x.v, f), mpfr_emulated(mant.v, e, f))) << i << " e " << e;
  }
  gmp_randclear(st);
}

TEST(RefRound, DoubleDoubleSplit) {
  const ref::Precision g(256);
  ref::real third = ref::make(1.0);
  mpfr_div_ui(ref::m(third), ref::m(third), 3, MPFR_RNDN);
  double hi = 0, lo = 0;
  ref::to_double_double(third, hi, lo);
  EXPECT_EQ(hi, 1.0 / 3);
  Mp s;
  mpfr_set_d(s.v, hi, MPFR_RNDN);
  mpfr_add_d(s.v, s.v, lo, MPFR_RNDN);
  EXPECT_LT(log2_absdiff(s.v, ref::m(third)), -106 - 1);
  EXPECT_EQ(std::fabs(lo) <= std::ldexp(std::fabs(hi), -53), true);
}

}  // namespace
}  // namespace qc::reftest
