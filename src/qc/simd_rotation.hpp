// Kernels of the float rotation-matrix ops: to_matrix, rotate and
// from_matrix in AVX2, forward / up / right (one column, column_ps) in SSE2.
// Each is column()'s, RotationW's
// or from_matrix_w's arithmetic (qc/rotate.hpp, qc/matrix.hpp), lane for
// lane: the same products, sums and quotient in the same order, in double.
// The target is "avx2" alone, so in a build for the x86-64 baseline (as
// ours) nothing can be contracted into an FMA: the values and error bounds
// are the scalar path's bit for bit, Ziv's test decides the same components,
// and what it leaves open (exact zeros, as the identity and axis turns give)
// goes to the same normwise decision the scalar path makes
// (decide_normwise_pd, qc/simd.hpp), on the same values; a kernel returns
// false for the caller to take the scalar path only where that too leaves a
// component open -- the results are the scalar path's exactly
// (tests/src/test_matrix.cpp compares both, with and without the normwise
// step). Built with FMA enabled
// throughout (-mfma, -march=native), GCC may contract the two paths
// differently; they then still agree wherever Ziv's test decides (both are
// correctly rounded there) and may differ only in a component rounded
// normwise (within a quarter ulp of the largest, either way).
//
// Column j of the matrix has, lane i (k = j+1, l = j+2 cyclic, s = 2/|q|^2):
//   i = j:  1 - s (q_k q_k + q_l q_l)
//   i = k:      s (q_j q_k + q_l w)
//   i = l:      s (q_j q_l - q_k w)
// i.e. s (a_i b_i + c_i d_i) with a, b, c, d lane permutations of q (c's sign
// flipped in lane l) -- four permutes per column instead of nine scalar
// products and a shuffle per entry. Lane 3 computes s (w w + w w), unused.
// Internal to the op headers; callers check have_rotation_kernel, and
// use_fma_kernels() (AVX2 present) for all but column_ps (SSE2), which the
// ops take with or without that switch.
#pragma once

#include <array>
#include <cmath>
#include <cstring>

#include "qc/detail.hpp"
#include "qc/fma.hpp"
#include "qc/simd.hpp"
#include "qc/types.hpp"

namespace qc::detail {

#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__)
inline constexpr bool have_rotation_kernel = true;

// Permute immediate putting q's lane vj in lane j, vk in lane k, vl in lane l
// and w in lane 3.
constexpr int column_lanes(int j, int vj, int vk, int vl) {
  const int k = (j + 1) % 3, l = (j + 2) % 3;
  return vj << (2 * j) | vk << (2 * k) | vl << (2 * l) | 3 << 6;
}

// Column J (lanes 0..2). Its error bound is one constant for every entry:
// column()'s bounds are at most 5 eps A + 2 eps |r| <= 12 eps (1 + 2^-50)
// with A <= 2 on the diagonal, and 5 eps s (|q_j q_k| + |q_l w|) + eps |r|
// <= 6 eps (1 + 2^-50) off it (2|ab| <= a^2 + b^2, so the sum is <= |q|^2 / 2;
// |r| <= 1). column_err = 16 eps is never below them: where the kernel's Ziv
// test decides, column()'s decides too and rounds r the same way.
inline constexpr double column_err = 0x1p-48;
template <int J>
__attribute__((target("avx2"), always_inline)) inline __m256d column_avx2(__m256d q, __m256d s) {
  constexpr int K = (J + 1) % 3, L = (J + 2) % 3;
  // (Immediates as constants: GCC's -O0 macro form of the intrinsic takes no call.)
  constexpr int pa = column_lanes(J, K, J, J), pb = column_lanes(J, K, K, L), pc = column_lanes(J, L, L, K),
                pd = column_lanes(J, L, 3, 3);
  const __m256d a = _mm256_permute4x64_pd(q, pa), b = _mm256_permute4x64_pd(q, pb);
  const __m256d c = _mm256_permute4x64_pd(q, pc), d = _mm256_permute4x64_pd(q, pd);
  const __m256d neg_l = _mm256_setr_pd(L == 0 ? -0.0 : 0.0, L == 1 ? -0.0 : 0.0, L == 2 ? -0.0 : 0.0, 0.0);
  const __m256d A = _mm256_mul_pd(s, _mm256_add_pd(_mm256_mul_pd(a, b), _mm256_mul_pd(_mm256_xor_pd(c, neg_l), d)));
  return _mm256_blend_pd(A, _mm256_sub_pd(_mm256_set1_pd(1.0), A), 1 << J);
}

// q in double lanes and s = 2/|q|^2 (two_over_norm2's sum order; 0 for q = 0).
__attribute__((target("avx2"), always_inline)) inline __m256d quat_pd(const Quat<float>& q, __m256d& s) {
  const double x = q.x, y = q.y, z = q.z, w = q.w;
  const double n2 = x * x + y * y + z * z + w * w;
  s = _mm256_set1_pd(n2 == 0.0 ? 0.0 : 2.0 / n2);
  return _mm256_cvtps_pd(load(q));
}

// Lanes 0..2 of r rounded to float when Ziv's test decides each of them.
__attribute__((target("avx2"), always_inline)) inline bool ziv3_avx2(__m256d r, __m256d err, __m128& v) {
  v = _mm256_cvtpd_ps(_mm256_sub_pd(r, err));
  return (_mm_movemask_ps(same_bits_ps(v, _mm256_cvtpd_ps(_mm256_add_pd(r, err)))) & 7) == 7;
}
// Lanes 0..2 left open by Ziv's test: decide_normwise_pd on the kernel's r
// and err -- the scalar path's, so what it accepts is that path's result,
// which would have run the same round_normwise on the same values.
__attribute__((target("avx2"), always_inline)) inline bool decide_normwise3(__m256d r, __m256d err, __m128& c) {
  return decide_normwise_pd(r, err, 0x7, c);
}
__attribute__((target("avx2"), always_inline)) inline bool ziv3_avx2(__m256d r, __m256d err, Vec3<float>& out) {
  __m128 v;
  if (!ziv3_avx2(r, err, v) && !decide_normwise3(r, err, v)) [[unlikely]]
    return false;
  float o[4];
  _mm_storeu_ps(o, v);
  out = {o[0], o[1], o[2]};
  return true;
}

// Column J of to_matrix(q) in SSE2 alone (the x86-64 baseline, so it
// inlines into forward, up and right, where column_avx2 was a call with its
// result passed through memory; inlined with no finiteness check ahead of
// it, bench min of 5: forward 7.11 -> 6.42 ns; inlined with the check kept
// ahead, 7.19, no gain). Lanes (K, L)
// are one pair, q_J (q_K, q_L) + w (q_L, -q_K), times s; the diagonal is
// 1 - s (q_K^2 + q_L^2). The same operations as column() -- the products of
// two floats exact in double, one rounding per sum, s from three sums and a
// division -- in another order. Both its error and column()'s are at most
// ~6 eps of the exact entry X against column_err = 16 eps, so where this
// kernel's Ziv test decides, X lies more than ~4 eps from every rounding
// boundary: column()'s fast test decides too and rounds to the same float.
// What the test leaves open (an exact zero: r -+ err straddle it) goes to
// column_avx2_decided where the CPU has AVX2, else to column(): a normwise
// decision must see column()'s own values (this order's |q|^2 can be an ulp
// off theirs, and a small entry made by cancellation then a float ulp or two
// off -- the independent review found forward != to_matrix's column so).
// q needs no finiteness check: a NaN or Inf component makes |q|^2 NaN or
// Inf, s NaN or 0, and some off-diagonal lane NaN (every component enters
// one of their products, and Inf times 0 is NaN), which the float compare
// declines. Only quiet operations touch a NaN (no max, no overflow: s is
// NaN then), so a NaN q raises no flag. The two bounds never both round to
// a zero (err = 2^-48 is far above the float range's bottom), so
// _mm_cmpeq_ps is exact here.
template <int J>
inline bool column_ps(const Quat<float>& q, Vec3<float>& out) {
  constexpr int K = (J + 1) % 3, L = (J + 2) % 3;
  const __m128 v = load(q);
  const __m128d xy = lo_pd(v), zw = hi_pd(v);
  const __m128d sq = _mm_add_pd(_mm_mul_pd(xy, xy), _mm_mul_pd(zw, zw));
  // q == 0 divides by 1, not by 0 (no FE_DIVBYZERO; its lanes are exact
  // zeros, declined), through a quiet compare: max would raise FE_INVALID
  // on a NaN.
  const __m128d n2_sum = _mm_add_pd(sq, swap_pd(sq));
  const __m128d n2 = _mm_add_pd(n2_sum, _mm_and_pd(_mm_cmpeq_pd(n2_sum, _mm_setzero_pd()), _mm_set1_pd(1.0)));
  const __m128d s = _mm_div_pd(_mm_set1_pd(2.0), n2);
  const __m128d kl = _mm_cvtps_pd(_mm_shuffle_ps(v, v, K | L << 2));
  const __m128d qj = _mm_cvtps_pd(_mm_shuffle_ps(v, v, J * 0x5)), w = _mm_cvtps_pd(_mm_shuffle_ps(v, v, 0xF));
  const __m128d off = _mm_mul_pd(s, _mm_add_pd(_mm_mul_pd(qj, kl), _mm_mul_pd(w, neg_hi_pd(swap_pd(kl)))));
  const __m128d kl2 = _mm_mul_pd(kl, kl);
  const __m128d diag = _mm_sub_pd(_mm_set1_pd(1.0), _mm_mul_pd(s, _mm_add_sd(kl2, swap_pd(kl2))));
  const __m128d e = _mm_set1_pd(column_err);
  // Lanes (K, L, J, J) rounded down and up.
  const __m128 lo = to_ps(_mm_sub_pd(off, e), _mm_sub_pd(diag, e)), hi = to_ps(_mm_add_pd(off, e), _mm_add_pd(diag, e));
  if ((_mm_movemask_ps(_mm_cmpeq_ps(lo, hi)) & 7) != 7) [[unlikely]]
    return false;
  // Lanes (K, L, J) to (0, 1, 2) by one shuffle, not through memory.
  // (The immediate as one constant: GCC's -O0 macro form takes no array element.)
  constexpr int src[3] = {0 == K ? 0 : 0 == L ? 1 : 2, 1 == K ? 0 : 1 == L ? 1 : 2, 2 == K ? 0 : 2 == L ? 1 : 2};
  constexpr int imm = src[0] | src[1] << 2 | src[2] << 4;
  const __m128 c = _mm_shuffle_ps(lo, lo, imm);
  out = {_mm_cvtss_f32(c), _mm_cvtss_f32(_mm_shuffle_ps(c, c, 1)), _mm_cvtss_f32(_mm_movehl_ps(c, c))};
  return true;
}

// Columns c_j = (m0j, m1j, m2j, .) to the rows' nine floats of m.
__attribute__((target("avx2"), always_inline)) inline void store_columns(__m128 c0, __m128 c1, __m128 c2,
                                                                         Mat3<float>& m) {
  static_assert(sizeof(Mat3<float>) == 9 * sizeof(float), "Mat3<float> must be nine packed floats");
  const __m128 t0 = _mm_unpacklo_ps(c0, c1), t1 = _mm_unpackhi_ps(c0, c1);  // (m00 m01 m10 m11), (m20 m21 . .)
  const __m128 u = _mm_shuffle_ps(c2, t0, 0xE4);                            // (m02 m12 m10 m11)
  float* f = &m(0, 0);
  _mm_storeu_ps(f, _mm_shuffle_ps(t0, u, 0x84));      // m00 m01 m02 m10
  _mm_storeu_ps(f + 4, _mm_shuffle_ps(u, t1, 0x47));  // m11 m12 m20 m21
  _mm_store_ss(f + 8, _mm_movehl_ps(c2, c2));         // m22
}

// to_matrix(q) (q finite), row-major into m.
__attribute__((target("avx2"))) inline bool to_matrix_avx2(const Quat<float>& q, Mat3<float>& m) {
  __m256d s;
  const __m256d qd = quat_pd(q, s), e = _mm256_set1_pd(column_err);
  const __m256d m0 = column_avx2<0>(qd, s), m1 = column_avx2<1>(qd, s), m2 = column_avx2<2>(qd, s);
  __m128 c0, c1, c2;
  const bool ok0 = ziv3_avx2(m0, e, c0), ok1 = ziv3_avx2(m1, e, c1), ok2 = ziv3_avx2(m2, e, c2);
  if (!(ok0 && ok1 && ok2)) [[unlikely]] {
    // Each column is a group of its own (as column() certifies them).
    if (!((ok0 || decide_normwise3(m0, e, c0)) && (ok1 || decide_normwise3(m1, e, c1)) &&
          (ok2 || decide_normwise3(m2, e, c2))))
      return false;
  }
  store_columns(c0, c1, c2, m);
  return true;
}

// Column J of to_matrix(q) (q finite) by to_matrix_avx2's arithmetic: Ziv's
// test, then the normwise decision, on column()'s values -- what forward,
// up and right take where column_ps leaves the column open, so they return
// to_matrix's columns bit for bit (and the scalar path's).
template <int J>
__attribute__((target("avx2"))) inline bool column_avx2_decided(const Quat<float>& q, Vec3<float>& out) {
  __m256d s;
  const __m256d qd = quat_pd(q, s);
  return ziv3_avx2(column_avx2<J>(qd, s), _mm256_set1_pd(column_err), out);
}

// rotate(q, v) (q, v finite): RotationW::apply with the matrix of the
// columns above, r = ((M0 x + M1 y) + M2 z) + 0 (the scalar path adds the
// finiteness term s = +0, which turns -0 into +0) and err = k |v|_1. Lane 3
// (the columns' spare lane: 2/|q|^2 times sums of two products of q's
// components, so up to 4 |v|_1) is cleared before Ziv's test converts it:
// beside v near FLT_MAX it overflowed float, FE_OVERFLOW on a finite result
// (subjects.Flags).
__attribute__((target("avx2"))) inline bool rotate_avx2(const Quat<float>& q, const Vec3<float>& v, double k,
                                                       Vec3<float>& out) {
  __m256d s;
  const __m256d qd = quat_pd(q, s);
  const __m256d m0 = column_avx2<0>(qd, s), m1 = column_avx2<1>(qd, s), m2 = column_avx2<2>(qd, s);
  const double x = v.x, y = v.y, z = v.z;
  __m256d r = _mm256_add_pd(
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, _mm256_set1_pd(x)), _mm256_mul_pd(m1, _mm256_set1_pd(y))),
                    _mm256_mul_pd(m2, _mm256_set1_pd(z))),
      _mm256_setzero_pd());
  r = _mm256_blend_pd(r, _mm256_setzero_pd(), 8);
  const double l1 = (__builtin_fabs(x) + __builtin_fabs(y)) + __builtin_fabs(z);
  return ziv3_avx2(r, _mm256_set1_pd(k * l1), out);
}

// from_matrix_w's orthonormality gap test on the rows of m: every entry of
// m^T m - I within gap (false for NaN and Inf). Lane i: column i's squared
// norm - 1, and column i . column i+1. Entries of 2 or more (gap < 3 then
// fails) are declined before the products, which could overflow.
__attribute__((target("avx2"), always_inline)) inline bool near_orthonormal_avx2(__m256d r0, __m256d r1, __m256d r2,
                                                                                double gap) {
  if (!below4<1>(r0, r1, r2)) [[unlikely]]
    return false;
  const __m256d d = _mm256_sub_pd(
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(r0, r0), _mm256_mul_pd(r1, r1)), _mm256_mul_pd(r2, r2)),
      _mm256_set1_pd(1.0));
  const __m256d o = _mm256_add_pd(
      _mm256_add_pd(_mm256_mul_pd(r0, _mm256_permute4x64_pd(r0, 0xC9)), _mm256_mul_pd(r1, _mm256_permute4x64_pd(r1, 0xC9))),
      _mm256_mul_pd(r2, _mm256_permute4x64_pd(r2, 0xC9)));
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL)), g = _mm256_set1_pd(gap);
  const int near = _mm256_movemask_pd(cmp_pd<_CMP_LE_OQ>(_mm256_and_pd(d, mag), g)) &
                   _mm256_movemask_pd(cmp_pd<_CMP_LE_OQ>(_mm256_and_pd(o, mag), g));
  return (near & 7) == 7;
}
// from_matrix_avx2's u where Ziv's test leaves a lane open -- an exact zero
// in the result (the identity, the quarter and half turns about the axes:
// u -+ err straddle it) -- decided as the scalar path decides it: u is
// from_matrix_w's c bit for bit (the same operations in the same order,
// see below), so decide_normwise4 is certify's round_normwise on the same
// values, and canonical_sign on its floats is from_matrix's own (w == 0,
// the half turns, included). False where that leaves a lane open (the
// scalar path then settles it). Out of line, by a tail call: the kernel's
// hot path holds no vector across a call and does not grow by this code.
// (decide_normwise4_cold leaves the upper halves clear, and nothing here
// touches a vector after it.)
[[gnu::noinline]] __attribute__((target("avx2"))) inline bool from_matrix_open_avx2(__m256d u, __m256d e,
                                                                                  Quat<float>& out) {
  Quat<float> q;
  if (!decide_normwise4_cold(u, e, q)) return false;
  out = canonical_sign(q);
  return true;
}
// from_matrix(m)'s fast path (m within gap of orthonormal):
// from_matrix_w's arithmetic in four lanes, K's columns as vectors -- the
// orthonormality gap as three column norms and three column dot products,
// each power step as ((K0 c_x + K1 c_y) + K2 c_z) + K3 c_w (K is symmetric,
// so lane i is from_matrix_w's row i in its order), the normalisation and
// Ziv's test with the uniform err, and canonical_sign. False (the caller
// runs from_matrix_w and its certified rounding) where m is not finite or
// farther from orthonormal (the gap test fails on NaN and Inf), and where
// a lane Ziv's test leaves open is open to the normwise decision too
// (from_matrix_open_avx2); otherwise out is what that path returns.
__attribute__((target("avx2"))) inline bool from_matrix_avx2(const Mat3<float>& mt, double gap, double err,
                                                            Quat<float>& out) {
  const double m00 = mt(0, 0), m01 = mt(0, 1), m02 = mt(0, 2), m10 = mt(1, 0), m11 = mt(1, 1), m12 = mt(1, 2),
               m20 = mt(2, 0), m21 = mt(2, 1), m22 = mt(2, 2);
  if (!near_orthonormal_avx2(_mm256_setr_pd(m00, m01, m02, 0.0), _mm256_setr_pd(m10, m11, m12, 0.0),
                             _mm256_setr_pd(m20, m21, m22, 0.0), gap))
    return false;
  const double tr = m00 + m11 + m22;
  const double kxx = 1.0 + m00 - m11 - m22, kyy = 1.0 - m00 + m11 - m22, kzz = 1.0 - m00 - m11 + m22, kww = 1.0 + tr;
  const double kxy = m01 + m10, kxz = m02 + m20, kyz = m12 + m21;
  const double kxw = m21 - m12, kyw = m02 - m20, kzw = m10 - m01;
  const __m256d K0 = _mm256_setr_pd(kxx, kxy, kxz, kxw), K1 = _mm256_setr_pd(kxy, kyy, kyz, kyw),
                K2 = _mm256_setr_pd(kxz, kyz, kzz, kzw), K3 = _mm256_setr_pd(kxw, kyw, kzw, kww);
  // Shepperd's column, selected by 0/1 weights as from_matrix_w does.
  const int t_max = int(tr >= m00) & int(tr >= m11) & int(tr >= m22);
  const int x_max = (1 - t_max) & int(m00 >= m11) & int(m00 >= m22);
  const int y_max = (1 - t_max) & (1 - x_max) & int(m11 >= m22);
  __m256d c = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(K3, _mm256_set1_pd(double(t_max))),
                                                        _mm256_mul_pd(K0, _mm256_set1_pd(double(x_max)))),
                                          _mm256_mul_pd(K1, _mm256_set1_pd(double(y_max)))),
                            _mm256_mul_pd(K2, _mm256_set1_pd(double(1 - t_max - x_max - y_max))));
  for (int it = 0; it < 2; ++it)
    c = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(K0, _mm256_permute4x64_pd(c, 0x00)),
                                                  _mm256_mul_pd(K1, _mm256_permute4x64_pd(c, 0x55))),
                                    _mm256_mul_pd(K2, _mm256_permute4x64_pd(c, 0xAA))),
                      _mm256_mul_pd(K3, _mm256_permute4x64_pd(c, 0xFF)));
  // normalize_w: 0 -> the identity.
  const double n2 = norm2_pd(c);
  const __m256d u = n2 == 0.0 ? _mm256_setr_pd(0.0, 0.0, 0.0, 1.0) : _mm256_div_pd(c, _mm256_set1_pd(sqrt_ieee(n2)));
  const __m256d e = _mm256_set1_pd(err);
  const __m128 lo = _mm256_cvtpd_ps(_mm256_sub_pd(u, e));
  if (_mm_movemask_ps(same_bits_ps(lo, _mm256_cvtpd_ps(_mm256_add_pd(u, e)))) != 0xF) [[unlikely]]
    return from_matrix_open_avx2(u, e, out);
  // canonical_sign: q times the sign of w (a sign flip), + 0 turning -0 into
  // +0. (w == 0 cannot pass Ziv's test -- err = 6 eps_double -- so this
  // decline is never taken; half turns come through the lane test above.)
  const __m128 w = _mm_shuffle_ps(lo, lo, 0xFF);
  if (_mm_cvtss_f32(w) == 0.0f) [[unlikely]]
    return false;
  out = store(_mm_add_ps(_mm_xor_ps(lo, _mm_and_ps(w, _mm_set1_ps(-0.0f))), _mm_setzero_ps()));
  return true;
}

// The rotation matrix of q/|q| in double-double (qc<double> on a CPU with
// AVX2 and FMA), as padded columns (lane i of column j is M_ij; lane 3 is 0)
// for apply_dd (qc/fma.hpp); each entry within 96u^2 of the exact one.
// Column j lane for lane as the float columns above, each value a
// double-double of qc/fma.hpp's add and mul (their bounds: FMA here only
// fuses roundings they count): With n2 = |q|^2 and s = 2/n2 (entries
// 1 - s(b^2 + c^2) and s(ab -+ cd)):
//   n2: exact squares, three adds: <= 8u^2 n2; s = div(2, n2): <= 25u^2 s;
//   off-diagonal ab -+ cd: <= 4u^2 (|ab| + |cd|) <= 2u^2 n2, |ab -+ cd| <=
//   n2/2, so s(ab -+ cd) (<= 1): <= 2u^2 n2 s + 25u^2 + 8u^2 = 37u^2;
//   diagonal b^2 + c^2 (<= n2): <= 4u^2 n2, so s(b^2 + c^2) (<= 2): <= 8u^2
//   + 50u^2 + 16u^2 = 74u^2, and 1 - that: + 4u^2 (1 + 2) = 86u^2;
// 96u^2 leaves the (1 + O(u)) factors. Requires 2^-800 <= n2 <= 2^800 (false
// otherwise, NaN included): no overflow, and products that underflow are off
// by <= 2^-1075 each, < 2^-270 relative to n2.
// (An exact-product sum a b + c d is add(two_prod(a, b), two_prod(c', d)),
// c' = -c in lane l.)
template <int J>
__attribute__((target("avx2,fma"), always_inline)) inline void column_dd4(__m256d q, DD s, __m256d& h, __m256d& l) {
  constexpr int K = (J + 1) % 3, L = (J + 2) % 3;
  constexpr int pa = column_lanes(J, K, J, J), pb = column_lanes(J, K, K, L), pc = column_lanes(J, L, L, K),
                pd = column_lanes(J, L, 3, 3);
  const __m256d a = _mm256_permute4x64_pd(q, pa), b = _mm256_permute4x64_pd(q, pb);
  const __m256d c = _mm256_xor_pd(_mm256_permute4x64_pd(q, pc),
                                  _mm256_setr_pd(L == 0 ? -0.0 : 0.0, L == 1 ? -0.0 : 0.0, L == 2 ? -0.0 : 0.0, 0.0));
  const __m256d d = _mm256_permute4x64_pd(q, pd);
  const __m256d p1 = _mm256_mul_pd(a, b), p2 = _mm256_mul_pd(c, d);
  __m256d sh, sl, th, tl, oh, ol;
  add_dd4(p1, _mm256_fmsub_pd(a, b, p1), p2, _mm256_fmsub_pd(c, d, p2), sh, sl);
  mul_dd4(sh, sl, _mm256_set1_pd(s.hi), _mm256_set1_pd(s.lo), th, tl);
  const __m256d neg = _mm256_set1_pd(-0.0);
  add_dd4(_mm256_set1_pd(1.0), _mm256_setzero_pd(), _mm256_xor_pd(th, neg), _mm256_xor_pd(tl, neg), oh, ol);
  h = _mm256_blend_pd(_mm256_blend_pd(th, oh, 1 << J), _mm256_setzero_pd(), 8);
  l = _mm256_blend_pd(_mm256_blend_pd(tl, ol, 1 << J), _mm256_setzero_pd(), 8);
}
// s = 2/|q|^2 in double-double; false outside 2^-800 <= |q|^2 <= 2^800.
__attribute__((target("avx2,fma"), always_inline)) inline bool two_over_norm2_dd(const Quat<double>& q, DD& s) {
  __m256d x;
  std::memcpy(&x, &q, sizeof x);
  if (!below4<401>(x)) [[unlikely]]  // (no flag from the squares: the range below)
    return false;
  const DD n2 = add(add(two_prod(q.w, q.w), two_prod(q.x, q.x)), add(two_prod(q.y, q.y), two_prod(q.z, q.z)));
  if (!(std::isgreaterequal(n2.hi, 0x1p-800) && std::islessequal(n2.hi, 0x1p800))) return false;
  s = div(DD{2, 0}, n2);
  return true;
}
__attribute__((target("avx2,fma"))) inline bool rotation_dd(const Quat<double>& q, RotationDD& r) {
  DD s;
  if (!two_over_norm2_dd(q, s)) return false;
  __m256d qd;
  std::memcpy(&qd, &q, sizeof qd);
  __m256d h, l;
  column_dd4<0>(qd, s, h, l);
  _mm256_store_pd(r.hi[0], h), _mm256_store_pd(r.lo[0], l);
  column_dd4<1>(qd, s, h, l);
  _mm256_store_pd(r.hi[1], h), _mm256_store_pd(r.lo[1], l);
  column_dd4<2>(qd, s, h, l);
  _mm256_store_pd(r.hi[2], h), _mm256_store_pd(r.lo[2], l);
  return true;
}
// Column j of that matrix rounded to double, each entry certified with err =
// 2^-99 = 128u^2 (the rounding of lo -+ err adds <= 2u^2); false when one is
// undecided (the caller takes the x87 column). round_column_dd from a formed
// matrix (to_matrix), column_dd from q alone (forward, up, right): the same
// values, so they decide every column alike and agree bit for bit.
__attribute__((target("avx2,fma"), always_inline)) inline bool round_column_dd4(__m256d h, __m256d l, Vec3<double>& out) {
  double o[4];
  if (!round_dd4(h, l, _mm256_set1_pd(0x1p-99), 0x7, o)) return false;
  out = {o[0], o[1], o[2]};
  return true;
}
__attribute__((target("avx2,fma"))) inline bool round_column_dd(const RotationDD& m, int j, Vec3<double>& out) {
  return round_column_dd4(_mm256_load_pd(m.hi[j]), _mm256_load_pd(m.lo[j]), out);
}
// Column J of q's double-double matrix from q alone (false outside
// two_over_norm2_dd's range).
template <int J>
__attribute__((target("avx2,fma"), always_inline)) inline bool column_dd_value(const Quat<double>& q, __m256d& h,
                                                                              __m256d& l) {
  DD s;
  if (!two_over_norm2_dd(q, s)) return false;
  __m256d qd;
  std::memcpy(&qd, &q, sizeof qd);
  column_dd4<J>(qd, s, h, l);
  return true;
}
template <int J>
__attribute__((target("avx2,fma"))) inline bool column_dd(const Quat<double>& q, Vec3<double>& out) {
  __m256d h, l;
  return column_dd_value<J>(q, h, l) && round_column_dd4(h, l, out);
}
// A group of three double-double values hi + lo, each within err of its
// entry, that a kernel's test left open (exact zeros, as the identity and
// the axis turns give, straddle every bound) -- here first a column
// round_column_dd4 left open (err = 2^-99): its test lane by lane (the same
// operations: hi + (lo -+ err), equal bits decide), then round_normwise's
// acceptance (accept_normwise, qc/rounded.hpp) of what stays open, on hi,
// within e = 2 (err + |lo|) of the entry (doubled, e covers its own
// rounding): a lane with |hi| + e < half and e <= a quarter ulp of half
// (big = max |hi_i| - e_i a lower bound of the largest entry) is hi, within
// half an ulp normwise with a factor 2 to spare. Where the x87 path would
// round such an entry normwise too, from its own value, the two may differ
// within that quarter ulp (as from_matrix's kernel and x87 path do);
// to_matrix and forward/up/right decide from the same values, so they agree.
inline bool decide_normwise_dd(const double (&hi)[4], const double (&lo)[4], double err, Vec3<double>& out) {
  if (!kernel_normwise_switch()) return false;
  Rounded<double, 3> g;
  std::array<double, 3> r{}, e{};
  for (std::size_t i = 0; i < 3; ++i) {
    g.v[i] = hi[i] + (lo[i] - err), g.hi[i] = hi[i] + (lo[i] + err);  // (round_dd4's test)
    if (std::memcmp(&g.v[i], &g.hi[i], sizeof(double)) != 0) g.open |= 1u << i;
    r[i] = hi[i], e[i] = 2 * (err + std::abs(lo[i]));
  }
  accept_normwise(r, e, g);
  if (g.open != 0) return false;
  out = {g.v[0], g.v[1], g.v[2]};
  return true;
}
inline bool decide_column_dd(const double (&hi)[4], const double (&lo)[4], Vec3<double>& out) {
  return decide_normwise_dd(hi, lo, 0x1p-99, out);
}
// The same on a kernel's value in vector lanes 0..2.
__attribute__((target("avx2,fma"))) inline bool decide_normwise_dd4(__m256d h, __m256d l, double err,
                                                                   Vec3<double>& out) {
  double hi[4], lo[4];
  _mm256_storeu_pd(hi, h), _mm256_storeu_pd(lo, l);
  return decide_normwise_dd(hi, lo, err, out);
}
// column_dd, then decide_column_dd on the same value for what it leaves open
// (forward, up and right; to_matrix does the same from its formed matrix).
template <int J>
__attribute__((target("avx2,fma"))) inline bool column_dd_decided(const Quat<double>& q, Vec3<double>& out) {
  __m256d h, l;
  if (!column_dd_value<J>(q, h, l)) return false;
  if (round_column_dd4(h, l, out)) [[likely]]
    return true;
  return decide_normwise_dd4(h, l, 0x1p-99, out);
}

// rotate<double> without forming the matrix: R v = v + s (w t + u x t),
// t = u x v, u = (x, y, z), s = 2/|q|^2 (for unit q, v + 2w(u x v) +
// 2u x (u x v)), in double-double on three lanes (a cross product is two
// lane permutations of each side), each component correctly rounded where
// decided. No pair (hi, lo) is renormalised (no TwoSum of a hi part with
// its own low part): a low part is only added to low parts or multiplied
// into them, so a bound |lo| <= k u (its scale) is all the error bound
// needs, and each renormalisation was a TwoSum on the dependent chain
// (rotate_batch N x N, whose kernel is this one lane for lane: 20.0 ->
// 12.3 us per 4096, Zen 5). u = 2^-53, m = max |q_i| (m^2 <= n = |q|^2),
// L = |v|_1, P_k = |u_{k+1} v_{k+2}| + |u_{k+2} v_{k+1}| (sum P_k <= 2m L);
// each bound below holds to a factor 1 + O(u):
//   n: exact squares (FMA), TwoSums (w^2 + x^2) and (y^2 + z^2), nh their
//   rounded sum; nl the seven errors (<= 3u n together) in six roundings
//   that count them at most 8u n times over: |nh + nl - n| <= 8u^2 n.
//   s = q1 + q2: q1 = 2/nh rounded, its remainder 2 - q1 nh exact (FMA),
//   q2 = (that - q1 nl)/nh in two roundings. |nl| <= 3u n, so |q2| <= 4u
//   (2/n), rounded to 5u of itself: |s - 2/n| <= (20 + 8) u^2 (2/n).
//   t_k = u_{k+1} v_{k+2} - u_{k+2} v_{k+1}: exact products, th the TwoSum
//   of their hi parts, tl its error plus theirs (two roundings): within
//   3u^2 P_k; |tl_k| <= 2u P_k, |th_k| <= P_k.
//   g_k = w t_k + (u x t)_k: the hi products exact, TwoSummed into gh; gl
//   their errors, the TwoSum errors and w tl + u x tl in eight roundings.
//   With M = |w th_k| + |u_{k+1} th_{k+2}| + |u_{k+2} th_{k+1}| <= 2m^2 L
//   and Lambda the same of tl (<= 4u m^2 L): within 8u^2 M + 5u Lambda,
//   plus t's error 6u^2 m^2 L: 43u^2 m^2 L; |gl| <= 3uM + Lambda <= 10.1u
//   m^2 L; |g_k| <= n L (g = n (R v - v)/2).
//   s g: gh q1 exact (FMA), gh q2 + gl q1 (<= 8u L + 20.2u L) in three
//   roundings, 80u^2 L; gl q2 dropped, 81u^2 L (gl and q2 are not
//   renormalised: 10.1u m^2 L times 4u (2/n)); g's error times s,
//   86u^2 L; g times s's error, 57u^2 L.
//   v + s g: TwoSum, and the low parts (|kl| <= 31u L) rounded once, 34u^2 L.
// 338u^2 L in all; the Ziv test's rounding of lo -+ err adds u |lo| <=
// 34u^2 L: 372u^2 L <= err = 2^-97 L = 512u^2 L (the test measures at most
// 16u^2 L, a review's search 33u^2 L). Requires 2^-400 <= n <= 2^400 and
// 2^-500 <= L <= 2^590 (false otherwise): the products stay below 2^1000,
// and the errors of those that underflow (<= 2^-1075 each, times s <= 2/m^2)
// below 2^-660, against u^2 L >= 2^-606. False also when a component is
// undecided (an exact zero, for one): the caller takes the matrix path,
// whose results are the same where both decide (each rounds correctly).
// rotate_fma's value: components hi + lo (lanes 0..2), within err of R v;
// false where its ranges fail.
__attribute__((target("avx2,fma"), always_inline)) inline bool rotate_fma_value(const Quat<double>& q,
                                                                               const Vec3<double>& v, __m256d& hi,
                                                                               __m256d& lo, double& err) {
  const double l1 = (abs_clamped(v.x) + abs_clamped(v.y)) + abs_clamped(v.z);  // (no flag where declined)
  if (!(std::isgreaterequal(l1, 0x1p-500) && std::islessequal(l1, 0x1p590))) return false;
  __m256d u;
  std::memcpy(&u, &q, sizeof u);
  if (!below4<201>(u)) [[unlikely]]  // (no flag from the squares: n's range below)
    return false;
  double q1, q2;
  {
    const DD ww = two_prod(q.w, q.w), xx = two_prod(q.x, q.x), yy = two_prod(q.y, q.y), zz = two_prod(q.z, q.z);
    const DD a = two_sum(ww.hi, xx.hi), b = two_sum(yy.hi, zz.hi), n2 = two_sum(a.hi, b.hi);
    const double nl = n2.lo + ((a.lo + (ww.lo + xx.lo)) + (b.lo + (yy.lo + zz.lo)));
    if (!(std::isgreaterequal(n2.hi, 0x1p-400) && std::islessequal(n2.hi, 0x1p400))) return false;
    q1 = 2 / n2.hi;
    q2 = __builtin_fma(-q1, nl, __builtin_fma(-q1, n2.hi, 2.0)) / n2.hi;
  }
  const __m256d w = _mm256_permute4x64_pd(u, 0xFF);
  u = _mm256_blend_pd(u, _mm256_setzero_pd(), 8);
  const __m256d vv = _mm256_setr_pd(v.x, v.y, v.z, 0.0);
  // Lanes (1, 2, 0, 3) and (2, 0, 1, 3): a x b = a_yzx b_zxy - a_zxy b_yzx.
  constexpr int yzx = 1 | 2 << 2 | 0 << 4 | 3 << 6, zxy = 2 | 0 << 2 | 1 << 4 | 3 << 6;
  const __m256d u1 = _mm256_permute4x64_pd(u, yzx), u2 = _mm256_permute4x64_pd(u, zxy);
  __m256d th, tl;
  {
    const __m256d b1 = _mm256_permute4x64_pd(vv, zxy), b2 = _mm256_permute4x64_pd(vv, yzx);
    const __m256d p1 = _mm256_mul_pd(u1, b1), p2 = _mm256_mul_pd(u2, b2);
    const __m256d e = _mm256_sub_pd(_mm256_fmsub_pd(u1, b1, p1), _mm256_fmsub_pd(u2, b2, p2));
    __m256d he;
    two_sum4(p1, _mm256_xor_pd(p2, _mm256_set1_pd(-0.0)), th, he);
    tl = _mm256_add_pd(he, e);
  }
  __m256d gh, gl;
  {
    const __m256d th1 = _mm256_permute4x64_pd(th, zxy), th2 = _mm256_permute4x64_pd(th, yzx);
    const __m256d tl1 = _mm256_permute4x64_pd(tl, zxy), tl2 = _mm256_permute4x64_pd(tl, yzx);
    const __m256d a = _mm256_mul_pd(w, th), c1 = _mm256_mul_pd(u1, th1), c2 = _mm256_mul_pd(u2, th2);
    const __m256d errs = _mm256_add_pd(_mm256_fmsub_pd(w, th, a),
                                       _mm256_sub_pd(_mm256_fmsub_pd(u1, th1, c1), _mm256_fmsub_pd(u2, th2, c2)));
    const __m256d lows = _mm256_fmadd_pd(w, tl, _mm256_fmsub_pd(u1, tl1, _mm256_mul_pd(u2, tl2)));
    __m256d s1, e1, e2;
    two_sum4(c1, _mm256_xor_pd(c2, _mm256_set1_pd(-0.0)), s1, e1);
    two_sum4(s1, a, gh, e2);
    gl = _mm256_add_pd(_mm256_add_pd(e1, e2), _mm256_add_pd(errs, lows));
  }
  const __m256d sh = _mm256_set1_pd(q1), sl = _mm256_set1_pd(q2);
  const __m256d kh = _mm256_mul_pd(gh, sh);
  const __m256d kl = _mm256_add_pd(_mm256_fmsub_pd(gh, sh, kh), _mm256_fmadd_pd(gh, sl, _mm256_mul_pd(gl, sh)));
  __m256d re;
  two_sum4(vv, kh, hi, re);
  lo = _mm256_add_pd(re, kl);
  err = 0x1p-97 * l1;
  return true;
}
// The same value in arrays (tests check its bound exactly).
__attribute__((target("avx2,fma"))) inline bool rotate_fma_value(const Quat<double>& q, const Vec3<double>& v,
                                                                double (&hi)[4], double (&lo)[4], double& err) {
  __m256d h, l;
  if (!rotate_fma_value(q, v, h, l, err)) return false;
  _mm256_storeu_pd(hi, h), _mm256_storeu_pd(lo, l);
  return true;
}
__attribute__((target("avx2,fma"))) inline bool rotate_fma(const Quat<double>& q, const Vec3<double>& v,
                                                          Vec3<double>& out) {
  __m256d h, l;
  double err;
  if (!rotate_fma_value(q, v, h, l, err)) return false;
  double o[4];
  if (!round_dd4(h, l, _mm256_set1_pd(err), 0x7, o)) return false;
  out = {o[0], o[1], o[2]};
  return true;
}
// rotate<double> where apply_dd leaves a component open: rotate_fma's value,
// its Ziv test unless the caller has run rotate_fma on this vector already
// (ziv_tried), then decide_normwise_dd on that value (err = 2^-97 |v|_1
// absolute, so the same argument) -- for qc::rotate and the batch kernels'
// open lanes alike (detail::Rotation::apply), which therefore still agree
// bit for bit. The value is renormalised first (TwoSum, exact): the
// normwise decision takes hi itself, and rotate_fma_value's low part holds
// s g's unnormalised one (up to 31u |v|_1), so for a component that
// cancels to zero hi alone is too far from it to decide.
__attribute__((target("avx2,fma"))) inline bool rotate_fma_normwise(const Quat<double>& q, const Vec3<double>& v,
                                                                   Vec3<double>& out, bool ziv_tried = true) {
  __m256d h, l;
  double err;
  if (!rotate_fma_value(q, v, h, l, err)) return false;
  double o[4];
  if (!ziv_tried && round_dd4(h, l, _mm256_set1_pd(err), 0x7, o)) {
    out = {o[0], o[1], o[2]};
    return true;
  }
  __m256d nh, nl;
  two_sum4(h, l, nh, nl);
  return decide_normwise_dd4(nh, nl, err, out);
}

// from_matrix<double>'s fast path on a CPU with AVX2 and FMA. Its wide
// type, x87 long double, leaves 11 bits above double: the x87 path took
// ~450 ns per rotation here (bench, Zen 3), a quarter of it in the
// __float128 iteration its Ziv test falls back to; this kernel ~90 ns.
// It rounds every component correctly, where the x87 path may round one
// below half the largest normwise (exact.hpp round_normwise): the two
// differ in about 1 of 2000 random rotations, each within its contract.
// The target is q*, the unit dominant eigenvector of the exact K(m)
// (Shepperd's / Bar-Itzhack's symmetric matrix, see from_matrix_w; the
// MPFR reference computes the same). Here: K in double-double, Shepperd's
// column as the start, two power steps in double-double, the normalisation,
// and Ziv's test of every component with err = 2^-99 = 128u^2 (u = 2^-53)
// -- a proven bound, unlike the x87 path's validated one:
//   * Eigenvalues. For a rotation U, K(U) = 4 q q^T (eigenvalues 4, 0, 0,
//     0); K is affine in m, and its linear part K' has |K'(D)|_F = 2 |D|_F
//     (the four diagonal entries +-D00 +-D11 +-D22 have orthogonal sign
//     patterns; each off-diagonal pair (Dij + Dji, Dij - Dji) twice). With
//     U the polar factor of m (a rotation when det m > 0) and m = U P,
//     |m - U|_F = |P - I|_F <= |P^2 - I|_F = |m^T m - I|_F <= 3 g (g its
//     largest entry). The kernel requires the computed g <= 2^-40 (true g
//     within 5u of it) and det m > 1/2, so G = 3 (g + 5u) < 2^-38 and, by
//     Weyl, lambda_1 >= 4 - 2G, |lambda_k| <= 2G otherwise: a power step
//     multiplies tan(angle to q*) by rho <= 2G / (4 - 2G) < 2^-39 (1 + 2^-37).
//   * Start: Shepperd's column i (the largest diagonal entry) is K e_i, one
//     exact step from e_i; K_ii >= tr K / 4 gives q*_i^2 >= 1/4 - G (plus
//     the selection's rounding), so tan(e_i, q*) <= 1.74 and tan(K e_i, q*)
//     <= 2^-38.2. Its hi parts (c1, relative error <= u) add 1.01u.
//   * Each step p = K c: per lane, products K_ij c_j exact as P_j + E_j
//     (FMA), the low parts' products added (dropped K_lo c_lo <= u^2 |P|;
//     each rounding <= 3u^2 |P|: <= 6u^2 |P_j| per product, |L_j| <= 3u |P_j|),
//     P_j summed by TwoSum in a tree (errors <= u sum |P|, exact), the seven
//     low terms at depth 3 (<= 18u^2 sum |P|): <= 24u^2 sum_j |K_ij c_j|.
//     K's diagonal in double-double is within 14u^2 (1 + m00 - m11 - m22:
//     three TwoSums, their errors summed twice), its off-diagonal exact. So
//     |p - K c| <= (24u^2 |K|_F + 14u^2) |c| <= 111u^2 |c|, and |K c| >=
//     lambda_1 cos(c, q*) |c| >= 3.99 |c|: relative 28u^2, which adds
//     1.01 * 28u^2 to the tangent. Two steps: <= rho 2^-38.2 + 28.3u^2 <
//     2^-77.1, then <= rho 2^-77.1 + 28.3u^2 < 28.4u^2.
//   * Normalisation: |p|^2 from the exact squares of the hi parts, 2 hi lo
//     (FMA) and TwoSum in a lane tree: within 18u^2 |p|^2. sq = sqrt of its
//     hi part, r0 = 1/sq (each correctly rounded), L = sq + ll with ll =
//     (|p|^2 - sq^2) r0 / 2 (the residual of sq exact by FMA): within 6u^2
//     + 9u^2 of |p|. q1 = p_hi r0 is within 5u of p_i / L; the remainder
//     p_i - q1 L (<= 5u |p_i|) rounded three times (16u^2 |p_i|), times r0:
//     y_i = q1 + that (TwoSum) within 34u^2 + 15u^2 of p_i / |p|, which is
//     within the angle (< 28.4u^2) of s q*_i (s = +-1). (GCC fuses the
//     product res r0 into both of that TwoSum's uses of it: y_i is then
//     within u^2 |y_i| of q1 + res r0 exactly, inside the bound of its
//     rounding; |y_lo| <= ulp(y_hi) / 2 either way.)
// 77.4u^2, and the rounding of lo -+ err (<= u (|lo| + err) <= 1.1u^2),
// inside 128u^2 (measured: <= 10u^2). Equal bits then give s q*_i
// correctly rounded in every lane, which canonical_sign turns into
// from_matrix's result; false (the caller runs from_matrix_w) for m not
// finite, farther from orthonormal, det <= 1/2 or an undecided component
// (exact zeros among them). Entries are then within 1 + 2^-40, |c| grows by
// <= 4.01 per step (no overflow), and an underflowing product is off by
// <= 2^-1075, absolutely, against 128u^2.
inline constexpr double from_matrix_dd_gap = 0x1p-40;
inline constexpr double from_matrix_dd_err = 0x1p-99;  // 128u^2, absolute
// sum_j (P_j + L_j), lane by lane, as a double-double: the P_j summed by
// TwoSum in a tree, the L_j and the TwoSum errors at depth 3, renormalised.
__attribute__((target("avx2,fma"), always_inline)) inline void tree_sum_dd4(const __m256d (&P)[4], const __m256d (&L)[4],
                                                                            __m256d& h, __m256d& l) {
  __m256d s01, e01, s23, e23, s, e;
  two_sum4(P[0], P[1], s01, e01);
  two_sum4(P[2], P[3], s23, e23);
  two_sum4(s01, s23, s, e);
  const __m256d low = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(L[0], L[1]), _mm256_add_pd(L[2], L[3])),
                                    _mm256_add_pd(_mm256_add_pd(e01, e23), e));
  two_sum4(s, low, h, l);
}
// sum_j K_j c_j, lane by lane, for K_j = (kh, kl) and c_j = (ch, cl) (cl
// unused when C_lo is false), as above.
template <bool C_lo>
__attribute__((target("avx2,fma"), always_inline)) inline void k_row_dd(const __m256d (&kh)[4], const __m256d (&kl)[4],
                                                                        const __m256d (&ch)[4], const __m256d (&cl)[4],
                                                                        __m256d& h, __m256d& l) {
  __m256d P[4], L[4];
#pragma GCC unroll 4
  for (int j = 0; j < 4; ++j) {
    P[j] = _mm256_mul_pd(kh[j], ch[j]);
    L[j] = _mm256_fmadd_pd(kl[j], ch[j], _mm256_fmsub_pd(kh[j], ch[j], P[j]));
    if constexpr (C_lo) L[j] = _mm256_fmadd_pd(kh[j], cl[j], L[j]);
  }
  tree_sum_dd4(P, L, h, l);
}
// K c for K's columns (kh, kl) and c's lanes (ch, cl): k_row_dd with c_j in
// every lane (immediate operands: Clang needs constants).
template <bool C_lo>
__attribute__((target("avx2,fma"), always_inline)) inline void k_times_dd(const __m256d (&kh)[4], const __m256d (&kl)[4],
                                                                          __m256d ch, __m256d cl, __m256d& h,
                                                                          __m256d& l) {
  const __m256d bh[4] = {_mm256_permute4x64_pd(ch, 0x00), _mm256_permute4x64_pd(ch, 0x55),
                         _mm256_permute4x64_pd(ch, 0xAA), _mm256_permute4x64_pd(ch, 0xFF)};
  const __m256d bl[4] = {_mm256_permute4x64_pd(cl, 0x00), _mm256_permute4x64_pd(cl, 0x55),
                         _mm256_permute4x64_pd(cl, 0xAA), _mm256_permute4x64_pd(cl, 0xFF)};
  k_row_dd<C_lo>(kh, kl, bh, bl, h, l);
}
// The unrounded y (lanes x, y, z, w) of a matrix the kernel accepts (the
// tests measure its error against a __float128 iteration).
__attribute__((target("avx2,fma"), always_inline)) inline bool from_matrix_dd4(const Mat3<double>& mt, __m256d& yh,
                                                                               __m256d& yl) {
  const double m00 = mt(0, 0), m01 = mt(0, 1), m02 = mt(0, 2), m10 = mt(1, 0), m11 = mt(1, 1), m12 = mt(1, 2),
               m20 = mt(2, 0), m21 = mt(2, 1), m22 = mt(2, 2);
  if (!near_orthonormal_avx2(_mm256_setr_pd(m00, m01, m02, 0.0), _mm256_setr_pd(m10, m11, m12, 0.0),
                             _mm256_setr_pd(m20, m21, m22, 0.0), from_matrix_dd_gap))
    return false;
  const double det = m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20) + m02 * (m10 * m21 - m11 * m20);
  if (!std::isgreater(det, 0.5)) return false;
  // K's diagonal (xx, yy, zz, ww) = 1 + (+-m00) + (+-m11) + (+-m22), and its
  // off-diagonal entries (xy, xz, yz, -) and (xw, yw, zw, -), exact.
  __m256d dh, dl, oh, ol, wh, wl;
  {
    const __m256d a = _mm256_xor_pd(_mm256_set1_pd(m00), _mm256_setr_pd(0.0, -0.0, -0.0, 0.0));
    const __m256d b = _mm256_xor_pd(_mm256_set1_pd(m11), _mm256_setr_pd(-0.0, 0.0, -0.0, 0.0));
    const __m256d c = _mm256_xor_pd(_mm256_set1_pd(m22), _mm256_setr_pd(-0.0, -0.0, 0.0, 0.0));
    __m256d s1, e1, s2, e2, s3, e3;
    two_sum4(a, b, s1, e1);
    two_sum4(s1, c, s2, e2);
    two_sum4(_mm256_set1_pd(1.0), s2, s3, e3);
    two_sum4(s3, _mm256_add_pd(_mm256_add_pd(e1, e2), e3), dh, dl);
    two_sum4(_mm256_setr_pd(m01, m02, m12, 0.0), _mm256_setr_pd(m10, m20, m21, 0.0), oh, ol);
    two_sum4(_mm256_setr_pd(m21, m02, m10, 0.0), _mm256_setr_pd(-m12, -m20, -m01, 0.0), wh, wl);
  }
  // Columns (K is symmetric): x (xx, xy, xz, xw), y (xy, yy, yz, yw),
  // z (xz, yz, zz, zw), w (xw, yw, zw, ww).
  __m256d kh[4], kl[4];
  {
    constexpr int x_o = 3 | 0 << 2 | 1 << 4 | 3 << 6, z_o = 1 | 2 << 2 | 2 << 4 | 3 << 6;
    const __m256d dd[2] = {dh, dl}, od[2] = {oh, ol}, wd[2] = {wh, wl};
    __m256d* out[2] = {kh, kl};
    for (int p = 0; p < 2; ++p) {
      const __m256d D = dd[p], O = od[p], W = wd[p];
      out[p][0] = _mm256_blend_pd(_mm256_blend_pd(_mm256_permute4x64_pd(O, x_o), D, 1), _mm256_permute4x64_pd(W, 0x00), 8);
      out[p][1] = _mm256_blend_pd(_mm256_blend_pd(O, D, 2), _mm256_permute4x64_pd(W, 0x55), 8);
      out[p][2] = _mm256_blend_pd(_mm256_blend_pd(_mm256_permute4x64_pd(O, z_o), D, 4), _mm256_permute4x64_pd(W, 0xAA), 8);
      out[p][3] = _mm256_blend_pd(W, D, 8);
    }
  }
  // Shepperd's column (hi parts), selected by 0/1 weights as from_matrix_w.
  const double tr = m00 + m11 + m22;
  const int t_max = int(tr >= m00) & int(tr >= m11) & int(tr >= m22);
  const int x_max = (1 - t_max) & int(m00 >= m11) & int(m00 >= m22);
  const int y_max = (1 - t_max) & (1 - x_max) & int(m11 >= m22);
  const __m256d c1 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(kh[3], _mm256_set1_pd(double(t_max))),
                                                 _mm256_mul_pd(kh[0], _mm256_set1_pd(double(x_max)))),
                                   _mm256_add_pd(_mm256_mul_pd(kh[1], _mm256_set1_pd(double(y_max))),
                                                 _mm256_mul_pd(kh[2], _mm256_set1_pd(double(1 - t_max - x_max - y_max)))));
  __m256d h2, l2, h3, l3;
  k_times_dd<false>(kh, kl, c1, c1, h2, l2);
  k_times_dd<true>(kh, kl, h2, l2, h3, l3);
  // |p|^2 in every lane (each lane sums the same four squares, and TwoSum's
  // error is the same exact value in either order), then p / |p|, as above.
  __m256d nh, nl;
  {
    const __m256d P = _mm256_mul_pd(h3, h3);
    const __m256d lo = _mm256_fmadd_pd(_mm256_add_pd(h3, h3), l3, _mm256_fmsub_pd(h3, h3, P));
    __m256d s1, e1, s2, e2;
    two_sum4(P, _mm256_permute_pd(P, 5), s1, e1);  // lanes (0 1) and (2 3)
    two_sum4(s1, _mm256_permute2f128_pd(s1, s1, 1), s2, e2);
    const __m256d lo1 = _mm256_add_pd(lo, _mm256_permute_pd(lo, 5));
    const __m256d low = _mm256_add_pd(_mm256_add_pd(lo1, _mm256_permute2f128_pd(lo1, lo1, 1)),
                                      _mm256_add_pd(_mm256_add_pd(e1, _mm256_permute2f128_pd(e1, e1, 1)), e2));
    two_sum4(s2, low, nh, nl);
  }
  const __m256d sq = _mm256_sqrt_pd(nh), r0 = _mm256_div_pd(_mm256_set1_pd(1.0), sq);
  const __m256d ll = _mm256_mul_pd(_mm256_add_pd(_mm256_fnmadd_pd(sq, sq, nh), nl), _mm256_mul_pd(r0, _mm256_set1_pd(0.5)));
  const __m256d q1 = _mm256_mul_pd(h3, r0);
  const __m256d res = _mm256_fnmadd_pd(q1, ll, _mm256_add_pd(_mm256_fnmadd_pd(q1, sq, h3), l3));
  two_sum4(q1, _mm256_mul_pd(res, r0), yh, yl);
  return true;
}
__attribute__((target("avx2,fma"))) inline bool from_matrix_dd_value(const Mat3<double>& m, double (&hi)[4],
                                                                    double (&lo)[4]) {
  __m256d h, l;
  if (!from_matrix_dd4(m, h, l)) return false;
  _mm256_storeu_pd(hi, h), _mm256_storeu_pd(lo, l);
  return true;
}
__attribute__((target("avx2,fma"))) inline bool from_matrix_dd(const Mat3<double>& m, Quat<double>& out) {
  __m256d h, l;
  if (!from_matrix_dd4(m, h, l)) return false;
  double o[4];
  if (!round_dd4(h, l, _mm256_set1_pd(from_matrix_dd_err), 0xF, o)) return false;
  // canonical_sign: q times the sign of w, + 0 turning -0 into +0. (w == 0,
  // whose rule looks at x, y, z, cannot pass Ziv's test: w -+ 2^-99 round
  // to doubles of opposite signs.)
  const __m256d v = _mm256_loadu_pd(o), w = _mm256_permute4x64_pd(v, 0xFF);
  const __m256d q = _mm256_add_pd(_mm256_xor_pd(v, _mm256_and_pd(w, _mm256_set1_pd(-0.0))), _mm256_setzero_pd());
  _mm256_storeu_pd(o, q);
  out = {o[0], o[1], o[2], o[3]};
  return true;
}

#else
// Elsewhere the ops take their scalar paths (the tests call these directly).
inline constexpr bool have_rotation_kernel = false;
template <int J>
inline bool column_ps(const Quat<float>&, Vec3<float>&) { return false; }
template <int J>
inline bool column_avx2_decided(const Quat<float>&, Vec3<float>&) { return false; }
inline bool to_matrix_avx2(const Quat<float>&, Mat3<float>&) { return false; }
inline bool rotate_avx2(const Quat<float>&, const Vec3<float>&, double, Vec3<float>&) { return false; }
inline bool from_matrix_avx2(const Mat3<float>&, double, double, Quat<float>&) { return false; }
inline bool rotation_dd(const Quat<double>&, RotationDD&) { return false; }
inline bool round_column_dd(const RotationDD&, int, Vec3<double>&) { return false; }
inline bool rotate_fma(const Quat<double>&, const Vec3<double>&, Vec3<double>&) { return false; }
inline bool rotate_fma_value(const Quat<double>&, const Vec3<double>&, double (&)[4], double (&)[4], double&) {
  return false;
}
inline bool from_matrix_dd_value(const Mat3<double>&, double (&)[4], double (&)[4]) { return false; }
inline bool from_matrix_dd(const Mat3<double>&, Quat<double>&) { return false; }
template <int J>
inline bool column_dd(const Quat<double>&, Vec3<double>&) { return false; }
template <int J>
inline bool column_dd_decided(const Quat<double>&, Vec3<double>&) { return false; }
inline bool decide_column_dd(const double (&)[4], const double (&)[4], Vec3<double>&) { return false; }
inline bool rotate_fma_normwise(const Quat<double>&, const Vec3<double>&, Vec3<double>&, bool = true) {
  return false;
}
#endif

}  // namespace qc::detail
