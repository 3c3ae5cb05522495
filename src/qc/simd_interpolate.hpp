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
#else
// Elsewhere nlerp takes its scalar path (the tests call this directly).
inline constexpr bool have_interpolate_kernel = false;
inline bool nlerp_avx2(const Quat<float>&, const Quat<float>&, float, Quat<float>&) { return false; }
#endif

}  // namespace qc::detail
