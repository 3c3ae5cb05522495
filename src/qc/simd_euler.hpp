// AVX2+FMA kernels of qc<float> from_euler and euler_to_matrix. from_euler:
// the three half angles' sines and cosines from trig::sincos4_v (kept in
// registers), and the product of the three axis quaternions as its
// expansion into monomials (EulerTerms). euler_to_matrix: the full angles'
// sines and cosines, and the product of the three axis matrices as its
// expansion (MatrixTerms). These ops round a double value once (they are
// not certified: from_euler_w's is a few double ulps from the exact one,
// 2^-29 of a float ulp); the kernels' double value differs from the scalar
// path's only in those last bits, so the two agree but where it lies within
// ~2^-48 of a float rounding boundary (tests/src/test_euler.cpp counts it;
// products and sums may be fused here, which only moves those last bits).
// Declined, to the scalar path: NaN, Inf, |angle| > 2^20 (from_euler) or
// 2^19 (euler_to_matrix), the orders XXX, YYY, ZZZ, and for from_euler a
// half angle within 2^-44 of a nonzero multiple of pi/2 (no float is). Internal to the op headers; callers check
// have_euler_kernel and use_fma_kernels().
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
// Lanes 0, 1, 2 of v, each in all four lanes.
__attribute__((target("avx2,fma"), always_inline)) inline void broadcast3(__m256d v, __m256d (&b)[3]) {
  b[0] = _mm256_permute4x64_pd(v, 0x00), b[1] = _mm256_permute4x64_pd(v, 0x55), b[2] = _mm256_permute4x64_pd(v, 0xAA);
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
    trig::f64x4 s, c;  // (sincos4_v declines NaN and Inf, raising nothing on a quiet NaN)
    if (trig::sincos4_v(trig::f64x4(_mm256_mul_pd(vec3_pd(a), _mm256_set1_pd(0.5))), s, c) != 0xF) return false;
    __m256d S[3], C[3];
    broadcast3(__m256d(s), S), broadcast3(__m256d(c), C);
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

// euler_to_matrix expands the product of the three axis matrices directly:
// R_a(t) has 1 at (a, a), cos t at the other two diagonal places and
// -eps_aij sin t at (i, j) for i != j, both != a, so each entry of
// R_0 R_1 R_2 (intrinsic; R_2 R_1 R_0 extrinsic) is a sum of products of
// one factor per angle, each 1, cos or sin with a sign -- at most two such
// products for every order but XXX, YYY, ZZZ (four in each entry of the
// 2 x 2 block off the axis: those take the scalar path). Built at compile
// time per order as MatrixTerms.
// Two products deep from the full angles' sines and cosines, where the
// matrix of from_euler's quaternion was five (the quaternion, then its
// columns, then a transposition): euler_to_matrix from 1.23x GLM's time
// to 0.94-0.95x (bench, min of 5; 0.96x in make bench at 09dde27).
struct MatrixTerms {
  bool valid = true;
  // [row i][term t][angle k]: bit j (column) set where the factor is sin /
  // 1 (else cos); neg and absent: the columns whose term t is negated / zero.
  unsigned char sin_lanes[3][2][3] = {}, one_lanes[3][2][3] = {}, neg[3][2] = {}, absent[3][2] = {};
};
// Entry (i, j) of R_a as kind (0 zero, 1 one, 2 cos, 3 sin) and sign.
struct Factor {
  int kind, sign;
};
constexpr Factor axis_entry(int a, int i, int j) {
  if (i == a || j == a) return {i == j ? 1 : 0, 1};
  if (i == j) return {2, 1};
  return {3, i == (a + 1) % 3 ? -1 : 1};  // -eps_aij: (a, i, j) cyclic iff i == a + 1
}
constexpr MatrixTerms matrix_terms(int a0, int a1, int a2, bool intrinsic) {
  MatrixTerms r;
  const int ax[3] = {a0, a1, a2};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      int terms = 0;
      for (int m = 0; m < 3; ++m)
        for (int n = 0; n < 3; ++n) {
          // The factors in product order (left to right), then by angle.
          const int angle[3] = {intrinsic ? 0 : 2, 1, intrinsic ? 2 : 0};
          const Factor f[3] = {axis_entry(ax[angle[0]], i, m), axis_entry(ax[angle[1]], m, n),
                               axis_entry(ax[angle[2]], n, j)};
          if (f[0].kind == 0 || f[1].kind == 0 || f[2].kind == 0) continue;
          if (terms == 2) return MatrixTerms{false};
          for (int p = 0; p < 3; ++p) {
            const int k = angle[p];
            r.sin_lanes[i][terms][k] |= static_cast<unsigned char>((f[p].kind == 3) << j);
            r.one_lanes[i][terms][k] |= static_cast<unsigned char>((f[p].kind == 1) << j);
          }
          r.neg[i][terms] |= static_cast<unsigned char>((f[0].sign * f[1].sign * f[2].sign < 0) << j);
          ++terms;
        }
      for (int t = terms; t < 2; ++t) r.absent[i][t] |= static_cast<unsigned char>(1 << j);
    }
  return r;
}
inline constexpr auto matrix_terms_table = [] {
  std::array<MatrixTerms, 54> t{};
  for (int i = 0; i < 54; ++i) t[std::size_t(i)] = matrix_terms(i / 18, i / 6 % 3, i / 2 % 3, i % 2 == 0);
  return t;
}();
static_assert(matrix_terms_table[code_of(euler_order(0))].valid &&
                  matrix_terms_table[code_of(EulerOrder{Axis::X, Axis::X, Axis::Y, Frame::extrinsic})].valid &&
                  !matrix_terms_table[code_of(EulerOrder{Axis::Z, Axis::Z, Axis::Z, Frame::intrinsic})].valid,
              "every Euler order but XXX, YYY, ZZZ expands into two products per matrix entry");

// Row I, term T: the factors by blends (1.0 where one_lanes), their
// product, the sign and the absent lanes as constants; then the row, the
// two terms summed, in float.
// (Masks as template arguments: clang takes only constants in a blend.)
template <int SinLanes, int OneLanes>
__attribute__((target("avx2,fma"), always_inline)) inline __m256d matrix_factor(__m256d c, __m256d s) {
  const __m256d f = _mm256_blend_pd(c, s, SinLanes);
  if constexpr (OneLanes != 0)
    return _mm256_blend_pd(f, _mm256_set1_pd(1.0), OneLanes);
  else
    return f;
}
template <int Code, int I, int T>
__attribute__((target("avx2,fma"), always_inline)) inline __m256d matrix_term(const __m256d (&S)[3],
                                                                              const __m256d (&C)[3]) {
  constexpr const MatrixTerms& E = matrix_terms_table[Code];
  const __m256d f0 = matrix_factor<E.sin_lanes[I][T][0], E.one_lanes[I][T][0]>(C[0], S[0]),
                f1 = matrix_factor<E.sin_lanes[I][T][1], E.one_lanes[I][T][1]>(C[1], S[1]),
                f2 = matrix_factor<E.sin_lanes[I][T][2], E.one_lanes[I][T][2]>(C[2], S[2]);
  constexpr int neg = E.neg[I][T], absent = E.absent[I][T];
  const __m256d sign = _mm256_setr_pd(neg & 1 ? -0.0 : 0.0, neg & 2 ? -0.0 : 0.0, neg & 4 ? -0.0 : 0.0, 0.0);
  const __m256d p = _mm256_xor_pd(_mm256_mul_pd(_mm256_mul_pd(f0, f1), f2), sign);
  if constexpr (absent != 0)
    return _mm256_blend_pd(p, _mm256_setzero_pd(), absent);
  else
    return p;
}
// Exactly zero entries are +0, as the scalar path gives: a product is zero
// only through a sine of +-0 (a cosine of a float angle is never 0), made +0
// by the caller (sin(-0) = -0), so a zero entry is -0 only where both its
// terms are negated products of +0 (the identity of the proper-Euler
// orders); + 0.0 turns that into +0 and leaves every other value as it is.
// Only rows with an entry whose two terms are both negated get it (not
// XYZ's: in every row it cost ~5% of euler_to_matrix, bench).
template <int Code, int I>
__attribute__((target("avx2,fma"), always_inline)) inline __m128 matrix_row(const __m256d (&S)[3],
                                                                            const __m256d (&C)[3]) {
  constexpr const MatrixTerms& E = matrix_terms_table[Code];
  const __m256d r = _mm256_add_pd(matrix_term<Code, I, 0>(S, C), matrix_term<Code, I, 1>(S, C));
  if constexpr ((E.neg[I][0] & E.neg[I][1] & 7) != 0)
    return _mm256_cvtpd_ps(_mm256_add_pd(r, _mm256_setzero_pd()));
  else
    return _mm256_cvtpd_ps(r);
}
// The sines and cosines of the full angles from sincos4_v, taken wherever
// its reduction's bound holds (|t| <= 2^19: n pio2_1 and its subtraction
// exact, |r - r_true| <= 2^-53 |r| + 2^-66), also next to the multiples of
// pi/2, with its second reduction step skipped (sincos4_v<false>): that step
// keeps the *relative* error of a small r small, while an entry of a rotation matrix
// needs only an absolute error small against 1 (the metric is normwise;
// trig.hpp states the absolute bound, test_trig.cpp tests it on the
// declined lanes). So each factor is within ~2u of its exact value (u =
// 2^-53; |factor| <= 1, quarter turns exact), a term of three within ~8u
// with its two roundings, an entry of two terms within ~17u = 2^-48.9 plus
// one rounding (an independent review measured 2.9u at worst over the 48
// orders and 10^6 angle triples each). (GCC may fuse a product whose sign
// is not flipped into the sum: one rounding fewer.) Rounded once to float,
// each entry is within 0.25 + 2^-25 ulps of 1 (tests/src/test_euler.cpp:
// EulerKernels). Rows are built in lanes j =
// 0, 1, 2 (lane 3 junk) and stored in order, each row's fourth float
// overwritten by the next row's first, instead of columns transposed.
template <int Code>
__attribute__((target("avx2,fma"))) inline bool euler_to_matrix_k(const Vec3<float>& a, Mat3<float>& m) {
  if constexpr (!matrix_terms_table[Code].valid) {
    (void)a, (void)m;
    return false;
  } else {
    const __m256d t = vec3_pd(a);
    const __m256d abs_t = _mm256_andnot_pd(_mm256_set1_pd(-0.0), t);  // (NaN fails the ordered compare)
    if (_mm256_movemask_pd(cmp_pd<_CMP_LE_OQ>(abs_t, _mm256_set1_pd(0x1p19))) != 0xF) return false;
    trig::f64x4 s, c;
    trig::sincos4_v<false>(trig::f64x4(t), s, c);  // (its mask ignored: above; so its second reduction step skipped)
    __m256d S[3], C[3];
    broadcast3(_mm256_add_pd(__m256d(s), _mm256_setzero_pd()), S), broadcast3(__m256d(c), C);  // (+0: matrix_row)
    static_assert(sizeof(Mat3<float>) == 9 * sizeof(float), "Mat3<float> must be nine packed floats");
    float* f = &m(0, 0);
    const __m128 r0 = matrix_row<Code, 0>(S, C), r1 = matrix_row<Code, 1>(S, C), r2 = matrix_row<Code, 2>(S, C);
    _mm_storeu_ps(f, r0);
    _mm_storeu_ps(f + 3, r1);
    _mm_storel_pi(reinterpret_cast<__m64*>(f + 6), r2);
    _mm_store_ss(f + 8, _mm_movehl_ps(r2, r2));
    return true;
  }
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
