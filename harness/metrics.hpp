// Error metrics, shared by properties, fuzzers and reports.
//
// Exact values arrive as double-double pairs (hi + lo, ~106 bits) from the
// reference dispatcher, so every metric here is plain double arithmetic.
//
//   ulp(x)            glibc's definition, in the TARGET format: 2^(e - p + 1) for
//                     normal x with exponent e and precision p; the smallest
//                     subnormal for zero and subnormals. x is first rounded to
//                     the target, so an exact 1 - 2^-300 has the ulp of 1.
//   ulp_error         componentwise |r - e| / ulp(e); 0.5 = correctly rounded.
//   normwise_error    max_i |r_i - e_i| / ulp(||e||) over a quaternion or vector,
//                     per column for matrices (the gate's metric: componentwise
//                     error is unbounded under cancellation, normwise is not).
//   angular_error     angle of the rotation r^-1 e, radians.
//   bits_of_error     log2(1 + n) for results n floats apart (Herbie).
//   Special values    NaN vs NaN is 0; NaN vs a number is +inf; equal infinities
//                     are 0; +0 and -0 are equal.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <span>

#include "harness/values.hpp"

namespace qc::harness {

struct Exact {
  double hi = 0, lo = 0;
  // (x - hi - lo) * 2^tail_shift: the part of a tiny x (|x| < tiny_exact) that
  // lo cannot carry, because doubles stop at 2^-1074. Without it a double
  // result below ~2^-968 is measured in whole ulps (a 0.500004-ulp error read
  // as 1 ulp: a fuzz finding against qc<double> inverse). 0 elsewhere.
  double tail = 0;
};
inline constexpr int tail_shift = 1100;
inline constexpr double tiny_exact = 0x1p-900;

constexpr int mantissa_bits(Precision p) { return p == Precision::f32 ? 24 : 53; }
constexpr int min_exponent(Precision p) { return p == Precision::f32 ? -126 : -1022; }

inline double round_to_target(double x, Precision p) {
  return p == Precision::f32 ? static_cast<double>(static_cast<float>(x)) : x;
}

// 2^k for k in [-1074, 1023], exact: built from its bits instead of a
// libm ldexp call (the metric runs for every checked sample; ldexp and ilogb
// were ~5% of a to_matrix sample's time, bench --qc_throughput).
constexpr double pow2(int k) {
  if (k >= -1022) return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52);
  return std::bit_cast<double>(std::uint64_t{1} << (k + 1074));  // subnormal
}

// ulp of x (taken in the target format); NaN for NaN or Inf.
inline double ulp(double x, Precision p) {
  if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
  const double r = std::fabs(round_to_target(x, p));
  if (std::isinf(r)) return pow2((p == Precision::f32 ? 128 : 1024) - mantissa_bits(p));
  const int emin = min_exponent(p);
  const double smallest = pow2(emin - mantissa_bits(p) + 1);
  // The exponent field: r's binary exponent when r is normal in double; a
  // zero or subnormal double is below emin in either format.
  const int biased = static_cast<int>(std::bit_cast<std::uint64_t>(r) >> 52);
  if (biased == 0) return smallest;
  const int e = biased - 1023;
  if (e < emin) return smallest;
  return pow2(e - mantissa_bits(p) + 1);
}

// |r - e| in double, with e = hi + lo: (r - hi) is exact when r is close to hi
// (Sterbenz) and accurate to a relative 2^-53 otherwise — ample for an error.
inline double abs_diff(double r, Exact e) { return std::fabs((r - e.hi) - e.lo); }

// |r - e| * 2^tail_shift for tiny e (|e.hi| < tiny_exact, r near it): r - hi
// and then - lo are exact (all multiples of 2^-1074, far below 2^-900), and the
// scaled difference is formed with the tail at full resolution.
inline double scaled_abs_diff(double r, Exact e) {
  return std::fabs(std::ldexp((r - e.hi) - e.lo, tail_shift) - e.tail);
}
inline bool tiny(Exact e, Precision p) { return p == Precision::f64 && std::fabs(e.hi) < tiny_exact; }

inline double special_error(double r, Exact e, bool& handled) {
  handled = true;
  const bool rn = std::isnan(r), en = std::isnan(e.hi);
  if (rn || en) return (rn && en) ? 0.0 : std::numeric_limits<double>::infinity();
  if (std::isinf(r) || std::isinf(e.hi)) return r == e.hi ? 0.0 : std::numeric_limits<double>::infinity();
  handled = false;
  return 0.0;
}

inline double ulp_error(double r, Exact e, Precision p) {
  bool handled = false;
  const double s = special_error(r, e, handled);
  if (handled) return s;
  if (tiny(e, p)) return scaled_abs_diff(r, e) / std::ldexp(ulp(e.hi + e.lo, p), tail_shift);
  return abs_diff(r, e) / ulp(e.hi + e.lo, p);
}

// Normwise error of one group (vector, quaternion, matrix column).
inline double normwise_error(std::span<const double> r, std::span<const Exact> e, Precision p) {
  double worst = 0.0, max_diff = 0.0;
  double scale = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    bool handled = false;
    const double s = special_error(r[i], e[i], handled);
    if (handled) {
      worst = std::max(worst, s);
      continue;
    }
    max_diff = std::max(max_diff, abs_diff(r[i], e[i]));
    scale = std::max(scale, std::fabs(e[i].hi));
  }
  if (max_diff == 0.0) return worst;
  if (p == Precision::f64 && scale < tiny_exact) {
    // Every component is tiny: the differences at the tails' resolution.
    double scaled = 0.0, n2 = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (std::isnan(r[i]) || std::isinf(r[i])) continue;
      scaled = std::max(scaled, scaled_abs_diff(r[i], e[i]));
      const double t = e[i].hi / scale;
      n2 += t * t;
    }
    return std::max(worst, scaled / std::ldexp(ulp(scale * std::sqrt(n2), p), tail_shift));
  }
  // ||e|| by a scaled sum of squares (no overflow for huge e), hi parts only:
  // their relative error 2^-53 cannot move ||e|| across a binade except within
  // 2^-53 of a power of two, where rounding to the target decides anyway.
  double ss = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double t = e[i].hi / scale;
    ss += t * t;
  }
  const double n = scale * std::sqrt(ss);
  return std::max(worst, max_diff / ulp(n, p));
}

inline double bits_of_error(double ulps) {
  if (std::isnan(ulps)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(ulps)) return 64.0;
  return std::log2(1.0 + ulps);
}

// Angle (radians) of the rotation taking r to e, both scaled to unit length
// first (so tiny or huge quaternions neither underflow nor overflow), sign-
// insensitive: 4 atan2(|r - s e|, |r + s e|) with s = sign(r.e), which stays
// accurate for tiny angles where 2 acos|r.e| loses half the digits. NaN when
// either is zero (no rotation to compare).
inline double angular_error(std::span<const double> r, std::span<const Exact> e) {
  double sr = 0.0, se = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    sr = std::max(sr, std::fabs(r[i]));
    se = std::max(se, std::fabs(e[i].hi));
  }
  if (!(sr > 0.0) || !(se > 0.0) || !std::isfinite(sr)) return std::numeric_limits<double>::quiet_NaN();
  std::array<double, 4> a{}, b{};
  double d = 0.0, na = 0.0, nb = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    a[i] = r[i] / sr;
    b[i] = (e[i].hi / se) + (e[i].lo / se);
    d += a[i] * b[i];
    na += a[i] * a[i];
    nb += b[i] * b[i];
  }
  const double s = d < 0 ? -1.0 : 1.0;
  const double ia = 1.0 / std::sqrt(na), ib = s / std::sqrt(nb);
  double minus = 0.0, plus = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const double x = a[i] * ia, y = b[i] * ib;
    minus += (x - y) * (x - y);
    plus += (x + y) * (x + y);
  }
  return 4.0 * std::atan2(std::sqrt(minus), std::sqrt(plus));
}

}  // namespace qc::harness
