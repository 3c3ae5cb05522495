// SSE2 kernels of the float ops whose scalar form is dominated by the
// float -> double -> float conversions and the bad-input check: the same
// arithmetic (float inputs widened to double, products exact, sums rounded in
// double, one rounding to float), two double lanes at a time. SSE2 is the
// x86-64 baseline, so no target flags are needed; elsewhere have_sse2 is false
// and the ops take their scalar path. Where the CPU has AVX2+FMA (checked at
// run time, use_fma_kernels) mul, normalize and inverse take four double lanes at
// once instead (mul_avx2, quotients_avx2). Internal to the op headers.
#pragma once

#include <cmath>
#include <cstring>
#include <limits>

#include "qc/fma.hpp"
#include "qc/rounded.hpp"
#include "qc/types.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace qc::detail {

static_assert(sizeof(Quat<float>) == 4 * sizeof(float), "Quat<float> must be four packed floats");

// A float kernel's group that Ziv's test left open: round_normwise
// (qc/rounded.hpp) on the kernel's own approximations and bounds (both
// rigorous). Structured inputs -- the identity, axis turns, zero components
// -- give exact zeros, which straddle every bound; the kernels had handed
// those groups to the whole scalar path (rotate<float> of such inputs 56 ns
// a call against 7-9 on random ones; 14 now). Where the kernel's r and err
// are the scalar path's (rotate, to_matrix) the result is that path's;
// otherwise (column_ps, mul_avx2) it may differ in a component rounded
// normwise, as the kernels' contract allows. Tests switch it off to reach
// the scalar path with the inputs the kernels now decide, and to count them.
inline bool& kernel_normwise_switch() {
  static bool on = true;
  return on;
}
#if defined(__SSE2__)
inline constexpr bool have_sse2 = true;

inline __m128 load(const Quat<float>& q) {
  __m128 v;
  std::memcpy(&v, &q, sizeof v);
  return v;
}
inline Quat<float> store(__m128 v) {
  Quat<float> q;
  std::memcpy(static_cast<void*>(&q), &v, sizeof q);  // Quat<float> is trivially copyable
  return q;
}
// Lanes (x, y) and (z, w) in double.
inline __m128d lo_pd(__m128 v) { return _mm_cvtps_pd(v); }
inline __m128d hi_pd(__m128 v) { return _mm_cvtps_pd(_mm_movehl_ps(v, v)); }
inline __m128 to_ps(__m128d lo, __m128d hi) { return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi)); }

// Lanes of v that are NaN or +-Inf, all ones: the magnitude's bits above
// FLT_MAX's, an integer compare. (The v - v form, NaN exactly for those,
// raised FE_INVALID on an Inf and took one instruction more -- a copy, SSE
// being two-operand: dot<float> 2.50 -> 2.25 ns with this.)
inline __m128i nonfinite_lanes_ps(__m128 v) {
  const __m128i mag = _mm_and_si128(_mm_castps_si128(v), _mm_set1_epi32(0x7fffffff));
  return _mm_cmpgt_epi32(mag, _mm_set1_epi32(0x7f7fffff));
}
// True when no lane is NaN or +-Inf. Raises no flag.
inline bool finite_ps(__m128 v) { return _mm_movemask_ps(_mm_castsi128_ps(nonfinite_lanes_ps(v))) == 0; }
inline bool finite_ps(__m128 a, __m128 b) {
  return _mm_movemask_ps(_mm_castsi128_ps(_mm_or_si128(nonfinite_lanes_ps(a), nonfinite_lanes_ps(b)))) == 0;
}
inline bool finite_pd(__m128d a, __m128d b) {
  const __m128d d = _mm_add_pd(_mm_sub_pd(a, a), _mm_sub_pd(b, b));
  return _mm_movemask_pd(_mm_cmpunord_pd(d, d)) == 0;
}

// Lanes equal bit for bit (unlike _mm_cmpeq_ps, -0 != +0): a Ziv test whose
// two bounds round to zeros of different signs has not decided the sign.
inline __m128 same_bits_ps(__m128 a, __m128 b) {
  return _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_castps_si128(a), _mm_castps_si128(b)));
}

inline __m128d swap_pd(__m128d a) { return _mm_shuffle_pd(a, a, 1); }
inline __m128d neg_hi_pd(__m128d a) { return _mm_xor_pd(a, _mm_set_pd(-0.0, 0.0)); }  // (a0, -a1)
inline __m128d neg_pd(__m128d a) { return _mm_xor_pd(a, _mm_set1_pd(-0.0)); }

// Hamilton product p*q of float quaternions in double lanes:
//   (x, y) = pw (qx, qy) + (px, -px)(qw, qz) + py (qz, qw) + (-pz, pz)(qy, qx)
//   (z, w) = pw (qz, qw) + (px, -px)(qy, qx) - py (qx, qy) + (pz, -pz)(qw, qz)
// Every product of two floats is exact in double; each component is a sum of
// four exact products rounded three times in double, so |r - X| <= 3u S with
// S the sum of |products| (u = 2^-53), computed alongside from |p| and |q|.
// Ziv's test with err = 8u S (as qc::dot): when float(r - err) == float(r + err)
// in every lane, that is the correctly rounded product.
// Returns 1 with r set; 0 when a lane is undecided (the caller takes the
// certified scalar path); -1 when the result is not finite in double, which
// for float inputs happens exactly when an input is NaN or +-Inf (every
// component has a term with each input component; float products cannot
// overflow double).
inline int mul_ps(const Quat<float>& p, const Quat<float>& q, Quat<float>& r) {
  const __m128 pv = load(p), qv = load(q);
  const __m128d plo = lo_pd(pv), phi = hi_pd(pv), qlo = lo_pd(qv), qhi = hi_pd(qv);
  const __m128d px = _mm_unpacklo_pd(plo, plo), py = _mm_unpackhi_pd(plo, plo), pz = _mm_unpacklo_pd(phi, phi),
                pw = _mm_unpackhi_pd(phi, phi);
  const __m128d a = neg_hi_pd(px), c = neg_pd(neg_hi_pd(pz)), sq_lo = swap_pd(qlo), sq_hi = swap_pd(qhi);
  const __m128d lo = _mm_add_pd(_mm_add_pd(_mm_mul_pd(pw, qlo), _mm_mul_pd(a, sq_hi)),
                                _mm_add_pd(_mm_mul_pd(py, qhi), _mm_mul_pd(c, sq_lo)));
  const __m128d hi = _mm_add_pd(_mm_add_pd(_mm_mul_pd(pw, qhi), _mm_mul_pd(a, sq_lo)),
                                _mm_sub_pd(_mm_mul_pd(neg_pd(c), sq_hi), _mm_mul_pd(py, qlo)));
  if (!finite_pd(lo, hi)) [[unlikely]]
    return -1;
  // S per lane: the same products with |p| and |q|, all added.
  const __m128d mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
  const __m128d apx = _mm_and_pd(px, mask), apy = _mm_and_pd(py, mask), apz = _mm_and_pd(pz, mask),
                apw = _mm_and_pd(pw, mask), aqlo = _mm_and_pd(qlo, mask), aqhi = _mm_and_pd(qhi, mask),
                asq_lo = swap_pd(aqlo), asq_hi = swap_pd(aqhi);
  const __m128d slo = _mm_add_pd(_mm_add_pd(_mm_mul_pd(apw, aqlo), _mm_mul_pd(apx, asq_hi)),
                                 _mm_add_pd(_mm_mul_pd(apy, aqhi), _mm_mul_pd(apz, asq_lo)));
  const __m128d shi = _mm_add_pd(_mm_add_pd(_mm_mul_pd(apw, aqhi), _mm_mul_pd(apx, asq_lo)),
                                 _mm_add_pd(_mm_mul_pd(apz, asq_hi), _mm_mul_pd(apy, aqlo)));
  const __m128d k = _mm_set1_pd(0x1p-50);  // 8u
  const __m128d elo = _mm_mul_pd(k, slo), ehi = _mm_mul_pd(k, shi);
  const __m128 down = to_ps(_mm_sub_pd(lo, elo), _mm_sub_pd(hi, ehi));
  const __m128 up = to_ps(_mm_add_pd(lo, elo), _mm_add_pd(hi, ehi));
  if (_mm_movemask_ps(same_bits_ps(down, up)) != 0xF) [[unlikely]]
    return 0;
  r = store(down);
  return 1;
}

#if defined(__GNUC__) && defined(__x86_64__)
// That decision for a group of three (lanes = 7) or four (lanes = 15)
// components in the double lanes of r with bounds e, r finite
// (round_normwise's ordered compares would raise FE_INVALID on a NaN), in
// AVX for the AVX kernels that call it: the same operations on the same
// values as round_normwise's -- Ziv's test per lane, big = max(0, |r_i| -
// e_i), bt = the float below float(big), half and a quarter ulp of it in
// double, T(r_i) for an open lane with |r_i| + e_i < half and e_i <= that
// -- so the same decisions and
// values (tests/src/test_exact.cpp compares the two). True with v set when
// no lane is left open. (round_normwise itself, a call, took 6-11 ns a
// group: to_matrix of structured inputs ran 44 ns, 22 with this; the
// SSE2 form on two register pairs, with bt through the integer registers,
// ran ~80 instructions, 4.8 ns a call in a loop of calls.) Lanes in
// `exact` have r == X exactly (the kernel proved it): T(r) is X correctly
// rounded, so they are decided too, as T(r), whatever their size.
__attribute__((target("avx"))) inline bool decide_normwise_pd(__m256d r, __m256d e, int lanes, __m128& v,
                                                              int exact = 0) {
  if (!kernel_normwise_switch()) return false;
  const __m128 lo = _mm256_cvtpd_ps(_mm256_sub_pd(r, e));
  const int open = ~_mm_movemask_ps(same_bits_ps(lo, _mm256_cvtpd_ps(_mm256_add_pd(r, e)))) & lanes;
  // v: float(r) in the open lanes, lo (Ziv's rounding) in the rest. (No
  // lambda: it would not inherit the target attribute.)
  const __m128i bit = _mm_setr_epi32(1, 2, 4, 8);
  const __m128 take = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(open), bit), bit));
  if ((open & ~exact) == 0) {
    v = _mm_blendv_ps(lo, _mm256_cvtpd_ps(r), take);
    return true;
  }
  const __m256d a = _mm256_and_pd(r, _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL)));
  // Lane 3 out of a group of three: its d is +0, which leaves the max as is.
  const __m256d keep3 = _mm256_castsi256_pd(_mm256_setr_epi64x(-1, -1, -1, lanes & 8 ? -1 : 0));
  const __m256d d4 = _mm256_and_pd(_mm256_sub_pd(a, e), keep3);
  const __m128d d = _mm_max_pd(_mm256_castpd256_pd128(d4), _mm256_extractf128_pd(d4, 1));
  const __m128d big = _mm_max_sd(_mm_max_sd(d, _mm_unpackhi_pd(d, d)), _mm_setzero_pd());
  // bt = next_below(float(big)) (0 for a zero big, else its bits minus one),
  // the range test on it, and pow2_floor(bt) (its exponent bits), on the
  // float's bits in vector registers. The range test is a lane mask folded
  // into the one branch at the end.
  const __m128 fb = _mm_cvtsd_ss(_mm_setzero_ps(), big);
  const __m128 bt = _mm_and_ps(_mm_castsi128_ps(_mm_sub_epi32(_mm_castps_si128(fb), _mm_set1_epi32(1))),
                               _mm_cmpgt_ps(fb, _mm_setzero_ps()));
  const int in_range = _mm_movemask_ps(_mm_and_ps(_mm_cmpge_ps(bt, _mm_set1_ps(4 * std::numeric_limits<float>::min())),
                                                  _mm_cmple_ps(bt, _mm_set1_ps(std::numeric_limits<float>::max())))) &
                       1;
  const __m128 p2 = _mm_and_ps(bt, _mm_castsi128_ps(_mm_set1_epi32(int(0xFF800000u))));
  const __m128d half = _mm_mul_sd(_mm_cvtss_sd(_mm_setzero_pd(), p2), _mm_set_sd(0.5));
  const __m128d quarter_ulp = _mm_mul_sd(half, _mm_set_sd(double(std::numeric_limits<float>::epsilon()) / 4));
  const __m128d h2 = _mm_unpacklo_pd(half, half), q2 = _mm_unpacklo_pd(quarter_ulp, quarter_ulp);
  const __m256d h = _mm256_insertf128_pd(_mm256_castpd128_pd256(h2), h2, 1),
                qu = _mm256_insertf128_pd(_mm256_castpd128_pd256(q2), q2, 1);
  const int accept = _mm256_movemask_pd(
      _mm256_and_pd(_mm256_cmp_pd(_mm256_add_pd(a, e), h, _CMP_LT_OS), _mm256_cmp_pd(e, qu, _CMP_LE_OS)));
  if (((open & ~(accept | exact)) | (in_range ^ 1)) != 0) return false;
  v = _mm_blendv_ps(lo, _mm256_cvtpd_ps(r), take);
  return true;
}
// decide_normwise_pd on four lanes, into q.
__attribute__((target("avx"))) inline bool decide_normwise4(__m256d r, __m256d err, Quat<float>& q, int exact = 0) {
  __m128 v;
  if (!decide_normwise_pd(r, err, 0xF, v, exact))
    return false;
  q = store(v);
  return true;
}
// decide_normwise4 out of line, for a kernel to reach by a tail call from
// its Ziv test (inlined, its stack operand gave nlerp_avx2 a 32-byte-aligned
// frame on every call: +1.4 ns a call on random inputs). Vector arguments
// exempt a function from the compiler's vzeroupper at its return, and the
// SSE code it returns to ran slower with dirty upper halves (structured
// from_matrix 41 -> 47 ns, nlerp 24 -> 27), so it clears them itself.
[[gnu::noinline]] __attribute__((target("avx"))) inline bool decide_normwise4_cold(__m256d r, __m256d err,
                                                                                 Quat<float>& q) {
  const bool decided = decide_normwise4(r, err, q);
  _mm256_zeroupper();
  return decided;
}
// mul_ps in one 4-lane register: r = pw q + px (qw, -qz, qy, -qx)
// + py (qz, qw, -qx, -qy) + pz (-qy, qx, qw, -qz), the first product exact,
// each fused multiply-add rounding once, so |r - X| <= 3u S (S as mul_ps:
// the same products of |p| and |q|); the same Ziv test with err = 8u S and
// the same results: the correctly rounded product, 0 when undecided, -1 when
// not finite. 7.0 -> 3.8 ns a call on the bench machine (the lane shuffles
// of the two-lane form were the bottleneck). What the test leaves open
// mul_avx2_open decides where it can: the fused sums round apart from
// mul_certified's, so a component rounded normwise may differ from that
// path's, within a quarter ulp of the largest (tests/src/test_algebra.cpp
// compares both paths so).
// mul_avx2's values: r4 (and the FMA chain's parts), its bound e; false when
// r4 is not finite.
struct MulAvx2 {
  __m256d px, py, pz, pw, qd, b1, b2, b3, r4, e;
};
__attribute__((target("avx2,fma"), always_inline)) inline bool mul_avx2_value(const Quat<float>& p,
                                                                              const Quat<float>& q, MulAvx2& m) {
  const __m256d pd = _mm256_cvtps_pd(load(p)), qd = _mm256_cvtps_pd(load(q));
  m.px = _mm256_permute4x64_pd(pd, 0x00), m.py = _mm256_permute4x64_pd(pd, 0x55);
  m.pz = _mm256_permute4x64_pd(pd, 0xAA), m.pw = _mm256_permute4x64_pd(pd, 0xFF);
  m.qd = qd;
  // q permuted to (w, z, y, x), (z, w, x, y), (y, x, w, z), each with its signs.
  m.b1 = _mm256_xor_pd(_mm256_permute4x64_pd(qd, 0x1B), _mm256_set_pd(-0.0, 0.0, -0.0, 0.0));
  m.b2 = _mm256_xor_pd(_mm256_permute4x64_pd(qd, 0x4E), _mm256_set_pd(-0.0, -0.0, 0.0, 0.0));
  m.b3 = _mm256_xor_pd(_mm256_permute4x64_pd(qd, 0xB1), _mm256_set_pd(-0.0, 0.0, 0.0, -0.0));
  m.r4 = _mm256_fmadd_pd(m.pz, m.b3, _mm256_fmadd_pd(m.py, m.b2, _mm256_fmadd_pd(m.px, m.b1, _mm256_mul_pd(m.pw, qd))));
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  if (_mm256_movemask_pd(cmp_pd<_CMP_LT_OQ>(_mm256_and_pd(m.r4, mag), _mm256_set1_pd(__builtin_inf()))) != 0xF)
    [[unlikely]]
    return false;
  const __m256d ap = _mm256_and_pd(pd, mag), aq = _mm256_and_pd(qd, mag);
  const __m256d S = _mm256_fmadd_pd(
      _mm256_permute4x64_pd(ap, 0xAA), _mm256_permute4x64_pd(aq, 0xB1),
      _mm256_fmadd_pd(_mm256_permute4x64_pd(ap, 0x55), _mm256_permute4x64_pd(aq, 0x4E),
                      _mm256_fmadd_pd(_mm256_permute4x64_pd(ap, 0x00), _mm256_permute4x64_pd(aq, 0x1B),
                                      _mm256_mul_pd(_mm256_permute4x64_pd(ap, 0xFF), aq))));
  m.e = _mm256_mul_pd(_mm256_set1_pd(0x1p-50), S);  // 8u
  return true;
}
__attribute__((target("avx2,fma"))) inline int mul_avx2(const Quat<float>& p, const Quat<float>& q, Quat<float>& r) {
  MulAvx2 m;
  if (!mul_avx2_value(p, q, m)) [[unlikely]]
    return -1;
  const __m128 down = _mm256_cvtpd_ps(_mm256_sub_pd(m.r4, m.e)), up = _mm256_cvtpd_ps(_mm256_add_pd(m.r4, m.e));
  if (_mm_movemask_ps(same_bits_ps(down, up)) != 0xF) [[unlikely]]
    return 0;
  r = store(down);
  return 1;
}
// Where mul_avx2 leaves a lane open (returned 0), qc::mul calls this: the
// same values again (a call in mul_avx2 itself cost its fast path ~5 %,
// 3.38 -> 3.56 ns), then lanes where r4 is X exactly -- each FMA adds an
// exact product of two floats to the sum so far, so it rounds exactly when
// that addition's TwoSum error is zero; structured inputs give such exact
// components at float midpoints ((0.6, 0, 0, 0.8) (1/2, 1/2, 1/2, 1/2): 0.7 on
// the tie between two floats), which no bound decides -- and the normwise
// decision (decide_normwise4). True with r set when no lane is left open. A
// product that is zero in every component (p or q zero) is left to the
// scalar path, which gives the zeros their signs.
[[gnu::noinline]] __attribute__((target("avx2,fma"))) inline bool mul_avx2_open(const Quat<float>& p,
                                                                                const Quat<float>& q, Quat<float>& r) {
  MulAvx2 m;
  if (!mul_avx2_value(p, q, m)) return false;
  const __m256d t0 = _mm256_mul_pd(m.pw, m.qd), t1 = _mm256_fmadd_pd(m.px, m.b1, t0),
                t2 = _mm256_fmadd_pd(m.py, m.b2, t1);
  // (The products are exact, so TwoSum of the sum so far and the product
  // rounds to the FMA's result: its error is the FMA's.)
  const int exact = _mm256_movemask_pd(_mm256_and_pd(
      _mm256_and_pd(sum_exact4(t0, _mm256_mul_pd(m.px, m.b1)), sum_exact4(t1, _mm256_mul_pd(m.py, m.b2))),
      sum_exact4(t2, _mm256_mul_pd(m.pz, m.b3))));
  if (_mm256_movemask_pd(cmp_pd<_CMP_EQ_OQ>(m.r4, _mm256_setzero_pd())) == 0xF) return false;
  return decide_normwise4(m.r4, m.e, r, exact);
}

// |c|^2 of four double lanes summed x, y, z, w in order (norm2_w's order).
__attribute__((target("avx2"), always_inline)) inline double norm2_pd(__m256d c) {
  alignas(32) double sq[4];
  _mm256_store_pd(sq, _mm256_mul_pd(c, c));
  return ((sq[0] + sq[1]) + sq[2]) + sq[3];
}

// normalize (q / |q|) and inverse (q* / |q|^2) of a float quaternion in four
// double lanes: float squares are exact in double and float inputs can
// neither overflow nor underflow |q|^2 there (no scaling needed), so each
// lane is a quotient with the relative error of algebra.hpp's quotient_err
// (|q|^2 <= 3u, sqrt 1.5u, division u; bound 8u). Ziv's test per
// lane as certify_quotients, a zero lane being exact; returns false (the
// caller takes the scalar path) for a zero, NaN or Inf input or an undecided
// lane. Decided lanes are the correctly rounded quotients, so the results are
// the scalar path's (but where that rounds a small component normwise).
// inverse 5.7 -> 5.0 ns, normalize 8.1 -> 6.1 ns on the bench machine.
__attribute__((target("avx2,fma"))) inline bool quotients_avx2(const Quat<float>& q, bool inverse, Quat<float>& r) {
  const __m256d v = _mm256_cvtps_pd(load(q));
  const __m256d sq = _mm256_mul_pd(v, v);
  const __m128d h = _mm_add_pd(_mm256_castpd256_pd128(sq), _mm256_extractf128_pd(sq, 1));  // (x2 + z2, y2 + w2)
  const __m128d n2_1 = _mm_add_sd(h, _mm_unpackhi_pd(h, h));
  const double n2 = _mm_cvtsd_f64(n2_1);
  if (!(std::isgreater(n2, 0.0) && std::isless(n2, __builtin_inf()))) [[unlikely]]
    return false;
  const __m256d den = _mm256_set1_pd(inverse ? n2 : sqrt_ieee(n2));
  const __m256d num = inverse ? _mm256_xor_pd(v, _mm256_set_pd(0.0, -0.0, -0.0, -0.0)) : v;
  const __m256d x = _mm256_div_pd(num, den);
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d e = _mm256_mul_pd(_mm256_and_pd(x, mag), _mm256_set1_pd(0x1p-50));  // 8u |x|
  // e < |x|, so both bounds have the sign of x and a value comparison decides
  // (a zero lane is exact: e == 0); x rounded lies between them, so where
  // they are equal it is `down` (bit for bit: same sign, and in round to
  // nearest, which the ops assume, a zero lane's x - 0 is x).
  const __m128 down = _mm256_cvtpd_ps(_mm256_sub_pd(x, e)), up = _mm256_cvtpd_ps(_mm256_add_pd(x, e));
  if (_mm_movemask_ps(_mm_cmpeq_ps(down, up)) != 0xF) [[unlikely]]
    return false;
  r = store(down);
  return true;
}

// A Vec3<float> in double lanes (x, y, z, 0): two loads (no read past its
// twelve bytes) and one conversion, where three scalar conversions and their
// inserts took ~1 ns of euler_to_matrix's 12.6 (bench, min of 5).
__attribute__((target("avx2,fma"), always_inline)) inline __m256d vec3_pd(const Vec3<float>& a) {
  static_assert(sizeof(Vec3<float>) == 3 * sizeof(float), "Vec3<float> must be three packed floats");
  return _mm256_cvtps_pd(
      _mm_movelh_ps(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(&a.x)), _mm_load_ss(&a.z)));
}
#else
// Only keep the discarded branches well-formed (have_fma_kernel is false).
int mul_avx2(const Quat<float>& p, const Quat<float>& q, Quat<float>& r);
bool mul_avx2_open(const Quat<float>& p, const Quat<float>& q, Quat<float>& r);
bool quotients_avx2(const Quat<float>& q, bool inverse, Quat<float>& r);
#endif

// p . q: the four exact products in double, their sum s = (t0 + t2) + (t1 + t3)
// (two roundings) and the bound sum |t_i| the scalar dot's Ziv test needs.
inline void dot_terms_ps(const Quat<float>& p, const Quat<float>& q, double& s, double& abs_sum) {
  const __m128 pv = load(p), qv = load(q);
  const __m128d tlo = _mm_mul_pd(lo_pd(pv), lo_pd(qv)), thi = _mm_mul_pd(hi_pd(pv), hi_pd(qv));
  const __m128d u = _mm_add_pd(tlo, thi);
  const __m128d mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
  const __m128d au = _mm_add_pd(_mm_and_pd(tlo, mask), _mm_and_pd(thi, mask));
  s = _mm_cvtsd_f64(_mm_add_sd(u, _mm_unpackhi_pd(u, u)));
  abs_sum = _mm_cvtsd_f64(_mm_add_sd(au, _mm_unpackhi_pd(au, au)));
}

// (-x, -y, -z, w).
inline Quat<float> conjugate_ps(const Quat<float>& q) {
  return store(_mm_xor_ps(load(q), _mm_set_ps(0.0f, -0.0f, -0.0f, -0.0f)));
}
// The same for double in two lanes, with the NaN/Inf contract (all NaN)
// folded in: one vector test instead of the scalar tree of (x - x) sums.
inline Quat<double> conjugate_pd(const Quat<double>& q) {
  __m128d a, b;
  std::memcpy(&a, &q.x, sizeof a);
  std::memcpy(&b, &q.z, sizeof b);
  if (!finite_pd(a, b)) [[unlikely]]
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
            std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  a = _mm_xor_pd(a, _mm_set1_pd(-0.0)), b = _mm_xor_pd(b, _mm_set_pd(0.0, -0.0));
  Quat<double> r;
  std::memcpy(static_cast<void*>(&r.x), &a, sizeof a);
  std::memcpy(static_cast<void*>(&r.z), &b, sizeof b);
  return r;
}
#else
// Without SSE2 the ops take their scalar path; these declarations only keep
// the discarded `if constexpr` branches well-formed (qualified names are looked
// up at definition) and are never called or defined.
inline constexpr bool have_sse2 = false;
int mul_ps(const Quat<float>& p, const Quat<float>& q, Quat<float>& r);
int mul_avx2(const Quat<float>& p, const Quat<float>& q, Quat<float>& r);
bool mul_avx2_open(const Quat<float>& p, const Quat<float>& q, Quat<float>& r);
bool quotients_avx2(const Quat<float>& q, bool inverse, Quat<float>& r);
void dot_terms_ps(const Quat<float>& p, const Quat<float>& q, double& s, double& abs_sum);
Quat<float> conjugate_ps(const Quat<float>& q);
Quat<double> conjugate_pd(const Quat<double>& q);
#endif

}  // namespace qc::detail
