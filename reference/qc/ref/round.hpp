// qc::ref round: correct rounding of reference values to float and double,
// subnormals, overflow and signed zeros included.
//
// Method (one rounding, from the working-precision value): a value of MPFR
// exponent E (x = m 2^E, 1/2 <= |m| < 1) is rounded to nearest-even at
//   p_eff = p                      if E >= emin   (normal range)
//   p_eff = p - (emin - E)         otherwise      (subnormal: fixed quantum)
// bits, where p = 24 / 53 and emin = -125 / -1021 is the MPFR exponent of the
// smallest normal number. p_eff == 0 (x in [q/2, q), q the smallest
// subnormal) rounds to q unless x == q/2 (tie -> 0, even); p_eff < 0 -> 0.
// A rounded magnitude >= 2^emax (emax = 128 / 1024) overflows to Inf. The
// tests check this against MPFR's own emin/emax + mpfr_subnormalize (with the
// exponent range set, see LLVM libc's pitfall) and against the hardware.
#pragma once

#include <mpfr.h>

#include <cmath>
#include <limits>

#include "qc/ref/real.hpp"

namespace qc::ref {

enum class Format : std::uint8_t { f32, f64 };

struct FormatSpec {
  int p;             // significand bits
  mpfr_exp_t emin;   // MPFR exponent of the smallest normal
  mpfr_exp_t emax;   // largest MPFR exponent of a finite value
};
constexpr FormatSpec format_spec(Format f) { return f == Format::f32 ? FormatSpec{24, -125, 128} : FormatSpec{53, -1021, 1024}; }

// x rounded to nearest-even in format f, returned as a double (exact: every
// float is a double).
inline double round_to_format(mpfr_srcptr x, Format f) {
  if (mpfr_nan_p(x)) return std::numeric_limits<double>::quiet_NaN();
  const bool negative = mpfr_signbit(x) != 0;
  const double inf = std::numeric_limits<double>::infinity();
  if (mpfr_inf_p(x)) return negative ? -inf : inf;
  if (mpfr_zero_p(x)) return negative ? -0.0 : 0.0;
  const FormatSpec fs = format_spec(f);
  const mpfr_exp_t e = mpfr_get_exp(x);
  // Normal range of double: mpfr_get_d is exactly this one rounding to 53 bits
  // (round to nearest-even; a carry past the largest finite double gives Inf).
  if (f == Format::f64 && e >= fs.emin) return mpfr_get_d(x, MPFR_RNDN);
  const mpfr_exp_t p_eff = e >= fs.emin ? fs.p : fs.p - (fs.emin - e);
  if (p_eff <= 0) {
    const mpfr_exp_t e_tiny = fs.emin - fs.p + 1;  // MPFR exponent of the smallest subnormal q
    const double q = std::ldexp(1.0, static_cast<int>(e_tiny - 1));
    bool up = false;
    if (p_eff == 0)  // |x| in [q/2, q): q unless |x| == q/2 (tie to even 0)
      up = negative ? mpfr_cmp_si_2exp(x, -1, e_tiny - 2) < 0 : mpfr_cmp_ui_2exp(x, 1, e_tiny - 2) > 0;
    const double v = up ? q : 0.0;
    return negative ? -v : v;
  }
  static thread_local real t;
  mpfr_set_prec(m(t), p_eff);
  mpfr_set(m(t), x, MPFR_RNDN);
  if (mpfr_get_exp(m(t)) > fs.emax) return negative ? -inf : inf;
  return mpfr_get_d(m(t), MPFR_RNDN);  // exact
}
inline double round_to_format(const real& x, Format f) { return round_to_format(m(x), f); }

}  // namespace qc::ref

namespace qc::ref {

// x as a double-double: hi = x rounded to nearest double, lo = (x - hi)
// rounded to nearest double (x - hi is formed exactly). hi == +-Inf -> lo = 0.
inline void to_double_double(mpfr_srcptr x, double& hi, double& lo) {
  hi = round_to_format(x, Format::f64);
  if (!std::isfinite(hi)) {
    lo = std::isnan(hi) ? hi : 0.0;
    return;
  }
  static thread_local real d;
  mpfr_set_prec(m(d), mpfr_get_prec(x) + 2);
  mpfr_sub_d(m(d), x, hi, MPFR_RNDN);  // exact: x and hi are multiples of x's last-bit quantum
  lo = round_to_format(m(d), Format::f64);
}
inline void to_double_double(const real& x, double& hi, double& lo) { to_double_double(m(x), hi, lo); }

}  // namespace qc::ref
