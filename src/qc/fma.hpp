// FMA kernels of the double ops: where the CPU has FMA (checked once at run
// time; the kernels are compiled for it with a target attribute whatever the
// build flags), a product of two doubles is exact as p + e with
// p = a*b, e = fma(a, b, -p), so a short sum of products can be carried in
// double-double and certified to ~2^-100 relative -- where x87 long double
// (qc<double>'s wide type) leaves 11 bits, fails the Ziv test for ~11 % of
// random products and sends ~2 % to the exact expansions (about 1.4 us each).
// Internal to the op headers; a kernel returns false when it cannot decide
// and the op takes its certified long-double path.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "qc/types.hpp"

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#endif

namespace qc::detail {

// (v + round_magic) - round_magic is v rounded to an integer for |v| < 2^51
// (round to nearest, as the ops assume throughout), and the low bits of
// v + round_magic hold that integer in two's complement: the argument
// reductions of qc/trig.hpp and qc/trig_dd.hpp.
inline constexpr double round_magic = 0x1.8p52;

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
// Lane-wise a P b for a quiet predicate P (_CMP_*_OQ, _CMP_*_UQ), as the
// instruction with that predicate: GCC emits the intrinsics' predicates as
// given, but clang, under its default -ffp-exception-behavior=ignore, may
// emit a signalling one instead (vcmplepd for _CMP_LE_OQ), which raises
// FE_INVALID on a quiet NaN lane where the ops raise nothing
// (subjects.Flags); written out as the instruction the predicate stays
// (both assembler syntaxes; b may be a memory operand, as the intrinsic's).
constexpr bool quiet_predicate(int p) {
  for (int q : {_CMP_EQ_OQ, _CMP_UNORD_Q, _CMP_NEQ_UQ, _CMP_ORD_Q, _CMP_EQ_UQ, _CMP_FALSE_OQ, _CMP_NEQ_OQ,
                _CMP_TRUE_UQ, _CMP_LT_OQ, _CMP_LE_OQ, _CMP_NLT_UQ, _CMP_NLE_UQ, _CMP_NGE_UQ, _CMP_NGT_UQ,
                _CMP_GE_OQ, _CMP_GT_OQ})
    if (p == q) return true;
  return false;
}
// IEEE sqrt of one double (sqrtsd). __builtin_sqrt keeps errno's contract:
// a call to libm for x < 0 (or NaN), so a kernel holding ymm values across
// it spills them to a 32-byte-aligned frame set up on every call, the hot
// path included (nlerp_avx2: ~10 instructions a call); the callers pass
// x >= 0 or want NaN, which sqrtsd gives without the call.
__attribute__((target("sse2"), always_inline)) inline double sqrt_ieee(double x) {
  return _mm_cvtsd_f64(_mm_sqrt_sd(_mm_setzero_pd(), _mm_set_sd(x)));
}
template <int P>
__attribute__((target("avx"), always_inline)) inline __m256d cmp_pd(__m256d a, __m256d b) {
  static_assert(quiet_predicate(P), "a signalling predicate raises FE_INVALID on a quiet NaN");
#if defined(__clang__)
  __m256d r;
  __asm__("vcmppd {%3, %2, %1, %0|%0, %1, %2, %3}" : "=x"(r) : "x"(a), "xm"(b), "i"(P));
  return r;
#else
  return _mm256_cmp_pd(a, b, P);
#endif
}
template <int P>
__attribute__((target("avx512f"), always_inline)) inline __mmask8 cmp_pd_mask(__m512d a, __m512d b) {
  static_assert(quiet_predicate(P), "a signalling predicate raises FE_INVALID on a quiet NaN");
#if defined(__clang__)
  __mmask8 k;
  __asm__("vcmppd {%3, %2, %1, %0|%0, %1, %2, %3}" : "=k"(k) : "v"(a), "vm"(b), "i"(P));
  return k;
#else
  return _mm512_cmp_pd_mask(a, b, P);
#endif
}
// Whether every lane of each argument is finite and below 2^E in
// magnitude: |x| < 2^E by a quiet compare (_CMP_NLT_UQ marks NaN lanes
// beyond, and raises nothing on a quiet NaN). The kernels test their inputs so before forming a
// product: one that overflows (FE_OVERFLOW), and the Inf - Inf of the
// TwoSum after it (FE_INVALID), would raise flags on an input the kernel
// then declines by its range test, where the scalar path it falls back to
// scales and raises nothing (q = (2^600, 0, 0, 0) has a finite inverse; a
// quiet NaN beside a component at DBL_MAX: subjects.Flags). (Not the OR of
// the inputs' bits, tested once: 0.75 | 3 has the exponent field of 2^1023.
// Nor integer compares of the bits: GCC builds their 64-bit constants in
// general registers: mul<double> ran 5.10 -> 6.28 ns, against 5.67 in this
// form, Zen 5.)
template <int E>
__attribute__((target("avx2"), always_inline)) inline __m256i beyond_lanes4(__m256d x) {
  static_assert(-1022 <= E && E <= 1023);
  const __m256d a = _mm256_and_pd(x, _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL)));
  return _mm256_castpd_si256(cmp_pd<_CMP_NLT_UQ>(a, _mm256_set1_pd(__builtin_ldexp(1.0, E))));
}
template <int E, class... V>
__attribute__((target("avx2"), always_inline)) inline bool below4(__m256d x, V... more) {
  if constexpr (E == 1) {
    // |x| < 2 exactly when the exponent field's top bit (bit 62) is clear,
    // so here the OR of the inputs, tested once, is exact.
    __m256d any = x;
    ((any = _mm256_or_pd(any, more)), ...);
    return _mm256_testz_si256(_mm256_castpd_si256(any), _mm256_set1_epi64x(std::int64_t(1) << 62));
  } else {
    __m256i beyond = beyond_lanes4<E>(x);
    ((beyond = _mm256_or_si256(beyond, beyond_lanes4<E>(more))), ...);
    return _mm256_testz_si256(beyond, beyond);
  }
}
// below4 for eight lanes (AVX-512): the largest |x| bits of the arguments
// (an integer max; the masked form, as sigma8: GCC 12 warns the plain one
// reads an uninitialised operand), against 2^E's.
template <int E, class... V>
__attribute__((target("avx512f"), always_inline)) inline bool below8(__m512d x, V... more) {
  static_assert(-1022 <= E && E <= 1023);
  const __m512i abs = _mm512_set1_epi64(0x7fffffffffffffffLL);
  __m512i m = _mm512_and_si512(_mm512_castpd_si512(x), abs);
  ((m = _mm512_maskz_max_epu64(0xFF, m, _mm512_and_si512(_mm512_castpd_si512(more), abs))), ...);
  return _mm512_cmp_epu64_mask(m, _mm512_set1_epi64(std::int64_t(1023 + E) << 52), _MM_CMPINT_LT) == 0xFF;
}
#endif

#if defined(__GNUC__) && defined(__x86_64__)
inline constexpr bool have_fma_kernel = true;

inline bool cpu_has_fma() {
  static const bool has = __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2");
  return has;
}
// The ops take the AVX2+FMA kernels (these, and those of qc/simd.hpp and
// qc/trig.hpp) where the CPU has them, unless switched off: the tests switch
// them off to compare both paths on one machine.
inline bool& fma_kernels_switch() {
  static bool on = true;
  return on;
}
inline bool use_fma_kernels() { return cpu_has_fma() && fma_kernels_switch(); }

static_assert(sizeof(Quat<double>) == 4 * sizeof(double), "Quat<double> must be four packed doubles");

// TwoSum (Knuth) lane by lane, no branches: a + b == s + e exactly.
__attribute__((target("avx2,fma"))) inline void two_sum4(__m256d a, __m256d b, __m256d& s, __m256d& e) {
  s = _mm256_add_pd(a, b);
  const __m256d v = _mm256_sub_pd(s, a);
  e = _mm256_add_pd(_mm256_sub_pd(a, _mm256_sub_pd(s, v)), _mm256_sub_pd(b, v));
}

// Double-double add and mul lane by lane, as add and mul below (their
// bounds; FMA only fuses roundings they count).
__attribute__((target("avx2,fma"), always_inline)) inline void add_dd4(__m256d xh, __m256d xl, __m256d yh, __m256d yl,
                                                                       __m256d& h, __m256d& l) {
  __m256d sh, sl;
  two_sum4(xh, yh, sh, sl);
  two_sum4(sh, _mm256_add_pd(sl, _mm256_add_pd(xl, yl)), h, l);
}
__attribute__((target("avx2,fma"), always_inline)) inline void mul_dd4(__m256d xh, __m256d xl, __m256d yh, __m256d yl,
                                                                       __m256d& h, __m256d& l) {
  const __m256d p = _mm256_mul_pd(xh, yh), e = _mm256_fmsub_pd(xh, yh, p);
  two_sum4(p, _mm256_add_pd(e, _mm256_fmadd_pd(xh, yl, _mm256_mul_pd(xl, yh))), h, l);
}
// Ziv's test lane by lane on double-double values (hi, lo) with bounds err:
// hi + (lo -+ err) are two correctly rounded additions bracketing X; equal
// bits in every lane of `lanes` (a bit mask) -> o holds X correctly rounded.
__attribute__((target("avx2,fma"))) inline bool round_dd4(__m256d hi, __m256d lo, __m256d err, int lanes,
                                                         double (&o)[4]) {
  const __m256d a = _mm256_add_pd(hi, _mm256_sub_pd(lo, err)), b = _mm256_add_pd(hi, _mm256_add_pd(lo, err));
  const __m256i same = _mm256_cmpeq_epi64(_mm256_castpd_si256(a), _mm256_castpd_si256(b));
  _mm256_storeu_pd(o, a);
  return (_mm256_movemask_pd(_mm256_castsi256_pd(same)) & lanes) == lanes;
}
// The same test for err = k base, each bound lo -+ k base one FMA (one
// rounding of the exact value). A product err can be subnormal, so inexact,
// and then the fused and unfused forms round apart and may decide
// differently (the review of d7b405d found such inputs for mul_fma): written
// as FMAs, the result does not depend on whether the compiler contracts a
// product into the sum. GCC contracted the two-step form into exactly these.
__attribute__((target("avx2,fma"), always_inline)) inline int decided_dd4_scaled(__m256d hi, __m256d lo, __m256d k,
                                                                                 __m256d base, double (&o)[4]) {
  const __m256d a = _mm256_add_pd(hi, _mm256_fnmadd_pd(k, base, lo)), b = _mm256_add_pd(hi, _mm256_fmadd_pd(k, base, lo));
  const __m256i same = _mm256_cmpeq_epi64(_mm256_castpd_si256(a), _mm256_castpd_si256(b));
  _mm256_storeu_pd(o, a);
  return _mm256_movemask_pd(_mm256_castsi256_pd(same));
}
__attribute__((target("avx2,fma"), always_inline)) inline bool round_dd4_scaled(__m256d hi, __m256d lo, __m256d k,
                                                                                __m256d base, int lanes,
                                                                                double (&o)[4]) {
  return (decided_dd4_scaled(hi, lo, k, base, o) & lanes) == lanes;
}
// Lanes where a + b is exact in double (TwoSum's error is zero).
__attribute__((target("avx2,fma"), always_inline)) inline __m256d sum_exact4(__m256d a, __m256d b) {
  __m256d s, e;
  two_sum4(a, b, s, e);
  return cmp_pd<_CMP_EQ_OQ>(e, _mm256_setzero_pd());
}
// Lanes where |x| is 0 or in [2^-480, 2^500): products of two such values
// are exact zeros or normal with exact FMA error terms (their lowest bits,
// >= 2^-1064, are representable) and cannot overflow a sum of four.
__attribute__((target("avx2,fma"), always_inline)) inline int exact_range4(__m256d x) {
  const __m256d a = _mm256_and_pd(x, _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL)));
  return _mm256_movemask_pd(_mm256_or_pd(
      cmp_pd<_CMP_EQ_OQ>(a, _mm256_setzero_pd()),
      _mm256_and_pd(cmp_pd<_CMP_GE_OQ>(a, _mm256_set1_pd(0x1p-480)), cmp_pd<_CMP_LT_OQ>(a, _mm256_set1_pd(0x1p500)))));
}
__attribute__((target("avx2,fma"), always_inline)) inline bool exact_inputs4(const Quat<double>& p,
                                                                             const Quat<double>& q) {
  __m256d pv, qv;
  std::memcpy(&pv, &p, sizeof pv);
  std::memcpy(&qv, &q, sizeof qv);
  return (exact_range4(pv) & exact_range4(qv)) == 0xF;
}

// p*q, lane i = component i (x, y, z, w), as the signed sum of four products
//   term 0: pw (qx, qy, qz, qw)      term 1: px (qw, -qz, qy, -qx)
//   term 2: py (qz, qw, -qx, -qy)    term 3: pz (-qy, qx, qw, -qz)
// Each product exactly as P_j + E_j (FMA); s = ((P0 + P1) + P2) + P3 by
// TwoSum, exactly s + e1 + e2 + e3; so X = s + L exactly with
// L = (E0 + E1) + (E2 + E3) + ((e1 + e2) + e3). With u = 2^-53 and
// S = sum |P_j|: |E_j| <= u |P_j|, |e_k| <= u |partial sum| <= u S (1 + 3u),
// so sum |L terms| <= 4u S (1 + 3u), and their depth-3 sum l has
// |l - L| <= 3u (1 + 3u) 4u S < 13 u^2 S. err = 32 u^2 S_c (S_c the rounded S,
// >= (1 - 3u) S) covers that and the rounding of l -+ err (<= u (|l| + err)
// < 5 u^2 S), so l - err <= L <= l + err after rounding. Then s + (l -+ err),
// each one correctly rounded addition, bracket X (rounding is monotone):
// equal bits -> that is X correctly rounded. The kernel returns false unless
// every input is below 2^509 in magnitude (NaN and Inf fail), so that S_c <=
// 2^1020 (above, overflow could break TwoSum), and unless 2^-960 <= S_c in
// every lane: below, E_j of products whose exponent is under
// about -969 (where the error term would need subnormal bits) are off by up
// to 2^-1075 each, which err = 2^-101 S_c >= 2^-1061 then covers
// (and no constant term is needed: a subnormal operand would cost a
// microcode assist on every call, ~40 ns here). So does any lane the test
// leaves open (e.g. an exact zero, whose sign the slow path decides).
__attribute__((target("avx2,fma"))) inline bool mul_fma(const Quat<double>& p, const Quat<double>& q,
                                                       Quat<double>& r) {
  __m256d pv, qv;
  std::memcpy(&pv, &p, sizeof pv);
  std::memcpy(&qv, &q, sizeof qv);
  // Inputs below 2^509: products below 2^1018 and S_c <= 2^1020 (the range
  // above), tested before any product (no flag from one that overflows).
  if (!below4<509>(pv, qv)) [[unlikely]]
    return false;
  // _mm256_set_pd lists lanes 3..0 (w, z, y, x).
  const __m256d a0 = _mm256_set1_pd(p.w), a1 = _mm256_xor_pd(_mm256_set1_pd(p.x), _mm256_set_pd(-0.0, 0.0, -0.0, 0.0)),
                a2 = _mm256_xor_pd(_mm256_set1_pd(p.y), _mm256_set_pd(-0.0, -0.0, 0.0, 0.0)),
                a3 = _mm256_xor_pd(_mm256_set1_pd(p.z), _mm256_set_pd(-0.0, 0.0, 0.0, -0.0));
  const __m256d b0 = qv, b1 = _mm256_permute4x64_pd(qv, 0x1B) /* w z y x */,
                b2 = _mm256_permute4x64_pd(qv, 0x4E) /* z w x y */, b3 = _mm256_permute_pd(qv, 0x5) /* y x w z */;
  const __m256d P0 = _mm256_mul_pd(a0, b0), P1 = _mm256_mul_pd(a1, b1), P2 = _mm256_mul_pd(a2, b2),
                P3 = _mm256_mul_pd(a3, b3);
  const __m256d E0 = _mm256_fmsub_pd(a0, b0, P0), E1 = _mm256_fmsub_pd(a1, b1, P1), E2 = _mm256_fmsub_pd(a2, b2, P2),
                E3 = _mm256_fmsub_pd(a3, b3, P3);
  __m256d s1, e1, s2, e2, s3, e3;
  two_sum4(P0, P1, s1, e1);
  two_sum4(s1, P2, s2, e2);
  two_sum4(s2, P3, s3, e3);
  const __m256d lE01 = _mm256_add_pd(E0, E1), lE23 = _mm256_add_pd(E2, E3), lE = _mm256_add_pd(lE01, lE23),
                le12 = _mm256_add_pd(e1, e2), le = _mm256_add_pd(le12, e3), l = _mm256_add_pd(lE, le);
  const __m256d abs = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d S = _mm256_add_pd(_mm256_add_pd(_mm256_and_pd(P0, abs), _mm256_and_pd(P1, abs)),
                                  _mm256_add_pd(_mm256_and_pd(P2, abs), _mm256_and_pd(P3, abs)));
  const int range = _mm256_movemask_pd(cmp_pd<_CMP_GE_OQ>(S, _mm256_set1_pd(0x1p-960)));
  // Structured inputs (zeros, axis rotations, the identity) give components
  // that are exact sums, often exact zeros, which the test below cannot
  // decide: r -+ err straddle them, and a component whose four products are
  // all zero has S = 0, below the range. With every input an exact zero or
  // in exact_range4's range, the split is exact (X = s3 + L, each E_j exact),
  // so a lane whose l was summed without a rounding error has X = s3 + l
  // exactly, and the one addition s3 + l rounds it correctly (an exact zero
  // to +0, as the exact path does: s3 is -0 only when all four products are,
  // and then l = +0 and the test below decides the lane). Otherwise (and for an
  // all-zero product, whose zeros' signs the slow path decides) those lanes
  // are declined, as before. Without this qc::mul<double> took the x87 path
  // for them: 80 ns a call against 6 on random products.
  if (range != 0xF && !(range != 0 && exact_inputs4(p, q) &&
                        (range | _mm256_movemask_pd(cmp_pd<_CMP_EQ_OQ>(S, _mm256_setzero_pd()))) == 0xF))
    return false;
  // err = 2^-101 S (the pairs the review of d7b405d found are in
  // test_batch.cpp). One rounding of the exact l -+ err: <= u |l -+ err|, or
  // 2^-1075 below the normal range, inside the 14u^2 S > 2^-1063 margin.
  // The batch kernel (mul_n_dd8, qc/batch.hpp) does the same FMAs, so it
  // matches this lane for lane under any compiler.
  double o[4];
  const int decided = decided_dd4_scaled(s3, l, _mm256_set1_pd(0x1p-101), S, o);
  if (decided != 0xF) [[unlikely]] {
    if (!exact_inputs4(p, q)) return false;
    const __m256d exact =
        _mm256_and_pd(_mm256_and_pd(_mm256_and_pd(sum_exact4(E0, E1), sum_exact4(E2, E3)), sum_exact4(lE01, lE23)),
                      _mm256_and_pd(_mm256_and_pd(sum_exact4(e1, e2), sum_exact4(le12, e3)), sum_exact4(lE, le)));
    const int m = _mm256_movemask_pd(exact);
    if ((decided | m) != 0xF) return false;
    double x[4];
    _mm256_storeu_pd(x, _mm256_add_pd(s3, l));
    for (int i = 0; i < 4; ++i)
      if (!(decided >> i & 1)) o[i] = x[i];
  }
  r = {o[0], o[1], o[2], o[3]};
  return true;
}

// Double-double building blocks (u = 2^-53; no overflow, products above the
// subnormal range -- the callers check both). Every result is renormalised by
// TwoSum, which is exact whatever the magnitudes (Fast2Sum is not when
// cancellation leaves the high part below the low one).
struct DD {
  double hi, lo;
};
__attribute__((target("fma"))) inline DD two_sum(double a, double b) {
  const double s = a + b, v = s - a;
  return {s, (a - (s - v)) + (b - v)};
}
// a*b exactly.
__attribute__((target("fma"))) inline DD two_prod(double a, double b) {
  const double p = a * b;
  return {p, __builtin_fma(a, b, -p)};
}
// |add(x, y) - (x + y)| <= 4u^2 (|x| + |y|): two roundings in the low sum,
// each of a value <= 3u (|x| + |y|).
__attribute__((target("fma"))) inline DD add(DD x, DD y) {
  const DD s = two_sum(x.hi, y.hi);
  return two_sum(s.hi, s.lo + (x.lo + y.lo));
}
// |mul(x, y) - x y| <= 8u^2 |x| |y|: x.lo y.lo (<= u^2) dropped, three
// roundings of terms <= 3u |x y| in the low part.
__attribute__((target("fma"))) inline DD mul(DD x, DD y) {
  const DD p = two_prod(x.hi, y.hi);
  return two_sum(p.hi, p.lo + (x.hi * y.lo + x.lo * y.hi));
}
// |div(x, y) - x/y| <= 16u^2 |x/y|: the remainder x.hi - q1 y.hi of a
// correctly rounded quotient is exact by FMA, the rest of x - q1 y (terms
// <= u |q1 y|) is rounded three times, and q2 = r / y.hi once more.
__attribute__((target("fma"))) inline DD div(DD x, DD y) {
  const double q1 = x.hi / y.hi;
  const double r = (__builtin_fma(-q1, y.hi, x.hi) + x.lo) - q1 * y.lo;
  return two_sum(q1, r / y.hi);
}

// Rounds a double-double approximation x of X with |x.hi + x.lo - X| <= e to
// double if that decides it: x.hi + (x.lo -+ err) are two correctly rounded
// additions bracketing X when err >= e plus the rounding of x.lo -+ err
// (<= u (|x.lo| + err), or 2^-1075 below the normal range). Bitwise equal
// -> X correctly rounded. err = k base, each bound one FMA, as
// round_dd4_scaled and for its reason.
__attribute__((target("fma"))) inline bool round_dd(DD x, double k, double base, double& out) {
  const double a = x.hi + __builtin_fma(-k, base, x.lo), b = x.hi + __builtin_fma(k, base, x.lo);
  std::uint64_t ba, bb;
  std::memcpy(&ba, &a, sizeof ba);
  std::memcpy(&bb, &b, sizeof bb);
  out = a;
  return ba == bb;
}

// dot_fma's (below) slow path, out of line: inline, it cost random pairs
// ~6 %. Structured inputs (the identity, axis turns, the (+-1/2, ...) family)
// give exact zeros and exact values, which no bound decides. With every input
// 0 or in [2^-480, 2^500) (exact_inputs4) each product is P_j + E_j exactly
// and none underflows or overflows; where each of the six additions forming l
// is exact too (TwoSum's error zero: E0 + E2, E1 + E3, their sum, the TwoSum
// errors' sum f0 + f1, + s.lo, the total), l = L, so X = s.hi + l exactly and
// its one rounding is X correctly rounded -- ties included. An exact zero is
// +0 (E_j of a zero or exact product is a - a = +0, so l is never -0), as the
// x87 path's (dot_exact's sum starts at +0), except where every product is
// zero (S = 0): that path's fast test returns their IEEE sum, s.hi, -0 when
// all are -0 (p = -1, q = 0).
[[gnu::noinline]] __attribute__((target("avx2,fma"))) inline bool dot_fma_exact(const Quat<double>& p,
                                                                                 const Quat<double>& q, __m256d E,
                                                                                 __m128d e2, DD s, double l,
                                                                                 double S, double& r) {
  if (!exact_inputs4(p, q)) return false;
  double e[4], f[2];
  _mm256_storeu_pd(e, E);
  _mm_storeu_pd(f, e2);
  const DD eh0 = two_sum(e[0], e[2]), eh1 = two_sum(e[1], e[3]), la = two_sum(eh0.hi, eh1.hi),
           f01 = two_sum(f[0], f[1]), lb = two_sum(f01.hi, s.lo), sum = two_sum(la.hi, lb.hi);
  if (eh0.lo != 0 || eh1.lo != 0 || la.lo != 0 || f01.lo != 0 || lb.lo != 0 || sum.lo != 0) return false;
  r = S == 0 ? s.hi : s.hi + l;
  return true;
}

// p.q, the four products exact as P_j + E_j (FMA) lane by lane, s = (P0 + P1)
// + (P2 + P3) by TwoSum: exactly s + e01 + e23 + e', so X = s + L exactly with
// L = (E0 + E1) + (E2 + E3) + ((e01 + e23) + e'). With u = 2^-53 and S = sum
// |P_j|: sum |E_j| <= u S, |e01| + |e23| <= u S, |e'| <= u S (1 + u), so the
// seven terms of L sum to <= 3u S (1 + u) and their depth-3 sum l is within
// 3u (1 + 3u) 3u S < 10 u^2 S of L. err = 32 u^2 S_c (S_c the rounded S)
// covers that and the rounding of l -+ err, as in mul_fma; so do its range
// (inputs below 2^509, NaN and Inf failing, so S_c <= 2^1020; 2^-960 <=
// S_c) and its Ziv test (equal
// bits -> X correctly rounded). What those leave open (S = 0 among them),
// dot_fma_exact (above) decides where the sums are exact, else false.
__attribute__((target("avx2,fma"))) inline bool dot_fma(const Quat<double>& p, const Quat<double>& q, double& r) {
  __m256d a, b;
  std::memcpy(&a, &p, sizeof a);
  std::memcpy(&b, &q, sizeof b);
  if (!below4<509>(a, b)) [[unlikely]]  // (as mul_fma: S_c <= 2^1020)
    return false;
  const __m256d P = _mm256_mul_pd(a, b), E = _mm256_fmsub_pd(a, b, P);
  const __m128d p01 = _mm256_castpd256_pd128(P), p23 = _mm256_extractf128_pd(P, 1);
  // (P0, P2) + (P1, P3) by TwoSum in two lanes, then the two sums by TwoSum.
  const __m128d x = _mm_unpacklo_pd(p01, p23), y = _mm_unpackhi_pd(p01, p23);
  const __m128d s2 = _mm_add_pd(x, y), v = _mm_sub_pd(s2, x);
  const __m128d e2 = _mm_add_pd(_mm_sub_pd(x, _mm_sub_pd(s2, v)), _mm_sub_pd(y, v));
  const DD s = two_sum(_mm_cvtsd_f64(s2), _mm_cvtsd_f64(_mm_unpackhi_pd(s2, s2)));
  const __m128d e01 = _mm256_castpd256_pd128(E), e23 = _mm256_extractf128_pd(E, 1);
  const __m128d eh = _mm_add_pd(e01, e23);  // (E0 + E2, E1 + E3)
  const double l = (_mm_cvtsd_f64(eh) + _mm_cvtsd_f64(_mm_unpackhi_pd(eh, eh))) +
                   ((_mm_cvtsd_f64(e2) + _mm_cvtsd_f64(_mm_unpackhi_pd(e2, e2))) + s.lo);
  const __m256d abs = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d ap = _mm256_and_pd(P, abs);
  const __m128d sp = _mm_add_pd(_mm256_castpd256_pd128(ap), _mm256_extractf128_pd(ap, 1));
  const double S = _mm_cvtsd_f64(sp) + _mm_cvtsd_f64(_mm_unpackhi_pd(sp, sp));
  if (std::isgreaterequal(S, 0x1p-960) && round_dd(DD{s.hi, l}, 0x1p-101, S, r))
    [[likely]]
    return true;
  return dot_fma_exact(p, q, E, e2, s, l, S, r);
}

// The rotation matrix of q/|q| in double-double as padded columns (lane i of
// column j is M_ij; lane 3 is 0), formed by rotation_dd (qc/simd_rotation.hpp).
struct RotationDD {
  alignas(32) double hi[3][4], lo[3][4];
};
// 4 * 2^floor(log2 max |v_j|) for apply_dd's extraction, by bits: the
// largest exponent field of the three (integer max of the masked fields,
// no compare of doubles, so a quiet NaN raises nothing) plus 2. apply_dd
// calls it only where its range test accepts (m normal and below 2^1000,
// so sigma <= 2^1001); the batch kernels' sigma8/sigma4 make it a quiet
// NaN in the lanes that test declines.
inline double extraction_sigma(double x, double y, double z) {
  const auto field = [](double a) {
    std::uint64_t b;
    std::memcpy(&b, &a, sizeof b);
    return b & 0x7FF0000000000000u;
  };
  const std::uint64_t e = std::max(std::max(field(x), field(y)), field(z)) + (std::uint64_t(2) << 52);
  double s;
  std::memcpy(&s, &e, sizeof s);
  return s;
}
// |a|, or 2^1000 where |a| is larger or NaN: by bits (an integer min), so
// that a range test's |v|_1 neither overflows nor meets a NaN (no flag
// from an element apply_dd declines), and is the same sum where it accepts.
inline double abs_clamped(double a) {
  std::uint64_t b;
  std::memcpy(&b, &a, sizeof b);
  b = std::min(b & 0x7FFFFFFFFFFFFFFFu, std::uint64_t(0x7E70000000000000u));
  std::memcpy(&a, &b, sizeof a);
  return a;
}
// M v with M from rotation_dd, correctly rounded where decided; the three
// components in the lanes of one vector. X_i = sum_j R_ij v_j (R the exact
// matrix of q/|q|; M = hi + lo within 96u^2 of it entrywise, |lo| <= u
// |hi|; so |hi| <= (1 + 96u^2)/(1 - u) < 1 + 2u, and hi, a double, is at
// most 1; a row of hi has 2-norm <= 1 + 1.01u) by error-free extraction
// against one power of two (Rump, Ogita and Oishi, "Accurate floating-point
// summation part I", SIAM J. Sci. Comput. 31, 2008, ExtractScalar; the FMA
// puts the product in unrounded), not by TwoSums. With m = max |v_j| and
// sigma = 4 * 2^floor(log2 m) (extraction_sigma; 2m < sigma <= 4m), each
// p_j = hi_j v_j has |p_j| <= m < sigma/2, so T_j = fma(hi_j, v_j, sigma)
// lies in [sigma/2, 3 sigma/2] and H_j = T_j - sigma is exact (Sterbenz),
// a multiple of 2^-53 sigma within u sigma of p_j. The three H_j and their
// partial sums are multiples of 2^-53 sigma below sigma in magnitude (V =
// sum |p_j| <= |row|_2 |v|_2 <= sqrt 3 (1 + 1.01u) m < 0.87 sigma, plus
// 3u sigma), so S = (H_0 + H_1) + H_2 is exact, and M v = S + T exactly
// with T = sum_j (p_j - H_j + lo_j v_j). T is summed in plain double: r_j
// = fms(hi_j, v_j, H_j) (|p_j - H_j| <= u sigma, rounded to u^2 sigma),
// c_j = fma(lo_j, v_j, r_j) (rounded to u^2 (sigma + |p_j|)), t = (c_0 +
// c_1) + c_2 (sum |c_j| <= u (3 sigma + V); two roundings, at most 2u^2
// (3 sigma + V)): |t - T| <= (12 sigma + 3V) u^2 (1 + O(u)) <= 51.1u^2
// |v|_1 (sigma <= 4 |v|_1, V <= (1 + 2u) |v|_1). With the matrix's 96u^2
// |v|_1, |S + t - X_i| < 148u^2 |v|_1; the rounding of t -+ err adds <= u
// (|t| + err) < 13.1u^2 |v|_1: 161u^2 |v|_1, inside err = 256u^2 |v|_1
// (computed: a power of two times l1 >= (1 - 2u) |v|_1). Then S + (t -+
// err), two correctly rounded additions, bracket X_i (rounding is
// monotone): equal bits -> X_i correctly rounded. Per component 16
// operations before the test, against 25 for the compensated dot product
// (Ogita, Rump and Oishi's Dot2: TwoProducts and two TwoSums) it replaced,
// on shorter chains: the batch kernels of qc/batch.hpp run it lane for
// lane (rotate_batch 1 x N double, Zen 5: SoA 4.15 -> 3.37 us per 4096,
// AoS 5.19 -> 4.37; 3.60 and 4.68 with their guards against flags on
// lanes out of range, qc/batch.hpp). |v|_1 is summed from abs_clamped, the
// same sum where the range test accepts. Requires 2^-900 <= |v|_1 < 2^1000 (false otherwise,
// NaN and Inf included): m >= 2^-902 is normal, sigma <= 2^1001 finite,
// and underflowing r_j and c_j (off by <= 2^-1075 each, six of them) far
// below u^2 |v|_1 >= 2^-1006. False also when a component is undecided (an
// exact zero, for one).
__attribute__((target("avx2,fma"), always_inline)) inline bool apply_dd_value(const RotationDD& r, double x, double y,
                                                                             double z, __m256d& hi, __m256d& lo,
                                                                             double& err) {
  const double l1 = (abs_clamped(x) + abs_clamped(y)) + abs_clamped(z);
  if (!(std::isgreaterequal(l1, 0x1p-900) && std::isless(l1, 0x1p1000))) return false;
  const double v[3] = {x, y, z};
  const __m256d sg = _mm256_set1_pd(extraction_sigma(x, y, z));
  __m256d H[3], c[3];
  for (int j = 0; j < 3; ++j) {
    const __m256d h = _mm256_load_pd(r.hi[j]), vj = _mm256_set1_pd(v[j]);
    H[j] = _mm256_sub_pd(_mm256_fmadd_pd(h, vj, sg), sg);
    c[j] = _mm256_fmadd_pd(_mm256_load_pd(r.lo[j]), vj, _mm256_fmsub_pd(h, vj, H[j]));
  }
  hi = _mm256_add_pd(_mm256_add_pd(H[0], H[1]), H[2]);
  lo = _mm256_add_pd(_mm256_add_pd(c[0], c[1]), c[2]);
  err = 0x1p-98 * l1;
  return true;
}
// The same value in arrays (tests check its bound exactly).
__attribute__((target("avx2,fma"))) inline bool apply_dd_value(const RotationDD& r, double x, double y, double z,
                                                              double (&hi)[4], double (&lo)[4], double& err) {
  __m256d h, l;
  if (!apply_dd_value(r, x, y, z, h, l, err)) return false;
  _mm256_storeu_pd(hi, h), _mm256_storeu_pd(lo, l);
  return true;
}
__attribute__((target("avx2,fma"))) inline bool apply_dd(const RotationDD& r, double x, double y, double z,
                                                        Vec3<double>& out) {
  __m256d h, l;
  double err, o[4];
  if (!apply_dd_value(r, x, y, z, h, l, err) || !round_dd4(h, l, _mm256_set1_pd(err), 0x7, o)) return false;
  out = {o[0], o[1], o[2]};
  return true;
}
// |q|^2 in double-double, within 8u^2 |q|^2 (exact squares, three adds).
// (Callers test q first, below4<510> or stricter: the squares stay below
// 2^1020.)
__attribute__((target("fma"))) inline DD norm2_dd(const Quat<double>& q) {
  return add(add(two_prod(q.w, q.w), two_prod(q.x, q.x)), add(two_prod(q.y, q.y), two_prod(q.z, q.z)));
}

// x / d for the four lanes of x (double) and one double-double d, as div
// lane by lane (quotients_dd4; div's bound needs its FMA remainder exact,
// which holds where x and the quotient are 0 or >= 2^-960 in magnitude --
// quotients_dd checks that, callers of quotients_dd4 must), rounded to
// double where decided (quotients_dd): with |d - D| <= k u^2 D for the exact
// D, the quotient div(x, d) is within (16 + k) u^2 (1 + O(u)) |x/D| of it; the test
// uses err = 2^-100 |hi| = 64u^2 |hi| (k <= 32; the rounding of lo -+ err adds
// <= 2u^2). Declines (false) unless every lane is an exact zero (x / d = x)
// or has 2^-960 <= |x|, 2^-960 <= |hi| < 2^1020 (the remainder x - q1 d.hi
// is then exact by FMA; NaN and Inf) and is decided.
__attribute__((target("avx2,fma"), always_inline)) inline void quotients_dd4(__m256d x, DD d, __m256d& hi, __m256d& lo) {
  const __m256d yh = _mm256_set1_pd(d.hi), yl = _mm256_set1_pd(d.lo);
  const __m256d q1 = _mm256_div_pd(x, yh);
  const __m256d rem = _mm256_sub_pd(_mm256_fnmadd_pd(q1, yh, x), _mm256_mul_pd(q1, yl));
  two_sum4(q1, _mm256_div_pd(rem, yh), hi, lo);
}
__attribute__((target("avx2,fma"))) inline bool quotients_dd(__m256d x, DD d, Quat<double>& r) {
  __m256d hi, lo;
  quotients_dd4(x, d, hi, lo);
  const __m256d abs = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d ahi = _mm256_and_pd(hi, abs), tiny = _mm256_set1_pd(0x1p-960);
  const __m256d in_range =
      _mm256_and_pd(_mm256_and_pd(cmp_pd<_CMP_GE_OQ>(ahi, tiny), cmp_pd<_CMP_GE_OQ>(_mm256_and_pd(x, abs), tiny)),
                    cmp_pd<_CMP_LT_OQ>(ahi, _mm256_set1_pd(0x1p1020)));
  // Exact zeros (structured inputs: the identity, axis turns): x / d is x,
  // its sign IEEE's, as the x87 path's. (Their hi + lo -+ 0 agree: the test
  // passes them.)
  const int range = _mm256_movemask_pd(in_range);
  __m256d zero = _mm256_setzero_pd();
  if (range != 0xF) [[unlikely]] {
    zero = cmp_pd<_CMP_EQ_OQ>(x, zero);
    if ((range | _mm256_movemask_pd(zero)) != 0xF) return false;
  }
  double o[4];
  if (!round_dd4_scaled(hi, lo, _mm256_set1_pd(0x1p-100), ahi, 0xF, o)) return false;  // (ahi: err can be subnormal)
  if (range != 0xF) [[unlikely]]
    _mm256_storeu_pd(o, _mm256_blendv_pd(_mm256_loadu_pd(o), x, zero));
  r = {o[0], o[1], o[2], o[3]};
  return true;
}

// q^-1 = (-x, -y, -z, w) / |q|^2: |q|^2 within 8u^2 (k = 8). Declines for
// |q|^2 outside [2^-900, 2^900] (no overflow or underflow in the squares
// that matter; zero and NaN included).
__attribute__((target("avx2,fma"))) inline bool inverse_fma(const Quat<double>& q, Quat<double>& r) {
  __m256d x;
  std::memcpy(&x, &q, sizeof x);
  if (!below4<510>(x)) [[unlikely]]
    return false;
  const DD n2 = norm2_dd(q);
  if (!(std::isgreaterequal(n2.hi, 0x1p-900) && std::islessequal(n2.hi, 0x1p900))) return false;
  return quotients_dd(_mm256_xor_pd(x, _mm256_set_pd(0.0, -0.0, -0.0, -0.0)), n2, r);
}

// sqrt(N) of a double-double N > 0 (normalised, N.hi in the normal range):
// s = sqrt(N.hi) correctly rounded, e = N - s^2 = fma(-s, s, N.hi) (exact) +
// N.lo (|e| <= 3u s^2), sqrt(N) ~ s + e / (2s): dropped term e^2 / (8 s^3) <=
// 1.2u^2 s, roundings of e and e / 2s <= 3u^2 s, so within 5u^2 sqrt(N).
__attribute__((target("fma"))) inline DD sqrt_dd(DD n) {
  const double sq = sqrt_ieee(n.hi);
  return two_sum(sq, (__builtin_fma(-sq, sq, n.hi) + n.lo) / (2 * sq));
}
// q / |q|: |q| = sqrt_dd(|q|^2), within 5u^2, and |q|^2's 8u^2 adds 4u^2:
// k = 9. Same range as inverse.
__attribute__((target("avx2,fma"))) inline bool normalize_fma(const Quat<double>& q, Quat<double>& r) {
  __m256d x;
  std::memcpy(&x, &q, sizeof x);
  if (!below4<510>(x)) [[unlikely]]
    return false;
  const DD n2 = norm2_dd(q);
  if (!(std::isgreaterequal(n2.hi, 0x1p-900) && std::islessequal(n2.hi, 0x1p900))) return false;
  return quotients_dd(x, sqrt_dd(n2), r);
}
#else
inline constexpr bool have_fma_kernel = false;
inline bool cpu_has_fma() { return false; }
inline bool& fma_kernels_switch() {
  static bool on = true;
  return on;
}
inline bool use_fma_kernels() { return false; }
inline bool mul_fma(const Quat<double>&, const Quat<double>&, Quat<double>&) { return false; }
inline bool inverse_fma(const Quat<double>&, Quat<double>&) { return false; }
inline bool normalize_fma(const Quat<double>&, Quat<double>&) { return false; }
struct DD {
  double hi, lo;
};
inline bool round_dd(DD, double, double, double&) { return false; }
inline bool dot_fma(const Quat<double>&, const Quat<double>&, double&) { return false; }
struct RotationDD {
  double hi[3][4], lo[3][4];
};
inline bool apply_dd(const RotationDD&, double, double, double, Vec3<double>&) { return false; }
inline bool apply_dd_value(const RotationDD&, double, double, double, double (&)[4], double (&)[4], double&) {
  return false;
}
#endif

}  // namespace qc::detail
