// AVX2+FMA kernels of qc<float> from_euler and euler_to_matrix: the three
// half angles' sines and cosines from trig::sincos4_v (kept in registers),
// the product of the three axis quaternions as its expansion into monomials
// (EulerTerms), and for euler_to_matrix the columns of qc/simd_rotation.hpp
// on that double quaternion. These ops round a double
// value once (they are not certified: from_euler_w's is a few double ulps
// from the exact one, 2^-29 of a float ulp); the kernels' double value
// differs from the scalar path's only in those last bits, so the two agree
// but where it lies within ~2^-50 of a float rounding boundary
// (tests/src/test_euler.cpp counts it; the columns' products and sums may be
// fused here, which only moves those last bits). A lane sincos4_v declines
// (NaN, Inf, |angle| > 2^20, a half angle within 2^-10 of a nonzero multiple
// of pi/2) makes the kernel return false and the op take the scalar path. Internal to the op headers; callers check have_euler_kernel and
// use_fma_kernels().
#pragma once

#include <array>
#include <cstdint>
#include <utility>

#include "qc/fma.hpp"
#include "qc/simd.hpp"
#include "qc/simd_rotation.hpp"
#include "qc/trig.hpp"
#include "qc/types.hpp"

namespace qc::detail {

#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__)
inline constexpr bool have_euler_kernel = true;

// q0 q1 q2 (intrinsic; q2 q1 q0 extrinsic) with q_k = c_k + s_k e_{a_k}
// expands into eight monomials, one per choice of s_k or c_k for each factor,
// each times a signed basis unit; for every valid order each component gets
// exactly two of them (so for degenerate ones such as XXY too; not XXX,
// where w gets four). EulerTerms lists, per lane i (x, y, z, w) and term t,
// the choice (bit k set: s_k) and whether the unit's sign is negative -- so
// the kernel forms q_i = +-A0 A1 A2 +- B0 B1 B2 from blends of the sines and
// cosines: two products deep instead of two Hamilton products in a row.
// Built at compile time for every (a0, a1, a2, frame); `valid` is false
// where a component gets more than two (a0 == a1 == a2), which take the
// scalar path.
struct EulerTerms {
  bool valid = true;
  unsigned char sel[2][4] = {}, neg[2][4] = {};
};
// e_i e_j = sign e_k for the basis units (0, 1, 2: e_x, e_y, e_z; 3: 1).
constexpr std::pair<int, int> unit_mul(int i, int j) {
  if (i == 3) return {1, j};
  if (j == 3) return {1, i};
  if (i == j) return {-1, 3};
  return {j == (i + 1) % 3 ? 1 : -1, 3 - i - j};  // e_x e_y = e_z, e_y e_x = -e_z, ...
}
constexpr EulerTerms euler_terms(int a0, int a1, int a2, bool intrinsic) {
  EulerTerms r;
  int filled[4] = {0, 0, 0, 0};
  const int ax[3] = {a0, a1, a2};
  for (int bits = 0; bits < 8; ++bits) {
    int sign = 1, unit = 3;
    for (int n = 0; n < 3; ++n) {
      const int k = intrinsic ? n : 2 - n;
      const auto [s, u] = unit_mul(unit, (bits >> k & 1) ? ax[k] : 3);
      sign *= s, unit = u;
    }
    if (filled[unit] == 2) return EulerTerms{false};
    r.sel[filled[unit]][unit] = static_cast<unsigned char>(bits);
    r.neg[filled[unit]][unit] = sign < 0;
    ++filled[unit];
  }
  return r;
}
inline constexpr auto euler_terms_table = [] {
  std::array<EulerTerms, 54> t{};
  for (int i = 0; i < 54; ++i) t[std::size_t(i)] = euler_terms(i / 18, i / 6 % 3, i / 2 % 3, i % 2 == 0);
  return t;
}();
constexpr std::size_t code_of(EulerOrder o) {
  return std::size_t(((int(o.a0) * 3 + int(o.a1)) * 3 + int(o.a2)) * 2 + (o.frame == Frame::extrinsic));
}
constexpr const EulerTerms& terms_of(EulerOrder o) { return euler_terms_table[code_of(o)]; }
static_assert(terms_of(euler_order(0)).valid && terms_of(euler_order(23)).valid &&
                  terms_of(EulerOrder{Axis::X, Axis::X, Axis::Y, Frame::intrinsic}).valid &&
                  !terms_of(EulerOrder{Axis::X, Axis::X, Axis::X, Frame::intrinsic}).valid,
              "every Euler order expands into two monomials per component");

// The lanes of term t whose factor k is the sine (a blend immediate).
constexpr int sine_lanes(const EulerTerms& e, int t, int k) {
  int m = 0;
  for (int i = 0; i < 4; ++i) m |= (e.sel[t][i] >> k & 1) << i;
  return m;
}
template <int Code, int T>
__attribute__((target("avx2,fma"), always_inline)) inline __m256d euler_term(const __m256d (&S)[3],
                                                                             const __m256d (&C)[3]) {
  constexpr const EulerTerms& E = euler_terms_table[Code];
  constexpr int m0 = sine_lanes(E, T, 0), m1 = sine_lanes(E, T, 1), m2 = sine_lanes(E, T, 2);
  const __m256d f0 = _mm256_blend_pd(C[0], S[0], m0), f1 = _mm256_blend_pd(C[1], S[1], m1),
                f2 = _mm256_blend_pd(C[2], S[2], m2);
  const __m256d sign = _mm256_setr_pd(E.neg[T][0] ? -0.0 : 0.0, E.neg[T][1] ? -0.0 : 0.0, E.neg[T][2] ? -0.0 : 0.0,
                                      E.neg[T][3] ? -0.0 : 0.0);
  return _mm256_xor_pd(_mm256_mul_pd(_mm256_mul_pd(f0, f1), f2), sign);
}
// from_euler_w's quaternion in double: q_i = +-A0 A1 A2 +- B0 B1 B2, each
// factor the sine or cosine of its half angle (rounded twice in the products,
// once in the sum: a few double ulps, as from_euler_w's). One instance per
// order (Code: terms_of's index), so each choice of sine or cosine is a blend
// with an immediate and each sign a constant: decoding EulerTerms at run time
// (widening its bytes, shifts and variable blends, per term) took ~13% of
// from_euler (min of 7 in a standalone harness calling the XYZ kernel
// directly: 20.5 -> 17.8 ns; in the bench, with sincos4_v's Estrin tails,
// 20.5 -> 18.3).
template <int Code>
__attribute__((target("avx2,fma"), always_inline)) inline bool from_euler_pd(const Vec3<float>& a, __m256d& q) {
  if constexpr (!euler_terms_table[Code].valid) {
    (void)a, (void)q;
    return false;
  } else {
    trig::f64x4 s, c;
    if (trig::sincos4_v(trig::f64x4{double(a.x) / 2, double(a.y) / 2, double(a.z) / 2, 0.0}, s, c) != 0xF)
      return false;
    const __m256d Sv = __m256d(s), Cv = __m256d(c);
    const __m256d S[3] = {_mm256_permute4x64_pd(Sv, 0x00), _mm256_permute4x64_pd(Sv, 0x55),
                          _mm256_permute4x64_pd(Sv, 0xAA)};
    const __m256d C[3] = {_mm256_permute4x64_pd(Cv, 0x00), _mm256_permute4x64_pd(Cv, 0x55),
                          _mm256_permute4x64_pd(Cv, 0xAA)};
    // (Where a term negates no lane, GCC may fuse its last product into the
    // sum: one rounding fewer, within the same bound.)
    q = _mm256_add_pd(euler_term<Code, 0>(S, C), euler_term<Code, 1>(S, C));
    return true;
  }
}

template <int Code>
__attribute__((target("avx2,fma"))) inline bool from_euler_k(const Vec3<float>& a, Quat<float>& out) {
  __m256d q;
  if (!from_euler_pd<Code>(a, q)) return false;
  out = store(_mm256_cvtpd_ps(q));
  return true;
}

// to_matrix_w of that quaternion, each entry rounded to float, with s = 2
// in place of 2/|q|^2: the sines and cosines are within 2 double ulps, so
// |q|^2 is 1 to within ~2^-48, which moves the entries by less than that --
// 2^-24 of a float ulp -- and saves the sum and the division the matrix of
// a general q needs.
template <int Code>
__attribute__((target("avx2,fma"))) inline bool euler_to_matrix_k(const Vec3<float>& a, Mat3<float>& m) {
  __m256d q;
  if (!from_euler_pd<Code>(a, q)) return false;
  const __m256d s = _mm256_set1_pd(2.0);
  store_columns(_mm256_cvtpd_ps(column_avx2<0>(q, s)), _mm256_cvtpd_ps(column_avx2<1>(q, s)),
                _mm256_cvtpd_ps(column_avx2<2>(q, s)), m);
  return true;
}

// The kernels of all 54 codes, indexed as euler_terms_table.
template <std::size_t... I>
constexpr auto euler_kernels(std::index_sequence<I...>) {
  struct Table {
    bool (*from_euler[sizeof...(I)])(const Vec3<float>&, Quat<float>&);
    bool (*to_matrix[sizeof...(I)])(const Vec3<float>&, Mat3<float>&);
  };
  return Table{{&from_euler_k<int(I)>...}, {&euler_to_matrix_k<int(I)>...}};
}
inline constexpr auto euler_kernel_table = euler_kernels(std::make_index_sequence<euler_terms_table.size()>{});

// An order holding values outside its enums (qc::in_range false) is
// declined: its code would index past the table or alias another order.
// (The public ops return all NaN for it before calling here; this check
// keeps the kernels safe when called directly, as the tests do.)
inline bool from_euler_avx2(const Vec3<float>& a, EulerOrder o, Quat<float>& out) {
  return in_range(o) && euler_kernel_table.from_euler[code_of(o)](a, out);
}
inline bool euler_to_matrix_avx2(const Vec3<float>& a, EulerOrder o, Mat3<float>& m) {
  return in_range(o) && euler_kernel_table.to_matrix[code_of(o)](a, m);
}
#else
// Elsewhere the ops take their scalar paths (the tests call these directly).
inline constexpr bool have_euler_kernel = false;
inline bool from_euler_avx2(const Vec3<float>&, EulerOrder, Quat<float>&) { return false; }
inline bool euler_to_matrix_avx2(const Vec3<float>&, EulerOrder, Mat3<float>&) { return false; }
#endif

}  // namespace qc::detail
