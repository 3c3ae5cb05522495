// qc::ref::atan2 (double seed + one correction, real.hpp) against MPFR's
// correctly rounded mpfr_atan2 at the same precision, at 128 and 256 bits:
// random, tiny and huge ratios, every quadrant, near the axes and the branch
// cut, and exponents far outside double's range.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "qc/ref/real.hpp"

namespace qc::reftest {
namespace {

namespace R = qc::ref;

// |a - b| in ulps of b at precision p (0 when equal).
double ulps(const R::real& a, mpfr_srcptr b, mpfr_prec_t p) {
  if (mpfr_equal_p(R::m(a), b)) return 0;
  mpfr_t d;
  mpfr_init2(d, 4 * p);
  mpfr_sub(d, R::m(a), b, MPFR_RNDN);
  mpfr_abs(d, d, MPFR_RNDN);
  mpfr_mul_2si(d, d, static_cast<long>(p) - mpfr_get_exp(b), MPFR_RNDN);
  const double r = mpfr_get_d(d, MPFR_RNDN);
  mpfr_clear(d);
  return r;
}

TEST(RefAtan2, WithinTwoUlpsOfMpfrAtan2) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int bits : {64, 128, 256}) {
    const R::Precision guard(bits);
    R::Scratch<3> s;
    mpfr_t want;
    mpfr_init2(want, bits);
    double worst = 0;
    int fallbacks_exact = 0;
    for (int n = 0; n < 20000; ++n) {
      double y = uni(rng), x = uni(rng);
      long ey = 0, ex = 0;
      switch (n % 8) {
        case 1: ey = -static_cast<long>(rng() % 3000); break;      // tiny ratio
        case 2: ex = -static_cast<long>(rng() % 3000); break;      // huge ratio (near +-pi/2)
        case 3: ey = ex = static_cast<long>(rng() % 4000) - 2000; break;  // outside double's range
        case 4: y = std::ldexp(y, -static_cast<int>(rng() % 60)); x = -std::fabs(x); break;  // near the cut
        case 5: x = std::ldexp(x, -static_cast<int>(rng() % 60)); break;                     // near +-pi/2
        case 6: y = std::round(y * 4), x = std::round(x * 4); break;                          // small integers, zeros
        default: break;
      }
      R::set(s[0], y), R::set(s[1], x);
      mpfr_mul_2si(R::m(s[0]), R::m(s[0]), ey, MPFR_RNDN);
      mpfr_mul_2si(R::m(s[1]), R::m(s[1]), ex, MPFR_RNDN);
      R::atan2(s[2], s[0], s[1]);
      mpfr_atan2(want, R::m(s[0]), R::m(s[1]), MPFR_RNDN);
      if (mpfr_zero_p(want)) {
        EXPECT_TRUE(mpfr_equal_p(R::m(s[2]), want) && mpfr_signbit(R::m(s[2])) == mpfr_signbit(want)) << y << " " << x;
        ++fallbacks_exact;
        continue;
      }
      const double u = ulps(s[2], want, bits);
      worst = std::max(worst, u);
      EXPECT_LE(u, 2.0) << bits << " bits: atan2(" << y << " 2^" << ey << ", " << x << " 2^" << ex << ")";
    }
    mpfr_clear(want);
    std::printf("  %3d bits: worst %.3f ulp (%d zero results, compared exactly)\n", bits, worst, fallbacks_exact);
  }
}

}  // namespace
}  // namespace qc::reftest
