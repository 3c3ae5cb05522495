// Batch forms of the hot loops: rotate N vectors by one quaternion, N vectors
// by N quaternions, multiply N pairs, N matrix -> quaternion conversions.
//
// Same results contract as the per-element ops (qc::rotate, qc::mul,
// qc::from_matrix): the same accuracy class, NaN/Inf in -> all NaN out for the
// affected element. Two layouts:
//   * AoS: spans of Vec3<T> / Quat<T> / Mat3<T> (what most callers hold);
//   * SoA: Vec3Soa<T> (three arrays x[], y[], z[]), which lets rotate_batch run
//     branch-free over contiguous lanes so the compiler vectorises it.
// `out` may not overlap the inputs (except that it may be the same span as
// the vector input for rotate_batch, element for element). Sizes must match;
// a size mismatch processes the common prefix only (no error channel here:
// these sit in hot loops).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif
#include <span>

#include "qc/algebra.hpp"
#include "qc/matrix.hpp"
#include "qc/rotate.hpp"

namespace qc {

// Structure-of-arrays view of n vectors.
template <class T>
struct Vec3Soa {
  T* x;
  T* y;
  T* z;
  std::size_t n;
};
template <class T>
struct Vec3SoaConst {
  const T* x;
  const T* y;
  const T* z;
  std::size_t n;
};

namespace detail {
// Four floats per step, computed in two-lane double vectors (SSE2, the
// x86-64 baseline): the same products and sums in the same order as
// RotationW<float>::apply, so the results are bitwise equal to the scalar loop
// (tests/src/test_batch.cpp checks it). GCC -O2 (its "very cheap" cost model)
// leaves the scalar loop scalar, and its generic vector extensions convert
// float pairs to double through scalar code, hence the intrinsics. Other
// targets take the scalar loop.
#if defined(__SSE2__)
inline constexpr bool have_soa_kernel = true;

// The lanes (bits of `open`) of elements i .. i+3 that Ziv's test left open,
// by the scalar RotationW::apply, from the loaded inputs fx, fy, fz (out may be
// the input itself: in place). Out of line, here and in the two below: inlined
// into a kernel compiled for AVX-512 (which brings FMA) GCC would contract the
// scalar path's products and sums into FMAs and round differently from
// qc::rotate (independent review: 13096 of 400000 N x N results differed).
[[gnu::noinline]] inline void settle_lanes(const RotationW<float>& r, __m128 fx, __m128 fy, __m128 fz, int open, Vec3Soa<float> out,
                         std::size_t i) {
  float xs[4], ys[4], zs[4];
  _mm_storeu_ps(xs, fx), _mm_storeu_ps(ys, fy), _mm_storeu_ps(zs, fz);
  for (int j = 0; j < 4; ++j)
    if (open >> j & 1) {
      const std::size_t t = i + std::size_t(j);
      const Vec3<float> o = r.apply(xs[j], ys[j], zs[j]);
      out.x[t] = o.x, out.y[t] = o.y, out.z[t] = o.z;
    }
}

// The same for AoS: element i + j for bit j of open, from the inputs' lanes.
[[gnu::noinline]] inline void settle_lanes_aos(const RotationW<float>& r, const float* xs, const float* ys,
                                               const float* zs, int open, Vec3<float>* out) {
  for (int j = 0; open >> j; ++j)
    if (open >> j & 1) out[j] = r.apply(xs[j], ys[j], zs[j]);
}
// And for N x N, by qc::rotate.
[[gnu::noinline]] inline void settle_lanes_nxn(const Quat<float>* q, const float* xs, const float* ys,
                                               const float* zs, int open, Vec3<float>* out) {
  for (int j = 0; open >> j; ++j)
    if (open >> j & 1) out[j] = rotate(q[j], Vec3<float>{xs[j], ys[j], zs[j]});
}

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
// The same kernel in four-lane AVX doubles, compiled for AVX whatever the
// build flags (target attribute) and taken when the CPU has AVX (checked once
// at run time): one conversion per four floats instead of two shuffles and two
// conversions, which bound the SSE2 kernel. Same operations in the same order
// (no FMA in a baseline build, see qc/simd_rotation.hpp), so still bitwise
// equal to the scalar loop.
inline constexpr bool have_avx_kernel = true;
// |x| + |y| + |z| of four double lanes, in RotationW::apply's order.
__attribute__((target("avx"), always_inline)) inline __m256d l1_4(__m256d x, __m256d y, __m256d z) {
  const __m256d abs = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  return _mm256_add_pd(_mm256_add_pd(_mm256_and_pd(x, abs), _mm256_and_pd(y, abs)), _mm256_and_pd(z, abs));
}
// Ziv's test on four lanes of (tx, ty, tz), each within e of the exact
// value: ox, oy, oz the roundings of t - e; returns the lanes where t + e
// rounds otherwise (open).
__attribute__((target("avx"), always_inline)) inline int ziv4_avx(__m256d tx, __m256d ty, __m256d tz, __m256d e,
                                                                   __m128& ox, __m128& oy, __m128& oz) {
  ox = _mm256_cvtpd_ps(_mm256_sub_pd(tx, e)), oy = _mm256_cvtpd_ps(_mm256_sub_pd(ty, e)),
  oz = _mm256_cvtpd_ps(_mm256_sub_pd(tz, e));
  const __m128 same = _mm_and_ps(_mm_and_ps(same_bits_ps(ox, _mm256_cvtpd_ps(_mm256_add_pd(tx, e))),
                                            same_bits_ps(oy, _mm256_cvtpd_ps(_mm256_add_pd(ty, e)))),
                                 same_bits_ps(oz, _mm256_cvtpd_ps(_mm256_add_pd(tz, e))));
  return ~_mm_movemask_ps(same) & 0xF;
}
// Elements (fx, fy, fz) rotated into (ox, oy, oz); returns the lanes Ziv's
// test left open (bits), which the caller settles with settle_lanes.
__attribute__((target("avx"), always_inline)) inline int rotate4_avx(const RotationW<float>& r, __m128 fx, __m128 fy,
                                                                      __m128 fz, __m128& ox, __m128& oy, __m128& oz) {
  const __m256d m00 = _mm256_set1_pd(r.m00), m01 = _mm256_set1_pd(r.m01), m02 = _mm256_set1_pd(r.m02),
                m10 = _mm256_set1_pd(r.m10), m11 = _mm256_set1_pd(r.m11), m12 = _mm256_set1_pd(r.m12),
                m20 = _mm256_set1_pd(r.m20), m21 = _mm256_set1_pd(r.m21), m22 = _mm256_set1_pd(r.m22);
  const __m256d k = _mm256_set1_pd(RotationW<float>::err_per_l1);
  const __m256d s = _mm256_cvtps_pd(_mm_add_ps(_mm_add_ps(_mm_sub_ps(fx, fx), _mm_sub_ps(fy, fy)), _mm_sub_ps(fz, fz)));
  const __m256d x = _mm256_cvtps_pd(fx), y = _mm256_cvtps_pd(fy), z = _mm256_cvtps_pd(fz);
  // (No lambda: it would not inherit the target attribute.)
  const __m256d tx = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m00, x), _mm256_mul_pd(m01, y)), _mm256_mul_pd(m02, z)), s);
  const __m256d ty = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m10, x), _mm256_mul_pd(m11, y)), _mm256_mul_pd(m12, z)), s);
  const __m256d tz = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m20, x), _mm256_mul_pd(m21, y)), _mm256_mul_pd(m22, z)), s);
  // Ziv's test of RotationW::apply, lane by lane: err = k |v|_1. A NaN/Inf
  // lane (s NaN) is left to RotationW::apply, as in rotate8_avx512.
  return ziv4_avx(tx, ty, tz, _mm256_mul_pd(k, l1_4(x, y, z)), ox, oy, oz) |
         _mm256_movemask_pd(_mm256_cmp_pd(s, s, _CMP_UNORD_Q));
}
__attribute__((target("avx"))) inline void rotate_soa_avx(const RotationW<float>& r, Vec3SoaConst<float> v,
                                                          Vec3Soa<float> out, std::size_t n) {
  for (std::size_t i = 0; i < n; i += 4) {
    const __m128 fx = _mm_loadu_ps(v.x + i), fy = _mm_loadu_ps(v.y + i), fz = _mm_loadu_ps(v.z + i);
    __m128 ox, oy, oz;
    const int open = rotate4_avx(r, fx, fy, fz, ox, oy, oz);
    _mm_storeu_ps(out.x + i, ox);
    _mm_storeu_ps(out.y + i, oy);
    _mm_storeu_ps(out.z + i, oz);
    if (open != 0) [[unlikely]]
      settle_lanes(r, fx, fy, fz, open, out, i);
  }
}
// Four Vec3<float> (three 16-byte loads) transposed to x, y, z lanes, and
// back: seven shuffles each way.
__attribute__((target("avx"), always_inline)) inline void load_aos4(const float* in, __m128& fx, __m128& fy,
                                                                     __m128& fz) {
  // a = (x0 y0 z0 x1), b = (y1 z1 x2 y2), c = (z2 x3 y3 z3)
  const __m128 a = _mm_loadu_ps(in), b = _mm_loadu_ps(in + 4), c = _mm_loadu_ps(in + 8);
  const __m128 t0 = _mm_shuffle_ps(b, c, 0x4E);  // (x2 y2 z2 x3)
  const __m128 t1 = _mm_shuffle_ps(a, b, 0x49);  // (y0 z0 y1 z1)
  const __m128 t2 = _mm_shuffle_ps(b, c, 0xE3);  // (y2 . y3 z3)
  fx = _mm_shuffle_ps(a, t0, 0xCC);                                    // (x0 x1 x2 x3)
  fy = _mm_shuffle_ps(t1, t2, 0x88);                                   // (y0 y1 y2 y3)
  fz = _mm_shuffle_ps(t1, _mm_shuffle_ps(t0, t2, 0xF2), 0x8D);         // (z0 z1 z2 z3)
}
__attribute__((target("avx"), always_inline)) inline void store_aos4(float* o, __m128 ox, __m128 oy, __m128 oz) {
  const __m128 xy_lo = _mm_unpacklo_ps(ox, oy), xy_hi = _mm_unpackhi_ps(ox, oy);  // (x0 y0 x1 y1), (x2 y2 x3 y3)
  const __m128 u = _mm_shuffle_ps(oz, xy_lo, 0xE4);                               // (z0 z1 x1 y1)
  const __m128 w = _mm_shuffle_ps(oz, xy_hi, 0xEE);                               // (z2 z3 x3 y3)
  _mm_storeu_ps(o, _mm_shuffle_ps(xy_lo, u, 0x84));      // (x0 y0 z0 x1)
  _mm_storeu_ps(o + 4, _mm_shuffle_ps(u, xy_hi, 0x47));  // (y1 z1 x2 y2)
  _mm_storeu_ps(o + 8, _mm_shuffle_ps(w, w, 0x78));      // (z2 x3 y3 z3)
}
// (a b c d) x four -> their columns.
__attribute__((target("avx"), always_inline)) inline void transpose4(__m128& a, __m128& b, __m128& c, __m128& d) {
  const __m128 ab_lo = _mm_unpacklo_ps(a, b), ab_hi = _mm_unpackhi_ps(a, b), cd_lo = _mm_unpacklo_ps(c, d),
               cd_hi = _mm_unpackhi_ps(c, d);
  a = _mm_movelh_ps(ab_lo, cd_lo), b = _mm_movehl_ps(cd_lo, ab_lo), c = _mm_movelh_ps(ab_hi, cd_hi),
  d = _mm_movehl_ps(cd_hi, ab_hi);
}
// The AoS form of the same kernel, four Vec3<float> at a time, against four
// scalar RotationW::apply calls. n a multiple of 4; out may be v.
__attribute__((target("avx"))) inline void rotate_aos_avx(const RotationW<float>& r, const Vec3<float>* v,
                                                          Vec3<float>* out, std::size_t n) {
  static_assert(sizeof(Vec3<float>) == 3 * sizeof(float), "Vec3<float> must be three packed floats");
  const float* in = reinterpret_cast<const float*>(v);  // (not &v[0].x: v may be null for n = 0)
  float* o = reinterpret_cast<float*>(out);
  for (std::size_t i = 0; i < n; i += 4) {
    __m128 fx, fy, fz, ox, oy, oz;
    load_aos4(in + 3 * i, fx, fy, fz);
    const int open = rotate4_avx(r, fx, fy, fz, ox, oy, oz);
    store_aos4(o + 3 * i, ox, oy, oz);
    if (open != 0) [[unlikely]] {
      float xs[4], ys[4], zs[4];
      _mm_storeu_ps(xs, fx), _mm_storeu_ps(ys, fy), _mm_storeu_ps(zs, fz);
      settle_lanes_aos(r, xs, ys, zs, open, out + i);
    }
  }
}
// The same kernels for CPUs with AVX2 and FMA (without AVX-512): RotationW's
// r and err, with its three products and two sums per component contracted
// into a product and two FMAs, which only removes roundings: this t is within
// 21u |v|_1 of M v as RotationW's r is (u = 2^-53). Ziv's test here takes
// 3 err (err = err_per_l1 |v|_1 = 32u |v|_1, 2 err > 21u + 21u), the N x N
// kernel's margin: wherever it decides, r -+ err lies inside t -+ 3 err, so
// the scalar loop's own test decides the same floats, and the results are
// bitwise the scalar loop's (which would round a small component normwise,
// not correctly, where its test failed). Without the finiteness term s,
// non-finite v (err not below Inf) go to the scalar loop, which makes them
// all NaN. Zeros need no case: v = 0 gives err = 0 and t = +-0, and
// (-0 - 0, -0 + 0) = (-0, +0) fails the bitwise test where +0 passes, the
// scalar loop's zero ("+ s" turns -0 into +0); any other zero t is within
// err > 0 of both signs.
// (Near float's overflow t + 3 err can overflow where the scalar loop's
// r + err does not: FE_OVERFLOW is raised there with the same results, as
// in the N x N kernel -- README's exception to the flag contract: results
// within a Ziv bound of FLT_MAX + ulp/2.)
// Twelve fewer operations per 4 elements than rotate4_avx: rotate_batch of
// 4096 elements 8.5 -> 7.0 us SoA, 10.6 -> 9.3 us AoS (bench, min of 5, Zen 3).
__attribute__((target("avx2,fma"), always_inline)) inline int rotate4_fma(const __m256d (&m)[9], __m128 fx,
                                                                       __m128 fy, __m128 fz, __m128& ox,
                                                                       __m128& oy, __m128& oz) {
  const __m256d k = _mm256_set1_pd(3 * RotationW<float>::err_per_l1);
  const __m256d x = _mm256_cvtps_pd(fx), y = _mm256_cvtps_pd(fy), z = _mm256_cvtps_pd(fz);
  const __m256d tx = _mm256_fmadd_pd(m[2], z, _mm256_fmadd_pd(m[1], y, _mm256_mul_pd(m[0], x)));
  const __m256d ty = _mm256_fmadd_pd(m[5], z, _mm256_fmadd_pd(m[4], y, _mm256_mul_pd(m[3], x)));
  const __m256d tz = _mm256_fmadd_pd(m[8], z, _mm256_fmadd_pd(m[7], y, _mm256_mul_pd(m[6], x)));
  const __m256d e = _mm256_mul_pd(k, l1_4(x, y, z));
  const int non_finite = _mm256_movemask_pd(cmp_pd<_CMP_NLT_UQ>(e, _mm256_set1_pd(__builtin_inf())));
  return ziv4_avx(tx, ty, tz, e, ox, oy, oz) | non_finite;
}
// RotationW's matrix, each entry in four lanes.
struct MatrixLanes {
  __m256d m[9];
  __attribute__((target("avx"))) explicit MatrixLanes(const RotationW<float>& r)
      : m{_mm256_set1_pd(r.m00), _mm256_set1_pd(r.m01), _mm256_set1_pd(r.m02),
          _mm256_set1_pd(r.m10), _mm256_set1_pd(r.m11), _mm256_set1_pd(r.m12),
          _mm256_set1_pd(r.m20), _mm256_set1_pd(r.m21), _mm256_set1_pd(r.m22)} {}
};
// Elements i .. i + 4 Blocks - 1 (Blocks 1 or 2): two blocks of four per
// step share one branch to the settle path, which measured 10% faster (SoA
// 6.74 -> 6.03 us, AoS 8.70 -> 7.88 for 4096 elements; two branches: no gain,
// four blocks: 6.57). open_lanes (tests) adds the lanes left to the scalar loop.
template <int Blocks>
__attribute__((target("avx2,fma"), always_inline)) inline void rotate_soa_fma_step(const MatrixLanes& m,
                                                                                  const RotationW<float>& r,
                                                                                  Vec3SoaConst<float> v,
                                                                                  Vec3Soa<float> out, std::size_t i,
                                                                                  std::size_t* open_lanes) {
  const __m128 fx = _mm_loadu_ps(v.x + i), fy = _mm_loadu_ps(v.y + i), fz = _mm_loadu_ps(v.z + i);
  __m128 gx = _mm_setzero_ps(), gy = gx, gz = gx, ox, oy, oz, px, py, pz;
  const int open = rotate4_fma(m.m, fx, fy, fz, ox, oy, oz);
  int open2 = 0;
  if constexpr (Blocks == 2) {
    gx = _mm_loadu_ps(v.x + i + 4), gy = _mm_loadu_ps(v.y + i + 4), gz = _mm_loadu_ps(v.z + i + 4);
    open2 = rotate4_fma(m.m, gx, gy, gz, px, py, pz);
  }
  _mm_storeu_ps(out.x + i, ox), _mm_storeu_ps(out.y + i, oy), _mm_storeu_ps(out.z + i, oz);
  if constexpr (Blocks == 2) _mm_storeu_ps(out.x + i + 4, px), _mm_storeu_ps(out.y + i + 4, py), _mm_storeu_ps(out.z + i + 4, pz);
  if ((open | open2) != 0) [[unlikely]] {
    if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open | open2 << 4)));
    settle_lanes(r, fx, fy, fz, open, out, i);
    if constexpr (Blocks == 2) settle_lanes(r, gx, gy, gz, open2, out, i + 4);
  }
}
// n a multiple of 4.
__attribute__((target("avx2,fma"))) inline void rotate_soa_fma(const RotationW<float>& r, Vec3SoaConst<float> v,
                                                               Vec3Soa<float> out, std::size_t n,
                                                               std::size_t* open_lanes = nullptr) {
  const MatrixLanes m(r);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) rotate_soa_fma_step<2>(m, r, v, out, i, open_lanes);
  if (i < n) rotate_soa_fma_step<1>(m, r, v, out, i, open_lanes);
}
template <int Blocks>
__attribute__((target("avx2,fma"), always_inline)) inline void rotate_aos_fma_step(const MatrixLanes& m,
                                                                                  const RotationW<float>& r,
                                                                                  const float* in, float* o,
                                                                                  Vec3<float>* out,
                                                                                  std::size_t* open_lanes) {
  __m128 fx, fy, fz, gx = _mm_setzero_ps(), gy = gx, gz = gx, ox, oy, oz, px, py, pz;
  load_aos4(in, fx, fy, fz);
  const int open = rotate4_fma(m.m, fx, fy, fz, ox, oy, oz);
  int open2 = 0;
  if constexpr (Blocks == 2) {
    load_aos4(in + 12, gx, gy, gz);
    open2 = rotate4_fma(m.m, gx, gy, gz, px, py, pz);
  }
  store_aos4(o, ox, oy, oz);
  if constexpr (Blocks == 2) store_aos4(o + 12, px, py, pz);
  if ((open | open2) != 0) [[unlikely]] {
    if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open | open2 << 4)));
    float xs[8], ys[8], zs[8];  // v's lanes: out may be v
    _mm_storeu_ps(xs, fx), _mm_storeu_ps(ys, fy), _mm_storeu_ps(zs, fz);
    _mm_storeu_ps(xs + 4, gx), _mm_storeu_ps(ys + 4, gy), _mm_storeu_ps(zs + 4, gz);
    settle_lanes_aos(r, xs, ys, zs, open | open2 << 4, out);
  }
}
// n a multiple of 4; out may be v.
__attribute__((target("avx2,fma"))) inline void rotate_aos_fma(const RotationW<float>& r, const Vec3<float>* v,
                                                               Vec3<float>* out, std::size_t n,
                                                               std::size_t* open_lanes = nullptr) {
  const MatrixLanes m(r);
  const float* in = reinterpret_cast<const float*>(v);  // (not &v[0].x: v may be null for n = 0)
  float* o = reinterpret_cast<float*>(out);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) rotate_aos_fma_step<2>(m, r, in + 3 * i, o + 3 * i, out + i, open_lanes);
  if (i < n) rotate_aos_fma_step<1>(m, r, in + 3 * i, o + 3 * i, out + i, open_lanes);
}
// Four Quat<float> as x, y, z, w lanes.
__attribute__((target("avx"), always_inline)) inline void load_quat4(const float* in, __m128 (&c)[4]) {
  c[0] = _mm_loadu_ps(in), c[1] = _mm_loadu_ps(in + 4), c[2] = _mm_loadu_ps(in + 8), c[3] = _mm_loadu_ps(in + 12);
  transpose4(c[0], c[1], c[2], c[3]);
}
// The N x N kernel of rotate_nxn_avx512 (below: its formula, error bound and
// Ziv bound) four lanes at a time, for CPUs with AVX2 and FMA but not
// AVX-512. Plain products and sums here may be contracted into FMAs by the
// compiler: that only removes roundings, and the bound holds either way.
__attribute__((target("avx2,fma"))) inline void rotate_nxn_avx2(const Quat<float>* q, const Vec3<float>* v,
                                                                Vec3<float>* out, std::size_t n,
                                                                std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Quat<float>) == 4 * sizeof(float), "Quat<float> must be four packed floats");
  const float* qf = reinterpret_cast<const float*>(q);
  const float* in = reinterpret_cast<const float*>(v);  // (not &v[0].x: v may be null for n = 0)
  float* o = reinterpret_cast<float*>(out);
  const __m256d c2 = _mm256_set1_pd(2.0), inf = _mm256_set1_pd(__builtin_inf()), zero = _mm256_setzero_pd();
  const __m256d k = _mm256_set1_pd(3 * RotationW<float>::err_per_l1);
  // Block i + 4 loaded ahead (quaternions transposed to x, y, z, w lanes),
  // as mul_n_avx512.
  __m128 nq[4], nx, ny, nz;
  if (n != 0) load_quat4(qf, nq), load_aos4(in, nx, ny, nz);
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256d X = _mm256_cvtps_pd(nq[0]), Y = _mm256_cvtps_pd(nq[1]), Z = _mm256_cvtps_pd(nq[2]),
                  W = _mm256_cvtps_pd(nq[3]);
    const __m128 fx = nx, fy = ny, fz = nz;
    if (i + 4 < n) load_quat4(qf + 4 * (i + 4), nq), load_aos4(in + 3 * (i + 4), nx, ny, nz);
    const __m256d yy = _mm256_mul_pd(Y, Y), zz = _mm256_mul_pd(Z, Z), xw = _mm256_mul_pd(X, W),
                  yw = _mm256_mul_pd(Y, W), zw = _mm256_mul_pd(Z, W);
    const __m256d dxx = _mm256_fmadd_pd(Y, Y, zz), dyy = _mm256_fmadd_pd(X, X, zz), dzz = _mm256_fmadd_pd(X, X, yy);
    const __m256d n2 = _mm256_fmadd_pd(W, W, _mm256_fmadd_pd(Z, Z, dzz));
    const int bad_q = _mm256_movemask_pd(cmp_pd<_CMP_NLT_UQ>(n2, inf));
    // (s = 0 where n2 is, as rotate_nxn_avx512's masked division gives,
    // with 2/2 divided there: 2/0 raised FE_DIVBYZERO on a zero q, where
    // qc::rotate raises nothing: subjects.Flags.)
    const __m256d nonzero = cmp_pd<_CMP_NEQ_UQ>(n2, zero);
    const __m256d s = _mm256_and_pd(nonzero, _mm256_div_pd(c2, _mm256_blendv_pd(c2, n2, nonzero)));
    const __m256d pxy = _mm256_fmsub_pd(X, Y, zw), pxz = _mm256_fmadd_pd(X, Z, yw), pyx = _mm256_fmadd_pd(X, Y, zw),
                  pyz = _mm256_fmsub_pd(Y, Z, xw), pzx = _mm256_fmsub_pd(X, Z, yw), pzy = _mm256_fmadd_pd(Y, Z, xw);
    const __m256d x = _mm256_cvtps_pd(fx), y = _mm256_cvtps_pd(fy), z = _mm256_cvtps_pd(fz);
    const __m256d sx = _mm256_fmadd_pd(pxz, z, _mm256_fmsub_pd(pxy, y, _mm256_mul_pd(dxx, x)));
    const __m256d sy = _mm256_fmadd_pd(pyz, z, _mm256_fmsub_pd(pyx, x, _mm256_mul_pd(dyy, y)));
    const __m256d sz = _mm256_fmadd_pd(pzy, y, _mm256_fmsub_pd(pzx, x, _mm256_mul_pd(dzz, z)));
    const __m256d tx = _mm256_fmadd_pd(s, sx, x), ty = _mm256_fmadd_pd(s, sy, y), tz = _mm256_fmadd_pd(s, sz, z);
    const __m256d e = _mm256_mul_pd(k, l1_4(x, y, z));
    __m128 ox, oy, oz;
    const int ziv_open = ziv4_avx(tx, ty, tz, e, ox, oy, oz);
    const int bad_v = _mm256_movemask_pd(cmp_pd<_CMP_NLT_UQ>(e, inf));
    const int open = (ziv_open | bad_q | bad_v) & 0xF;
    store_aos4(o + 3 * i, ox, oy, oz);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      float xs[4], ys[4], zs[4];  // v's lanes: out may be v
      _mm_storeu_ps(xs, fx), _mm_storeu_ps(ys, fy), _mm_storeu_ps(zs, fz);
      settle_lanes_nxn(q + i, xs, ys, zs, open, out + i);
    }
  }
}
inline bool cpu_has_avx() {
  static const bool has = __builtin_cpu_supports("avx");
  return has;
}
// from_matrix_batch (float): from_matrix_avx2 (qc/simd_rotation.hpp), the
// path qc::from_matrix takes first, for four matrices at a time, one per
// lane, with the same operations in the same order lane for lane (entries,
// Shepperd's column by 0/1 weights, two power steps, the normalisation,
// Ziv's test with the uniform err, canonical_sign), compiled without FMA as
// it is: each lane it decides is from_matrix's result bit for bit. A lane it
// declines (m not finite or not within the gap of orthonormal, Ziv's test
// undecided) is done by from_matrix. (The per-element form holds one
// matrix's values in the lanes of a vector, with scalar conversions and lane
// permutes between its steps; here each lane is a matrix, with no permutes
// after the loads.) n a multiple of 4; out may not overlap m.
[[gnu::noinline]] inline void settle_lanes_from_matrix(const Mat3<float>* m, int open, Quat<float>* out) {
  for (int j = 0; open >> j; ++j)
    if (open >> j & 1) out[j] = from_matrix(m[j]);
}
// Four-lane arithmetic, for the long formulas below (lambdas would not
// inherit the target attribute).
__attribute__((target("avx"), always_inline)) inline __m256d mul4(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
__attribute__((target("avx"), always_inline)) inline __m256d add4(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
__attribute__((target("avx"), always_inline)) inline __m256d sub4(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
// |x| <= g lane by lane (false for NaN).
__attribute__((target("avx"), always_inline)) inline __m256d within(__m256d x, __m256d g) {
  return cmp_pd<_CMP_LE_OQ>(_mm256_and_pd(x, _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL))), g);
}
// from_matrix_w's orthonormality gap test lane by lane (a matrix per lane):
// every entry of m^T m - I within gap (false for NaN and Inf) -- the
// columns' squared norms - 1 and column i . column i+1, each sum in
// near_orthonormal_avx2's order.
__attribute__((target("avx"), always_inline)) inline __m256d near_orthonormal4(__m256d m00, __m256d m01, __m256d m02,
                                                                               __m256d m10, __m256d m11, __m256d m12,
                                                                               __m256d m20, __m256d m21, __m256d m22,
                                                                               __m256d gap) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d d0 = sub4(add4(add4(mul4(m00, m00), mul4(m10, m10)), mul4(m20, m20)), one);
  const __m256d d1 = sub4(add4(add4(mul4(m01, m01), mul4(m11, m11)), mul4(m21, m21)), one);
  const __m256d d2 = sub4(add4(add4(mul4(m02, m02), mul4(m12, m12)), mul4(m22, m22)), one);
  const __m256d o0 = add4(add4(mul4(m00, m01), mul4(m10, m11)), mul4(m20, m21));
  const __m256d o1 = add4(add4(mul4(m01, m02), mul4(m11, m12)), mul4(m21, m22));
  const __m256d o2 = add4(add4(mul4(m02, m00), mul4(m12, m10)), mul4(m22, m20));
  return _mm256_and_pd(_mm256_and_pd(_mm256_and_pd(within(d0, gap), within(d1, gap)), within(d2, gap)),
                       _mm256_and_pd(_mm256_and_pd(within(o0, gap), within(o1, gap)), within(o2, gap)));
}
// Shepperd's column as 0/1 weights of K's columns w, x, y, z, lane by lane
// (from_matrix_w's tests on tr, m00, m11, m22).
__attribute__((target("avx"), always_inline)) inline void shepperd_weights4(__m256d m00, __m256d m11, __m256d m22,
                                                                            __m256d tr, __m256d& wt, __m256d& wx,
                                                                            __m256d& wy, __m256d& wz) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d t_max = _mm256_and_pd(_mm256_and_pd(cmp_pd<_CMP_GE_OQ>(tr, m00), cmp_pd<_CMP_GE_OQ>(tr, m11)),
                                      cmp_pd<_CMP_GE_OQ>(tr, m22));
  const __m256d x_max =
      _mm256_andnot_pd(t_max, _mm256_and_pd(cmp_pd<_CMP_GE_OQ>(m00, m11), cmp_pd<_CMP_GE_OQ>(m00, m22)));
  const __m256d y_max = _mm256_andnot_pd(_mm256_or_pd(t_max, x_max), cmp_pd<_CMP_GE_OQ>(m11, m22));
  wt = _mm256_and_pd(t_max, one), wx = _mm256_and_pd(x_max, one), wy = _mm256_and_pd(y_max, one);
  wz = _mm256_andnot_pd(_mm256_or_pd(_mm256_or_pd(t_max, x_max), y_max), one);
}
__attribute__((target("avx2"))) inline void from_matrix_n_avx2(const Mat3<float>* m, Quat<float>* out, std::size_t n,
                                                              std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Mat3<float>) == 9 * sizeof(float), "Mat3<float> must be nine packed floats");
  const float* f = reinterpret_cast<const float*>(m);  // (not &m[0]: m may be null for n = 0)
  float* o = reinterpret_cast<float*>(out);
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d gap = _mm256_set1_pd(fast_orthonormal_gap<double>);
  const __m256d e = _mm256_set1_pd(double(from_matrix_err_eps) * std::numeric_limits<double>::epsilon());
  for (std::size_t i = 0; i < n; i += 4) {
    const float* b = f + 9 * i;
    // Floats 0..3, 4..7 and 5..8 of each matrix (none past its end):
    // (m00 m01 m02 m10), (m11 ...), (m12 m20 m21 m22); of the middle loads
    // only float 4 (m11) is gathered.
    __m128 a0 = _mm_loadu_ps(b), a1 = _mm_loadu_ps(b + 9), a2 = _mm_loadu_ps(b + 18), a3 = _mm_loadu_ps(b + 27);
    __m128 c0 = _mm_loadu_ps(b + 5), c1 = _mm_loadu_ps(b + 14), c2 = _mm_loadu_ps(b + 23), c3 = _mm_loadu_ps(b + 32);
    transpose4(a0, a1, a2, a3);
    transpose4(c0, c1, c2, c3);
    const __m128 b11 = _mm_movelh_ps(_mm_unpacklo_ps(_mm_loadu_ps(b + 4), _mm_loadu_ps(b + 13)),
                                     _mm_unpacklo_ps(_mm_loadu_ps(b + 22), _mm_loadu_ps(b + 31)));
    const __m256d m00 = _mm256_cvtps_pd(a0), m01 = _mm256_cvtps_pd(a1), m02 = _mm256_cvtps_pd(a2),
                  m10 = _mm256_cvtps_pd(a3), m11 = _mm256_cvtps_pd(b11), m12 = _mm256_cvtps_pd(c0),
                  m20 = _mm256_cvtps_pd(c1), m21 = _mm256_cvtps_pd(c2), m22 = _mm256_cvtps_pd(c3);
    const __m256d near = near_orthonormal4(m00, m01, m02, m10, m11, m12, m20, m21, m22, gap);
    const __m256d tr = add4(add4(m00, m11), m22);
    const __m256d kxx = sub4(sub4(add4(one, m00), m11), m22), kyy = sub4(add4(sub4(one, m00), m11), m22),
                  kzz = add4(sub4(sub4(one, m00), m11), m22), kww = add4(one, tr);
    const __m256d kxy = add4(m01, m10), kxz = add4(m02, m20), kyz = add4(m12, m21);
    const __m256d kxw = sub4(m21, m12), kyw = sub4(m02, m20), kzw = sub4(m10, m01);
    // Shepperd's column by 0/1 weights.
    __m256d wt, wx, wy, wz;
    shepperd_weights4(m00, m11, m22, tr, wt, wx, wy, wz);
    __m256d cx = add4(add4(add4(mul4(kxw, wt), mul4(kxx, wx)), mul4(kxy, wy)), mul4(kxz, wz));
    __m256d cy = add4(add4(add4(mul4(kyw, wt), mul4(kxy, wx)), mul4(kyy, wy)), mul4(kyz, wz));
    __m256d cz = add4(add4(add4(mul4(kzw, wt), mul4(kxz, wx)), mul4(kyz, wy)), mul4(kzz, wz));
    __m256d cw = add4(add4(add4(mul4(kww, wt), mul4(kxw, wx)), mul4(kyw, wy)), mul4(kzw, wz));
    for (int it = 0; it < 2; ++it) {
      const __m256d px = add4(add4(add4(mul4(kxx, cx), mul4(kxy, cy)), mul4(kxz, cz)), mul4(kxw, cw));
      const __m256d py = add4(add4(add4(mul4(kxy, cx), mul4(kyy, cy)), mul4(kyz, cz)), mul4(kyw, cw));
      const __m256d pz = add4(add4(add4(mul4(kxz, cx), mul4(kyz, cy)), mul4(kzz, cz)), mul4(kzw, cw));
      const __m256d pw = add4(add4(add4(mul4(kxw, cx), mul4(kyw, cy)), mul4(kzw, cz)), mul4(kww, cw));
      cx = px, cy = py, cz = pz, cw = pw;
    }
    // normalize_w. (Its case c = 0 cannot arise here: the column's own
    // diagonal entry is the largest of K's four, which sum to 4 (trace of
    // K), so c != 0; within the gap K is within O(gap) of 4 q q^T (or of
    // 2I - 4 q q^T for a reflection), so K c and K^2 c stay far from 0; a
    // NaN lane is declined by the gap test already.)
    const __m256d n2 = add4(add4(add4(mul4(cx, cx), mul4(cy, cy)), mul4(cz, cz)), mul4(cw, cw));
    const __m256d r = _mm256_sqrt_pd(n2);
    const __m256d ux = _mm256_div_pd(cx, r), uy = _mm256_div_pd(cy, r), uz = _mm256_div_pd(cz, r),
                  uw = _mm256_div_pd(cw, r);
    __m128 lx = _mm256_cvtpd_ps(sub4(ux, e)), ly = _mm256_cvtpd_ps(sub4(uy, e)), lz = _mm256_cvtpd_ps(sub4(uz, e)),
           lw = _mm256_cvtpd_ps(sub4(uw, e));
    const __m128 same = _mm_and_ps(_mm_and_ps(same_bits_ps(lx, _mm256_cvtpd_ps(add4(ux, e))),
                                              same_bits_ps(ly, _mm256_cvtpd_ps(add4(uy, e)))),
                                   _mm_and_ps(same_bits_ps(lz, _mm256_cvtpd_ps(add4(uz, e))),
                                              same_bits_ps(lw, _mm256_cvtpd_ps(add4(uw, e)))));
    // canonical_sign: times the sign of w, + 0. (w == 0 cannot pass Ziv's
    // test: err = 6 eps_double is far above float's underflow, so w -+ err
    // round to nonzero floats; those lanes, half turns, go to qc::from_matrix,
    // whose kernel decides them normwise.)
    const __m128 sign = _mm_and_ps(lw, _mm_set1_ps(-0.0f));
    const int open = (~_mm_movemask_ps(same) | ~_mm256_movemask_pd(near)) & 0xF;
    lx = _mm_add_ps(_mm_xor_ps(lx, sign), _mm_setzero_ps()), ly = _mm_add_ps(_mm_xor_ps(ly, sign), _mm_setzero_ps());
    lz = _mm_add_ps(_mm_xor_ps(lz, sign), _mm_setzero_ps()), lw = _mm_add_ps(_mm_xor_ps(lw, sign), _mm_setzero_ps());
    transpose4(lx, ly, lz, lw);
    _mm_storeu_ps(o + 4 * i, lx), _mm_storeu_ps(o + 4 * i + 4, ly), _mm_storeu_ps(o + 4 * i + 8, lz),
        _mm_storeu_ps(o + 4 * i + 12, lw);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      settle_lanes_from_matrix(m + i, open, out + i);
    }
  }
}


// Eight lanes in AVX-512 doubles: the AVX kernel's operations, twice as wide
// (the AVX kernel is bound by its instruction count, about 15 per element).
// Taken when the CPU has AVX-512F and AVX2 (the 8-float bitwise compare);
// n a multiple of 8. Same operations in the same order, no FMA: bitwise equal
// to the scalar loop.
// The full-mask conversions through their zero-masked forms: GCC 12's
// unmasked _mm512_cvtps_pd/_mm512_cvtpd_ps pass an "undefined" source that
// -Wmaybe-uninitialized reports (GCC bug 105593); same instructions.
__attribute__((target("avx512f"))) inline __m512d cvt8_pd(__m256 a) { return _mm512_maskz_cvtps_pd(0xFF, a); }
__attribute__((target("avx512f"))) inline __m256 cvt8_ps(__m512d a) { return _mm512_maskz_cvtpd_ps(0xFF, a); }
// Products and sums through the (full-)masked intrinsics: GCC compiles the
// plain _mm512_mul_pd/_mm512_add_pd as vector `*` and `+`, which it contracts
// to FMA under target("avx512f") (-ffp-contract=fast); the kernel must round
// as the scalar loop does (no FMA) to decide the same lanes. (The zero-masked
// forms also avoid GCC 12's maybe-uninitialized report, bug 105593.)
__attribute__((target("avx512f"))) inline __m512d mul8(__m512d a, __m512d b) {
  return _mm512_maskz_mul_pd(0xFF, a, b);
}
__attribute__((target("avx512f"))) inline __m512d add8(__m512d a, __m512d b) {
  return _mm512_maskz_add_pd(0xFF, a, b);
}
__attribute__((target("avx512f"))) inline __m512d sub8(__m512d a, __m512d b) {
  return _mm512_maskz_sub_pd(0xFF, a, b);
}
// a * b + c and a * b - c, rounded once.
__attribute__((target("avx512f"))) inline __m512d fma8(__m512d a, __m512d b, __m512d c) {
  return _mm512_maskz_fmadd_pd(0xFF, a, b, c);
}
__attribute__((target("avx512f"))) inline __m512d fms8(__m512d a, __m512d b, __m512d c) {
  return _mm512_maskz_fmsub_pd(0xFF, a, b, c);
}
// Ziv's test on eight lanes of (tx, ty, tz), each within e of the exact
// value: ox, oy, oz the roundings of t - e; returns the lanes where t + e
// rounds otherwise (open).
__attribute__((target("avx512f,avx2"), always_inline)) inline int ziv8_avx512(__m512d tx, __m512d ty, __m512d tz,
                                                                               __m512d e, __m256& ox, __m256& oy,
                                                                               __m256& oz) {
  ox = cvt8_ps(sub8(tx, e)), oy = cvt8_ps(sub8(ty, e)), oz = cvt8_ps(sub8(tz, e));
  // Bitwise lane compare of the two roundings (no lambda: it would not
  // inherit the target attribute).
  const __m256i ux = _mm256_castps_si256(cvt8_ps(add8(tx, e))), uy = _mm256_castps_si256(cvt8_ps(add8(ty, e))),
                uz = _mm256_castps_si256(cvt8_ps(add8(tz, e)));
  const __m256i all = _mm256_and_si256(_mm256_and_si256(_mm256_cmpeq_epi32(_mm256_castps_si256(ox), ux),
                                                        _mm256_cmpeq_epi32(_mm256_castps_si256(oy), uy)),
                                       _mm256_cmpeq_epi32(_mm256_castps_si256(oz), uz));
  return ~_mm256_movemask_ps(_mm256_castsi256_ps(all)) & 0xFF;
}
// |x| + |y| + |z| in RotationW::apply's order.
__attribute__((target("avx512f,avx2"), always_inline)) inline __m512d l1_8(__m512d x, __m512d y, __m512d z) {
  return add8(add8(_mm512_abs_pd(x), _mm512_abs_pd(y)), _mm512_abs_pd(z));
}
// (fx, fy, fz) times the matrix m (row-major) with RotationW::apply's sums,
// plus `add` (its finiteness term), and Ziv's test with its bound e =
// err_per_l1 |v|_1 (returned too).
__attribute__((target("avx512f,avx2"), always_inline)) inline int apply8_avx512(const __m512d (&m)[9], __m256 fx,
                                                                                 __m256 fy, __m256 fz, __m512d add,
                                                                                 __m256& ox, __m256& oy, __m256& oz,
                                                                                 __m512d& e) {
  const __m512d x = cvt8_pd(fx), y = cvt8_pd(fy), z = cvt8_pd(fz);
  const __m512d tx = add8(add8(add8(mul8(m[0], x), mul8(m[1], y)), mul8(m[2], z)), add);
  const __m512d ty = add8(add8(add8(mul8(m[3], x), mul8(m[4], y)), mul8(m[5], z)), add);
  const __m512d tz = add8(add8(add8(mul8(m[6], x), mul8(m[7], y)), mul8(m[8], z)), add);
  e = mul8(_mm512_set1_pd(RotationW<float>::err_per_l1), l1_8(x, y, z));
  return ziv8_avx512(tx, ty, tz, e, ox, oy, oz);
}
// Elements (fx, fy, fz) rotated by r into (ox, oy, oz); returns the open lanes.
__attribute__((target("avx512f,avx2"), always_inline)) inline int rotate8_avx512(const RotationW<float>& r, __m256 fx,
                                                                                  __m256 fy, __m256 fz, __m256& ox,
                                                                                  __m256& oy, __m256& oz) {
  const __m512d m[9] = {_mm512_set1_pd(r.m00), _mm512_set1_pd(r.m01), _mm512_set1_pd(r.m02),
                        _mm512_set1_pd(r.m10), _mm512_set1_pd(r.m11), _mm512_set1_pd(r.m12),
                        _mm512_set1_pd(r.m20), _mm512_set1_pd(r.m21), _mm512_set1_pd(r.m22)};
  const __m512d s =
      cvt8_pd(_mm256_add_ps(_mm256_add_ps(_mm256_sub_ps(fx, fx), _mm256_sub_ps(fy, fy)), _mm256_sub_ps(fz, fz)));
  __m512d e;
  // A NaN/Inf lane (s NaN) is left to RotationW::apply, whose NaN is the
  // per-element op's (+NaN): here the lane's NaN would be an input NaN's
  // (its sign and payload) or, from Inf - Inf, the CPU's default -NaN, and
  // both of its roundings agree, so Ziv's test would decide it.
  return apply8_avx512(m, fx, fy, fz, s, ox, oy, oz, e) | cmp_pd_mask<_CMP_UNORD_Q>(s, s);
}
__attribute__((target("avx512f,avx2"))) inline void rotate_soa_avx512(const RotationW<float>& r,
                                                                      Vec3SoaConst<float> v, Vec3Soa<float> out,
                                                                      std::size_t n) {
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256 fx = _mm256_loadu_ps(v.x + i), fy = _mm256_loadu_ps(v.y + i), fz = _mm256_loadu_ps(v.z + i);
    __m256 ox, oy, oz;
    const int open = rotate8_avx512(r, fx, fy, fz, ox, oy, oz);
    _mm256_storeu_ps(out.x + i, ox);
    _mm256_storeu_ps(out.y + i, oy);
    _mm256_storeu_ps(out.z + i, oz);
    if (open != 0) [[unlikely]] {
      settle_lanes(r, _mm256_castps256_ps128(fx), _mm256_castps256_ps128(fy), _mm256_castps256_ps128(fz), open & 0xF,
                   out, i);
      settle_lanes(r, _mm256_extractf128_ps(fx, 1), _mm256_extractf128_ps(fy, 1), _mm256_extractf128_ps(fz, 1),
                   open >> 4, out, i + 4);
    }
  }
}
// The low eight floats, and two sets of eight as one register (through the
// zero-masked forms, as cvt8_pd: GCC bug 105593).
__attribute__((target("avx512f"))) inline __m256 lo8(__m512 a) {
  return _mm256_castpd_ps(_mm512_maskz_extractf64x4_pd(0xF, _mm512_castps_pd(a), 0));
}
__attribute__((target("avx512f"))) inline __m512 join8(__m256 lo, __m256 hi) {
  return _mm512_castpd_ps(
      _mm512_maskz_insertf64x4(0xFF, _mm512_castpd256_pd512(_mm256_castps_pd(lo)), _mm256_castps_pd(hi), 1));
}
// Eight Vec3<float> (24 floats: a 64- and a 32-byte load) as x, y, z lanes,
// each component gathered by one two-source permute (vpermt2ps: component c
// of element i is float 3i + c; indices >= 16 pick the second source), and
// back, interleaved by two.
__attribute__((target("avx512f,avx2"), always_inline)) inline void load_aos8(const float* in, __m256& fx, __m256& fy,
                                                                             __m256& fz) {
  const __m512i gx = _mm512_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512i gy = _mm512_setr_epi32(1, 4, 7, 10, 13, 16, 19, 22, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512i gz = _mm512_setr_epi32(2, 5, 8, 11, 14, 17, 20, 23, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512 a = _mm512_loadu_ps(in);
  const __m256 b8 = _mm256_loadu_ps(in + 16);
  const __m512 b = join8(b8, b8);
  fx = lo8(_mm512_permutex2var_ps(a, gx, b)), fy = lo8(_mm512_permutex2var_ps(a, gy, b)),
  fz = lo8(_mm512_permutex2var_ps(a, gz, b));
}
__attribute__((target("avx512f,avx2"), always_inline)) inline void store_aos8(float* o, __m256 ox, __m256 oy,
                                                                              __m256 oz) {
  // Float k of the output is x_i (lane i of xy), y_i (lane 8 + i of xy) or
  // z_i (lane i of the second source, index 16 + i), i = k / 3.
  const __m512i s0 = _mm512_setr_epi32(0, 8, 16, 1, 9, 17, 2, 10, 18, 3, 11, 19, 4, 12, 20, 5);
  const __m512i s1 = _mm512_setr_epi32(13, 21, 6, 14, 22, 7, 15, 23, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512 xy = join8(ox, oy), zz = join8(oz, oz);
  _mm512_storeu_ps(o, _mm512_permutex2var_ps(xy, s0, zz));
  _mm256_storeu_ps(o + 16, lo8(_mm512_permutex2var_ps(xy, s1, zz)));
}
// AoS, eight Vec3<float> at a time. n a multiple of 8; out may be v.
__attribute__((target("avx512f,avx2"))) inline void rotate_aos_avx512(const RotationW<float>& r, const Vec3<float>* v,
                                                                      Vec3<float>* out, std::size_t n) {
  const float* in = reinterpret_cast<const float*>(v);  // (not &v[0].x: v may be null for n = 0)
  float* o = reinterpret_cast<float*>(out);
  __m256 nx, ny, nz;  // block i + 8, loaded ahead (mul_n_avx512): 3.99 -> 3.51 us per 4096
  if (n != 0) load_aos8(in, nx, ny, nz);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256 fx = nx, fy = ny, fz = nz;
    if (i + 8 < n) load_aos8(in + 3 * (i + 8), nx, ny, nz);
    __m256 ox, oy, oz;
    const int open = rotate8_avx512(r, fx, fy, fz, ox, oy, oz);
    store_aos8(o + 3 * i, ox, oy, oz);
    if (open != 0) [[unlikely]] {
      float xs[8], ys[8], zs[8];
      _mm256_storeu_ps(xs, fx), _mm256_storeu_ps(ys, fy), _mm256_storeu_ps(zs, fz);
      settle_lanes_aos(r, xs, ys, zs, open, out + i);
    }
  }
}
// Eight Quat<float> (32 floats, two 64-byte loads) as x, y, z, w lanes, and
// back (float k of a quaternion block is component k % 4 of element k / 4).
__attribute__((target("avx512f,avx2"), always_inline)) inline void load_quat8(const float* in, __m512d (&c)[4]) {
  const __m512 a = _mm512_loadu_ps(in), b = _mm512_loadu_ps(in + 16);
  const __m512i gx = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m512i one = _mm512_set1_epi32(1);
  __m512i g = gx;
#pragma GCC unroll 4
  for (int k = 0; k < 4; ++k, g = _mm512_add_epi32(g, one)) c[k] = cvt8_pd(lo8(_mm512_permutex2var_ps(a, g, b)));
}
__attribute__((target("avx512f,avx2"), always_inline)) inline void store_quat8(float* o, __m256 x, __m256 y, __m256 z,
                                                                               __m256 w) {
  // Output float k: x_i (lane i of xy), y_i (8 + i), z_i (16 + i: lane i of
  // zw), w_i (24 + i), i = k / 4.
  const __m512i lo = _mm512_setr_epi32(0, 8, 16, 24, 1, 9, 17, 25, 2, 10, 18, 26, 3, 11, 19, 27);
  const __m512i hi = _mm512_setr_epi32(4, 12, 20, 28, 5, 13, 21, 29, 6, 14, 22, 30, 7, 15, 23, 31);
  const __m512 xy = join8(x, y), zw = join8(z, w);
  _mm512_storeu_ps(o, _mm512_permutex2var_ps(xy, lo, zw));
  _mm512_storeu_ps(o + 16, _mm512_permutex2var_ps(xy, hi, zw));
}
// rotate(q[i], v[i]) for eight elements at a time, bitwise qc::rotate's
// results in any build. Each lane evaluates
//   R v = v + (2/n) S,  S_x = -D_xx x + P_xy y + P_xz z  (and y, z alike),
// n = |q|^2, D_xx = Y^2 + Z^2, P_xy = XY - ZW, ... (the matrix of
// qc/rotate.hpp as I - (2/n) D + (2/n) P, applied to v before the scaling):
// 29 multiplies and FMAs per lane instead of the 35 of forming RotationW's
// matrix and applying it, the bottleneck (the N x N form cannot share a
// matrix between elements). Error, u = 2^-53: products of floats and D, P
// are exact or rounded once (each |P| <= n/2, D <= n); S carries at most
// gamma_4 n |v|_1, 2/n's computed value 4u relative, so the final
// fma(2/n, S, v) is within 2 (4u + 4u) |v|_1 + u |v|_1 = 17u |v|_1 of the
// exact rotation (|R v| <= |v|_1). Ziv's test then uses E = 3 err_per_l1
// |v|_1 = 96u |v|_1, not the 17u that would suffice: the scalar path's value
// r_s (RotationW::apply's, or rotate_avx2's, which computes it in four lanes
// with the same bound) is within 21u |v|_1 (rotate.hpp), so this kernel's
// r_k is within 38u of it, and [r_s - e_s, r_s + e_s] (e_s = 32u |v|_1, plus
// both endpoint roundings, ~2u) lies inside [r_k - E, r_k + E]: a lane
// decided here is decided by qc::rotate's fast test too, with the same
// (correctly rounded) floats, whatever either's roundings (FMA contraction
// included). No test can see this margin (measured |r_k - r_s| <= 6.4u, the
// kernel's error <= 10.1u by the independent review): it rests on the
// analysis. The cost is more lanes left open: none of 80000 random ones in
// the tests, ~1% of the components of nearly perpendicular vectors (the
// review's count of those the scalar path decides). A lane with a NaN or Inf input, or
// which the test leaves open, is done by qc::rotate (counted in *open_lanes
// if given: the tests check the kernel decides). n a multiple of 8; out may
// be v.
__attribute__((target("avx512f,avx2"))) inline void rotate_nxn_avx512(const Quat<float>* q, const Vec3<float>* v,
                                                                      Vec3<float>* out, std::size_t n,
                                                                      std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Quat<float>) == 4 * sizeof(float), "Quat<float> must be four packed floats");
  const float* qf = reinterpret_cast<const float*>(q);
  const float* in = reinterpret_cast<const float*>(v);  // (not &v[0].x: v may be null for n = 0)
  float* o = reinterpret_cast<float*>(out);
  const __m512d c2 = _mm512_set1_pd(2.0), inf = _mm512_set1_pd(__builtin_inf()), zero = _mm512_setzero_pd();
  const __m512d k = _mm512_set1_pd(3 * RotationW<float>::err_per_l1);
  __m512d nq[4];  // block i + 8, loaded ahead (mul_n_avx512): 5.23 -> 4.60 us per 4096
  __m256 nx, ny, nz;
  if (n != 0) load_quat8(qf, nq), load_aos8(in, nx, ny, nz);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m512d X = nq[0], Y = nq[1], Z = nq[2], W = nq[3];
    const __m256 fx = nx, fy = ny, fz = nz;
    if (i + 8 < n) load_quat8(qf + 4 * (i + 8), nq), load_aos8(in + 3 * (i + 8), nx, ny, nz);
    const __m512d yy = mul8(Y, Y), zz = mul8(Z, Z), xw = mul8(X, W), yw = mul8(Y, W), zw = mul8(Z, W);
    const __m512d dxx = fma8(Y, Y, zz), dyy = fma8(X, X, zz), dzz = fma8(X, X, yy);
    const __m512d n2 = fma8(W, W, fma8(Z, Z, dzz));
    // A quaternion with NaN or Inf has n2 NaN or Inf (float squares cannot
    // overflow double): qc::rotate does that lane. q = 0 is computed here
    // with s = 0, so t = v, as the scalar path's identity matrix gives.
    const int bad_q = cmp_pd_mask<_CMP_NLT_UQ>(n2, inf);
    const __m512d s = _mm512_maskz_div_pd(cmp_pd_mask<_CMP_NEQ_UQ>(n2, zero), c2, n2);
    const __m512d pxy = fms8(X, Y, zw), pxz = fma8(X, Z, yw), pyx = fma8(X, Y, zw), pyz = fms8(Y, Z, xw),
                  pzx = fms8(X, Z, yw), pzy = fma8(Y, Z, xw);
    __m256 ox, oy, oz;
    const __m512d x = cvt8_pd(fx), y = cvt8_pd(fy), z = cvt8_pd(fz);
    const __m512d sx = fma8(pxz, z, fms8(pxy, y, mul8(dxx, x)));
    const __m512d sy = fma8(pyz, z, fms8(pyx, x, mul8(dyy, y)));
    const __m512d sz = fma8(pzy, y, fms8(pzx, x, mul8(dzz, z)));
    // No -0 can come out (RotationW::apply's + 0 turns -0 into +0): with
    // x = -0 the term -D_xx x is +0 or the sum nonzero, so S_x is +0 or
    // nonzero, and so is s S_x + x (s S_x is exact-nonzero or +0; s = 0 only
    // for q = 0, where S_x = +0). A v with NaN or Inf (E is then NaN or Inf)
    // goes to qc::rotate.
    const __m512d tx = fma8(s, sx, x), ty = fma8(s, sy, y), tz = fma8(s, sz, z);
    const __m512d e = mul8(k, l1_8(x, y, z));
    const int ziv_open = ziv8_avx512(tx, ty, tz, e, ox, oy, oz);
    const int bad_v = cmp_pd_mask<_CMP_NLT_UQ>(e, inf);
    const int open = (ziv_open | bad_q | bad_v) & 0xFF;
    store_aos8(o + 3 * i, ox, oy, oz);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      float xs[8], ys[8], zs[8];  // v's lanes: out may be v
      _mm256_storeu_ps(xs, fx), _mm256_storeu_ps(ys, fy), _mm256_storeu_ps(zs, fz);
      settle_lanes_nxn(q + i, xs, ys, zs, open, out + i);
    }
  }
}
// mul(p[i], q[i]) for eight elements at a time: lane for lane mul_avx2's
// arithmetic (qc/simd.hpp; component c of p q is pw q_c +- px . +- py . +- pz .
// summed in that order, the first product exact, each FMA rounding once),
// its bound e = 8u S (S the same sums of |p| and |q|; 2^-50 S is exact, so
// r -+ e rounds alike fused or not) and its Ziv test, so decided lanes are
// qc::mul's results bit for bit on a CPU where qc::mul runs mul_avx2 (the
// caller checks use_fma_kernels()). A lane with a non-finite product or left
// open is done by qc::mul. n a multiple of 8; out may be p or q.
// (Bound by its conversions and lane permutes -- 16 conversions and ~20
// permutes or extracts per 8 elements -- not by the arithmetic: a cheaper
// bound, one per lane, measured no faster.)
__attribute__((target("avx512f"))) inline __m512d fnma8(__m512d a, __m512d b, __m512d c) {
  return _mm512_maskz_fnmadd_pd(0xFF, a, b, c);
}
template <class T>
[[gnu::noinline]] inline void settle_lanes_mul(const Quat<T>* p, const Quat<T>* q, int open, Quat<T>* out) {
  for (int j = 0; open >> j; ++j)
    if (open >> j & 1) out[j] = mul(p[j], q[j]);
}
__attribute__((target("avx512f,avx2"))) inline void mul_n_avx512(const Quat<float>* p, const Quat<float>* q,
                                                                 Quat<float>* out, std::size_t n,
                                                                 std::size_t* open_lanes = nullptr) {
  const float* pf = reinterpret_cast<const float*>(p);
  const float* qf = reinterpret_cast<const float*>(q);
  float* o = reinterpret_cast<float*>(out);
  const __m512d k = _mm512_set1_pd(0x1p-50), inf = _mm512_set1_pd(__builtin_inf());  // 8u
  // Block i + 8 is loaded and converted before block i's arithmetic (blocks
  // are disjoint, so out may still be p or q): 6.80 -> 5.32 us per 4096.
  __m512d na[4], nb[4];
  if (n != 0) load_quat8(pf, na), load_quat8(qf, nb);
  for (std::size_t i = 0; i < n; i += 8) {
    // p's and q's x, y, z, w lanes
    const __m512d a[4] = {na[0], na[1], na[2], na[3]}, b[4] = {nb[0], nb[1], nb[2], nb[3]};
    if (i + 8 < n) load_quat8(pf + 4 * (i + 8), na), load_quat8(qf + 4 * (i + 8), nb);
    const __m512d px = a[0], py = a[1], pz = a[2], pw = a[3], qx = b[0], qy = b[1], qz = b[2], qw = b[3];
    const __m512d r[4] = {fnma8(pz, qy, fma8(py, qz, fma8(px, qw, mul8(pw, qx)))),
                          fma8(pz, qx, fma8(py, qw, fnma8(px, qz, mul8(pw, qy)))),
                          fma8(pz, qw, fnma8(py, qx, fma8(px, qy, mul8(pw, qz)))),
                          fnma8(pz, qz, fnma8(py, qy, fnma8(px, qx, mul8(pw, qw))))};
    const __m512d apx = _mm512_abs_pd(px), apy = _mm512_abs_pd(py), apz = _mm512_abs_pd(pz), apw = _mm512_abs_pd(pw),
                  aqx = _mm512_abs_pd(qx), aqy = _mm512_abs_pd(qy), aqz = _mm512_abs_pd(qz), aqw = _mm512_abs_pd(qw);
    const __m512d S[4] = {fma8(apz, aqy, fma8(apy, aqz, fma8(apx, aqw, mul8(apw, aqx)))),
                          fma8(apz, aqx, fma8(apy, aqw, fma8(apx, aqz, mul8(apw, aqy)))),
                          fma8(apz, aqw, fma8(apy, aqx, fma8(apx, aqy, mul8(apw, aqz)))),
                          fma8(apz, aqz, fma8(apy, aqy, fma8(apx, aqx, mul8(apw, aqw))))};
    __m256 down[4];
    __m256i same = _mm256_set1_epi32(-1);
    int bad = 0;
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
      bad |= cmp_pd_mask<_CMP_NLT_UQ>(_mm512_abs_pd(r[c]), inf);
      const __m512d e = mul8(k, S[c]);
      down[c] = cvt8_ps(sub8(r[c], e));
      same = _mm256_and_si256(same, _mm256_cmpeq_epi32(_mm256_castps_si256(down[c]),
                                                       _mm256_castps_si256(cvt8_ps(add8(r[c], e)))));
    }
    const int open = (~_mm256_movemask_ps(_mm256_castsi256_ps(same)) | bad) & 0xFF;
    Quat<float> ps[8], qs[8];  // the inputs of open lanes, before out (which may be p or q) is written
    if (open != 0) [[unlikely]]
      std::memcpy(ps, p + i, sizeof ps), std::memcpy(qs, q + i, sizeof qs);
    store_quat8(o + 4 * i, down[0], down[1], down[2], down[3]);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      settle_lanes_mul(ps, qs, open, out + i);
    }
  }
}
// mul_n_avx512 in four AVX2 lanes, for CPUs without AVX-512: lane for lane
// the same operations -- where it has fnmadd(a, b, c) this has the same,
// and mul_avx2 has fmadd(a, -b, c): one rounding of the same exact value
// -- the same bound and Ziv test, so decided lanes are qc::mul's bit for
// bit (tests/src/test_batch.cpp runs both widths). n a multiple of 4; out
// may be p or q.
__attribute__((target("avx2,fma"))) inline void mul_n_avx2(const Quat<float>* p, const Quat<float>* q,
                                                           Quat<float>* out, std::size_t n,
                                                           std::size_t* open_lanes = nullptr) {
  const float* pf = reinterpret_cast<const float*>(p);
  const float* qf = reinterpret_cast<const float*>(q);
  float* o = reinterpret_cast<float*>(out);
  const __m256d k = _mm256_set1_pd(0x1p-50), inf = _mm256_set1_pd(__builtin_inf());  // 8u
  const __m256d mag = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  // Block i + 4 loaded ahead, as mul_n_avx512.
  __m128 na[4], nb[4];
  if (n != 0) load_quat4(pf, na), load_quat4(qf, nb);
  for (std::size_t i = 0; i < n; i += 4) {
    const __m128 a0 = na[0], a1 = na[1], a2 = na[2], a3 = na[3], b0 = nb[0], b1 = nb[1], b2 = nb[2], b3 = nb[3];
    if (i + 4 < n) load_quat4(pf + 4 * (i + 4), na), load_quat4(qf + 4 * (i + 4), nb);
    const __m256d px = _mm256_cvtps_pd(a0), py = _mm256_cvtps_pd(a1), pz = _mm256_cvtps_pd(a2),
                  pw = _mm256_cvtps_pd(a3), qx = _mm256_cvtps_pd(b0), qy = _mm256_cvtps_pd(b1),
                  qz = _mm256_cvtps_pd(b2), qw = _mm256_cvtps_pd(b3);
    const __m256d r[4] = {
        _mm256_fnmadd_pd(pz, qy, _mm256_fmadd_pd(py, qz, _mm256_fmadd_pd(px, qw, _mm256_mul_pd(pw, qx)))),
        _mm256_fmadd_pd(pz, qx, _mm256_fmadd_pd(py, qw, _mm256_fnmadd_pd(px, qz, _mm256_mul_pd(pw, qy)))),
        _mm256_fmadd_pd(pz, qw, _mm256_fnmadd_pd(py, qx, _mm256_fmadd_pd(px, qy, _mm256_mul_pd(pw, qz)))),
        _mm256_fnmadd_pd(pz, qz, _mm256_fnmadd_pd(py, qy, _mm256_fnmadd_pd(px, qx, _mm256_mul_pd(pw, qw))))};
    const __m256d apx = _mm256_and_pd(px, mag), apy = _mm256_and_pd(py, mag), apz = _mm256_and_pd(pz, mag),
                  apw = _mm256_and_pd(pw, mag), aqx = _mm256_and_pd(qx, mag), aqy = _mm256_and_pd(qy, mag),
                  aqz = _mm256_and_pd(qz, mag), aqw = _mm256_and_pd(qw, mag);
    const __m256d S[4] = {
        _mm256_fmadd_pd(apz, aqy, _mm256_fmadd_pd(apy, aqz, _mm256_fmadd_pd(apx, aqw, _mm256_mul_pd(apw, aqx)))),
        _mm256_fmadd_pd(apz, aqx, _mm256_fmadd_pd(apy, aqw, _mm256_fmadd_pd(apx, aqz, _mm256_mul_pd(apw, aqy)))),
        _mm256_fmadd_pd(apz, aqw, _mm256_fmadd_pd(apy, aqx, _mm256_fmadd_pd(apx, aqy, _mm256_mul_pd(apw, aqz)))),
        _mm256_fmadd_pd(apz, aqz, _mm256_fmadd_pd(apy, aqy, _mm256_fmadd_pd(apx, aqx, _mm256_mul_pd(apw, aqw))))};
    __m128 down[4];
    __m128i same = _mm_set1_epi32(-1);
    int bad = 0;
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
      bad |= _mm256_movemask_pd(cmp_pd<_CMP_NLT_UQ>(_mm256_and_pd(r[c], mag), inf));
      const __m256d e = _mm256_mul_pd(k, S[c]);
      down[c] = _mm256_cvtpd_ps(_mm256_sub_pd(r[c], e));
      same = _mm_and_si128(same, _mm_cmpeq_epi32(_mm_castps_si128(down[c]),
                                                 _mm_castps_si128(_mm256_cvtpd_ps(_mm256_add_pd(r[c], e)))));
    }
    const int open = (~_mm_movemask_ps(_mm_castsi128_ps(same)) | bad) & 0xF;
    Quat<float> ps[4], qs[4];  // the inputs of open lanes, before out (which may be p or q) is written
    if (open != 0) [[unlikely]]
      std::memcpy(ps, p + i, sizeof ps), std::memcpy(qs, q + i, sizeof qs);
    transpose4(down[0], down[1], down[2], down[3]);  // back to one quaternion per register
    _mm_storeu_ps(o + 4 * i, down[0]), _mm_storeu_ps(o + 4 * i + 4, down[1]);
    _mm_storeu_ps(o + 4 * i + 8, down[2]), _mm_storeu_ps(o + 4 * i + 12, down[3]);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      settle_lanes_mul(ps, qs, open, out + i);
    }
  }
}
// TwoSum on eight lanes (the N x N and mul_n kernels' sums).
__attribute__((target("avx512f"))) inline void two_sum8(__m512d a, __m512d b, __m512d& s, __m512d& e) {
  s = add8(a, b);
  const __m512d v = sub8(s, a);
  e = add8(sub8(a, sub8(s, v)), sub8(b, v));
}
// N TwoSums, their operations interleaved (as apply_dd8's stages). s must not be
// a: s[i] is written before a[i] is read again.
template <int N>
__attribute__((target("avx512f"), always_inline)) inline void two_sum8n(const __m512d (&a)[N], const __m512d (&b)[N],
                                                                        __m512d (&s)[N], __m512d (&e)[N]) {
  __m512d v[N], w[N];
#pragma GCC unroll 4
  for (int i = 0; i < N; ++i) s[i] = add8(a[i], b[i]);
#pragma GCC unroll 4
  for (int i = 0; i < N; ++i) v[i] = sub8(s[i], a[i]);
#pragma GCC unroll 4
  for (int i = 0; i < N; ++i) w[i] = sub8(s[i], v[i]);
#pragma GCC unroll 4
  for (int i = 0; i < N; ++i) e[i] = add8(sub8(a[i], w[i]), sub8(b[i], v[i]));
}
[[gnu::noinline]] inline void settle_lanes_dd(const Rotation<double>& r, const double* xs, const double* ys,
                                              const double* zs, int open, Vec3<double>* out) {
  for (int j = 0; open >> j; ++j)
    if (open >> j & 1) out[j] = r.apply(xs[j], ys[j], zs[j]);
}
// qc<double> rotate_batch(q, v): apply_dd (qc/fma.hpp) for eight vectors at
// a time, lane for lane its operations in its order -- per component its
// error-free extraction against sigma (three products rounded into sigma
// by FMA, the exact remainders and the low matrix's products summed in
// double, the high parts' exact sum), then its range test on |v|_1 and its
// Ziv test with err = 2^-98 |v|_1 (exact: a power of two times l1 >=
// 2^-900) -- so decided lanes are apply_dd's results bit for bit; the rest
// (a declined range, an undecided component, NaN/Inf) go to
// Rotation::apply, element by element. (apply_dd puts the three components
// in the lanes of one vector; here each lane is an element.) sigma is
// extraction_sigma per lane, by the same bits: the exponent fields' integer
// maximum (no compare of doubles: a quiet NaN lane raises nothing) plus 2,
// and a quiet NaN where a component is 2^1000 or more (Inf and NaN
// included), so that a lane apply_dd declines computes NaNs, quietly: plus
// 2 would make sigma Inf for a component in [2^1022, 2^1023) and
// fma(hi, v, sigma) - sigma Inf - Inf (FE_INVALID, the review of e86baf3).
// |v|_1 sums the absolute values clamped to 2^1000 (integer min, as
// abs_clamped), the same sum where apply_dd accepts, and one that cannot
// overflow where it does not (two components near DBL_MAX beside a NaN
// raised FE_OVERFLOW before). The loops compute sigma with block i + 8's
// loads, a block ahead: taken in apply_dd8 it put four integer operations
// at the head of every chain, and SoA ran 4.53 us per 4096 (the kernel
// before, a compensated dot product with TwoSums, 4.15); ahead, 3.38 (3.60
// with the clamp and the NaN).
__attribute__((target("avx512f,avx2"), always_inline)) inline __m512d sigma8(__m512d x, __m512d y, __m512d z) {
  const __m512i em = _mm512_set1_epi64(0x7FF0000000000000);
  const __m512i ex = _mm512_and_si512(_mm512_castpd_si512(x), em), ey = _mm512_and_si512(_mm512_castpd_si512(y), em),
                ez = _mm512_and_si512(_mm512_castpd_si512(z), em);
  const __m512i f = _mm512_maskz_max_epu64(0xFF, _mm512_maskz_max_epu64(0xFF, ex, ey), ez);
  return _mm512_castsi512_pd(_mm512_mask_blend_epi64(
      _mm512_cmp_epu64_mask(f, _mm512_set1_epi64(0x7E70000000000000), _MM_CMPINT_NLT),
      _mm512_add_epi64(f, _mm512_set1_epi64(std::int64_t(2) << 52)), _mm512_set1_epi64(0x7FF8000000000000)));
}
// Eight elements (x, y, z lanes) into (ox, oy, oz); returns the open lanes.
__attribute__((target("avx512f,avx2"), always_inline)) inline int apply_dd8(const RotationDD& r, __m512d x, __m512d y,
                                                                             __m512d z, __m512d sg, __m512d& ox,
                                                                             __m512d& oy, __m512d& oz) {
  const __m512d v[3] = {x, y, z};
  const __m512i abs = _mm512_set1_epi64(INT64_MAX), lim = _mm512_set1_epi64(0x7E70000000000000);
  __m512d a[3];
#pragma GCC unroll 3
  for (int j = 0; j < 3; ++j)
    a[j] = _mm512_castsi512_pd(_mm512_maskz_min_epu64(0xFF, _mm512_and_si512(_mm512_castpd_si512(v[j]), abs), lim));
  const __m512d l1 = add8(add8(a[0], a[1]), a[2]);
  int ok = cmp_pd_mask<_CMP_GE_OQ>(l1, _mm512_set1_pd(0x1p-900)) &
           cmp_pd_mask<_CMP_LT_OQ>(l1, _mm512_set1_pd(0x1p1000));
  const __m512d k98 = _mm512_set1_pd(0x1p-98);
  // Stage by stage over the three components, each stage's operations
  // independent of one another: GCC keeps x86 code near source order (no
  // scheduling before register allocation at -O2), and written component by
  // component the chains reach Zen 5's schedulers one after another.
  // rotate_batch AoS 5.74 -> 5.32 us per 4096 (with rotate_aos_dd8's loads
  // one block ahead, 5.07).
  __m512d h[3][3], c[3][3], s[3], t[3], lo[3], up[3], o[3];
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i)
#pragma GCC unroll 3
    for (int j = 0; j < 3; ++j) h[i][j] = fma8(_mm512_set1_pd(r.hi[j][i]), v[j], sg);
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i)
#pragma GCC unroll 3
    for (int j = 0; j < 3; ++j) h[i][j] = sub8(h[i][j], sg);
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i)
#pragma GCC unroll 3
    for (int j = 0; j < 3; ++j)
      c[i][j] = fma8(_mm512_set1_pd(r.lo[j][i]), v[j], fms8(_mm512_set1_pd(r.hi[j][i]), v[j], h[i][j]));
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i) s[i] = add8(h[i][0], h[i][1]), t[i] = add8(c[i][0], c[i][1]);
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i) s[i] = add8(s[i], h[i][2]), t[i] = add8(t[i], c[i][2]);
  // t -+ err as FMAs of err = 2^-98 l1: the product is exact (l1 >= 2^-900
  // where the lane can be decided), so each rounds as t -+ err does, and
  // two adds per component leave the add units: SoA 4.54 -> 4.18 us per
  // 4096 (AoS 5.10 -> 5.06; N x N, the same for its Ziv test, 12.45 -> 12.26).
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i)
    lo[i] = _mm512_maskz_fnmadd_pd(0xFF, k98, l1, t[i]), up[i] = fma8(k98, l1, t[i]);
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i) o[i] = add8(s[i], lo[i]), up[i] = add8(s[i], up[i]);
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i)
    ok &= _mm512_cmp_epi64_mask(_mm512_castpd_si512(o[i]), _mm512_castpd_si512(up[i]), _MM_CMPINT_EQ);
  ox = o[0], oy = o[1], oz = o[2];
  return ~ok & 0xFF;
}
// SoA; n a multiple of 8; out may be v.
__attribute__((target("avx512f,avx2"))) inline void rotate_soa_dd8(const Rotation<double>& r, const RotationDD& m,
                                                                   Vec3SoaConst<double> v, Vec3Soa<double> out,
                                                                   std::size_t n) {
  __m512d nx, ny, nz, ns;
  if (n != 0)
    nx = _mm512_loadu_pd(v.x), ny = _mm512_loadu_pd(v.y), nz = _mm512_loadu_pd(v.z), ns = sigma8(nx, ny, nz);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m512d x = nx, y = ny, z = nz, sg = ns;
    if (i + 8 < n)
      nx = _mm512_loadu_pd(v.x + i + 8), ny = _mm512_loadu_pd(v.y + i + 8), nz = _mm512_loadu_pd(v.z + i + 8),
      ns = sigma8(nx, ny, nz);
    __m512d ox, oy, oz;
    const int open = apply_dd8(m, x, y, z, sg, ox, oy, oz);
    _mm512_storeu_pd(out.x + i, ox), _mm512_storeu_pd(out.y + i, oy), _mm512_storeu_pd(out.z + i, oz);
    if (open != 0) [[unlikely]] {
      double xs[8], ys[8], zs[8];
      _mm512_storeu_pd(xs, x), _mm512_storeu_pd(ys, y), _mm512_storeu_pd(zs, z);
      Vec3<double> o8[8];
      settle_lanes_dd(r, xs, ys, zs, open, o8);
      for (int j = 0; j < 8; ++j)
        if (open >> j & 1) out.x[i + j] = o8[j].x, out.y[i + j] = o8[j].y, out.z[i + j] = o8[j].z;
    }
  }
}
// AoS: eight Vec3<double> (24 doubles, three 64-byte loads) as x, y, z lanes
// and back. Component c of element i is double 3i + c, in register
// (3i + c) / 8 at lane (3i + c) mod 8; for each c those eight lanes are
// distinct (3 is odd), so two blends gather a component's eight values
// into one register, lane (3i + c) mod 8 holding element i's, and one
// permute puts them in element order (and back: 3 is its own inverse mod
// 8). Three permutes and six blends each way, where six two-source and
// masked permutes were: rotate_batch AoS 6.07-6.22 -> 5.78-6.05 us per
// 4096 (standalone loop, min of 15, two runs each; SoA 4.6-4.9). What is
// left is not the shuffles' count: loads and stores with no transposition
// at all (wrong results, timing only) ran 4.70, and one with four
// rotations (valignq) instead of these permutes 5.54-5.66. (The
// zero-masked permute: GCC 12's unmasked form warns, as cvt8_pd.)
__attribute__((target("avx512f,avx2"), always_inline)) inline void load_vec8_d(const double* in, __m512d& x, __m512d& y,
                                                                               __m512d& z) {
  const __m512d a = _mm512_loadu_pd(in), b = _mm512_loadu_pd(in + 8), c = _mm512_loadu_pd(in + 16);
  // x at a's lanes 0 3 6, b's 1 4 7, c's 2 5; y at a's 1 4 7, b's 2 5, c's
  // 0 3 6; z at a's 2 5, b's 0 3 6, c's 1 4 7.
  const __m512d tx = _mm512_mask_blend_pd(0x24, _mm512_mask_blend_pd(0x92, a, b), c),
                ty = _mm512_mask_blend_pd(0x49, _mm512_mask_blend_pd(0x24, a, b), c),
                tz = _mm512_mask_blend_pd(0x92, _mm512_mask_blend_pd(0x49, a, b), c);
  x = _mm512_maskz_permutexvar_pd(0xFF, _mm512_setr_epi64(0, 3, 6, 1, 4, 7, 2, 5), tx);  // lane (3i) mod 8
  y = _mm512_maskz_permutexvar_pd(0xFF, _mm512_setr_epi64(1, 4, 7, 2, 5, 0, 3, 6), ty);  // (3i + 1) mod 8
  z = _mm512_maskz_permutexvar_pd(0xFF, _mm512_setr_epi64(2, 5, 0, 3, 6, 1, 4, 7), tz);  // (3i + 2) mod 8
}
__attribute__((target("avx512f,avx2"), always_inline)) inline void store_vec8_d(double* o, __m512d ox, __m512d oy,
                                                                                __m512d oz) {
  // Element i's components to lanes (3i + c) mod 8 (i = 3 (lane - c) mod 8),
  // then each block blends the lanes its elements hold: block 0 is
  // x0 y0 z0 x1 y1 z1 x2 y2, block 1 z2 x3 y3 z3 x4 y4 z4 x5, block 2
  // y5 z5 x6 y6 z6 x7 y7 z7.
  const __m512d tx = _mm512_maskz_permutexvar_pd(0xFF, _mm512_setr_epi64(0, 3, 6, 1, 4, 7, 2, 5), ox),
                ty = _mm512_maskz_permutexvar_pd(0xFF, _mm512_setr_epi64(5, 0, 3, 6, 1, 4, 7, 2), oy),
                tz = _mm512_maskz_permutexvar_pd(0xFF, _mm512_setr_epi64(2, 5, 0, 3, 6, 1, 4, 7), oz);
  _mm512_storeu_pd(o, _mm512_mask_blend_pd(0x24, _mm512_mask_blend_pd(0x92, tx, ty), tz));
  _mm512_storeu_pd(o + 8, _mm512_mask_blend_pd(0x49, _mm512_mask_blend_pd(0x24, tx, ty), tz));
  _mm512_storeu_pd(o + 16, _mm512_mask_blend_pd(0x92, _mm512_mask_blend_pd(0x49, tx, ty), tz));
}
__attribute__((target("avx512f,avx2"))) inline void rotate_aos_dd8(const Rotation<double>& r, const RotationDD& m,
                                                                   const Vec3<double>* v, Vec3<double>* out,
                                                                   std::size_t n, std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Vec3<double>) == 3 * sizeof(double), "Vec3<double> must be three packed doubles");
  const double* in = reinterpret_cast<const double*>(v);  // (not &v[0].x: v may be null for n = 0)
  double* o = reinterpret_cast<double*>(out);
  // Block i + 8 is loaded and transposed before block i's arithmetic, which
  // then need not wait for its permutes (blocks are disjoint, so out may
  // still be v): 5.32 -> 5.07 us per 4096.
  __m512d nx, ny, nz, ns;
  if (n != 0) load_vec8_d(in, nx, ny, nz), ns = sigma8(nx, ny, nz);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m512d x = nx, y = ny, z = nz, sg = ns;
    if (i + 8 < n) load_vec8_d(in + 3 * (i + 8), nx, ny, nz), ns = sigma8(nx, ny, nz);
    __m512d ox, oy, oz;
    const int open = apply_dd8(m, x, y, z, sg, ox, oy, oz);
    store_vec8_d(o + 3 * i, ox, oy, oz);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      double xs[8], ys[8], zs[8];  // v's lanes: out may be v
      _mm512_storeu_pd(xs, x), _mm512_storeu_pd(ys, y), _mm512_storeu_pd(zs, z);
      settle_lanes_dd(r, xs, ys, zs, open, out + i);
    }
  }
}
// qc<double> rotate_batch(q[], v[]): rotate_fma (qc/simd_rotation.hpp) on
// eight elements at a time, lane for lane its operations in its order (its
// range tests, |q|^2 and 2/|q|^2, the cross products t = u x v and
// w t + u x t with their TwoSums, the product by s, v + s g, none of them
// renormalised, the Ziv test with err = 2^-97 |v|_1), through the unfused
// mul8/add8 where the scalar form's products feed its FMAs (which keeps
// compilers from contracting them there): decided lanes are rotate_fma's
// results; the rest (a declined range, an undecided component, NaN/Inf) go
// to qc::rotate element by element. Every decided lane is correctly rounded,
// as qc::rotate's double-double forms are, so the batch is qc::rotate's
// results bit for bit (tests/src/test_batch.cpp).
__attribute__((target("avx512f,avx2"), always_inline)) inline void two_prod8(__m512d a, __m512d b, __m512d& p,
                                                                             __m512d& e) {
  p = mul8(a, b), e = fms8(a, b, p);
}
// -a, sign bit flipped (zeros included; AVX-512F has no floating-point xor).
__attribute__((target("avx512f"), always_inline)) inline __m512d neg8(__m512d a) {
  return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(INT64_MIN)));
}
// Eight quaternions (32 doubles, four loads of two) as x, y, z, w lanes.
__attribute__((target("avx512f,avx2"), always_inline)) inline void load_quat8_d(const double* in, __m512d (&c)[4]) {
  const __m512d a = _mm512_loadu_pd(in), b = _mm512_loadu_pd(in + 8), d = _mm512_loadu_pd(in + 16),
                e = _mm512_loadu_pd(in + 24);
  const __m512i xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13), zw = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
  const __m512i lo = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11), hi = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  // (x0..x3 | y0..y3), (z0..z3 | w0..w3) of elements 0-3, the same of 4-7.
  const __m512d t0 = _mm512_permutex2var_pd(a, xy, b), t1 = _mm512_permutex2var_pd(a, zw, b),
                t2 = _mm512_permutex2var_pd(d, xy, e), t3 = _mm512_permutex2var_pd(d, zw, e);
  c[0] = _mm512_permutex2var_pd(t0, lo, t2), c[1] = _mm512_permutex2var_pd(t0, hi, t2);
  c[2] = _mm512_permutex2var_pd(t1, lo, t3), c[3] = _mm512_permutex2var_pd(t1, hi, t3);
}
// Lanes whose q has a component of 2^201 or more or none of 2^-202 or more
// (a zero q included), or whose v has one of 2^591 or more (NaN and Inf
// included: exponent fields compared as integers, no flag), which
// rotate_fma's ranges decline (2^-400 <= |q|^2 <= 2^400, |v|_1 <= 2^590):
// a block holding one goes to qc::rotate element by element, so that no
// kernel arithmetic meets a value whose products or sums overflow, a
// division 2/|q|^2 that overflows or divides by zero (the review of
// 8f4a980: a zero q raised FE_DIVBYZERO and FE_INVALID), or a NaN beside
// them (a quiet NaN element raises no flag).
__attribute__((target("avx512f,avx2"), always_inline)) inline __mmask8 nxn_beyond_range8(const __m512d (&c)[4],
                                                                                        const __m512d (&vv)[3]) {
  const __m512i em = _mm512_set1_epi64(0x7FF0000000000000);
  __m512i f[7];
#pragma GCC unroll 4
  for (int k = 0; k < 4; ++k) f[k] = _mm512_and_si512(_mm512_castpd_si512(c[k]), em);
#pragma GCC unroll 3
  for (int k = 0; k < 3; ++k) f[4 + k] = _mm512_and_si512(_mm512_castpd_si512(vv[k]), em);
  const __m512i fq = _mm512_maskz_max_epu64(0xFF, _mm512_maskz_max_epu64(0xFF, f[0], f[1]),
                                            _mm512_maskz_max_epu64(0xFF, f[2], f[3]));
  const __m512i fv = _mm512_maskz_max_epu64(0xFF, _mm512_maskz_max_epu64(0xFF, f[4], f[5]), f[6]);
  return _mm512_cmp_epu64_mask(fq, _mm512_set1_epi64(0x4C80000000000000), _MM_CMPINT_NLT) |
         _mm512_cmp_epu64_mask(fq, _mm512_set1_epi64(0x3350000000000000), _MM_CMPINT_LT) |
         _mm512_cmp_epu64_mask(fv, _mm512_set1_epi64(0x64E0000000000000), _MM_CMPINT_NLT);
}
[[gnu::noinline]] inline void settle_lanes_nxn_d(const Quat<double>* q, const double* xs, const double* ys,
                                                 const double* zs, int open, Vec3<double>* out) {
  for (int j = 0; open >> j; ++j)
    if (open >> j & 1) out[j] = rotate(q[j], Vec3<double>{xs[j], ys[j], zs[j]});
}
__attribute__((target("avx512f,avx2"))) inline void rotate_nxn_dd8(const Quat<double>* q, const Vec3<double>* v,
                                                                   Vec3<double>* out, std::size_t n,
                                                                   std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Quat<double>) == 4 * sizeof(double), "Quat<double> must be four packed doubles");
  const double* in = reinterpret_cast<const double*>(v);
  const double* qin = reinterpret_cast<const double*>(q);
  double* o = reinterpret_cast<double*>(out);
  const __m512d two = _mm512_set1_pd(2.0);
  // Stage by stage over the components, and block i + 8 loaded ahead, as
  // apply_dd8 and rotate_aos_dd8: 21.0 -> 19.7 us per 4096.
  __m512d nc[4], nv[3];
  if (n != 0) load_quat8_d(qin, nc), load_vec8_d(in, nv[0], nv[1], nv[2]);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m512d c[4] = {nc[0], nc[1], nc[2], nc[3]}, vv[3] = {nv[0], nv[1], nv[2]};
    if (i + 8 < n) load_quat8_d(qin + 4 * (i + 8), nc), load_vec8_d(in + 3 * (i + 8), nv[0], nv[1], nv[2]);
    if (nxn_beyond_range8(c, vv) != 0) [[unlikely]] {
      double xs[8], ys[8], zs[8];  // v's lanes: out may be v
      _mm512_storeu_pd(xs, vv[0]), _mm512_storeu_pd(ys, vv[1]), _mm512_storeu_pd(zs, vv[2]);
      if (open_lanes) *open_lanes += 8;
      settle_lanes_nxn_d(q + i, xs, ys, zs, 0xFF, out + i);
      continue;
    }
    const __m512d l1 = add8(add8(_mm512_abs_pd(vv[0]), _mm512_abs_pd(vv[1])), _mm512_abs_pd(vv[2]));
    int ok = cmp_pd_mask<_CMP_GE_OQ>(l1, _mm512_set1_pd(0x1p-500)) &
             cmp_pd_mask<_CMP_LE_OQ>(l1, _mm512_set1_pd(0x1p590));
    // |q|^2 = nh + nl: (w^2 + x^2) + (y^2 + z^2) by TwoSums, nl their errors;
    // then 2/|q|^2 = sh + sl (q1 and the remainder's quotient q2).
    __m512d sh, sl;
    {
      __m512d p[4], e[4], h[2], l[2], nh, se;
#pragma GCC unroll 4
      for (int k = 0; k < 4; ++k) p[k] = mul8(c[k], c[k]);
#pragma GCC unroll 4
      for (int k = 0; k < 4; ++k) e[k] = fms8(c[k], c[k], p[k]);
      two_sum8n<2>({p[3], p[1]}, {p[0], p[2]}, h, l);
      two_sum8(h[0], h[1], nh, se);
      const __m512d nl = add8(se, add8(add8(l[0], add8(e[3], e[0])), add8(l[1], add8(e[1], e[2]))));
      ok &= cmp_pd_mask<_CMP_GE_OQ>(nh, _mm512_set1_pd(0x1p-400)) &
            cmp_pd_mask<_CMP_LE_OQ>(nh, _mm512_set1_pd(0x1p400));
      sh = _mm512_maskz_div_pd(0xFF, two, nh);
      const __m512d rem = _mm512_maskz_fnmadd_pd(0xFF, sh, nl, _mm512_maskz_fnmadd_pd(0xFF, sh, nh, two));
      sl = _mm512_maskz_div_pd(0xFF, rem, nh);
    }
    const __m512d w = c[3];
    // t = u x v: t_k = u_{k+1} v_{k+2} - u_{k+2} v_{k+1} (indices mod 3).
    __m512d th[3], tl[3];
    {
      __m512d p1[3], p2[3], e[3], he[3], np2[3];
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k)
        p1[k] = mul8(c[(k + 1) % 3], vv[(k + 2) % 3]), p2[k] = mul8(c[(k + 2) % 3], vv[(k + 1) % 3]);
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k)
        e[k] = sub8(fms8(c[(k + 1) % 3], vv[(k + 2) % 3], p1[k]), fms8(c[(k + 2) % 3], vv[(k + 1) % 3], p2[k]));
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k) np2[k] = neg8(p2[k]);
      two_sum8n<3>(p1, np2, th, he);
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k) tl[k] = add8(he[k], e[k]);
    }
    __m512d res[3];
    int same = 0xFF;
    const __m512d k97 = _mm512_set1_pd(0x1p-97);
    {
      // g = w t + u x t, then s g, then v + s g.
      __m512d a[3], c1[3], nc2[3], errs[3], lows[3], s1[3], e1[3], e2[3], gh[3], gl[3];
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k)
        a[k] = mul8(w, th[k]), c1[k] = mul8(c[(k + 1) % 3], th[(k + 2) % 3]),
        nc2[k] = mul8(c[(k + 2) % 3], th[(k + 1) % 3]);
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k)
        errs[k] = add8(fms8(w, th[k], a[k]), sub8(fms8(c[(k + 1) % 3], th[(k + 2) % 3], c1[k]),
                                                  fms8(c[(k + 2) % 3], th[(k + 1) % 3], nc2[k])));
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k)
        lows[k] = fma8(w, tl[k], fms8(c[(k + 1) % 3], tl[(k + 2) % 3], mul8(c[(k + 2) % 3], tl[(k + 1) % 3])));
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k) nc2[k] = neg8(nc2[k]);
      two_sum8n<3>(c1, nc2, s1, e1);
      two_sum8n<3>(s1, a, gh, e2);
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k) gl[k] = add8(add8(e1[k], e2[k]), add8(errs[k], lows[k]));
      // k = g s: gh sh exact (FMA), gh sl + gl sh.
      __m512d kh[3], kl[3], rh[3], re[3];
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k) kh[k] = mul8(gh[k], sh);
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k) kl[k] = add8(fms8(gh[k], sh, kh[k]), fma8(gh[k], sl, mul8(gl[k], sh)));
      two_sum8n<3>(vv, kh, rh, re);
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k) re[k] = add8(re[k], kl[k]);
      // (lo -+ err as FMAs of err = 2^-97 l1, exact, as in apply_dd8.)
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k)
        res[k] = add8(rh[k], _mm512_maskz_fnmadd_pd(0xFF, k97, l1, re[k])), e1[k] = add8(rh[k], fma8(k97, l1, re[k]));
#pragma GCC unroll 3
      for (int k = 0; k < 3; ++k)
        same &= _mm512_cmp_epi64_mask(_mm512_castpd_si512(res[k]), _mm512_castpd_si512(e1[k]), _MM_CMPINT_EQ);
    }
    const int open = ~(ok & same) & 0xFF;
    double xs[8], ys[8], zs[8];  // v's lanes: out may be v
    if (open != 0) [[unlikely]]
      _mm512_storeu_pd(xs, vv[0]), _mm512_storeu_pd(ys, vv[1]), _mm512_storeu_pd(zs, vv[2]);
    store_vec8_d(o + 3 * i, res[0], res[1], res[2]);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      settle_lanes_nxn_d(q + i, xs, ys, zs, open, out + i);
    }
  }
}
// x, y, z, w lanes of eight quaternions back to 32 doubles (load_quat8_d's
// inverse).
__attribute__((target("avx512f,avx2"), always_inline)) inline void store_quat8_d(double* o, const __m512d (&c)[4]) {
  const __m512i xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13), zw = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
  const __m512i lo = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11), hi = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  // (x0..x3 | y0..y3), (z0..z3 | w0..w3) of elements 0-3, the same of 4-7.
  const __m512d t0 = _mm512_permutex2var_pd(c[0], lo, c[1]), t1 = _mm512_permutex2var_pd(c[2], lo, c[3]),
                t2 = _mm512_permutex2var_pd(c[0], hi, c[1]), t3 = _mm512_permutex2var_pd(c[2], hi, c[3]);
  _mm512_storeu_pd(o, _mm512_permutex2var_pd(t0, xy, t1)), _mm512_storeu_pd(o + 8, _mm512_permutex2var_pd(t0, zw, t1));
  _mm512_storeu_pd(o + 16, _mm512_permutex2var_pd(t2, xy, t3));
  _mm512_storeu_pd(o + 24, _mm512_permutex2var_pd(t2, zw, t3));
}
// qc<double> mul_batch: mul_fma (qc/fma.hpp) on eight pairs at a time, lane
// for lane its operations in its order -- per component its four signed
// products split exactly by FMA (the sign on p's factor, as there), the
// TwoSums ((P0 + P1) + P2) + P3, the low parts ((E0 + E1) + (E2 + E3)) +
// ((e1 + e2) + e3), S = (|P0| + |P1|) + (|P2| + |P3|) and its range test
// (every component of the pair), and its Ziv test s + (l -+ 2^-101 S) with
// fused l -+ 2^-101 S -- so decided lanes are mul_fma's results bit for bit
// and the rest (a declined range, an undecided component, NaN/Inf) go to
// qc::mul element by element: the batch is qc::mul's results bit for bit.
// (mul_fma puts the four components in the lanes of one vector; here each
// lane is a pair.) Through the masked mul8/add8 helpers, so GCC contracts
// nothing the scalar form does not.
__attribute__((target("avx512f,avx2"))) inline void mul_n_dd8(const Quat<double>* p, const Quat<double>* q,
                                                              Quat<double>* out, std::size_t n,
                                                              std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Quat<double>) == 4 * sizeof(double), "Quat<double> must be four packed doubles");
  const double* pin = reinterpret_cast<const double*>(p);
  const double* qin = reinterpret_cast<const double*>(q);
  double* o = reinterpret_cast<double*>(out);
  const __m512d k = _mm512_set1_pd(0x1p-101), lo_range = _mm512_set1_pd(0x1p-960);
  // Block i + 8 loaded ahead, as mul_n_avx512: 11.8 -> 10.3 us per 4096.
  // (A form also written stage by stage over the components, as apply_dd8,
  // measured 12.1 and was not kept.)
  __m512d na[4], nb[4];
  if (n != 0) load_quat8_d(pin, na), load_quat8_d(qin, nb);
  for (std::size_t i = 0; i < n; i += 8) {
    // p's and q's x, y, z, w lanes
    const __m512d a[4] = {na[0], na[1], na[2], na[3]}, b[4] = {nb[0], nb[1], nb[2], nb[3]};
    if (i + 8 < n) load_quat8_d(pin + 4 * (i + 8), na), load_quat8_d(qin + 4 * (i + 8), nb);
    // mul_fma's input test (below4<509>), for the block: one beyond it (NaN
    // and Inf included) sends the block to qc::mul before any product here
    // can overflow beside it.
    if (!below8<509>(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3])) [[unlikely]] {
      if (open_lanes) *open_lanes += 8;
      settle_lanes_mul(p + i, q + i, 0xFF, out + i);
      continue;
    }
    const __m512d px = a[0], py = a[1], pz = a[2], pw = a[3], qx = b[0], qy = b[1], qz = b[2], qw = b[3];
    const __m512d npx = neg8(px), npy = neg8(py), npz = neg8(pz);
    // Component c's terms j = 0..3 as (p factor, q factor), mul_fma's lanes:
    //   term 0: pw (qx, qy, qz, qw)      term 1: px (qw, -qz, qy, -qx)
    //   term 2: py (qz, qw, -qx, -qy)    term 3: pz (-qy, qx, qw, -qz)
    const __m512d f[4][4][2] = {{{pw, qx}, {px, qw}, {py, qz}, {npz, qy}},
                                {{pw, qy}, {npx, qz}, {py, qw}, {pz, qx}},
                                {{pw, qz}, {px, qy}, {npy, qx}, {pz, qw}},
                                {{pw, qw}, {npx, qx}, {npy, qy}, {npz, qz}}};
    __m512d res[4];
    int ok = 0xFF;
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
      __m512d P[4], E[4];
#pragma GCC unroll 4
      for (int j = 0; j < 4; ++j) P[j] = mul8(f[c][j][0], f[c][j][1]), E[j] = fms8(f[c][j][0], f[c][j][1], P[j]);
      __m512d s1, e1, s2, e2, s3, e3;
      two_sum8(P[0], P[1], s1, e1);
      two_sum8(s1, P[2], s2, e2);
      two_sum8(s2, P[3], s3, e3);
      const __m512d l = add8(add8(add8(E[0], E[1]), add8(E[2], E[3])), add8(add8(e1, e2), e3));
      const __m512d S = add8(add8(_mm512_abs_pd(P[0]), _mm512_abs_pd(P[1])), add8(_mm512_abs_pd(P[2]), _mm512_abs_pd(P[3])));
      ok &= cmp_pd_mask<_CMP_GE_OQ>(S, lo_range);
      res[c] = add8(s3, fnma8(k, S, l));
      ok &= _mm512_cmp_epi64_mask(_mm512_castpd_si512(res[c]), _mm512_castpd_si512(add8(s3, fma8(k, S, l))),
                                  _MM_CMPINT_EQ);
    }
    const int open = ~ok & 0xFF;
    Quat<double> ps[8], qs[8];  // the inputs of open lanes, before out (which may be p or q) is written
    if (open != 0) [[unlikely]]
      std::memcpy(ps, p + i, sizeof ps), std::memcpy(qs, q + i, sizeof qs);
    store_quat8_d(o + 4 * i, res);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      settle_lanes_mul(ps, qs, open, out + i);
    }
  }
}
// The double kernels above in four AVX2 lanes, for CPUs with AVX2 and FMA
// but not AVX-512: apply_dd4x is apply_dd8 and rotate_nxn_dd4 is
// rotate_nxn_dd8, lane for lane the same operations in the same order (so,
// as those are, apply_dd's and rotate_fma's), with AVX2 compares and
// movemask for the masks. Their results are therefore qc::rotate's bit for
// bit (tests/src/test_batch.cpp runs both widths against qc::rotate). Plain
// AVX2 arithmetic has no masked forms to keep GCC from contracting a product
// into a following add (the AVX-512 kernels' maskz operations). GCC fuses a
// product only when every use of it is an add or subtract; here every
// inexact product has another use, the fmsub of its TwoProduct or an FMA's
// addend, and the products it may fuse (2^-98 |v|_1, 2^-97 |v|_1) are exact.
// (x86-64 only: the double-double helpers of qc/fma.hpp are.)
#if defined(__x86_64__)
// AoS: four Vec3<double> (12 doubles, six 16-byte loads) as x, y, z lanes:
// a = (x0 y0 | x2 y2), b = (z0 x1 | z2 x3), c = (y1 z1 | y3 z3).
__attribute__((target("avx2,fma"), always_inline)) inline void load_vec4_d(const double* in, __m256d& x, __m256d& y,
                                                                          __m256d& z) {
  const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(in)), _mm_loadu_pd(in + 6), 1);
  const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(in + 2)), _mm_loadu_pd(in + 8), 1);
  const __m256d c = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(in + 4)), _mm_loadu_pd(in + 10), 1);
  x = _mm256_blend_pd(a, b, 0xA), y = _mm256_shuffle_pd(a, c, 0x5), z = _mm256_blend_pd(b, c, 0xA);
}
__attribute__((target("avx2,fma"), always_inline)) inline void store_vec4_d(double* o, __m256d x, __m256d y,
                                                                           __m256d z) {
  const __m256d a = _mm256_unpacklo_pd(x, y), b = _mm256_blend_pd(z, x, 0xA), c = _mm256_unpackhi_pd(y, z);
  _mm_storeu_pd(o, _mm256_castpd256_pd128(a)), _mm_storeu_pd(o + 2, _mm256_castpd256_pd128(b));
  _mm_storeu_pd(o + 4, _mm256_castpd256_pd128(c)), _mm_storeu_pd(o + 6, _mm256_extractf128_pd(a, 1));
  _mm_storeu_pd(o + 8, _mm256_extractf128_pd(b, 1)), _mm_storeu_pd(o + 10, _mm256_extractf128_pd(c, 1));
}
__attribute__((target("avx2,fma"), always_inline)) inline __m256d abs_d4(__m256d a) {
  return _mm256_and_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL)));
}
// Lanes whose a and b have the same bits, as a movemask.
__attribute__((target("avx2,fma"), always_inline)) inline int same_bits_d4(__m256d a, __m256d b) {
  return _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_castpd_si256(a), _mm256_castpd_si256(b))));
}
// Four elements (x, y, z lanes) into (ox, oy, oz); returns the open lanes.
// apply_dd's sigma for four lanes, as sigma8: the exponent fields masked,
// their largest by unsigned 32-bit max (the fields are in the high halves,
// the low halves masked to 0), plus 2; a quiet NaN from 2^1000 up.
__attribute__((target("avx2,fma"), always_inline)) inline __m256d sigma4(__m256d x, __m256d y, __m256d z) {
  const __m256i em = _mm256_set1_epi64x(0x7FF0000000000000);
  const __m256i ex = _mm256_and_si256(_mm256_castpd_si256(x), em), ey = _mm256_and_si256(_mm256_castpd_si256(y), em),
                ez = _mm256_and_si256(_mm256_castpd_si256(z), em);
  const __m256i f = _mm256_max_epu32(_mm256_max_epu32(ex, ey), ez);
  return _mm256_blendv_pd(_mm256_castsi256_pd(_mm256_add_epi64(f, _mm256_set1_epi64x(std::int64_t(2) << 52))),
                          _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FF8000000000000)),
                          _mm256_castsi256_pd(_mm256_cmpgt_epi64(f, _mm256_set1_epi64x(0x7E6FFFFFFFFFFFFF))));
}
// |a| with its bits clamped to 2^1000's (integer compare: no flag on NaN).
__attribute__((target("avx2,fma"), always_inline)) inline __m256d abs_clamped_d4(__m256d a) {
  const __m256i b = _mm256_and_si256(_mm256_castpd_si256(a), _mm256_set1_epi64x(INT64_MAX)),
                lim = _mm256_set1_epi64x(0x7E70000000000000);
  return _mm256_castsi256_pd(_mm256_blendv_epi8(b, lim, _mm256_cmpgt_epi64(b, lim)));
}
__attribute__((target("avx2,fma"), always_inline)) inline int apply_dd4x(const RotationDD& r, __m256d x, __m256d y,
                                                                         __m256d z, __m256d sg, __m256d& ox,
                                                                         __m256d& oy, __m256d& oz) {
  const __m256d v[3] = {x, y, z};
  const __m256d l1 = _mm256_add_pd(_mm256_add_pd(abs_clamped_d4(x), abs_clamped_d4(y)), abs_clamped_d4(z));
  int ok = _mm256_movemask_pd(_mm256_and_pd(cmp_pd<_CMP_GE_OQ>(l1, _mm256_set1_pd(0x1p-900)),
                                            cmp_pd<_CMP_LT_OQ>(l1, _mm256_set1_pd(0x1p1000))));
  const __m256d err = _mm256_mul_pd(_mm256_set1_pd(0x1p-98), l1);
  __m256d o[3];
#pragma GCC unroll 3
  for (int i = 0; i < 3; ++i) {
    __m256d H[3], c[3];
#pragma GCC unroll 3
    for (int j = 0; j < 3; ++j) {
      const __m256d h = _mm256_set1_pd(r.hi[j][i]);
      H[j] = _mm256_sub_pd(_mm256_fmadd_pd(h, v[j], sg), sg);
      c[j] = _mm256_fmadd_pd(_mm256_set1_pd(r.lo[j][i]), v[j], _mm256_fmsub_pd(h, v[j], H[j]));
    }
    const __m256d S = _mm256_add_pd(_mm256_add_pd(H[0], H[1]), H[2]);
    const __m256d t = _mm256_add_pd(_mm256_add_pd(c[0], c[1]), c[2]);
    o[i] = _mm256_add_pd(S, _mm256_sub_pd(t, err));
    ok &= same_bits_d4(o[i], _mm256_add_pd(S, _mm256_add_pd(t, err)));
  }
  ox = o[0], oy = o[1], oz = o[2];
  return ~ok & 0xF;
}
// SoA; n a multiple of 4; out may be v.
__attribute__((target("avx2,fma"))) inline void rotate_soa_dd4(const Rotation<double>& r, const RotationDD& m,
                                                               Vec3SoaConst<double> v, Vec3Soa<double> out,
                                                               std::size_t n) {
  __m256d nx, ny, nz, ns;  // block i + 4 and its sigma ahead, as rotate_soa_dd8
  if (n != 0)
    nx = _mm256_loadu_pd(v.x), ny = _mm256_loadu_pd(v.y), nz = _mm256_loadu_pd(v.z), ns = sigma4(nx, ny, nz);
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256d x = nx, y = ny, z = nz, sg = ns;
    if (i + 4 < n)
      nx = _mm256_loadu_pd(v.x + i + 4), ny = _mm256_loadu_pd(v.y + i + 4), nz = _mm256_loadu_pd(v.z + i + 4),
      ns = sigma4(nx, ny, nz);
    __m256d ox, oy, oz;
    const int open = apply_dd4x(m, x, y, z, sg, ox, oy, oz);
    _mm256_storeu_pd(out.x + i, ox), _mm256_storeu_pd(out.y + i, oy), _mm256_storeu_pd(out.z + i, oz);
    if (open != 0) [[unlikely]] {
      double xs[4], ys[4], zs[4];
      _mm256_storeu_pd(xs, x), _mm256_storeu_pd(ys, y), _mm256_storeu_pd(zs, z);
      Vec3<double> o4[4];
      settle_lanes_dd(r, xs, ys, zs, open, o4);
      for (int j = 0; j < 4; ++j)
        if (open >> j & 1) out.x[i + j] = o4[j].x, out.y[i + j] = o4[j].y, out.z[i + j] = o4[j].z;
    }
  }
}
__attribute__((target("avx2,fma"))) inline void rotate_aos_dd4(const Rotation<double>& r, const RotationDD& m,
                                                               const Vec3<double>* v, Vec3<double>* out,
                                                               std::size_t n, std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Vec3<double>) == 3 * sizeof(double), "Vec3<double> must be three packed doubles");
  const double* in = reinterpret_cast<const double*>(v);
  double* o = reinterpret_cast<double*>(out);
  // Block i + 4 loaded ahead (rotate_aos_dd8): 10.45 -> 10.18 us per 4096;
  // and its sigma.
  __m256d nx, ny, nz, ns;
  if (n != 0) load_vec4_d(in, nx, ny, nz), ns = sigma4(nx, ny, nz);
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256d x = nx, y = ny, z = nz, sg = ns;
    if (i + 4 < n) load_vec4_d(in + 3 * (i + 4), nx, ny, nz), ns = sigma4(nx, ny, nz);
    __m256d ox, oy, oz;
    const int open = apply_dd4x(m, x, y, z, sg, ox, oy, oz);
    store_vec4_d(o + 3 * i, ox, oy, oz);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      double xs[4], ys[4], zs[4];  // v's lanes: out may be v
      _mm256_storeu_pd(xs, x), _mm256_storeu_pd(ys, y), _mm256_storeu_pd(zs, z);
      settle_lanes_dd(r, xs, ys, zs, open, out + i);
    }
  }
}
__attribute__((target("avx2,fma"), always_inline)) inline __m256d neg_d4(__m256d a) {
  return _mm256_xor_pd(a, _mm256_set1_pd(-0.0));
}
// nxn_beyond_range8 on four lanes (64-bit fields by signed compare: the
// masked fields are non-negative).
__attribute__((target("avx2,fma"), always_inline)) inline int nxn_beyond_range4(const __m256d (&c)[4],
                                                                               const __m256d (&vv)[3]) {
  const __m256i em = _mm256_set1_epi64x(0x7FF0000000000000);
  __m256i f[7];
#pragma GCC unroll 4
  for (int k = 0; k < 4; ++k) f[k] = _mm256_and_si256(_mm256_castpd_si256(c[k]), em);
#pragma GCC unroll 3
  for (int k = 0; k < 3; ++k) f[4 + k] = _mm256_and_si256(_mm256_castpd_si256(vv[k]), em);
  const __m256i fq = _mm256_max_epu32(_mm256_max_epu32(f[0], f[1]), _mm256_max_epu32(f[2], f[3]));
  const __m256i fv = _mm256_max_epu32(_mm256_max_epu32(f[4], f[5]), f[6]);
  const __m256i out = _mm256_or_si256(_mm256_cmpgt_epi64(fq, _mm256_set1_epi64x(0x4C7FFFFFFFFFFFFF)),
                                      _mm256_cmpgt_epi64(_mm256_set1_epi64x(0x3350000000000000), fq));
  return _mm256_movemask_pd(
      _mm256_castsi256_pd(_mm256_or_si256(out, _mm256_cmpgt_epi64(fv, _mm256_set1_epi64x(0x64DFFFFFFFFFFFFF)))));
}
__attribute__((target("avx2,fma"))) inline void rotate_nxn_dd4(const Quat<double>* q, const Vec3<double>* v,
                                                               Vec3<double>* out, std::size_t n,
                                                               std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Quat<double>) == 4 * sizeof(double), "Quat<double> must be four packed doubles");
  const double* in = reinterpret_cast<const double*>(v);
  const double* qin = reinterpret_cast<const double*>(q);
  double* o = reinterpret_cast<double*>(out);
  const __m256d two = _mm256_set1_pd(2.0);
  for (std::size_t i = 0; i < n; i += 4) {
    __m256d c[4], vv[3];
    {  // four quaternions (one load each) as x, y, z, w lanes
      const __m256d a = _mm256_loadu_pd(qin + 4 * i), b = _mm256_loadu_pd(qin + 4 * i + 4),
                    d = _mm256_loadu_pd(qin + 4 * i + 8), e = _mm256_loadu_pd(qin + 4 * i + 12);
      const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b), t2 = _mm256_unpacklo_pd(d, e),
                    t3 = _mm256_unpackhi_pd(d, e);
      c[0] = _mm256_permute2f128_pd(t0, t2, 0x20), c[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
      c[1] = _mm256_permute2f128_pd(t1, t3, 0x20), c[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
    }
    load_vec4_d(in + 3 * i, vv[0], vv[1], vv[2]);
    if (nxn_beyond_range4(c, vv) != 0) [[unlikely]] {
      double xs[4], ys[4], zs[4];  // v's lanes: out may be v
      _mm256_storeu_pd(xs, vv[0]), _mm256_storeu_pd(ys, vv[1]), _mm256_storeu_pd(zs, vv[2]);
      if (open_lanes) *open_lanes += 4;
      settle_lanes_nxn_d(q + i, xs, ys, zs, 0xF, out + i);
      continue;
    }
    const __m256d l1 = _mm256_add_pd(_mm256_add_pd(abs_d4(vv[0]), abs_d4(vv[1])), abs_d4(vv[2]));
    __m256d okv = _mm256_and_pd(cmp_pd<_CMP_GE_OQ>(l1, _mm256_set1_pd(0x1p-500)),
                                cmp_pd<_CMP_LE_OQ>(l1, _mm256_set1_pd(0x1p590)));
    __m256d sh, sl;
    {  // |q|^2 and 2/|q|^2 as rotate_fma_value's
      __m256d p[4], e[4], ah, al, bh, bl, nh, se;
#pragma GCC unroll 4
      for (int k = 0; k < 4; ++k) p[k] = _mm256_mul_pd(c[k], c[k]), e[k] = _mm256_fmsub_pd(c[k], c[k], p[k]);
      two_sum4(p[3], p[0], ah, al);
      two_sum4(p[1], p[2], bh, bl);
      two_sum4(ah, bh, nh, se);
      const __m256d nl = _mm256_add_pd(se, _mm256_add_pd(_mm256_add_pd(al, _mm256_add_pd(e[3], e[0])),
                                                         _mm256_add_pd(bl, _mm256_add_pd(e[1], e[2]))));
      okv = _mm256_and_pd(okv, _mm256_and_pd(cmp_pd<_CMP_GE_OQ>(nh, _mm256_set1_pd(0x1p-400)),
                                             cmp_pd<_CMP_LE_OQ>(nh, _mm256_set1_pd(0x1p400))));
      sh = _mm256_div_pd(two, nh);
      sl = _mm256_div_pd(_mm256_fnmadd_pd(sh, nl, _mm256_fnmadd_pd(sh, nh, two)), nh);
    }
    const __m256d w = c[3];
    __m256d th[3], tl[3];
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
      const __m256d u1 = c[(k + 1) % 3], b1 = vv[(k + 2) % 3], u2 = c[(k + 2) % 3], b2 = vv[(k + 1) % 3];
      const __m256d p1 = _mm256_mul_pd(u1, b1), p2 = _mm256_mul_pd(u2, b2);
      const __m256d e = _mm256_sub_pd(_mm256_fmsub_pd(u1, b1, p1), _mm256_fmsub_pd(u2, b2, p2));
      __m256d he;
      two_sum4(p1, neg_d4(p2), th[k], he);
      tl[k] = _mm256_add_pd(he, e);
    }
    __m256d res[3];
    int same = 0xF;
    const __m256d err = _mm256_mul_pd(_mm256_set1_pd(0x1p-97), l1);
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
      const __m256d u1 = c[(k + 1) % 3], u2 = c[(k + 2) % 3];
      const __m256d th1 = th[(k + 2) % 3], th2 = th[(k + 1) % 3], tl1 = tl[(k + 2) % 3], tl2 = tl[(k + 1) % 3];
      const __m256d a = _mm256_mul_pd(w, th[k]), c1 = _mm256_mul_pd(u1, th1), c2 = _mm256_mul_pd(u2, th2);
      const __m256d errs = _mm256_add_pd(_mm256_fmsub_pd(w, th[k], a),
                                         _mm256_sub_pd(_mm256_fmsub_pd(u1, th1, c1), _mm256_fmsub_pd(u2, th2, c2)));
      const __m256d lows = _mm256_fmadd_pd(w, tl[k], _mm256_fmsub_pd(u1, tl1, _mm256_mul_pd(u2, tl2)));
      __m256d s1, e1, gh, e2, rh, re;
      two_sum4(c1, neg_d4(c2), s1, e1);
      two_sum4(s1, a, gh, e2);
      const __m256d gl = _mm256_add_pd(_mm256_add_pd(e1, e2), _mm256_add_pd(errs, lows));
      const __m256d kh = _mm256_mul_pd(gh, sh);
      const __m256d kl = _mm256_add_pd(_mm256_fmsub_pd(gh, sh, kh), _mm256_fmadd_pd(gh, sl, _mm256_mul_pd(gl, sh)));
      two_sum4(vv[k], kh, rh, re);
      const __m256d lo = _mm256_add_pd(re, kl);
      res[k] = _mm256_add_pd(rh, _mm256_sub_pd(lo, err));
      same &= same_bits_d4(res[k], _mm256_add_pd(rh, _mm256_add_pd(lo, err)));
    }
    const int open = ~(_mm256_movemask_pd(okv) & same) & 0xF;
    double xs[4], ys[4], zs[4];  // v's lanes: out may be v
    if (open != 0) [[unlikely]]
      _mm256_storeu_pd(xs, vv[0]), _mm256_storeu_pd(ys, vv[1]), _mm256_storeu_pd(zs, vv[2]);
    store_vec4_d(o + 3 * i, res[0], res[1], res[2]);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      settle_lanes_nxn_d(q + i, xs, ys, zs, open, out + i);
    }
  }
}
// from_matrix_batch (double): from_matrix_dd (qc/simd_rotation.hpp) for four
// matrices at a time, one per lane, with its operations in its order lane
// for lane (the gap test's sums, K's TwoSums, Shepperd's column by 0/1
// weights, each step's products, tree and low sums per component, |p|^2's
// tree, the square root, the quotients, Ziv's test with from_matrix_dd_err,
// and canonical_sign): its values, so each lane it decides is from_matrix's
// result bit for bit. (from_matrix_dd puts the components of one matrix in
// the lanes of a vector and is bound by its dependent chain, ~300 cycles;
// here the four chains run side by side: 92 -> 39 ns per matrix, bench,
// still bound by that chain -- about 1000 instructions per block of four,
// so the next block's cannot start early.) A lane it declines (m not
// finite, beyond the gap, det <= 1/2, undecided) is done by from_matrix.
// n a multiple of 4; out may not overlap m.
[[gnu::noinline]] inline void settle_lanes_from_matrix_d(const Mat3<double>* m, int open, Quat<double>* out) {
  for (int j = 0; open >> j; ++j)
    if (open >> j & 1) out[j] = from_matrix(m[j]);
}
// (a b c d) x four rows of doubles -> their columns.
__attribute__((target("avx2"), always_inline)) inline void transpose4_pd(__m256d& a, __m256d& b, __m256d& c, __m256d& d) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b), t2 = _mm256_unpacklo_pd(c, d),
                t3 = _mm256_unpackhi_pd(c, d);
  a = _mm256_permute2f128_pd(t0, t2, 0x20), b = _mm256_permute2f128_pd(t1, t3, 0x20);
  c = _mm256_permute2f128_pd(t0, t2, 0x31), d = _mm256_permute2f128_pd(t1, t3, 0x31);
}
// One of K's diagonal entries, 1 + a + b + c, as from_matrix_dd4 forms them.
__attribute__((target("avx2,fma"), always_inline)) inline void k_diag_dd(__m256d a, __m256d b, __m256d c, __m256d& h,
                                                                         __m256d& l) {
  __m256d s1, e1, s2, e2, s3, e3;
  two_sum4(a, b, s1, e1);
  two_sum4(s1, c, s2, e2);
  two_sum4(_mm256_set1_pd(1.0), s2, s3, e3);
  two_sum4(s3, _mm256_add_pd(_mm256_add_pd(e1, e2), e3), h, l);
}
__attribute__((target("avx2,fma"))) inline void from_matrix_n_dd4(const Mat3<double>* m, Quat<double>* out,
                                                                 std::size_t n, std::size_t* open_lanes = nullptr) {
  static_assert(sizeof(Mat3<double>) == 9 * sizeof(double), "Mat3<double> must be nine packed doubles");
  const double* f = reinterpret_cast<const double*>(m);  // (not &m[0]: m may be null for n = 0)
  double* o = reinterpret_cast<double*>(out);
  const __m256d one = _mm256_set1_pd(1.0), neg = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
  const __m256d gap = _mm256_set1_pd(from_matrix_dd_gap), err = _mm256_set1_pd(from_matrix_dd_err);
  for (std::size_t i = 0; i < n; i += 4) {
    const double* b = f + 9 * i;
    // Doubles 0..3 and 4..7 of each matrix, transposed; then m22.
    __m256d m00 = _mm256_loadu_pd(b), m01 = _mm256_loadu_pd(b + 9), m02 = _mm256_loadu_pd(b + 18),
            m10 = _mm256_loadu_pd(b + 27);
    __m256d m11 = _mm256_loadu_pd(b + 4), m12 = _mm256_loadu_pd(b + 13), m20 = _mm256_loadu_pd(b + 22),
            m21 = _mm256_loadu_pd(b + 31);
    transpose4_pd(m00, m01, m02, m10);
    transpose4_pd(m11, m12, m20, m21);
    const __m256d m22 = _mm256_setr_pd(b[8], b[17], b[26], b[35]);
    // near_orthonormal_avx2's input test (entries below 2), for the block:
    // one beyond it (NaN and Inf included) sends the block to qc::from_matrix
    // before any product here can overflow beside it.
    if (!below4<1>(m00, m01, m02, m10, m11, m12, m20, m21, m22)) [[unlikely]] {
      if (open_lanes) *open_lanes += 4;
      settle_lanes_from_matrix_d(m + i, 0xF, out + i);
      continue;
    }
    // near_orthonormal_avx2's sums (lane i there is column i here), then det.
    __m256d near = near_orthonormal4(m00, m01, m02, m10, m11, m12, m20, m21, m22, gap);
    {
      const __m256d det = _mm256_add_pd(
          _mm256_sub_pd(_mm256_mul_pd(m00, _mm256_sub_pd(_mm256_mul_pd(m11, m22), _mm256_mul_pd(m12, m21))),
                        _mm256_mul_pd(m01, _mm256_sub_pd(_mm256_mul_pd(m10, m22), _mm256_mul_pd(m12, m20)))),
          _mm256_mul_pd(m02, _mm256_sub_pd(_mm256_mul_pd(m10, m21), _mm256_mul_pd(m11, m20))));
      near = _mm256_and_pd(near, cmp_pd<_CMP_GT_OQ>(det, _mm256_set1_pd(0.5)));
    }
    // K[r][c] (symmetric), hi and lo.
    __m256d kh[4][4], kl[4][4];
    const __m256d n00 = _mm256_xor_pd(m00, neg), n11 = _mm256_xor_pd(m11, neg), n22 = _mm256_xor_pd(m22, neg);
    k_diag_dd(m00, n11, n22, kh[0][0], kl[0][0]);
    k_diag_dd(n00, m11, n22, kh[1][1], kl[1][1]);
    k_diag_dd(n00, n11, m22, kh[2][2], kl[2][2]);
    k_diag_dd(m00, m11, m22, kh[3][3], kl[3][3]);
    two_sum4(m01, m10, kh[0][1], kl[0][1]);
    two_sum4(m02, m20, kh[0][2], kl[0][2]);
    two_sum4(m12, m21, kh[1][2], kl[1][2]);
    two_sum4(m21, _mm256_xor_pd(m12, neg), kh[0][3], kl[0][3]);
    two_sum4(m02, _mm256_xor_pd(m20, neg), kh[1][3], kl[1][3]);
    two_sum4(m10, _mm256_xor_pd(m01, neg), kh[2][3], kl[2][3]);
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r)
#pragma GCC unroll 4
      for (int c = 0; c < r; ++c) kh[r][c] = kh[c][r], kl[r][c] = kl[c][r];
    // Shepperd's column by 0/1 weights, as from_matrix_dd4.
    const __m256d tr = _mm256_add_pd(_mm256_add_pd(m00, m11), m22);
    __m256d wt, wx, wy, wz;
    shepperd_weights4(m00, m11, m22, tr, wt, wx, wy, wz);
    __m256d c1[4], h2[4], l2[4], h3[4], l3[4];
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r)
      c1[r] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(kh[3][r], wt), _mm256_mul_pd(kh[0][r], wx)),
                            _mm256_add_pd(_mm256_mul_pd(kh[1][r], wy), _mm256_mul_pd(kh[2][r], wz)));
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r) k_row_dd<false>(kh[r], kl[r], c1, c1, h2[r], l2[r]);
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r) k_row_dd<true>(kh[r], kl[r], h2, l2, h3[r], l3[r]);
    // |p|^2 (from_matrix_dd4's lane tree: (0 1), (2 3), then both).
    __m256d nh, nl;
    {
      __m256d P[4], lo[4];
#pragma GCC unroll 4
      for (int r = 0; r < 4; ++r) {
        P[r] = _mm256_mul_pd(h3[r], h3[r]);
        lo[r] = _mm256_fmadd_pd(_mm256_add_pd(h3[r], h3[r]), l3[r], _mm256_fmsub_pd(h3[r], h3[r], P[r]));
      }
      tree_sum_dd4(P, lo, nh, nl);
    }
    const __m256d sq = _mm256_sqrt_pd(nh), r0 = _mm256_div_pd(one, sq);
    const __m256d ll = _mm256_mul_pd(_mm256_add_pd(_mm256_fnmadd_pd(sq, sq, nh), nl), _mm256_mul_pd(r0, _mm256_set1_pd(0.5)));
    __m256d y[4];
    int same = 0xF;
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r) {
      const __m256d q1 = _mm256_mul_pd(h3[r], r0);
      const __m256d res = _mm256_fnmadd_pd(q1, ll, _mm256_add_pd(_mm256_fnmadd_pd(q1, sq, h3[r]), l3[r]));
      __m256d yh, yl;
      two_sum4(q1, _mm256_mul_pd(res, r0), yh, yl);
      y[r] = _mm256_add_pd(yh, _mm256_sub_pd(yl, err));
      same &= _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(
          _mm256_castpd_si256(y[r]), _mm256_castpd_si256(_mm256_add_pd(yh, _mm256_add_pd(yl, err))))));
    }
    // canonical_sign: times the sign of w, + 0 (w == 0 cannot pass Ziv's test).
    const __m256d sign = _mm256_and_pd(y[3], neg);
    const int open = ~(_mm256_movemask_pd(near) & same) & 0xF;
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r) y[r] = _mm256_add_pd(_mm256_xor_pd(y[r], sign), zero);
    transpose4_pd(y[0], y[1], y[2], y[3]);
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r) _mm256_storeu_pd(o + 4 * (i + std::size_t(r)), y[r]);
    if (open != 0) [[unlikely]] {
      if (open_lanes) *open_lanes += std::size_t(__builtin_popcount(unsigned(open)));
      settle_lanes_from_matrix_d(m + i, open, out + i);
    }
  }
}
#endif
inline bool cpu_has_avx512() {
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2");
  return has;
}
#else
inline constexpr bool have_avx_kernel = false;
inline void rotate_soa_avx(const RotationW<float>&, Vec3SoaConst<float>, Vec3Soa<float>, std::size_t) {}
inline void rotate_aos_avx(const RotationW<float>&, const Vec3<float>*, Vec3<float>*, std::size_t) {}
inline void rotate_nxn_avx2(const Quat<float>*, const Vec3<float>*, Vec3<float>*, std::size_t,
                            std::size_t* = nullptr) {}
inline bool cpu_has_avx() { return false; }
inline void rotate_soa_fma(const RotationW<float>&, Vec3SoaConst<float>, Vec3Soa<float>, std::size_t,
                           std::size_t* = nullptr) {}
inline void rotate_aos_fma(const RotationW<float>&, const Vec3<float>*, Vec3<float>*, std::size_t,
                           std::size_t* = nullptr) {}
inline void rotate_soa_avx512(const RotationW<float>&, Vec3SoaConst<float>, Vec3Soa<float>, std::size_t) {}
inline void rotate_aos_avx512(const RotationW<float>&, const Vec3<float>*, Vec3<float>*, std::size_t) {}
inline void rotate_nxn_avx512(const Quat<float>*, const Vec3<float>*, Vec3<float>*, std::size_t,
                              std::size_t* = nullptr) {}
inline bool cpu_has_avx512() { return false; }
inline void mul_n_avx512(const Quat<float>*, const Quat<float>*, Quat<float>*, std::size_t, std::size_t* = nullptr) {}
inline void mul_n_avx2(const Quat<float>*, const Quat<float>*, Quat<float>*, std::size_t, std::size_t* = nullptr) {}
inline void from_matrix_n_avx2(const Mat3<float>*, Quat<float>*, std::size_t, std::size_t* = nullptr) {}
inline void rotate_aos_dd8(const Rotation<double>&, const RotationDD&, const Vec3<double>*, Vec3<double>*, std::size_t,
                           std::size_t* = nullptr) {}
inline void rotate_nxn_dd8(const Quat<double>*, const Vec3<double>*, Vec3<double>*, std::size_t,
                           std::size_t* = nullptr) {}
inline void mul_n_dd8(const Quat<double>*, const Quat<double>*, Quat<double>*, std::size_t, std::size_t* = nullptr) {}
#endif
// The double four-lane kernels' stand-ins where they are not built (they
// need qc/fma.hpp's x86-64 helpers): never called, as dd_matrix() is null
// and use_fma_kernels() false there.
#if !(defined(__GNUC__) && defined(__x86_64__))
inline void rotate_soa_dd4(const Rotation<double>&, const RotationDD&, Vec3SoaConst<double>, Vec3Soa<double>,
                           std::size_t) {}
inline void rotate_aos_dd4(const Rotation<double>&, const RotationDD&, const Vec3<double>*, Vec3<double>*, std::size_t,
                           std::size_t* = nullptr) {}
inline void rotate_nxn_dd4(const Quat<double>*, const Vec3<double>*, Vec3<double>*, std::size_t,
                           std::size_t* = nullptr) {}
inline void from_matrix_n_dd4(const Mat3<double>*, Quat<double>*, std::size_t, std::size_t* = nullptr) {}
#endif
// Off: the dispatchers below take the AVX2 (or AVX, SSE2) kernels on a CPU
// with AVX-512 too, as a CPU without it would -- so one run of the bench
// measures both (its batch table's AVX2 rows) and tests can reach the
// narrower paths through the public API. On by default; not thread-safe to
// flip while batches run.
inline bool& avx512_kernels_switch() {
  static bool on = true;
  return on;
}
inline bool use_avx512_kernels() { return cpu_has_avx512() && avx512_kernels_switch(); }

// n must be a multiple of 4.
inline void rotate_soa_sse2(const RotationW<float>& r, Vec3SoaConst<float> v, Vec3Soa<float> out, std::size_t n) {
  const __m128d m00 = _mm_set1_pd(r.m00), m01 = _mm_set1_pd(r.m01), m02 = _mm_set1_pd(r.m02),
                m10 = _mm_set1_pd(r.m10), m11 = _mm_set1_pd(r.m11), m12 = _mm_set1_pd(r.m12),
                m20 = _mm_set1_pd(r.m20), m21 = _mm_set1_pd(r.m21), m22 = _mm_set1_pd(r.m22);
  auto row = [](__m128d a, __m128d b, __m128d c, __m128d x, __m128d y, __m128d z) {
    return _mm_add_pd(_mm_add_pd(_mm_mul_pd(a, x), _mm_mul_pd(b, y)), _mm_mul_pd(c, z));
  };
  const __m128d k = _mm_set1_pd(RotationW<float>::err_per_l1);
  const __m128d abs = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
  auto join = [](__m128d lo, __m128d hi) { return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi)); };
  for (std::size_t i = 0; i < n; i += 4) {
    const __m128 fx = _mm_loadu_ps(v.x + i), fy = _mm_loadu_ps(v.y + i), fz = _mm_loadu_ps(v.z + i);
    // The contract term, as in RotationW::apply: 0 or NaN, added in double
    // before the rounding (adding it after would turn a tiny negative result,
    // which rounds to -0, into +0 -- unlike the scalar loop).
    const __m128 sf = _mm_add_ps(_mm_add_ps(_mm_sub_ps(fx, fx), _mm_sub_ps(fy, fy)), _mm_sub_ps(fz, fz));
    const __m128d s0 = _mm_cvtps_pd(sf), s1 = _mm_cvtps_pd(_mm_movehl_ps(sf, sf));
    const __m128d x0 = _mm_cvtps_pd(fx), y0 = _mm_cvtps_pd(fy), z0 = _mm_cvtps_pd(fz);
    const __m128d x1 = _mm_cvtps_pd(_mm_movehl_ps(fx, fx)), y1 = _mm_cvtps_pd(_mm_movehl_ps(fy, fy)),
                  z1 = _mm_cvtps_pd(_mm_movehl_ps(fz, fz));
    // Ziv's test of RotationW::apply: err = k |v|_1 per lane.
    const __m128d e0 = _mm_mul_pd(k, _mm_add_pd(_mm_add_pd(_mm_and_pd(x0, abs), _mm_and_pd(y0, abs)), _mm_and_pd(z0, abs)));
    const __m128d e1 = _mm_mul_pd(k, _mm_add_pd(_mm_add_pd(_mm_and_pd(x1, abs), _mm_and_pd(y1, abs)), _mm_and_pd(z1, abs)));
    __m128 same = _mm_castsi128_ps(_mm_set1_epi32(-1));
    auto out4 = [&](__m128d a, __m128d b, __m128d c) {
      const __m128d t0 = _mm_add_pd(row(a, b, c, x0, y0, z0), s0), t1 = _mm_add_pd(row(a, b, c, x1, y1, z1), s1);
      const __m128 down = join(_mm_sub_pd(t0, e0), _mm_sub_pd(t1, e1));
      same = _mm_and_ps(same, same_bits_ps(down, join(_mm_add_pd(t0, e0), _mm_add_pd(t1, e1))));
      return down;
    };
    _mm_storeu_ps(out.x + i, out4(m00, m01, m02));
    _mm_storeu_ps(out.y + i, out4(m10, m11, m12));
    _mm_storeu_ps(out.z + i, out4(m20, m21, m22));
    // A NaN/Inf lane (sf NaN) is left to RotationW::apply, as in
    // rotate8_avx512.
    const int open = (~_mm_movemask_ps(same) | _mm_movemask_ps(_mm_cmpunord_ps(sf, sf))) & 0xF;
    if (open != 0) [[unlikely]]
      settle_lanes(r, fx, fy, fz, open, out, i);
  }
}
// The widest kernel the CPU has (AVX-512 for blocks of 8, then AVX2+FMA,
// AVX, else SSE2); n a multiple of 4.
inline void rotate_soa_f4(const RotationW<float>& r, Vec3SoaConst<float> v, Vec3Soa<float> out, std::size_t n) {
  std::size_t done = 0;
  if (have_avx_kernel && use_avx512_kernels()) {
    done = n & ~std::size_t(7);
    rotate_soa_avx512(r, v, out, done);
    if (done == n) return;
  }
  const Vec3SoaConst<float> vr{v.x + done, v.y + done, v.z + done, n - done};
  const Vec3Soa<float> outr{out.x + done, out.y + done, out.z + done, n - done};
  if (have_avx_kernel && use_fma_kernels())
    rotate_soa_fma(r, vr, outr, n - done);
  else if (have_avx_kernel && cpu_has_avx())
    rotate_soa_avx(r, vr, outr, n - done);
  else
    rotate_soa_sse2(r, vr, outr, n - done);
}
// The AoS kernels where the CPU has AVX (AVX-512 for blocks of 8, then
// AVX2+FMA or AVX; on SSE2 alone the shuffles cost more than they save);
// returns how many elements they did (a multiple of 4).
inline std::size_t rotate_aos_f4(const RotationW<float>& r, const Vec3<float>* v, Vec3<float>* out, std::size_t n) {
  if (!(have_avx_kernel && cpu_has_avx())) return 0;
  std::size_t done = 0;
  if (use_avx512_kernels()) {
    done = n & ~std::size_t(7);
    rotate_aos_avx512(r, v, out, done);
  }
  const std::size_t head = n - n % 4;
  if (use_fma_kernels())
    rotate_aos_fma(r, v + done, out + done, head - done);
  else
    rotate_aos_avx(r, v + done, out + done, head - done);
  return head;
}
// The N x N kernels: AVX-512 for blocks of 8, then AVX2+FMA for one of 4
// (or all blocks of 4 without AVX-512); returns how many elements they did.
inline std::size_t rotate_nxn_f4(const Quat<float>* q, const Vec3<float>* v, Vec3<float>* out, std::size_t n) {
  std::size_t done = 0;
  if (have_avx_kernel && use_avx512_kernels()) {
    done = n & ~std::size_t(7);
    rotate_nxn_avx512(q, v, out, done);
  }
  if (!(have_avx_kernel && use_fma_kernels())) return done;
  const std::size_t head = n & ~std::size_t(3);
  rotate_nxn_avx2(q + done, v + done, out + done, head - done);
  return head;
}
// The mul_batch kernel where qc::mul runs mul_avx2: eight lanes with
// AVX-512, else four; returns how many elements it did (a multiple of 8 or 4).
inline std::size_t mul_n_f(const Quat<float>* p, const Quat<float>* q, Quat<float>* out, std::size_t n) {
  if (!(have_avx_kernel && use_fma_kernels())) return 0;
  if (use_avx512_kernels()) {
    const std::size_t head = n & ~std::size_t(7);
    mul_n_avx512(p, q, out, head);
    return head;
  }
  const std::size_t head = n & ~std::size_t(3);
  mul_n_avx2(p, q, out, head);
  return head;
}
// The mul_batch<double> kernel where qc::mul runs mul_fma, with AVX-512
// (without it the loop of qc::mul runs: mul_fma is already four AVX2 lanes,
// one per component); returns how many elements it did (a multiple of 8).
inline std::size_t mul_n_d(const Quat<double>* p, const Quat<double>* q, Quat<double>* out, std::size_t n) {
  if (!(use_fma_kernels() && use_avx512_kernels())) return 0;
  const std::size_t head = n & ~std::size_t(7);
  mul_n_dd8(p, q, out, head);
  return head;
}
// The from_matrix_batch kernel where qc::from_matrix runs from_matrix_avx2;
// returns how many elements it did (a multiple of 4).
inline std::size_t from_matrix_n_f4(const Mat3<float>* m, Quat<float>* out, std::size_t n) {
  if (!(have_avx_kernel && use_fma_kernels())) return 0;
  const std::size_t head = n & ~std::size_t(3);
  from_matrix_n_avx2(m, out, head);
  return head;
}
// The from_matrix_batch<double> kernel where qc::from_matrix runs
// from_matrix_dd; returns how many elements it did (a multiple of 4).
inline std::size_t from_matrix_n_d4(const Mat3<double>* m, Quat<double>* out, std::size_t n) {
  if (!(have_avx_kernel && use_fma_kernels())) return 0;
  const std::size_t head = n & ~std::size_t(3);
  from_matrix_n_dd4(m, out, head);
  return head;
}
// The double N x N kernel where qc::rotate runs rotate_fma: eight lanes
// with AVX-512, else four; returns how many elements it did (a multiple of
// 8 or 4).
inline std::size_t rotate_nxn_d(const Quat<double>* q, const Vec3<double>* v, Vec3<double>* out, std::size_t n) {
  if (!(have_avx_kernel && use_fma_kernels())) return 0;
  if (use_avx512_kernels()) {
    const std::size_t head = n & ~std::size_t(7);
    rotate_nxn_dd8(q, v, out, head);
    return head;
  }
  const std::size_t head = n & ~std::size_t(3);
  rotate_nxn_dd4(q, v, out, head);
  return head;
}
// The double 1 x N kernels where the rotation has its double-double matrix
// (the CPU has AVX2 and FMA): eight lanes with AVX-512, else four; return
// how many elements they did (a multiple of 8 or 4).
inline std::size_t rotate_aos_d(const Rotation<double>& r, const Vec3<double>* v, Vec3<double>* out, std::size_t n) {
  const RotationDD* m = r.dd_matrix();
  if (!(have_avx_kernel && m)) return 0;
  if (use_avx512_kernels()) {
    const std::size_t head = n & ~std::size_t(7);
    rotate_aos_dd8(r, *m, v, out, head);
    return head;
  }
  const std::size_t head = n & ~std::size_t(3);
  rotate_aos_dd4(r, *m, v, out, head);
  return head;
}
inline std::size_t rotate_soa_d(const Rotation<double>& r, Vec3SoaConst<double> v, Vec3Soa<double> out,
                                std::size_t n) {
  const RotationDD* m = r.dd_matrix();
  if (!(have_avx_kernel && m)) return 0;
  if (use_avx512_kernels()) {
    const std::size_t head = n & ~std::size_t(7);
    rotate_soa_dd8(r, *m, v, out, head);
    return head;
  }
  const std::size_t head = n & ~std::size_t(3);
  rotate_soa_dd4(r, *m, v, out, head);
  return head;
}
#else
inline constexpr bool have_soa_kernel = false;
inline std::size_t rotate_nxn_f4(const Quat<float>*, const Vec3<float>*, Vec3<float>*, std::size_t) { return 0; }
inline std::size_t rotate_nxn_d(const Quat<double>*, const Vec3<double>*, Vec3<double>*, std::size_t) { return 0; }
inline std::size_t mul_n_f(const Quat<float>*, const Quat<float>*, Quat<float>*, std::size_t) { return 0; }
inline std::size_t mul_n_d(const Quat<double>*, const Quat<double>*, Quat<double>*, std::size_t) { return 0; }
inline std::size_t from_matrix_n_f4(const Mat3<float>*, Quat<float>*, std::size_t) { return 0; }
inline std::size_t from_matrix_n_d4(const Mat3<double>*, Quat<double>*, std::size_t) { return 0; }
inline std::size_t rotate_aos_d(const Rotation<double>&, const Vec3<double>*, Vec3<double>*, std::size_t) {
  return 0;
}
inline std::size_t rotate_soa_d(const Rotation<double>&, Vec3SoaConst<double>, Vec3Soa<double>, std::size_t) {
  return 0;
}
inline void rotate_soa_f4(const RotationW<float>&, Vec3SoaConst<float>, Vec3Soa<float>, std::size_t) {}
inline std::size_t rotate_aos_f4(const RotationW<float>&, const Vec3<float>*, Vec3<float>*, std::size_t) { return 0; }
#endif
}  // namespace detail

// out[i] = rotate(q, v[i]) (the rotation of q/|q|; a zero q is the identity).
// Contract: non-finite q -> every out[i] all NaN; non-finite v[i] -> out[i] all NaN.
template <class T>
inline void rotate_batch(const Quat<T>& q, std::span<const Vec3<T>> v, std::span<Vec3<T>> out) {
  const std::size_t n = std::min(v.size(), out.size());
  if (!detail::finite(q)) [[unlikely]] {
    std::fill_n(out.begin(), n, detail::nan_vec<T>());
    return;
  }
  const detail::Rotation<T> r(q);  // as qc::rotate: bitwise its results
  std::size_t head = 0;  // elements done by the vector kernel (a multiple of 4)
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, float>) head = detail::rotate_aos_f4(r.wide(), v.data(), out.data(), n);
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, double>) head = detail::rotate_aos_d(r, v.data(), out.data(), n);
  for (std::size_t i = head; i < n; ++i) out[i] = r.apply(v[i].x, v[i].y, v[i].z);
}

// SoA form: out.x[i], out.y[i], out.z[i] = rotate(q, (v.x[i], v.y[i], v.z[i])).
template <class T>
inline void rotate_batch(const Quat<T>& q, Vec3SoaConst<T> v, Vec3Soa<T> out) {
  const std::size_t n = std::min(v.n, out.n);
  if (!detail::finite(q)) [[unlikely]] {
    std::fill_n(out.x, n, detail::nan<T>());
    std::fill_n(out.y, n, detail::nan<T>());
    std::fill_n(out.z, n, detail::nan<T>());
    return;
  }
  const detail::Rotation<T> r(q);
  std::size_t head = 0;  // elements done by the vector kernel (a multiple of 4)
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, float>) {
    head = n - n % 4;
    detail::rotate_soa_f4(r.wide(), v, out, head);
  }
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, double>) head = detail::rotate_soa_d(r, v, out, n);
  for (std::size_t i = head; i < n; ++i) {
    const Vec3<T> o = r.apply(v.x[i], v.y[i], v.z[i]);
    out.x[i] = o.x;
    out.y[i] = o.y;
    out.z[i] = o.z;
  }
}

// out[i] = rotate(q[i], v[i]).
template <class T>
inline void rotate_batch(std::span<const Quat<T>> q, std::span<const Vec3<T>> v, std::span<Vec3<T>> out) {
  const std::size_t n = std::min({q.size(), v.size(), out.size()});
  std::size_t head = 0;  // elements done by the vector kernel
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, float>) head = detail::rotate_nxn_f4(q.data(), v.data(), out.data(), n);
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, double>) head = detail::rotate_nxn_d(q.data(), v.data(), out.data(), n);
  for (std::size_t i = head; i < n; ++i) out[i] = rotate(q[i], v[i]);
}

// out[i] = mul(p[i], q[i]).
template <class T>
inline void mul_batch(std::span<const Quat<T>> p, std::span<const Quat<T>> q, std::span<Quat<T>> out) {
  const std::size_t n = std::min({p.size(), q.size(), out.size()});
  std::size_t head = 0;  // elements done by the vector kernel
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, float>) head = detail::mul_n_f(p.data(), q.data(), out.data(), n);
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, double>) head = detail::mul_n_d(p.data(), q.data(), out.data(), n);
  for (std::size_t i = head; i < n; ++i) out[i] = mul(p[i], q[i]);
}

// out[i] = from_matrix(m[i]).
template <class T>
inline void from_matrix_batch(std::span<const Mat3<T>> m, std::span<Quat<T>> out) {
  const std::size_t n = std::min(m.size(), out.size());
  std::size_t head = 0;  // elements done by the vector kernel
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, float>) head = detail::from_matrix_n_f4(m.data(), out.data(), n);
  if constexpr (detail::have_soa_kernel && std::is_same_v<T, double>) head = detail::from_matrix_n_d4(m.data(), out.data(), n);
  for (std::size_t i = head; i < n; ++i) out[i] = from_matrix(m[i]);
}

}  // namespace qc
