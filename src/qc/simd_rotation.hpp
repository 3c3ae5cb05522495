// AVX2 kernels of the float rotation-matrix ops: to_matrix, forward / up /
// right (one column) and rotate. Each is column()'s and RotationW's
// arithmetic of qc/rotate.hpp, lane for lane: the same products, sums and
// quotient in the same order, in double, without FMA (the target is "avx2"
// alone, so the compiler cannot contract a product and a sum either). So the
// values and error bounds are the scalar path's bit for bit, Ziv's test
// decides the same components, and a kernel that leaves one undecided
// returns false for the caller to take the scalar path: the results are the
// scalar path's exactly (tests/src/test_matrix.cpp compares both).
//
// Column j of the matrix has, lane i (k = j+1, l = j+2 cyclic, s = 2/|q|^2):
//   i = j:  1 - s (q_k q_k + q_l q_l)
//   i = k:      s (q_j q_k + q_l w)
//   i = l:      s (q_j q_l - q_k w)
// i.e. s (a_i b_i + c_i d_i) with a, b, c, d lane permutations of q (c's sign
// flipped in lane l) -- four permutes per column instead of nine scalar
// products and a shuffle per entry. Lane 3 computes s (w w + w w), unused.
// Internal to the op headers; callers check have_rotation_kernel and
// use_fma_kernels() (AVX2 present).
#pragma once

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
  const __m256d a = _mm256_permute4x64_pd(q, column_lanes(J, K, J, J));
  const __m256d b = _mm256_permute4x64_pd(q, column_lanes(J, K, K, L));
  const __m256d c = _mm256_permute4x64_pd(q, column_lanes(J, L, L, K));
  const __m256d d = _mm256_permute4x64_pd(q, column_lanes(J, L, 3, 3));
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

// Column J of to_matrix(q) (q finite), as detail::column<J> rounds it.
template <int J>
__attribute__((target("avx2"))) inline bool column_avx2(const Quat<float>& q, Vec3<float>& out) {
  __m256d s;
  const __m256d qd = quat_pd(q, s);
  __m128 v;
  if (!ziv3_avx2(column_avx2<J>(qd, s), _mm256_set1_pd(column_err), v)) [[unlikely]]
    return false;
  float o[4];
  _mm_storeu_ps(o, v);
  out = {o[0], o[1], o[2]};
  return true;
}

// to_matrix(q) (q finite), row-major into m.
__attribute__((target("avx2"))) inline bool to_matrix_avx2(const Quat<float>& q, Mat3<float>& m) {
  static_assert(sizeof(Mat3<float>) == 9 * sizeof(float), "Mat3<float> must be nine packed floats");
  __m256d s;
  const __m256d qd = quat_pd(q, s), e = _mm256_set1_pd(column_err);
  __m128 c0, c1, c2;
  const bool ok0 = ziv3_avx2(column_avx2<0>(qd, s), e, c0), ok1 = ziv3_avx2(column_avx2<1>(qd, s), e, c1),
             ok2 = ziv3_avx2(column_avx2<2>(qd, s), e, c2);
  if (!(ok0 && ok1 && ok2)) [[unlikely]]
    return false;
  // Columns c_j = (m0j, m1j, m2j) to the rows' nine floats.
  const __m128 t0 = _mm_unpacklo_ps(c0, c1), t1 = _mm_unpackhi_ps(c0, c1);  // (m00 m01 m10 m11), (m20 m21 . .)
  const __m128 u = _mm_shuffle_ps(c2, t0, 0xE4);                            // (m02 m12 m10 m11)
  float* f = &m(0, 0);
  _mm_storeu_ps(f, _mm_shuffle_ps(t0, u, 0x84));      // m00 m01 m02 m10
  _mm_storeu_ps(f + 4, _mm_shuffle_ps(u, t1, 0x47));  // m11 m12 m20 m21
  _mm_store_ss(f + 8, _mm_movehl_ps(c2, c2));         // m22
  return true;
}

// rotate(q, v) (q, v finite): RotationW::apply with the matrix of the
// columns above, r = ((M0 x + M1 y) + M2 z) + 0 (the scalar path adds the
// finiteness term s = +0, which turns -0 into +0) and err = k |v|_1.
__attribute__((target("avx2"))) inline bool rotate_avx2(const Quat<float>& q, const Vec3<float>& v, double k,
                                                       Vec3<float>& out) {
  __m256d s;
  const __m256d qd = quat_pd(q, s);
  const __m256d m0 = column_avx2<0>(qd, s), m1 = column_avx2<1>(qd, s), m2 = column_avx2<2>(qd, s);
  const double x = v.x, y = v.y, z = v.z;
  const __m256d r = _mm256_add_pd(
      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, _mm256_set1_pd(x)), _mm256_mul_pd(m1, _mm256_set1_pd(y))),
                    _mm256_mul_pd(m2, _mm256_set1_pd(z))),
      _mm256_setzero_pd());
  const double l1 = (__builtin_fabs(x) + __builtin_fabs(y)) + __builtin_fabs(z);
  __m128 o;
  if (!ziv3_avx2(r, _mm256_set1_pd(k * l1), o)) [[unlikely]]
    return false;
  float f[4];
  _mm_storeu_ps(f, o);
  out = {f[0], f[1], f[2]};
  return true;
}

#else
// Only keep the discarded branches well-formed (never called or defined).
inline constexpr bool have_rotation_kernel = false;
template <int J>
bool column_avx2(const Quat<float>& q, Vec3<float>& out);
bool to_matrix_avx2(const Quat<float>& q, Mat3<float>& m);
bool rotate_avx2(const Quat<float>& q, const Vec3<float>& v, double k, Vec3<float>& out);
#endif

}  // namespace qc::detail
