// sin and cos of long double arguments in double-double (AVX2+FMA, four
// lanes): the sines and cosines of the double ops (from_axis_angle, from_euler,
// euler_to_matrix, slerp), whose working type is x87 long double.
//
// Why: glibc's ldbl-96 sinl and cosl cost 80-100 ns a call on the AMD EPYC
// bench machine -- every |x| > pi/4 goes through the generic Payne-Hanek
// reduction (__kernel_rem_pio2, 20-31 % of from_euler<double> under perf) --
// and were most of the time of those ops (from_euler<double>: 932 ns, six
// calls). This kernel takes about one call's time for four arguments.
//
// What it gives: sin x and cos x as hi + lo with a relative error below
// 2^-74 (proof below), so after the conversion to long double (one rounding)
// the result is within 0.5 + 2^-10 ulps of long double, inside the 1 ulp
// glibc documents for sinl and cosl and what the ops' error analyses assume.
// It declines (qc/trig.hpp then calls libm) NaN, Inf, |x| > 2^20 and
// 0 < |x| < 2^-900 (x rounded to double), and x within 2^-60 of a nonzero
// multiple of pi/2.
//
// Algorithm (the table method of Tang 1990 and CRlibm's sin/cos, with a
// 128-entry table): x = N pi/64 + r, |r| <= pi/128; sin x = S cos r + C sin r
// and cos x = C cos r - S sin r with S, C = sin, cos (k pi/64), k = N mod 128,
// from the table in double-double; sin r and cos r by their Taylor series,
// the leading terms in double-double. Low parts are carried as corrections,
// not renormalised after each step (|lo| up to 2^-26 |hi|; the bounds below
// carry them): each TwoSum left out is ~15 cycles of a dependent chain that
// is the kernel's whole cost.
//
// Error analysis. u = 2^-53; a product's error is exact by FMA, TwoSum and
// FastTwoSum (|a| >= |b|) are exact; every other operation rounds once
// (relative u). rho = 0.02455 bounds |r|; |S|, |C| <= 1.
// 1. N = round(xh 64/pi): the FMA adds the rounding constant to the exact
//    product, and |xh| <= 2^20 makes xh (64/pi - inv_step) and xl 64/pi below
//    2^-28.6 each, so |r| <= (1/2 + 2^-27.6) pi/64 < rho. r0 = xh - N P1 in
//    one FMA is exact: N P1 is a multiple of ulp(P1) = 2^-57, and N != 0 only
//    for |xh| >= 2^-6, a multiple of 2^-58; |r0| < 2^-5.3 fits in 53 bits.
// 2. x - N pi/64 = r0 - (ph + pl) + xl - N P3 - N d, with N P2 = ph + pl
//    exactly and d = pi/64 - P1 - P2 - P3 (|N d| < 2^-144). TwoSums give
//    r0 - ph = a + ae, a + xl = rh + be; rl = ((ae + be) - pl) - N P3 in
//    three roundings of values below u (2 |r| + |xl|) + 2^-86.5 (|pl| <=
//    2^-87.5, |N P3| <= 2^-89.6, |xl| <= u |xh| <= 2^-33): the computed
//    r^ = rh + rl is within E_r = 2^-103 |r| + 2^-135 of r. (For N = 0 it is
//    x itself.) Steps 3-6 bound the error against sin r^, cos r^; E_r is added
//    at the end (the derivatives are at most 1).
// 3. zh + zl = r^2 to 2^-103 relative (rh^2 exactly as zh plus an FMA error,
//    2 rh rl added in one rounding, rl^2 dropped); z2 = zh (zh + 2 zl) = z^2
//    to 2.01u.
// 4. sin r = r (1 + U), U = z S1 + T, T = z^2 (S2 + z (S3 + z S4)), the
//    Taylor coefficients (S4's successor term is below rho^10 / 11! <
//    2^-78.7). T <= rho^4 / 120 < 2^-28.3, in double to 4.53u (z2 2.01u, the
//    coefficient S2 u/2, Horner's last FMA u -- the earlier ones are scaled by
//    z S3 / S2 < 2^-16 --, the product u): 2^-79.1. z S1 in double-double
//    (the cross terms rounded on values below 2^-66) and T added: the sum's
//    rounding u |T| < 2^-81.3, so U's error is below 2^-77.7. v = r^ U in the
//    same way (rl ul dropped: 2^-80.3 |r|; rh ul rounded: 2^-81.3 |r|); r^ +
//    v by FastTwoSum (|v| < 2^-13 |r|) and the corrections in two roundings
//    (2^-81.2 |r| + 2^-139): sin r^ within e_s = 2^-77 |r| + 2^-138.
// 5. cos r = 1 - z/2 + T', T' = z^2 (C2 + z (C3 + z (C4 + z C5))) (the next
//    term below rho^12 / 12! < 2^-93). T' < rho^4 / 24 < 2^-25.98 in double
//    to 4.53u as T: 2^-76.8; 1 - zh/2 by FastTwoSum, its error, -zl/2 and T'
//    summed in two roundings (2^-79): cos r^ within e_c = 2^-76.5.
// 6. sin x = S c + C s (cos x = C c - S s the same with S -> -S, C -> S):
//    the high products exact, one TwoSum, the cross terms and the errors
//    summed in double: the roundings and the dropped Sl crl come to
//    4 u 2^-25.98 |S| = 2^-77 |S| (the ones scaled by |s| or u^2 are below
//    2^-105), the table's own 2^-106, and e_c |S| + e_s |C| + E_r: in all
//    2^-75.7 |S| + 2^-77 |r| + 2^-105.
//    k = 0, 64: S = 0 and C = +-1 make every step exact, sin x = +-sin r^:
//    2^-77 + E_r / |r| relative, below 2^-74.6 for |r| >= 2^-60 (the kernel
//    declines smaller r there unless N = 0, where E_r = 0). Other k: |S| >=
//    sin(pi/64) and |sin x| >= |S| cos rho - sin rho >= 0.49 |S|, so the
//    relative error is below 2^-75.7 / 0.49 + (2^-77 rho + 2^-105) /
//    (0.49 sin(pi/64)) < 2^-74.4. cos x likewise (k = 32, 96: C = 0).
// tests/src/test_trig_dd.cpp measures the kernel against __float128 sinq and
// cosq on the ops' arguments, random long doubles and arguments next to
// multiples of pi/64 and pi/2 (worst 2^-76.34), and checks the table.
#pragma once

#include <array>
#include <cstdint>

#include "qc/fma.hpp"

namespace qc::detail::trig_dd {

// pi/64 as P1 + P2 + P3 (each the double nearest what is left) and 64/pi.
inline constexpr double P1 = 0x1.921fb54442d18p-5, P2 = 0x1.1a62633145c07p-59, P3 = -0x1.f1976b7ed8fbcp-115,
                        inv_step = 0x1.45f306dc9c883p+4, round_magic = 0x1.8p52;
// -1/6 in double-double; the Taylor tails in double.
inline constexpr double S1h = -0x1.5555555555555p-3, S1l = -0x1.5555555555555p-57;
inline constexpr double S2 = 0x1.1111111111111p-7, S3 = -0x1.a01a01a01a01ap-13, S4 = 0x1.71de3a556c734p-19;
inline constexpr double C2 = 0x1.5555555555555p-5, C3 = -0x1.6c16c16c16c17p-10, C4 = 0x1.a01a01a01a01ap-16,
                        C5 = -0x1.27e4fb7789f5cp-22;

// sin(k pi/64) for k = 0..32, each the double-double nearest it (hi, lo),
// printed by scripts/trig_dd_table.py (mpmath at 400 bits).
inline constexpr double quadrant[33][2] = {
    {0x0.0p+0, 0x0.0p+0},
    {0x1.91f65f10dd814p-5, -0x1.912bd0d569a90p-61},
    {0x1.917a6bc29b42cp-4, -0x1.e2718d26ed688p-60},
    {0x1.2c8106e8e613ap-3, 0x1.13000a89a11e0p-58},
    {0x1.8f8b83c69a60bp-3, -0x1.26d19b9ff8d82p-57},
    {0x1.f19f97b215f1bp-3, -0x1.42deef11da2c4p-57},
    {0x1.294062ed59f06p-2, -0x1.5d28da2c4612dp-56},
    {0x1.58f9a75ab1fddp-2, -0x1.efdc0d58cf620p-62},
    {0x1.87de2a6aea963p-2, -0x1.72cedd3d5a610p-57},
    {0x1.b5d1009e15cc0p-2, 0x1.5b362cb974183p-57},
    {0x1.e2b5d3806f63bp-2, 0x1.e0d891d3c6841p-58},
    {0x1.073879922ffeep-1, -0x1.a5a014347406cp-55},
    {0x1.1c73b39ae68c8p-1, 0x1.b25dd267f6600p-55},
    {0x1.30ff7fce17035p-1, -0x1.efcc626f74a6fp-57},
    {0x1.44cf325091dd6p-1, 0x1.8076a2cfdc6b3p-57},
    {0x1.57d69348ceca0p-1, -0x1.75720992bfbb2p-55},
    {0x1.6a09e667f3bcdp-1, -0x1.bdd3413b26456p-55},
    {0x1.7b5df226aafafp-1, -0x1.0f537acdf0ad7p-56},
    {0x1.8bc806b151741p-1, -0x1.2c5e12ed1336dp-55},
    {0x1.9b3e047f38741p-1, -0x1.30ee286712474p-55},
    {0x1.a9b66290ea1a3p-1, 0x1.9f630e8b6dac8p-60},
    {0x1.b728345196e3ep-1, -0x1.bc69f324e6d61p-55},
    {0x1.c38b2f180bdb1p-1, -0x1.6e0b1757c8d07p-56},
    {0x1.ced7af43cc773p-1, -0x1.e7b6bb5ab58aep-58},
    {0x1.d906bcf328d46p-1, 0x1.457e610231ac2p-56},
    {0x1.e212104f686e5p-1, -0x1.014c76c126527p-55},
    {0x1.e9f4156c62ddap-1, 0x1.760b1e2e3f81ep-55},
    {0x1.f0a7efb9230d7p-1, 0x1.52c7adc6b4989p-56},
    {0x1.f6297cff75cb0p-1, 0x1.562172a361fd3p-56},
    {0x1.fa7557f08a517p-1, -0x1.7a0a8ca13571fp-55},
    {0x1.fd88da3d12526p-1, -0x1.87df6378811c7p-55},
    {0x1.ff621e3796d7ep-1, -0x1.c57bc2e24aa15p-57},
    {0x1.0000000000000p+0, 0x0.0p+0},
};

// sin(k pi/64) for k = 0..127 from the quarter turn above (sin(pi - a) =
// sin a, sin(pi + a) = -sin a): hi[k], lo[k]; cos(k pi/64) is entry k + 32.
struct Table {
  std::array<double, 128> hi, lo;
};
inline constexpr Table table = [] {
  Table t{};
  for (int k = 0; k < 128; ++k) {
    const int m = k & 63, q = m <= 32 ? m : 64 - m;
    const double sign = k < 64 ? 1.0 : -1.0;
    t.hi[k] = sign * quadrant[q][0];
    t.lo[k] = sign * quadrant[q][1];
  }
  return t;
}();

#if defined(__GNUC__) && defined(__x86_64__)
// a + b = s + e exactly when |a| >= |b| (or a = 0): FastTwoSum (Dekker),
// half of TwoSum's latency.
__attribute__((target("avx2,fma"), always_inline)) inline void fast_two_sum4(__m256d a, __m256d b, __m256d& s,
                                                                             __m256d& e) {
  s = _mm256_add_pd(a, b);
  e = _mm256_sub_pd(b, _mm256_sub_pd(s, a));
}

// a b + g d = h + l for double-doubles a, b, g, d (low parts as corrections):
// the products of the high parts exact, the cross terms in double, one TwoSum
// and one renormalisation (step 6).
__attribute__((target("avx2,fma"), always_inline)) inline void sum_products_dd4(__m256d ah, __m256d al, __m256d bh,
                                                                                __m256d bl, __m256d gh, __m256d gl,
                                                                                __m256d dh, __m256d dl, __m256d& h,
                                                                                __m256d& l) {
  const __m256d p = _mm256_mul_pd(ah, bh), pe = _mm256_fmsub_pd(ah, bh, p);
  const __m256d q = _mm256_mul_pd(gh, dh), qe = _mm256_fmsub_pd(gh, dh, q);
  __m256d t, te;
  two_sum4(p, q, t, te);
  const __m256d cross =
      _mm256_add_pd(_mm256_fmadd_pd(ah, bl, _mm256_mul_pd(al, bh)), _mm256_fmadd_pd(gh, dl, _mm256_mul_pd(gl, dh)));
  fast_two_sum4(t, _mm256_add_pd(_mm256_add_pd(te, _mm256_add_pd(pe, qe)), cross), h, l);
}

// sin x = sh + sl, cos x = ch + cl lane by lane, for x = xh + xl (xl the
// low half of a long double: |xl| <= 2^-53 |xh|); returns the lanes it covers
// (bit i: lane i). The others are computed with x = 0 (no FE_INVALID from
// Inf arithmetic) and must be replaced by the caller. Inlined into its
// caller: called out of line, it returned with the upper halves of the
// vector registers dirty (GCC saw only AVX callers and left out vzeroupper)
// and the next SSE code stalled (sincos_x 190 instead of 55 ns).
__attribute__((target("avx2,fma"), always_inline)) inline int sincos_dd4(__m256d xh, __m256d xl, __m256d& sh, __m256d& sl,
                                                          __m256d& ch, __m256d& cl) {
  const __m256d sign = _mm256_set1_pd(-0.0), ax = _mm256_andnot_pd(sign, xh);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d in_range = _mm256_and_pd(
      _mm256_cmp_pd(ax, _mm256_set1_pd(0x1p20), _CMP_LE_OQ),
      _mm256_or_pd(_mm256_cmp_pd(ax, _mm256_set1_pd(0x1p-900), _CMP_GE_OQ), _mm256_cmp_pd(ax, zero, _CMP_EQ_OQ)));
  const __m256d x = _mm256_and_pd(in_range, xh), x_lo = _mm256_and_pd(in_range, xl);
  const __m256d magic = _mm256_set1_pd(round_magic);
  const __m256d fn = _mm256_sub_pd(_mm256_fmadd_pd(x, _mm256_set1_pd(inv_step), magic), magic);
  // Steps 1-2: r = x - N pi/64 = rh + rl.
  const __m256d r0 = _mm256_fnmadd_pd(fn, _mm256_set1_pd(P1), x);
  const __m256d ph = _mm256_mul_pd(fn, _mm256_set1_pd(P2)), pl = _mm256_fmsub_pd(fn, _mm256_set1_pd(P2), ph);
  __m256d a, ae, rh, be;
  two_sum4(r0, _mm256_sub_pd(zero, ph), a, ae);
  two_sum4(a, x_lo, rh, be);
  const __m256d rl = _mm256_fnmadd_pd(fn, _mm256_set1_pd(P3), _mm256_sub_pd(_mm256_add_pd(ae, be), pl));
  // Step 3: z = r^2 = zh + zl; z2 = z^2 (zh (zh + 2 zl): the tails' bound).
  const __m256d zh = _mm256_mul_pd(rh, rh);
  const __m256d zl = _mm256_fmadd_pd(_mm256_add_pd(rh, rh), rl, _mm256_fmsub_pd(rh, rh, zh));
  const __m256d z2 = _mm256_mul_pd(zh, _mm256_fmadd_pd(_mm256_set1_pd(2.0), zl, zh));
  // Step 4: u = z S1 + tail = uh + ul, v = r u = vh + vl, sin r = r + v.
  const __m256d s_tail = _mm256_mul_pd(
      z2, _mm256_fmadd_pd(zh, _mm256_fmadd_pd(zh, _mm256_set1_pd(S4), _mm256_set1_pd(S3)), _mm256_set1_pd(S2)));
  const __m256d s1h = _mm256_set1_pd(S1h);
  const __m256d uh = _mm256_mul_pd(zh, s1h);
  const __m256d ul = _mm256_add_pd(
      _mm256_fmadd_pd(zh, _mm256_set1_pd(S1l), _mm256_fmadd_pd(zl, s1h, _mm256_fmsub_pd(zh, s1h, uh))), s_tail);
  const __m256d vh = _mm256_mul_pd(rh, uh);
  const __m256d vl = _mm256_fmadd_pd(rh, ul, _mm256_fmadd_pd(rl, uh, _mm256_fmsub_pd(rh, uh, vh)));
  __m256d srh, se;
  fast_two_sum4(rh, vh, srh, se);  // |v| < 2^-13 |r|
  const __m256d srl = _mm256_add_pd(_mm256_add_pd(se, rl), vl);
  // Step 5: cos r = (1 - z/2) + (-zl/2 + z^2 C(z)).
  const __m256d c_tail = _mm256_mul_pd(
      z2, _mm256_fmadd_pd(
              zh,
              _mm256_fmadd_pd(zh, _mm256_fmadd_pd(zh, _mm256_set1_pd(C5), _mm256_set1_pd(C4)), _mm256_set1_pd(C3)),
              _mm256_set1_pd(C2)));
  const __m256d half = _mm256_set1_pd(0.5);
  __m256d crh, ce;
  fast_two_sum4(one, _mm256_mul_pd(zh, _mm256_set1_pd(-0.5)), crh, ce);
  const __m256d crl = _mm256_add_pd(_mm256_fnmadd_pd(zl, half, ce), c_tail);
  // Step 6: rotate by k pi/64 (the table), k = N mod 128 (N's low bits in
  // the magic sum, two's complement): sin x = S c + C s, cos x = C c - S s.
  const __m256i n = _mm256_castpd_si256(_mm256_add_pd(fn, magic));
  const __m256i k = _mm256_and_si256(n, _mm256_set1_epi64x(127));
  const __m256i kc = _mm256_and_si256(_mm256_add_epi64(n, _mm256_set1_epi64x(32)), _mm256_set1_epi64x(127));
  const __m256d Sh = _mm256_i64gather_pd(table.hi.data(), k, 8), Sl = _mm256_i64gather_pd(table.lo.data(), k, 8);
  const __m256d Ch = _mm256_i64gather_pd(table.hi.data(), kc, 8), Cl = _mm256_i64gather_pd(table.lo.data(), kc, 8);
  sum_products_dd4(Sh, Sl, crh, crl, Ch, Cl, srh, srl, sh, sl);
  sum_products_dd4(Ch, Cl, crh, crl, _mm256_xor_pd(Sh, sign), _mm256_xor_pd(Sl, sign), srh, srl, ch, cl);
  // x = +-0: sin x = x (the sign kept, as libm), cos x = 1 (from the sums).
  const __m256d x_zero = _mm256_cmp_pd(x, zero, _CMP_EQ_OQ);
  sh = _mm256_blendv_pd(sh, x, x_zero);
  sl = _mm256_blendv_pd(sl, x, x_zero);
  // Declined: r within 2^-60 of a nonzero multiple of pi/2 (k = 0 mod 32).
  const __m256d on_axis = _mm256_andnot_pd(
      _mm256_cmp_pd(fn, zero, _CMP_EQ_OQ),
      _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(n, _mm256_set1_epi64x(31)), _mm256_setzero_si256())));
  const __m256d near_axis =
      _mm256_and_pd(on_axis, _mm256_cmp_pd(_mm256_andnot_pd(sign, rh), _mm256_set1_pd(0x1p-60), _CMP_LT_OQ));
  return _mm256_movemask_pd(_mm256_andnot_pd(near_axis, in_range));
}
#endif

}  // namespace qc::detail::trig_dd
