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

#include <cstring>

#include "qc/types.hpp"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

namespace qc::detail {

#if defined(__GNUC__) && defined(__x86_64__)
inline constexpr bool have_fma_kernel = true;

inline bool cpu_has_fma() {
  static const bool has = __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2");
  return has;
}

static_assert(sizeof(Quat<double>) == 4 * sizeof(double), "Quat<double> must be four packed doubles");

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
// 2^-960 <= S_c < 2^1020 in every lane: above, overflow could break TwoSum
// (NaN and Inf fail too); below, E_j of products under the normal range are
// off by up to 2^-1075 each, which err = 2^-101 S_c >= 2^-1061 then covers
// (and no constant term is needed: a subnormal operand would cost a
// microcode assist on every call, ~40 ns here). So does any lane the test
// leaves open (e.g. an exact zero, whose sign the slow path decides).
__attribute__((target("avx2,fma"))) inline bool mul_fma(const Quat<double>& p, const Quat<double>& q,
                                                       Quat<double>& r) {
  __m256d qv;
  std::memcpy(&qv, &q, sizeof qv);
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
  // TwoSum (Knuth), no branches: x + y == s + e exactly. (Written out: a
  // lambda would not inherit the target attribute.)
  const __m256d s1 = _mm256_add_pd(P0, P1), v1 = _mm256_sub_pd(s1, P0),
                e1 = _mm256_add_pd(_mm256_sub_pd(P0, _mm256_sub_pd(s1, v1)), _mm256_sub_pd(P1, v1));
  const __m256d s2 = _mm256_add_pd(s1, P2), v2 = _mm256_sub_pd(s2, s1),
                e2 = _mm256_add_pd(_mm256_sub_pd(s1, _mm256_sub_pd(s2, v2)), _mm256_sub_pd(P2, v2));
  const __m256d s3 = _mm256_add_pd(s2, P3), v3 = _mm256_sub_pd(s3, s2),
                e3 = _mm256_add_pd(_mm256_sub_pd(s2, _mm256_sub_pd(s3, v3)), _mm256_sub_pd(P3, v3));
  const __m256d l = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(E0, E1), _mm256_add_pd(E2, E3)),
                                  _mm256_add_pd(_mm256_add_pd(e1, e2), e3));
  const __m256d abs = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d S = _mm256_add_pd(_mm256_add_pd(_mm256_and_pd(P0, abs), _mm256_and_pd(P1, abs)),
                                  _mm256_add_pd(_mm256_and_pd(P2, abs), _mm256_and_pd(P3, abs)));
  const __m256d in_range = _mm256_and_pd(_mm256_cmp_pd(S, _mm256_set1_pd(0x1p1020), _CMP_LT_OQ),
                                         _mm256_cmp_pd(S, _mm256_set1_pd(0x1p-960), _CMP_GE_OQ));
  if (_mm256_movemask_pd(in_range) != 0xF) return false;
  const __m256d err = _mm256_mul_pd(_mm256_set1_pd(0x1p-101), S);
  const __m256d lo = _mm256_add_pd(s3, _mm256_sub_pd(l, err)), hi = _mm256_add_pd(s3, _mm256_add_pd(l, err));
  const __m256i same = _mm256_cmpeq_epi64(_mm256_castpd_si256(lo), _mm256_castpd_si256(hi));
  if (_mm256_movemask_pd(_mm256_castsi256_pd(same)) != 0xF) return false;
  std::memcpy(static_cast<void*>(&r), &lo, sizeof r);
  return true;
}
#else
inline constexpr bool have_fma_kernel = false;
inline bool cpu_has_fma() { return false; }
inline bool mul_fma(const Quat<double>&, const Quat<double>&, Quat<double>&) { return false; }
#endif

}  // namespace qc::detail
