// Shared helpers of the reference tests.
#pragma once

#include <mpfr.h>

#include <array>
#include <cmath>
#include <initializer_list>

#include "harness/reference.hpp"
#include "qc/ref/ref.hpp"

namespace qc::reftest {

using harness::Call;
using harness::Op;

inline Call make_call(Op op, std::initializer_list<double> in, int order = 0) {
  Call c;
  c.op = op;
  c.order = euler_order(order);
  for (double x : in) c.in.push(x);
  return c;
}

// 16 MPFR numbers of a fixed precision.
struct MpOut {
  explicit MpOut(mpfr_prec_t p = 1200) {
    for (std::size_t i = 0; i < 16; ++i) mpfr_init2(v[i], p), ptr[i] = v[i];
  }
  ~MpOut() {
    for (auto& x : v) mpfr_clear(x);
  }
  MpOut(const MpOut&) = delete;
  MpOut& operator=(const MpOut&) = delete;
  std::array<mpfr_t, 16> v;
  std::array<mpfr_ptr, 16> ptr{};
};

// max_i |a_i - b_i| as a double log2 (-inf for equal), and max_i |b_i| as log2.
inline double log2_absdiff(mpfr_srcptr a, mpfr_srcptr b) {
  mpfr_t d;
  mpfr_init2(d, 1300);
  mpfr_sub(d, a, b, MPFR_RNDN);
  mpfr_abs(d, d, MPFR_RNDN);
  double r = -INFINITY;
  if (!mpfr_zero_p(d)) {
    long e = 0;
    const double m = mpfr_get_d_2exp(&e, d, MPFR_RNDN);
    r = std::log2(m) + static_cast<double>(e);
  }
  mpfr_clear(d);
  return r;
}
inline double log2_abs(mpfr_srcptr a) {
  if (mpfr_zero_p(a)) return -INFINITY;
  long e = 0;
  const double m = std::fabs(mpfr_get_d_2exp(&e, a, MPFR_RNDN));
  return std::log2(m) + static_cast<double>(e);
}

}  // namespace qc::reftest
