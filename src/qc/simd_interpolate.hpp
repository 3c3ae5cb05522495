// AVX2 kernel of qc<float> nlerp: nlerp_x<double>'s arithmetic (qc/
// interpolate.hpp) in four double lanes -- the blend, |c|^2 summed in its
// order, the quotients and the per-component error bounds -- without FMA
// (the target is "avx2" alone; in a build for the x86-64 baseline nothing
// can be contracted, see qc/simd_rotation.hpp), so the values and bounds are
// the scalar path's bit for bit and Ziv's test decides the same components. Where it
// cannot decide (the shorter arc's sign not settled by the fast dot test, a
// blend that is zero or not finite -- NaN and Inf inputs land here -- or an
// undecided component) it returns false and nlerp takes the scalar path:
// the results are the scalar path's exactly (tests/src/test_interpolate.cpp).
// Internal to the op headers; callers check have_interpolate_kernel and
// use_fma_kernels() (AVX2 present).
#pragma once

#include "qc/fma.hpp"
#include "qc/simd.hpp"
#include "qc/types.hpp"

namespace qc::detail {

#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__)
inline constexpr bool have_interpolate_kernel = true;

// (a0 + a1) + (a2 + a3), the pairwise order of dot_sign and nlerp_x's |d|_1.
__attribute__((target("avx2"), always_inline)) inline double pairwise_sum(__m256d a) {
  const __m128d h = _mm_hadd_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
  return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
}

// dot_err<float> (4 eps of double) and nlerp_x's 2 eps and 4 eps.
__attribute__((target("avx2"))) inline bool nlerp_avx2(const Quat<float>& q0, const Quat<float>& q1, float t,
                                                      Quat<float>& out) {
  constexpr double eps = 0x1p-52;
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d a = _mm256_cvtps_pd(load(q0)), b1 = _mm256_cvtps_pd(load(q1));
  // dot_sign's fast test: exact products, the pairwise sum, 4 eps sum |t_i|.
  const __m256d p = _mm256_mul_pd(a, b1);
  const double s_dot = pairwise_sum(p), e_dot = (4 * eps) * pairwise_sum(_mm256_and_pd(p, mag));
  if (!(s_dot > e_dot || s_dot < -e_dot)) return false;
  const __m256d b = s_dot < 0 ? _mm256_xor_pd(b1, _mm256_set1_pd(-0.0)) : b1;
  const double s = 1.0 - double(t), u = double(t);
  const __m256d c = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(s), a), _mm256_mul_pd(_mm256_set1_pd(u), b));
  const double n2 = norm2_pd(c);
  if (!(n2 > 0.0 && n2 < __builtin_inf())) return false;
  const __m256d n = _mm256_set1_pd(__builtin_sqrt(n2));
  const __m256d d = _mm256_mul_pd(_mm256_set1_pd(2 * eps),
                                  _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(__builtin_fabs(s)), _mm256_and_pd(a, mag)),
                                                _mm256_mul_pd(_mm256_set1_pd(__builtin_fabs(u)), _mm256_and_pd(b, mag))));
  const __m256d r = _mm256_div_pd(c, n);
  const __m256d err = _mm256_add_pd(_mm256_div_pd(_mm256_add_pd(d, _mm256_set1_pd(pairwise_sum(d))), n),
                                    _mm256_set1_pd(4 * eps));
  const __m128 lo = _mm256_cvtpd_ps(_mm256_sub_pd(r, err));
  if (_mm_movemask_ps(same_bits_ps(lo, _mm256_cvtpd_ps(_mm256_add_pd(r, err)))) != 0xF) [[unlikely]]
    return false;
  out = store(lo);
  return true;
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
// Components within the bound of a rounding boundary, exact zeros among
// them, make it return false and nlerp take the scalar path. The scalar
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
  const __m256d p = _mm256_mul_pd(a, b);
  const double s_dot = pairwise_sum(p), e_dot = 0x1p-50 * pairwise_sum(_mm256_and_pd(p, mag)) + 0x1p-1000;
  if (!(s_dot > e_dot || s_dot < -e_dot)) return false;
  // The shorter arc's flip as the sign of s_dot on t b (no branch).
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
  if (_mm256_movemask_pd(_mm256_cmp_pd(C, _mm256_set1_pd(0x1p500), _CMP_LT_OQ)) != 0xF) return false;
  // |c|^2: the squares, then (c0^2 + c1^2) + (c2^2 + c3^2) in every lane.
  const __m256d sq = _mm256_mul_pd(ch, ch);
  __m256d nh, nl, xh, xl;
  two_sum4(sq, _mm256_fmadd_pd(_mm256_add_pd(ch, ch), cl, _mm256_fmsub_pd(ch, ch, sq)), nh, nl);
  add_dd4(nh, nl, _mm256_permute_pd(nh, 0x5), _mm256_permute_pd(nl, 0x5), xh, xl);
  add_dd4(xh, xl, _mm256_permute4x64_pd(xh, 0x4E), _mm256_permute4x64_pd(xl, 0x4E), nh, nl);
  const double N = _mm256_cvtsd_f64(nh), Nl = _mm256_cvtsd_f64(nl);
  if (!(N >= 0x1p-900 && N <= 0x1p900)) return false;
  const double y0 = 1.0 / __builtin_sqrt(N);
  const double y2 = y0 * y0, y2e = __builtin_fma(y0, y0, -y2);
  const double rho = (__builtin_fma(-N, y2, 1.0) - N * y2e) - Nl * y2;
  const DD y = two_sum(y0, 0.5 * y0 * rho);
  const double d1 = 0x1p-103 * pairwise_sum(C);
  if (!(d1 * y0 <= 0x1p-20)) return false;
  __m256d rh, rl;
  mul_dd4(ch, cl, _mm256_set1_pd(y.hi), _mm256_set1_pd(y.lo), rh, rl);
  const __m256d err = _mm256_fmadd_pd(_mm256_set1_pd(0x1p-102 * y0), C,
                                      _mm256_fmadd_pd(_mm256_set1_pd(2 * (d1 * y0 + 0x1p-100)), _mm256_and_pd(rh, mag),
                                                      _mm256_set1_pd(0x1p-600)));
  double o[4];
  if (!round_dd4(rh, rl, err, 0xF, o)) return false;
  out = {o[0], o[1], o[2], o[3]};
  return true;
}
#else
// Elsewhere nlerp takes its scalar path (the tests call these directly).
inline constexpr bool have_interpolate_kernel = false;
inline bool nlerp_avx2(const Quat<float>&, const Quat<float>&, float, Quat<float>&) { return false; }
inline bool nlerp_fma(const Quat<double>&, const Quat<double>&, double, Quat<double>&) { return false; }
#endif

}  // namespace qc::detail
