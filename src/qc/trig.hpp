// Math in every working type, by overload: sincos_x, atan2_x, sqrt_x (and
// sin_x for long double), and four lanes at a time sincos4_x, atan2_4_x (the
// __float128 overloads of the slow paths live in qc/exact.hpp).
//
// long double (the working type of the double ops): sin, cos and atan2 by
// the double-double kernels of qc/trig_dd.hpp (AVX2+FMA; libm for the
// arguments they decline), sqrt by libm.
// double (the working type of the float ops): sincos_x, atan2_x and the
// four-lane forms are the AVX2+FMA kernels below (one value: the other lanes
// repeat it), because glibc's double sin plus cos and atan2 cost 9 and 17 ns
// a call on the 2026-12-13 Xeon bench machine (20 and 24 on the AMD EPYC one)
// and were most of the time of from_euler, euler_to_matrix, to_euler and
// slerp<float>, which need three of them each. The kernels cost about one call for four lanes. The float ops
// need a value a few double ulps (2^-52) from the true one, 2^29 times finer
// than float's ulp; the kernels give that (<= 2 ulps; tests/src/test_trig.cpp
// measures them against long double libm) and hand to libm the lanes where
// their error analysis does not hold, and all lanes on a CPU or compiler
// without AVX2+FMA (chosen at run time).
//
// Every function that touches the 32-byte vector type is compiled for
// AVX2+FMA (the target attribute, repeated on each: passing such a vector
// between functions of different targets changes the ABI, which Clang
// rejects). FMA contraction of a*b+c only removes roundings, so the error
// analysis below holds with or without it.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "qc/fma.hpp"
#include "qc/trig_dd.hpp"

namespace qc::detail {

inline long double sqrt_x(long double x) { return std::sqrt(x); }
inline double sqrt_x(double x) { return std::sqrt(x); }

namespace trig {

// fdlibm's minimax polynomials on |r| <= pi/4 (Sun Microsystems 1993, k_sin.c
// and k_cos.c, as carried by musl and FreeBSD): sin(r) = r + r^3 (S1 + z S(z)),
// cos(r) = 1 - z/2 + z^2 C(z), z = r^2, each fit better than 2^-58 relative.
inline constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                        S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                        S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
inline constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                        C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                        C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
// Cody-Waite: pio2_1 holds the first 33 bits of pi/2, pio2_1t the rest rounded
// to double (fdlibm e_rem_pio2.c); N by round_magic (qc/fma.hpp).
inline constexpr double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11,
                        inv_pio2 = 6.36619772367581382433e-01;
// fdlibm's second 33 bits of pi/2 and the rest after them rounded to double
// (pi/2 - pio2_1 - pio2_2 - pio2_2t below 2^-122).
inline constexpr double pio2_2 = 6.07710050630396597660e-11, pio2_2t = 2.02226624879595063154e-21;

// fdlibm's atan (s_atan.c): atan(t) = t - t (z P1(w) + w P2(w)), z = t^2,
// w = z^2, a minimax fit on |t| <= 7/16 better than 2^-57 relative; atan(1/2),
// atan(1), pi/2 and pi split as hi + lo (lo below hi's ulp).
inline constexpr double aT[11] = {3.33333333333329318027e-01,  -1.99999999998764832476e-01,
                                  1.42857142725034663711e-01,  -1.11111104054623557880e-01,
                                  9.09088713343650656196e-02,  -7.69187620504482999495e-02,
                                  6.66107313738753120669e-02,  -5.83357013379057348645e-02,
                                  4.97687799461593236017e-02,  -3.65315727442169155270e-02,
                                  1.62858201153657823623e-02};
inline constexpr double atan_half_hi = 4.63647609000806093515e-01, atan_half_lo = 2.26987774529616870924e-17,
                        atan_one_hi = 7.85398163397448278999e-01, atan_one_lo = 3.06161699786838301793e-17,
                        pio2_hi = 1.57079632679489655800e+00, pio2_lo = 6.12323399573676603587e-17,
                        pi_hi = 3.14159265358979311600e+00, pi_lo = 1.22464679914735317720e-16;

#if defined(__GNUC__) && defined(__x86_64__)
typedef double f64x4 __attribute__((vector_size(32)));
typedef long long i64x4 __attribute__((vector_size(32)));
inline constexpr long long sign_bit = (long long)(1ULL << 63);

__attribute__((target("avx2,fma"))) inline i64x4 bits(f64x4 x) { return (i64x4)x; }
__attribute__((target("avx2,fma"))) inline f64x4 from_bits(i64x4 b) { return (f64x4)b; }
__attribute__((target("avx2,fma"))) inline f64x4 splat(double v) { return f64x4{} + v; }
// Lane-wise m ? a : b for an all-ones/all-zeros mask (what a comparison
// gives): one vblendvpd on the mask's sign bits. (The bitwise and/or form
// became one only where GCC saw the mask come from a vector-extension
// compare, not from the quiet compares' intrinsic: atan2_4 grew by six
// instructions.)
__attribute__((target("avx2,fma"))) inline f64x4 select(i64x4 m, f64x4 a, f64x4 b) {
  return f64x4(_mm256_blendv_pd(__m256d(b), __m256d(a), __m256d(m)));
}
__attribute__((target("avx2,fma"))) inline f64x4 abs(f64x4 x) { return from_bits(bits(x) & ~sign_bit); }
__attribute__((target("avx2,fma"))) inline void store(f64x4 v, double (&a)[4]) { std::memcpy(a, &v, sizeof v); }
// Bit i of the result: lane i of the mask is set (its sign bit: one
// vmovmskpd, where reading the lanes one by one took a third of from_euler's
// kernel).
__attribute__((target("avx2,fma"))) inline int lanes(i64x4 m) { return _mm256_movemask_pd(__m256d(m)); }
// cmp_pd (qc/fma.hpp) on the lane types: a P b for a quiet predicate P
// (the vector operators' <, <=, >, >= are the signalling ones).
template <int P>
__attribute__((target("avx2,fma"), always_inline)) inline i64x4 quiet(f64x4 a, f64x4 b) {
  return i64x4(cmp_pd<P>(__m256d(a), __m256d(b)));
}

// sin x and cos x; returns the lanes whose error analysis holds.
// Reduction x = n pi/2 + r: for |x| <= 2^19, |n| < 2^19, so n pio2_1 is exact
// (19 + 33 bits) and so is x - n pio2_1 (Sterbenz: within a factor 2 of each
// other, or n == 0); what remains is the rounding of n pio2_1t and of the
// subtraction and n times pio2_1t's own error: |r - r_true| <= 2^-53 |r| +
// 2^-66. Where r is below 2^-10 from n != 0 (x next to a nonzero multiple of
// pi/2, where 2^-66 is no longer small against r), a second step (below)
// reduces it again, off the hot path. Declined: |x| > 2^19 (and NaN, Inf),
// and r below 2^-44 after the second step. Then sin r (the leading r kept out of the polynomial: a tiny r
// returns itself) and cos r (1 - z/2 formed as w plus its exact rounding error
// (1 - w) - z/2, musl's __cos); n mod 4 rotates them by quarter turns: swapped
// when n is odd, sin negated when n & 2, cos when (n + 1) & 2 -- on the bits,
// with no branch, since n is as random as x.
// The inputs come by value, in registers: read from the caller's array of
// four separately stored doubles as one 32-byte load they would defeat store
// forwarding (measured: 26 instead of 10 ns a call on the bench machine).
// (sincos4_v: the same on a vector, results in registers, for kernels that
// go on computing with them.) The mask is about relative error: on every
// lane with |x| <= 2^19, declined or not, the reduction bound above holds,
// so sin and cos are within ~2u = 2^-52 absolute (test_trig.cpp:
// SinCosAbsoluteErrorOnEveryLaneInReach, 1.04u measured). euler_to_matrix's
// kernel (qc/simd_euler.hpp) relies on that and ignores the mask there.
// Relative = false skips the second step (and its branch) for a caller that
// ignores the mask (it needs only the absolute bound, which holds either way).
template <bool Relative = true>
__attribute__((target("avx2,fma"), always_inline)) inline int sincos4_v(f64x4 x, f64x4& s, f64x4& c) {
  const f64x4 fn = (x * inv_pio2 + round_magic) - round_magic;
  f64x4 r = (x - fn * pio2_1) - fn * pio2_1t;
  const i64x4 in_reach = quiet<_CMP_LE_OQ>(abs(x), splat(0x1p19));
  i64x4 away = quiet<_CMP_GE_OQ>(abs(r), splat(0x1p-10));
  const i64x4 near = ~away & quiet<_CMP_NEQ_OQ>(fn, f64x4{}) & in_reach;
  if (Relative && lanes(near) != 0) [[unlikely]] {
    // x next to a nonzero multiple of pi/2 (the half turns of from_euler's
    // and from_axis_angle's half angles): pi/2 to 2 x 33 bits plus a rest,
    // fdlibm's second step, with the subtraction's error kept exactly by
    // TwoSum (t and n pio2_2 need not be ordered): n pio2_2 is exact (19 +
    // 33 bits), t - n pio2_2 = r1 + e1 exactly, and what remains is the
    // rounding of n pio2_2t (<= 2^-104: |n| <= 2^18.4, |n pio2_2t| < 2^-50),
    // of e1 - that (<= 2^-104 + 2^-106 |r1|) and of the final sum (2^-53 |r|),
    // and n times the rest's error (<= 2^-104.5): |r - r_true| <= 2^-53 |r|
    // + 2^-102, stated as 2^-100. Taken where |r| >= 2^-44, so the absolute
    // part is at most 2^-56 |r|, as the first step's 2^-66 is at |r| >= 2^-10.
    const f64x4 t = x - fn * pio2_1, p = fn * pio2_2;
    const f64x4 r1 = t - p, v = r1 - t, e1 = (t - (r1 - v)) - (p + v);
    const f64x4 r2 = r1 + (e1 - fn * pio2_2t);
    r = select(near, r2, r);
    away = away | (near & quiet<_CMP_GE_OQ>(abs(r2), splat(0x1p-44)));
  }
  const f64x4 z = r * r, z2 = z * z, z4 = z2 * z2;
  // The tails S(z) and C(z) in Estrin's scheme, three products deep where
  // Horner's rule is six (fdlibm's own k_sin/k_cos split them in two): the
  // kernels calling this wait on its latency. Their rounding moves only the
  // tail, below |r^3| / 6, by a few of its ulps -- the same bound as Horner's.
  const f64x4 s_tail = ((S1 + z * S2) + z2 * (S3 + z * S4)) + z4 * (S5 + z * S6);
  const f64x4 c_tail = ((C1 + z * C2) + z2 * (C3 + z * C4)) + z4 * (C5 + z * C6);
  // sin r carries the sign of r, zeros included (sin(-0) = -0, which the sum
  // alone would turn into +0).
  const f64x4 sr_sum = r + r * z * s_tail;
  const f64x4 sr = from_bits((bits(sr_sum) & ~sign_bit) | (bits(r) & sign_bit));
  const f64x4 hz = 0.5 * z, w = 1.0 - hz;
  const f64x4 cr = w + (((1.0 - w) - hz) + z2 * c_tail);
  const i64x4 n = bits(fn + round_magic);  // the low bits hold n (two's complement)
  const i64x4 odd = i64x4{} - (n & 1);
  s = from_bits(bits(select(odd, cr, sr)) ^ ((n & 2) << 62));
  c = from_bits(bits(select(odd, sr, cr)) ^ (((n + 1) & 2) << 62));
  // (Quiet compares: a quiet NaN x raises nothing.)
  return lanes(in_reach & ((fn == 0.0) | away));
}
__attribute__((target("avx2,fma"))) inline int sincos4(double x0, double x1, double x2, double x3, double (&sa)[4],
                                                        double (&ca)[4]) {
  f64x4 s, c;
  const int ok = sincos4_v(f64x4{x0, x1, x2, x3}, s, c);
  store(s, sa);
  store(c, ca);
  return ok;
}

// atan2(y, x) with one division; returns the lanes it covers.
// With a = min(|x|,|y|) <= b = max: atan(a/b) in [0, pi/4] is atan(c) +
// atan(t), t = (a - c b)/(b + c a), for c = 0, 1/2 or 1 as a/b lies below
// 7/16, below 11/16, or above (fdlibm's intervals; then |t| <= 7/16). a - c b
// is exact (c b is, then Sterbenz: a lies within a factor 2 of c b on c's
// interval), so t carries only the roundings of the denominator and the
// quotient. Then the octant as K + sigma angle: pi/2 - angle when |y| > |x|,
// pi minus that when x < 0, the sign of y. Declined outside 2^-1000 < b <
// 2^1000 (zeros, infinities, a NaN x, and c b or b + c a leaving the normal
// range); a NaN y with x in range is kept and gives NaN, as it should.
__attribute__((target("avx2,fma"))) inline int atan2_4(double y0, double y1, double y2, double y3, double x0,
                                                        double x1, double x2, double x3, double (&out)[4]) {
  const f64x4 y = {y0, y1, y2, y3}, x = {x0, x1, x2, x3};
  const f64x4 ax = abs(x), ay = abs(y);
  const i64x4 steep = quiet<_CMP_GT_OQ>(ay, ax), neg = quiet<_CMP_LT_OQ>(x, f64x4{});
  const f64x4 a_in = select(steep, ax, ay), b_in = select(steep, ay, ax);  // min and max
  // Declined lanes compute atan2(0, 1) instead: 0/0 or Inf arithmetic there
  // would raise FE_INVALID where libm's atan2 raises nothing (atan2(0, 0)).
  const i64x4 ok = quiet<_CMP_GT_OQ>(b_in, splat(0x1p-1000)) & quiet<_CMP_LT_OQ>(b_in, splat(0x1p1000));
  const f64x4 a = select(ok, a_in, f64x4{}), b = select(ok, b_in, splat(1.0));
  const i64x4 half = quiet<_CMP_GE_OQ>(a, 0.4375 * b), one = quiet<_CMP_GE_OQ>(a, 0.6875 * b);
  const f64x4 c = select(one, splat(1.0), select(half, splat(0.5), f64x4{}));
  const f64x4 t = (a - c * b) / (b + c * a);
  const f64x4 z = t * t, w = z * z;
  const f64x4 s1 = z * (aT[0] + w * (aT[2] + w * (aT[4] + w * (aT[6] + w * (aT[8] + w * aT[10])))));
  const f64x4 s2 = w * (aT[1] + w * (aT[3] + w * (aT[5] + w * (aT[7] + w * aT[9]))));
  const f64x4 hi = select(one, splat(atan_one_hi), select(half, splat(atan_half_hi), f64x4{})),
              lo = select(one, splat(atan_one_lo), select(half, splat(atan_half_lo), f64x4{}));
  const f64x4 ang = hi - ((t * (s1 + s2) - lo) - t);
  const f64x4 k_hi = select(steep, splat(pio2_hi), select(neg, splat(pi_hi), f64x4{})),
              k_lo = select(steep, splat(pio2_lo), select(neg, splat(pi_lo), f64x4{}));
  const f64x4 signed_ang = from_bits(bits(ang) ^ ((steep ^ neg) & sign_bit));
  const f64x4 r = k_hi + (k_lo + signed_ang);
  store(from_bits((bits(r) & ~sign_bit) | (bits(y) & sign_bit)), out);
  return lanes(ok);
}

#endif

}  // namespace trig

// Four lanes: the kernel where it applies, libm for each lane it declines.
inline void sincos4_x(const double (&x)[4], double (&s)[4], double (&c)[4]) {
  int ok = 0;
#if defined(__GNUC__) && defined(__x86_64__)
  if (use_fma_kernels()) ok = trig::sincos4(x[0], x[1], x[2], x[3], s, c);
#endif
  if (ok != 0xF) [[unlikely]]
    for (int i = 0; i < 4; ++i)
      if (!(ok >> i & 1)) s[i] = std::sin(x[i]), c[i] = std::cos(x[i]);
}
inline void atan2_4_x(const double (&y)[4], const double (&x)[4], double (&r)[4]) {
  int ok = 0;
#if defined(__GNUC__) && defined(__x86_64__)
  if (use_fma_kernels()) ok = trig::atan2_4(y[0], y[1], y[2], y[3], x[0], x[1], x[2], x[3], r);
#endif
  if (ok != 0xF) [[unlikely]]
    for (int i = 0; i < 4; ++i)
      if (!(ok >> i & 1)) r[i] = std::atan2(y[i], x[i]);
}
// One value through the four-lane kernels (the other lanes repeat it): a
// call of the kernel costs about half of libm's on the bench machine.
inline void sincos_x(double x, double& s, double& c) {
#if defined(__GNUC__) && defined(__x86_64__)
  double s4[4], c4[4];
  if (use_fma_kernels() && (trig::sincos4(x, x, x, x, s4, c4) & 1)) {
    s = s4[0], c = c4[0];
    return;
  }
#endif
  s = std::sin(x), c = std::cos(x);
}
inline double atan2_x(double y, double x) {
#if defined(__GNUC__) && defined(__x86_64__)
  double r[4];
  if (use_fma_kernels() && (trig::atan2_4(y, y, y, y, x, x, x, x, r) & 1)) return r[0];
#endif
  return std::atan2(y, x);
}

// long double (the working type of the double ops): the double-double kernels
// of qc/trig_dd.hpp where they apply (sin and cos within 0.5 + 2^-10 long
// double ulps, atan2 within 0.5 + 2^-14), libm's sinl, cosl and atan2l for
// each lane they decline and on CPUs without AVX2+FMA.
#if defined(__GNUC__) && defined(__x86_64__)
namespace trig_dd {
// x = h + l exactly (a long double's 64 bits fit in two doubles) where x is 0
// or lo <= |x| <= hi (the kernel's range); elsewhere h = NaN, l = 0, which the
// kernel declines -- without converting x, whose rounding to double could
// raise FE_OVERFLOW or FE_UNDERFLOW where libm raises neither (the
// comparisons are the quiet ones: a NaN x raises nothing).
inline void split(long double x, double& h, double& l, double lo, double hi) {
  const long double a = std::fabs(x);
  if (!(x == 0 || (std::isgreaterequal(a, (long double)lo) && std::islessequal(a, (long double)hi)))) [[unlikely]] {
    h = __builtin_nan(""), l = 0;
    return;
  }
  h = double(x);
  l = double(x - (long double)h);
}
// Four lanes in and out through 8-byte loads and stores: the x87 stores
// before and loads after forward from those, where a 32-byte load or store
// of the same four doubles stalls (the stores measured: sincos_x 70 -> 50 ns
// a call).
__attribute__((target("avx2,fma"), always_inline)) inline __m256d load_lanes(const double* a) {
  return _mm256_set_m128d(_mm_loadh_pd(_mm_load_sd(a + 2), a + 3), _mm_loadh_pd(_mm_load_sd(a), a + 1));
}
// One argument (Lanes == 1): a[0] in every lane.
template <int Lanes>
__attribute__((target("avx2,fma"), always_inline)) inline __m256d load_lanes(const double (&a)[4]) {
  if constexpr (Lanes == 1)
    return _mm256_set1_pd(a[0]);
  else
    return load_lanes(a + 0);
}
__attribute__((target("avx2,fma"), always_inline)) inline void store_lanes(__m256d v, double* a) {
  const __m128d low = _mm256_castpd256_pd128(v), high = _mm256_extractf128_pd(v, 1);
  _mm_storel_pd(a, low), _mm_storeh_pd(a + 1, low), _mm_storel_pd(a + 2, high), _mm_storeh_pd(a + 3, high);
}
// The kernels on four split arguments; their first `Lanes` lanes back to
// long double, each hi + lo rounded once.
template <int Lanes>
__attribute__((target("avx2,fma"))) inline int sincos_ld(const double (&h)[4], const double (&l)[4], long double* s,
                                                         long double* c) {
  __m256d sh, sl, ch, cl;
  const int ok = sincos_dd4(load_lanes<Lanes>(h), load_lanes<Lanes>(l), sh, sl, ch, cl);
  double a[4], b[4], d[4], e[4];
  store_lanes(sh, a), store_lanes(sl, b), store_lanes(ch, d), store_lanes(cl, e);
  for (int i = 0; i < Lanes; ++i) s[i] = (long double)a[i] + b[i], c[i] = (long double)d[i] + e[i];
  return ok;
}
template <int Lanes>
__attribute__((target("avx2,fma"))) inline int atan2_ld(const double (&yh)[4], const double (&yl)[4],
                                                        const double (&xh)[4], const double (&xl)[4], long double* r) {
  __m256d rh, rl;
  const int ok =
      atan2_dd4(load_lanes<Lanes>(yh), load_lanes<Lanes>(yl), load_lanes<Lanes>(xh), load_lanes<Lanes>(xl), rh, rl);
  double a[4], b[4];
  store_lanes(rh, a), store_lanes(rl, b);
  for (int i = 0; i < Lanes; ++i) r[i] = (long double)a[i] + b[i];
  return ok;
}
}  // namespace trig_dd
#endif

inline void sincos4_x(const long double (&x)[4], long double (&s)[4], long double (&c)[4]) {
  int ok = 0;
#if defined(__GNUC__) && defined(__x86_64__)
  if (use_fma_kernels()) {
    double h[4], l[4];
    for (int i = 0; i < 4; ++i) trig_dd::split(x[i], h[i], l[i], trig_dd::sincos_min, trig_dd::sincos_max);
    ok = trig_dd::sincos_ld<4>(h, l, s, c);
  }
#endif
  if (ok != 0xF) [[unlikely]]
    for (int i = 0; i < 4; ++i)
      if (!(ok >> i & 1)) s[i] = std::sin(x[i]), c[i] = std::cos(x[i]);
}
inline void sincos_x(long double x, long double& s, long double& c) {
#if defined(__GNUC__) && defined(__x86_64__)
  if (use_fma_kernels()) {
    double h[4], l[4];
    trig_dd::split(x, h[0], l[0], trig_dd::sincos_min, trig_dd::sincos_max);
    if (trig_dd::sincos_ld<1>(h, l, &s, &c) & 1) return;
  }
#endif
  s = std::sin(x), c = std::cos(x);
}
inline long double sin_x(long double x) {
  long double s, c;
  sincos_x(x, s, c);
  return s;
}
inline void atan2_4_x(const long double (&y)[4], const long double (&x)[4], long double (&r)[4]) {
  int ok = 0;
#if defined(__GNUC__) && defined(__x86_64__)
  if (use_fma_kernels()) {
    double yh[4], yl[4], xh[4], xl[4];
    for (int i = 0; i < 4; ++i)
      trig_dd::split(y[i], yh[i], yl[i], trig_dd::atan2_min, trig_dd::atan2_max),
          trig_dd::split(x[i], xh[i], xl[i], trig_dd::atan2_min, trig_dd::atan2_max);
    ok = trig_dd::atan2_ld<4>(yh, yl, xh, xl, r);
  }
#endif
  if (ok != 0xF) [[unlikely]]
    for (int i = 0; i < 4; ++i)
      if (!(ok >> i & 1)) r[i] = std::atan2(y[i], x[i]);
}
inline long double atan2_x(long double y, long double x) {
#if defined(__GNUC__) && defined(__x86_64__)
  if (use_fma_kernels()) {
    double yh[4], yl[4], xh[4], xl[4];
    trig_dd::split(y, yh[0], yl[0], trig_dd::atan2_min, trig_dd::atan2_max);
    trig_dd::split(x, xh[0], xl[0], trig_dd::atan2_min, trig_dd::atan2_max);
    long double r;
    if (trig_dd::atan2_ld<1>(yh, yl, xh, xl, &r) & 1) return r;
  }
#endif
  return std::atan2(y, x);
}

}  // namespace qc::detail
