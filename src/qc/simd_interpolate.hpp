// AVX2 kernel of qc<float> nlerp: nlerp_x<double>'s arithmetic (qc/
// interpolate.hpp) in four double lanes -- the blend, |c|^2 summed in its
// order, the quotients and the per-component error bounds -- without FMA
// (the target is "avx2" alone; in a build for the x86-64 baseline nothing
// can be contracted, see qc/simd_rotation.hpp), so the values and bounds are
// the scalar path's bit for bit and Ziv's test decides the same components. Where it
// cannot decide (the shorter arc's sign not settled by the fast dot test, a
// blend that is zero or not finite -- NaN and Inf inputs land here -- or an
// undecided component) it returns false and nlerp takes the scalar path:
// the results are the scalar path's exactly (tests/src/test_interpolate.cpp)
// -- in a build for the x86-64 baseline: where the build's flags let the
// compiler contract the scalar path's s a + u b into an FMA (-march=haswell),
// its r differs in the last bits, and a tiny component rounded normwise can
// differ by an ulp of itself (both within half an ulp normwise).
// Also qc<double>'s kernels: nlerp_fma and slerp_dd (double-double with
// FMA, correctly rounded where they decide; see each).
// Internal to the op headers; callers check have_interpolate_kernel and
// use_fma_kernels() (AVX2 present).
#pragma once

#include <cmath>

#include "qc/detail.hpp"
#include "qc/fma.hpp"
#include "qc/simd.hpp"
#include "qc/trig_dd.hpp"
#include "qc/types.hpp"

namespace qc::detail {

#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__)
inline constexpr bool have_interpolate_kernel = true;

// (a0 + a1) + (a2 + a3), the pairwise order of dot_sign and nlerp_x's |d|_1.
__attribute__((target("avx2"), always_inline)) inline double pairwise_sum(__m256d a) {
  const __m128d h = _mm_hadd_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
  return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
}

// nlerp_avx2 after the shorter arc's sign: a (q0) and b1 (q1) in double
// lanes, s_dot of the sign to take (not -0). dot_err<float> (4 eps of
// double) and nlerp_x's 2 eps and 4 eps.
__attribute__((target("avx2"), always_inline)) inline bool nlerp_blend_avx2(__m256d a, __m256d b1, double s_dot,
                                                                            float t, Quat<float>& out) {
  constexpr double eps = 0x1p-52;
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  // The shorter arc's flip as s_dot's sign bit on b, not a branch: random
  // pairs took it half the time, mispredicted (~2 ns a call).
  const __m256d b = _mm256_xor_pd(b1, _mm256_and_pd(_mm256_set1_pd(s_dot), _mm256_set1_pd(-0.0)));
  const double s = 1.0 - double(t), u = double(t);
  const __m256d c = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(s), a), _mm256_mul_pd(_mm256_set1_pd(u), b));
  const double n2 = norm2_pd(c);
  if (!(std::isgreater(n2, 0.0) && std::isless(n2, __builtin_inf()))) return false;
  const __m256d n = _mm256_set1_pd(sqrt_ieee(n2));
  const __m256d d = _mm256_mul_pd(_mm256_set1_pd(2 * eps),
                                  _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(__builtin_fabs(s)), _mm256_and_pd(a, mag)),
                                                _mm256_mul_pd(_mm256_set1_pd(__builtin_fabs(u)), _mm256_and_pd(b, mag))));
  const __m256d r = _mm256_div_pd(c, n);
  const __m256d err = _mm256_add_pd(_mm256_div_pd(_mm256_add_pd(d, _mm256_set1_pd(pairwise_sum(d))), n),
                                    _mm256_set1_pd(4 * eps));
  const __m128 lo = _mm256_cvtpd_ps(_mm256_sub_pd(r, err));
  if (_mm_movemask_ps(same_bits_ps(lo, _mm256_cvtpd_ps(_mm256_add_pd(r, err)))) != 0xF) [[unlikely]]
    // Exact zeros of structured blends (t = 1/2 between axis turns, say)
    // straddle every bound: the scalar path's normwise decision on its own
    // r and err (these, bit for bit; r is finite: 0 < n2 < Inf), so what it
    // accepts is that path's result; the rest go there.
    return decide_normwise4_cold(r, err, out);
  out = store(lo);
  return true;
}
// Orthogonal structured pairs have an exact zero dot, which no bound
// decides: where the pairwise sum of the exact products is exact (TwoSum's
// error zero at each of its three additions), it is the exact dot and its
// sign dot_sign's, a zero taken as +0 (no flip, as dot_sign's 0);
// otherwise (NaN and Inf included) false. Out of line, reached by a tail
// call: nlerp_avx2 keeps no vector live across a call.
[[gnu::noinline]] __attribute__((target("avx2"))) inline bool nlerp_exact_dot_avx2(const Quat<float>& q0,
                                                                                   const Quat<float>& q1, float t,
                                                                                   Quat<float>& out) {
  const __m256d a = _mm256_cvtps_pd(load(q0)), b1 = _mm256_cvtps_pd(load(q1));
  double p[4], h;
  _mm256_storeu_pd(p, _mm256_mul_pd(a, b1));
  if (!exact_pairwise_sum(p, h)) return false;
  return nlerp_blend_avx2(a, b1, h + 0.0, t, out);
}
__attribute__((target("avx2"))) inline bool nlerp_avx2(const Quat<float>& q0, const Quat<float>& q1, float t,
                                                      Quat<float>& out) {
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d a = _mm256_cvtps_pd(load(q0)), b1 = _mm256_cvtps_pd(load(q1));
  // dot_sign's fast test: exact products, the pairwise sum, 4 eps sum |t_i|
  // (one test on |s_dot|: its sign is a coin toss).
  const __m256d p = _mm256_mul_pd(a, b1);
  const double s_dot = pairwise_sum(p), e_dot = 0x1p-50 * pairwise_sum(_mm256_and_pd(p, mag));
  if (!std::isgreater(__builtin_fabs(s_dot), e_dot)) [[unlikely]]
    return nlerp_exact_dot_avx2(q0, q1, t, out);
  return nlerp_blend_avx2(a, b1, s_dot, t, out);
}

// qc<double> nlerp where the CPU has AVX2 and FMA: the blend, its norm and
// the quotients in double-double, the four components in the four lanes,
// each rounded correctly (long double, the scalar path's working type,
// leaves several per cent of the components undecided and sends them to
// __float128: ~200 ns a call). u = 2^-53; X = C / |C| is the exact result,
// C the exact blend, so |X_i| <= 1.
//   Shorter arc: the dot in double (rounded products, the pairwise sum) is
//   within 3u S (1 + 2u) of the exact one, S = sum |q0_j q1_j|, plus 2^-1073
//   for products that underflow; its sign is taken when |dot| > 8u S +
//   2^-1000, else false (dot_sign's exact test decides on the scalar path).
//   Blend: 1 - t = sh + sl exactly (TwoSum), c_j = sh a_j + t b_j + sl a_j
//   with the two products exact (FMA) and their sum by TwoSum; the rest
//   (sl a_j, of size <= u |s a_j|, and the low parts) rounded three times:
//   |c_j - C_j| <= 6u^2 C_j (1 + 4u), C_j = |s a_j| + |t b_j|, bounded by
//   d_j = 8u^2 (|sh a_j| + |t b_j|) (computed: (1 - 3u) of the true value).
//   N = |c|^2: each square within 5u^2 (cl^2 dropped, two roundings), the
//   pairwise double-double sum 8u^2 more (add: 4u^2 per level).
//   y = 1/|c| with no division by a double-double: y0 = RN(1/RN(sqrt(N.hi)))
//   is within 2u of 1/sqrt(N.hi), so rho = 1 - N y0^2 (y0^2 exactly by FMA,
//   1 - N.hi p by FMA, the other terms <= 2u each rounded) is within 16u^2 of
//   its exact value and |rho| <= 5u; one Newton step y = y0 + y0 rho/2 drops
//   3 rho^2/8 <= 10u^2 and rounds 3u^2 more: y within 21u^2 (+ 6.5u^2 from N)
//   of 1/|c|. r_i = mul(c_i, y): 8u^2 more.
// So |r_i - X_i| <= d_i y (1 + 2^-50) + |X_i| k, k = |d|_1 y + 36u^2 (X = C/|C|,
// ||C| - |c|| <= |d|_1), and with |X_i| <= |r_i| + E_i and k <= 2^-20 (false
// otherwise): E_i <= (d_i y + |r_i| k)(1 + 2^-19). err_i = 2 (d_i y + |r_i|
// (|d|_1 y + 2^-100)) + 2^-600 covers that, its own roundings and those of
// rl -+ err in the Ziv test (<= 2u^2 |r_i|); the 2^-600 covers underflow,
// every product below 2^-969 being off by <= 2^-1075, times y <= 2^450.
// Range: C_j < 2^500 (no overflow in the squares; NaN and Inf fail too) and
// 2^-900 <= N <= 2^900 (y0^2 >= 2^-900: its FMA low part is exact).
// Components within the bound of a rounding boundary make it return false
// and nlerp take the scalar path; exact zeros are decided (below). The scalar
// path accepts components below half the largest normwise (exact.hpp
// round_normwise), so the two can differ there by an ulp of that small
// component, both within half an ulp normwise (tests/src/test_interpolate.cpp
// checks this kernel's roundings exactly).
__attribute__((target("avx2,fma"))) inline bool nlerp_fma(const Quat<double>& q0, const Quat<double>& q1, double t,
                                                         Quat<double>& out) {
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  __m256d a, b;
  std::memcpy(&a, &q0, sizeof a);
  std::memcpy(&b, &q1, sizeof b);
  // The products below 2^1000 (the range test on C below, and no flag
  // before it); t as well, in every lane.
  if (!below4<500>(a, b, _mm256_set1_pd(t))) [[unlikely]]
    return false;
  const __m256d p = _mm256_mul_pd(a, b);
  double s_dot = pairwise_sum(p);
  const double s_abs = pairwise_sum(_mm256_and_pd(p, mag)), e_dot = 0x1p-50 * s_abs + 0x1p-1000;
  if (!(std::isgreater(s_dot, e_dot) || std::isless(s_dot, -e_dot))) [[unlikely]] {
    // (No product here overflows or is NaN: the input gate above.)
    if (!dot_fma(q0, q1, s_dot)) return false;
    if (s_dot == 0) s_dot = 0.0;  // (-0 where every product is -0: no flip)
  }
  // The shorter arc's flip as the sign of s_dot on t b (no branch); where the
  // rounded dot cannot give that sign, dot_fma's correctly rounded one does
  // (orthogonal structured pairs: an exact zero, no flip, as dot_sign's 0;
  // a nonzero dot it decides is above 2^-1075, its sign kept).
  const __m256d flip = _mm256_and_pd(_mm256_set1_pd(s_dot), _mm256_set1_pd(-0.0));
  const DD s = two_sum(1.0, -t);
  const __m256d sh = _mm256_set1_pd(s.hi), sl = _mm256_set1_pd(s.lo), tv = _mm256_set1_pd(t);
  const __m256d p1 = _mm256_mul_pd(sh, a), tb = _mm256_mul_pd(tv, b);
  const __m256d p1e = _mm256_fmsub_pd(sh, a, p1), p2e = _mm256_xor_pd(_mm256_fmsub_pd(tv, b, tb), flip);
  const __m256d p2 = _mm256_xor_pd(tb, flip);
  __m256d h, e, ch, cl;
  two_sum4(p1, p2, h, e);
  two_sum4(h, _mm256_add_pd(e, _mm256_fmadd_pd(sl, a, _mm256_add_pd(p1e, p2e))), ch, cl);
  const __m256d C = _mm256_add_pd(_mm256_and_pd(p1, mag), _mm256_and_pd(tb, mag));
  if (_mm256_movemask_pd(cmp_pd<_CMP_LT_OQ>(C, _mm256_set1_pd(0x1p500))) != 0xF) return false;
  // |c|^2: the squares, then (c0^2 + c1^2) + (c2^2 + c3^2) in every lane.
  const __m256d sq = _mm256_mul_pd(ch, ch);
  __m256d nh, nl, xh, xl;
  two_sum4(sq, _mm256_fmadd_pd(_mm256_add_pd(ch, ch), cl, _mm256_fmsub_pd(ch, ch, sq)), nh, nl);
  add_dd4(nh, nl, _mm256_permute_pd(nh, 0x5), _mm256_permute_pd(nl, 0x5), xh, xl);
  add_dd4(xh, xl, _mm256_permute4x64_pd(xh, 0x4E), _mm256_permute4x64_pd(xl, 0x4E), nh, nl);
  const double N = _mm256_cvtsd_f64(nh), Nl = _mm256_cvtsd_f64(nl);
  if (!(std::isgreaterequal(N, 0x1p-900) && std::islessequal(N, 0x1p900))) return false;
  const double y0 = 1.0 / sqrt_ieee(N);
  const double y2 = y0 * y0, y2e = __builtin_fma(y0, y0, -y2);
  const double rho = (__builtin_fma(-N, y2, 1.0) - N * y2e) - Nl * y2;
  const DD y = two_sum(y0, 0.5 * y0 * rho);
  const double d1 = 0x1p-103 * pairwise_sum(C);
  if (!std::islessequal(d1 * y0, 0x1p-20)) return false;
  __m256d rh, rl;
  mul_dd4(ch, cl, _mm256_set1_pd(y.hi), _mm256_set1_pd(y.lo), rh, rl);
  const __m256d err = _mm256_fmadd_pd(_mm256_set1_pd(0x1p-102 * y0), C,
                                      _mm256_fmadd_pd(_mm256_set1_pd(2 * (d1 * y0 + 0x1p-100)), _mm256_and_pd(rh, mag),
                                                      _mm256_set1_pd(0x1p-600)));
  double o[4];
  if (!round_dd4(rh, rl, err, 0xF, o)) [[unlikely]] {
    // Exact zeros (structured inputs): C_j = (p1 + p1e) + (p2 + p2e) + sl a_j
    // is 0 where p1 = -p2 and p1e = -p2e (a rounded sum is 0 only when
    // exact), sl a_j = 0 (sl = 0 or a_j = 0), and both products are exact:
    // |p1| = |p2| >= 2^-960, or each a zero by a zero factor (an underflowing
    // t b_j, e.g. t = -2^-1074, is not a zero). r_j is then p1 + p2, IEEE's
    // signed zero: the x87 path's c_j / |c| where it computes that zero (it
    // may keep a tiny value instead, accepted normwise) -- for t in [0, 1].
    // Outside, the blend can be tiny next to its terms, the x87 path's
    // normwise acceptance fails and its exact stage returns +0 (the
    // independent review: q0 = (1, 0, 0, 0), q1 = (0.5, -0, 2^-30, 1.5 2^-499),
    // t = 2): declined. The other lanes as above.
    // (No lambda for the compares: it would not inherit the target attribute.)
    const __m256d zero = _mm256_setzero_pd();
    const __m256d a0 = cmp_pd<_CMP_EQ_OQ>(a, zero);
    const __m256d exact_products = _mm256_or_pd(
        cmp_pd<_CMP_GE_OQ>(_mm256_and_pd(p1, mag), _mm256_set1_pd(0x1p-960)),
        _mm256_and_pd(_mm256_or_pd(cmp_pd<_CMP_EQ_OQ>(sh, zero), a0),
                      _mm256_or_pd(cmp_pd<_CMP_EQ_OQ>(tv, zero), cmp_pd<_CMP_EQ_OQ>(b, zero))));
    const __m256d z = _mm256_and_pd(_mm256_and_pd(cmp_pd<_CMP_EQ_OQ>(_mm256_add_pd(p1, p2), zero),
                                                  cmp_pd<_CMP_EQ_OQ>(_mm256_add_pd(p1e, p2e), zero)),
                                    _mm256_and_pd(_mm256_or_pd(cmp_pd<_CMP_EQ_OQ>(sl, zero), a0), exact_products));
    const int zm = _mm256_movemask_pd(z);
    if (zm == 0 || !(t >= 0 && t <= 1) || !round_dd4(rh, rl, err, 0xF & ~zm, o)) return false;
    _mm256_storeu_pd(o, _mm256_blendv_pd(_mm256_loadu_pd(o), _mm256_add_pd(p1, p2), z));
  }
  out = {o[0], o[1], o[2], o[3]};
  return true;
}
// qc<double>'s slerp in double-double (AVX2+FMA), ahead of its x87 path:
// that path's error allowance (slerp_err_eps, validated) is ~2^-58 against
// double's half ulp 2^-54, so about one call in ten went on to __float128
// (sinq, atan2q: 61 % of slerp<double>'s time under perf). Here the same
// formula, a = q0/|q0|, b = q1'/|q1'| (q1' the caller's shorter-arc flip),
// ang = 2 atan2(|a - b|, |a + b|), c0 = sin((1-t) ang)/sin ang, c1 =
// sin(t ang)/sin ang, r = c0 a + c1 b, runs in double-double with the
// kernels of qc/trig_dd.hpp; r_i is within err_i of the exact slerp of q0,
// q1' (proof below), and Ziv's test on err_i decides all but about 2^-17 of
// ordinary inputs (err_i ~ 2^-72 |r_i| against a half ulp of 2^-54 |r_i|).
// Declines (false; the x87 path then runs as before): t outside [0, 1] or -0,
// |q0|^2 or |q1|^2 outside [2^-900, 2^900], a nonzero input component or
// a_i, b_i below 2^-960 (below that the FMA remainder of the quotient need
// not be exact: found by an independent review, errors up to 8e5 times err
// at |q| ~ 2^-300 with a 2^-1074 component), ang = 0 or below atan2_dd4's
// range (|a - b| < 2^-125), arguments sincos_dd4 declines (ang within 2^-60
// of pi/2, (1-t) ang or t ang in (0, 2^-250)), and any component left open
// -- components below ~2^-900 among them (err's 2^-960). A component that
// is zero in both inputs (as in rotations about one coordinate axis) is
// exactly zero, and -0 where both are -0 (after the flip), as the x87 path
// computes it (c0, c1 >= +0 for t in [+0, 1], so c0 a_i + c1 b_i is +-0 by
// IEEE's signs; its Ziv test and round_normwise then keep that zero).
// Every component it decides is correctly rounded componentwise; the x87
// path accepts components below half the largest within a quarter ulp of
// the largest (exact.hpp round_normwise), so the two can differ there by
// that much (tests/src/test_interpolate.cpp compares them).
// Error analysis (u = 2^-53; qc/fma.hpp's bounds for add, mul, div,
// sqrt_dd and quotients_dd4; hats are exact values):
// s1. |q|^2 within 8u^2 (norm2_dd), |q| within 9u^2 (sqrt_dd), each a_i,
//     b_i within 25u^2 |a^_i| + 2^-1074 (quotients_dd4: 16u^2 + 9u^2, its
//     remainder exact for components and quotients 0 or >= 2^-960; a
//     quotient that underflows to 0 is off by less than 2^-1074, which err's
//     2^-960 covers); normwise |a - a^| <= 25u^2 + 2^-1073.
// s2. d = a - b, s = a + b by add_dd4: 4u^2 (|a_i| + |b_i|) per component,
//     <= 8u^2 normwise; |d|^2 in double-double (mul_dd4 8u^2, three adds
//     8u^2 relative) and sqrt_dd: within 14u^2 |d|. So |d| and |s| are each
//     within 25 + 25 + 8 + 28 = 86u^2 of |a^ - b^| and |a^ + b^|.
// s3. Their squares sum to 4 (a^, b^ unit), so atan2's gradient is 1/2:
//     half = atan2(|d|, |s|) within (86 sqrt 2 / 2) u^2 < 61u^2 of the exact
//     half angle, and atan2_dd4's 2^-78 relative; ang = 2 half exactly:
//     Delta = |ang - ang^| <= 122u^2 + 2^-77 ang^ < 2^-76.3 (ang^ <= pi/2).
// s4. The sine arguments (1 - t) ang (1 - t exact by TwoSum) and t ang by
//     mul, 8u^2 relative, move each sine by <= 8u^2 relative (|x cot x| <=
//     1); sincos_dd4 adds 2^-74; div 16u^2: c_j = c_j(ang) (1 + eta),
//     |eta| < 2 (2^-74 + 9u^2) + 16u^2 < 2^-72.99, c_j(theta) =
//     sin(t_j theta)/sin theta with t_0 = 1 - t, t_1 = t.
// s5. c_j(ang) - c_j(ang^): 0 <= c_j' <= 1/2 for t_j in [0, 1], theta in
//     (0, pi/2] (the numerator of c_j', t_j cos(t_j theta) sin theta -
//     sin(t_j theta) cos theta, is 0 at 0 with derivative (1 - t_j^2)
//     sin(t_j theta) sin theta in [0, (1 - t_j^2) t_j theta^2], so c_j' <=
//     (1 - t_j^2) t_j theta^3 / 3 / sin^2 theta <= (pi^2/12)(1 - t_j^2) t_j
//     theta < 0.5), so within Delta / 2 < 2^-77.3.
// s6. r_i = c0 a_i + c1 b_i by mul_dd4 and add_dd4: 12u^2 (|c0 a_i| +
//     |c1 b_i|). In all |r_i - r^_i| <= (2^-72.99 + 37u^2) (|c0 a_i| +
//     |c1 b_i|) + 2^-77.3 (|a_i| + |b_i|) (+ O(2^-140) from the computed
//     against the exact magnitudes); err_i = 2^-72 (|c0 a_i| + |c1 b_i|) +
//     2^-76 (|a_i| + |b_i|) + 2^-960 covers that, the rounding of lo -+ err
//     (u (|lo| + err)) and, with the 2^-960, products of components below
//     2^-900 whose FMA low parts underflow (each off by <= 2^-1075). (The
//     2^-76 term is redundant: sin is concave on [0, pi/2], so c_j >= t_j
//     and c_j' <= (pi^2/12) theta c_j < 1.3 c_j, which folds s5 into the
//     first term; it is kept as the plain statement of s5.)
// tests/harness/test_certified_bounds.cpp measures the error against the
// MPFR reference over every slerp input class (at most half of err_i) and
// checks every decided component against the reference's rounding.
// err[i] == 0 marks a component that is exact in hi[i] (both inputs zero).
struct SlerpDD {
  alignas(32) double hi[4], lo[4], err[4];
};
// sum of the four lanes' squares of h + l: mul_dd4, then (0 + 1) + (2 + 3).
__attribute__((target("avx2,fma"), always_inline)) inline DD sum_squares_dd4(__m256d h, __m256d l) {
  __m256d sh, sl;
  mul_dd4(h, l, h, l, sh, sl);
  alignas(32) double ph[4], pl[4];
  _mm256_store_pd(ph, sh), _mm256_store_pd(pl, sl);
  return add(add(DD{ph[0], pl[0]}, DD{ph[1], pl[1]}), add(DD{ph[2], pl[2]}, DD{ph[3], pl[3]}));
}
// Lanes that are 0 or at least 2^-960 in magnitude (all ones): trig_dd's
// integer range test, as sincos_dd4 admits its zeros (no flags).
__attribute__((target("avx2,fma"), always_inline)) inline __m256d zero_or_normal(__m256d v) {
  return _mm256_or_pd(trig_dd::magnitude_in(v, 0x1p-960, __builtin_inf()),
                      cmp_pd<_CMP_EQ_OQ>(v, _mm256_setzero_pd()));
}
// The unrounded result and its bound; false where declined (above).
__attribute__((target("avx2,fma"))) inline bool slerp_dd4(const Quat<double>& q0, const Quat<double>& q1, double t,
                                                         SlerpDD& r) {
  // t = -0 is declined too: the x87 path's c1 = sin(-0 ang)/sin ang is -0,
  // which flips the sign of an exact zero component (found by review).
  if (!(std::isgreaterequal(t, 0.0) && std::islessequal(t, 1.0)) || __builtin_signbit(t)) return false;
  __m256d x0, x1;
  std::memcpy(&x0, &q0, sizeof x0);
  std::memcpy(&x1, &q1, sizeof x1);
  if (!below4<451>(x0, x1)) return false;  // (no flag from the squares: the range below)
  const DD n0 = norm2_dd(q0), n1 = norm2_dd(q1);
  if (!(std::isgreaterequal(n0.hi, 0x1p-900) && std::islessequal(n0.hi, 0x1p900) &&
        std::isgreaterequal(n1.hi, 0x1p-900) && std::islessequal(n1.hi, 0x1p900)))
    return false;
  __m256d ah, al, bh, bl, dh, dl, sh, sl;
  quotients_dd4(x0, sqrt_dd(n0), ah, al);
  quotients_dd4(x1, sqrt_dd(n1), bh, bl);
  // Components and quotients 0 or >= 2^-960 (s1).
  if (_mm256_movemask_pd(_mm256_and_pd(_mm256_and_pd(zero_or_normal(x0), zero_or_normal(x1)),
                                       _mm256_and_pd(zero_or_normal(ah), zero_or_normal(bh)))) != 0xF)
    return false;
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d neg = _mm256_set1_pd(-0.0);
  add_dd4(ah, al, _mm256_xor_pd(bh, neg), _mm256_xor_pd(bl, neg), dh, dl);
  add_dd4(ah, al, bh, bl, sh, sl);
  const DD d2 = sum_squares_dd4(dh, dl), s2 = sum_squares_dd4(sh, sl);
  if (!std::isgreaterequal(d2.hi, 0x1p-500)) return false;  // ang == 0 or below atan2_dd4's range
  const DD dn = sqrt_dd(d2), sn = sqrt_dd(s2);
  __m256d hh, hl;  // lanes 1-3: atan2(0, 1)
  const __m256d one = _mm256_set1_pd(1.0);
  if (!(trig_dd::atan2_dd4(_mm256_setr_pd(dn.hi, 0, 0, 0), _mm256_setr_pd(dn.lo, 0, 0, 0),
                           _mm256_blend_pd(one, _mm256_set1_pd(sn.hi), 1), _mm256_setr_pd(sn.lo, 0, 0, 0), hh,
                           hl) &
        1))
    return false;
  const DD ang{2 * _mm256_cvtsd_f64(hh), 2 * _mm256_cvtsd_f64(hl)};
  const DD a1 = mul(two_sum(1.0, -t), ang), a2 = mul(DD{t, 0.0}, ang);
  __m256d snh, snl, csh, csl;
  if ((trig_dd::sincos_dd4(_mm256_setr_pd(ang.hi, a1.hi, a2.hi, 0.0), _mm256_setr_pd(ang.lo, a1.lo, a2.lo, 0.0), snh,
                           snl, csh, csl) &
       7) != 7)
    return false;
  alignas(32) double sin_h[4], sin_l[4];
  _mm256_store_pd(sin_h, snh), _mm256_store_pd(sin_l, snl);
  const DD s0{sin_h[0], sin_l[0]};
  const DD c0 = div(DD{sin_h[1], sin_l[1]}, s0), c1 = div(DD{sin_h[2], sin_l[2]}, s0);
  __m256d ph, pl, qh, ql, rh, rl;
  mul_dd4(ah, al, _mm256_set1_pd(c0.hi), _mm256_set1_pd(c0.lo), ph, pl);
  mul_dd4(bh, bl, _mm256_set1_pd(c1.hi), _mm256_set1_pd(c1.lo), qh, ql);
  add_dd4(ph, pl, qh, ql, rh, rl);
  const __m256d err = _mm256_fmadd_pd(
      _mm256_set1_pd(0x1p-72), _mm256_add_pd(_mm256_and_pd(ph, mag), _mm256_and_pd(qh, mag)),
      _mm256_fmadd_pd(_mm256_set1_pd(0x1p-76), _mm256_add_pd(_mm256_and_pd(ah, mag), _mm256_and_pd(bh, mag)),
                      _mm256_set1_pd(0x1p-960)));
  // Both inputs zero: r_i = c0 (+-0) + c1 (+-0) exactly, -0 iff both are -0
  // (the inputs' signs: TwoSum in quotients_dd4 turns a_i = -0 into +0).
  const __m256d zero = _mm256_setzero_pd();
  const __m256d both_zero = _mm256_and_pd(cmp_pd<_CMP_EQ_OQ>(x0, zero), cmp_pd<_CMP_EQ_OQ>(x1, zero));
  _mm256_store_pd(r.hi, _mm256_blendv_pd(rh, _mm256_and_pd(x0, x1), both_zero));
  _mm256_store_pd(r.lo, _mm256_blendv_pd(rl, zero, both_zero));
  _mm256_store_pd(r.err, _mm256_blendv_pd(err, zero, both_zero));
  return true;
}
// slerp_dd4 rounded: true with out correctly rounded componentwise where
// every component is decided.
__attribute__((target("avx2,fma"))) inline bool slerp_dd(const Quat<double>& q0, const Quat<double>& q1, double t,
                                                        Quat<double>& out) {
  SlerpDD r;
  if (!slerp_dd4(q0, q1, t, r)) return false;
  const __m256d hi = _mm256_load_pd(r.hi), err = _mm256_load_pd(r.err);
  const __m256d exact = cmp_pd<_CMP_EQ_OQ>(err, _mm256_setzero_pd());
  double o[4];
  if (!round_dd4(hi, _mm256_load_pd(r.lo), err, 0xF & ~_mm256_movemask_pd(exact), o)) return false;
  _mm256_storeu_pd(o, _mm256_blendv_pd(_mm256_loadu_pd(o), hi, exact));
  out = {o[0], o[1], o[2], o[3]};
  return true;
}
#else
// Elsewhere nlerp takes its scalar path (the tests call these directly).
inline constexpr bool have_interpolate_kernel = false;
inline bool nlerp_avx2(const Quat<float>&, const Quat<float>&, float, Quat<float>&) { return false; }
inline bool nlerp_fma(const Quat<double>&, const Quat<double>&, double, Quat<double>&) { return false; }
struct SlerpDD {
  double hi[4], lo[4], err[4];
};
inline bool slerp_dd4(const Quat<double>&, const Quat<double>&, double, SlerpDD&) { return false; }
inline bool slerp_dd(const Quat<double>&, const Quat<double>&, double, Quat<double>&) { return false; }
#endif

}  // namespace qc::detail
