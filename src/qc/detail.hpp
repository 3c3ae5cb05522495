// Internal helpers shared by the qc op headers: the wide working type, the
// finiteness check of the bad-input contract, and accurate kernels.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "qc/simd.hpp"
#include "qc/types.hpp"

namespace qc::detail {

// Working precision. Every op computes in wide_t<T> and rounds to T once at the
// end, so the result carries (almost) only the final rounding:
//   * float  -> double: products of two floats are exact in double (24+24 <= 53
//     bits), so sums of products carry a relative error of a few 2^-53, far
//     below float's 2^-24.
//   * double -> long double (x86-64: 80-bit, 64-bit mantissa): 11 extra bits, so
//     the accumulated rounding of a short sum of products or of a libm call stays
//     well below half an ulp of double.
// The exponent range of the wide type also covers the squares of T's extreme
// values (float: 2^±298 inside double; double: 2^±2148 inside long double),
// which is why norm/normalize/inverse need no explicit rescaling on x86-64.
template <class T>
struct wide;
template <>
struct wide<float> {
  using type = double;
};
template <>
struct wide<double> {
  using type = long double;
};
template <class T>
using wide_t = typename wide<T>::type;

// True when the squares of every finite T (down to the smallest subnormal) and
// sums of four of them are finite and nonzero in wide_t<T>. When false (e.g. a
// platform where long double == double), the ops rescale by a power of two.
template <class T>
inline constexpr bool wide_covers_squares =
    std::numeric_limits<wide_t<T>>::max_exponent >= 2 * std::numeric_limits<T>::max_exponent + 2 &&
    std::numeric_limits<wide_t<T>>::min_exponent - std::numeric_limits<wide_t<T>>::digits <=
        2 * (std::numeric_limits<T>::min_exponent - std::numeric_limits<T>::digits) - 2;

template <class T>
constexpr T nan() {
  return std::numeric_limits<T>::quiet_NaN();
}
template <class T>
constexpr Quat<T> nan_quat() {
  return {nan<T>(), nan<T>(), nan<T>(), nan<T>()};
}
template <class T>
constexpr Vec3<T> nan_vec() {
  return {nan<T>(), nan<T>(), nan<T>()};
}

// Output sign convention: w >= 0; when w == 0, the first nonzero of x, y, z is
// positive. Applied to the rounded T values.
template <class T>
inline Quat<T> canonical_sign(Quat<T> q) {
  // A multiply by the sign of w, not a branch on it: for random rotations the
  // sign is random and a mispredicted branch costs ~20 cycles. w == 0 (exact
  // half turns) is rare and takes the branch.
  T s = std::copysign(T(1), q.w);
  if (q.w == T(0)) [[unlikely]]
    s = (q.x < T(0) || (q.x == T(0) && (q.y < T(0) || (q.y == T(0) && q.z < T(0))))) ? T(-1) : T(1);
  return {s * q.x + T(0), s * q.y + T(0), s * q.z + T(0), s * q.w + T(0)};  // -0 -> +0
}

// One branch for "is every input finite?": for double, the largest |x| by
// its bits below Inf's (finite() below); otherwise x - x is 0 for finite x
// and NaN for +-Inf and NaN, and a sum containing a NaN is NaN. (Requires
// IEEE semantics: do not compile with -ffinite-math-only / -ffast-math.)
// Pairwise (tree) sum of d[B, E), unrolled at compile time.
template <class C, std::size_t N, std::size_t B = 0, std::size_t E = N>
inline C tree_sum(const C (&d)[N]) {
  if constexpr (E - B == 1) {
    return d[B];
  } else {
    constexpr std::size_t M = B + (E - B) / 2;
    return tree_sum<C, N, B, M>(d) + tree_sum<C, N, M, E>(d);
  }
}
// The largest of d[B, E), the same tree.
template <std::size_t N, std::size_t B = 0, std::size_t E = N>
inline std::uint64_t tree_max(const std::uint64_t (&d)[N]) {
  if constexpr (E - B == 1) {
    return d[B];
  } else {
    constexpr std::size_t M = B + (E - B) / 2;
    return std::max(tree_max<N, B, M>(d), tree_max<N, M, E>(d));
  }
}
// The sum is a tree, so its latency is ~log2(n) adds, not n (a serial chain of
// 16 dependent float ops sat on the critical path of every op). For double,
// the largest |x| by its bits (integers) below Inf's: clang-14 vectorises
// the tree of x - x with unsubtracted inputs in a lane (an addpd of a raw
// entry with itself, 2 DBL_MAX for finite(Mat3)), which overflowed and
// raised FE_OVERFLOW on a quiet NaN matrix (subjects.Flags under clang);
// integer operations raise no flag whatever the compiler does with them.
template <class... T>
inline bool finite(T... xs) {
  using C = std::common_type_t<T...>;
  if constexpr (std::is_same_v<C, double>) {
    const std::uint64_t b[] = {(std::bit_cast<std::uint64_t>(C(xs)) & 0x7FFFFFFFFFFFFFFFu)...};
    return tree_max(b) < 0x7FF0000000000000u;
  } else {
    const C d[] = {(xs - xs)...};
    const C s = tree_sum(d);
    return s == s;
  }
}
template <class T>
inline bool finite(const Quat<T>& q) {
  if constexpr (have_sse2 && std::is_same_v<T, float>)
    return finite_ps(load(q));
  else
    return finite(q.x, q.y, q.z, q.w);
}
// Both quaternions finite (one vector check for float).
template <class T>
inline bool finite(const Quat<T>& p, const Quat<T>& q) {
  if constexpr (have_sse2 && std::is_same_v<T, float>)
    return finite_ps(load(p), load(q));
  else
    return finite(p.x, p.y, p.z, p.w, q.x, q.y, q.z, q.w);
}
template <class T>
inline bool finite(const Vec3<T>& v) {
  return finite(v.x, v.y, v.z);
}
template <class T>
inline bool finite(const Mat3<T>& m) {
  return finite(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2));
}

// Quaternion in a working type, with the operations the ops need.
template <class W>
struct QuatW {
  W x, y, z, w;
};

template <class W, class T>
inline QuatW<W> widen(const Quat<T>& q) {
  return {W(q.x), W(q.y), W(q.z), W(q.w)};
}
template <class T, class W>
inline Quat<T> narrow(const QuatW<W>& q) {
  return {T(q.x), T(q.y), T(q.z), T(q.w)};
}

template <class W>
inline QuatW<W> mul_w(const QuatW<W>& p, const QuatW<W>& q) {
  return {p.w * q.x + q.w * p.x + (p.y * q.z - p.z * q.y), p.w * q.y + q.w * p.y + (p.z * q.x - p.x * q.z),
          p.w * q.z + q.w * p.z + (p.x * q.y - p.y * q.x), p.w * q.w - (p.x * q.x + p.y * q.y + p.z * q.z)};
}

template <class W>
inline W norm2_w(const QuatW<W>& q) {
  return q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
}

// q / |q| in the working type; zero -> identity.
template <class W>
inline QuatW<W> normalize_w(const QuatW<W>& q) {
  const W n2 = norm2_w(q);
  if (n2 == W(0)) [[unlikely]]
    return {W(0), W(0), W(0), W(1)};
  const W n = std::sqrt(n2);
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

#if defined(__SSE2__)
// The double working type (float ops): the same quotients in two packed
// divisions instead of four scalar ones (IEEE division is correctly rounded
// either way, so the bits are those of the template), which halves the cost of
// the divider, the bottleneck of normalize, from_matrix and nlerp.
inline QuatW<double> normalize_w(const QuatW<double>& q) {
  const double n2 = norm2_w(q);
  if (n2 == 0.0) [[unlikely]]
    return {0.0, 0.0, 0.0, 1.0};
  const __m128d n = _mm_set1_pd(std::sqrt(n2));
  const __m128d xy = _mm_div_pd(_mm_set_pd(q.y, q.x), n), zw = _mm_div_pd(_mm_set_pd(q.w, q.z), n);
  return {_mm_cvtsd_f64(xy), _mm_cvtsd_f64(_mm_unpackhi_pd(xy, xy)), _mm_cvtsd_f64(zw),
          _mm_cvtsd_f64(_mm_unpackhi_pd(zw, zw))};
}
#endif

// Scale factor exponent e such that v * 2^-e has its largest |component| in
// [1, 2); 0 for the zero vector. Multiplying by 2^-e is exact (up to components
// that fall into the subnormal range, which are negligible next to the largest).
template <class T>
inline int unit_exponent(T a, T b, T c, T d = T(0)) {
  const T m = std::max(std::max(std::abs(a), std::abs(b)), std::max(std::abs(c), std::abs(d)));
  return m == T(0) ? 0 : std::ilogb(m);
}

// Exact product in W of two T values when W has room for the half-products
// (double -> x87 long double): a*b == p + e exactly, with no FMA (std::fma is a
// library call without -mfma). Each factor is split in W (Veltkamp) into a head
// of digits(T)/2 bits and a tail of at most digits(T) - digits(T)/2 + 1 bits, so
// every half-product is exact in W; Dekker's error chain is then exact too (all
// intermediate values are multiples of lsb(a)*lsb(b) within W's precision).
// Requires W's exponent range to hold the products (wide_covers_squares): no
// overflow or underflow, also for subnormal factors.
template <class T>
inline constexpr bool wide_two_product =
    wide_covers_squares<T> &&
    2 * (std::numeric_limits<T>::digits - std::numeric_limits<T>::digits / 2 + 1) <=
        std::numeric_limits<wide_t<T>>::digits;

template <class T, class W = wide_t<T>>
inline void split_w(W a, W& hi, W& lo) {
  constexpr int sigma = std::numeric_limits<W>::digits - std::numeric_limits<T>::digits / 2;
  constexpr W c = W(1ULL << sigma) + W(1);
  const W t = c * a;
  hi = t - (t - a);
  lo = a - hi;
}

// As two_product_w for W values of at most digits(T) + 1 bits (e.g. a midpoint
// between adjacent T values).
template <class T, class W = wide_t<T>>
inline void two_product_ww(W aw, W bw, W& p, W& e) {
  p = aw * bw;
  W ah, al, bh, bl;
  split_w<T>(aw, ah, al);
  split_w<T>(bw, bh, bl);
  e = (((ah * bh - p) + ah * bl) + al * bh) + al * bl;
}

template <class T, class W = wide_t<T>>
inline void two_product_w(T a, T b, W& p, W& e) {
  const W aw = W(a), bw = W(b);
  p = aw * bw;
  W ah, al, bh, bl;
  split_w<T>(aw, ah, al);
  split_w<T>(bw, bh, bl);
  e = (((ah * bh - p) + ah * bl) + al * bh) + al * bl;
}

// Cross product of two T vectors, accurate to a few ulps of wide_t<T> in every
// component, including under cancellation (nearly parallel inputs) and for
// subnormal inputs or products. For float, the products are exact in double and
// each component is a single rounding of an exact difference. For double, each
// product is split exactly in long double (p + e == a*b, two_product_w; no
// underflow in long double's range) and the difference is formed in long
// double: the p parts cancel exactly (Sterbenz) when they are close. Without a
// wide long double, products are split with an FMA and inputs must be scaled
// so the products neither overflow nor underflow double (see unit_exponent).
template <class T>
inline wide_t<T> diff_of_products(T a, T b, T c, T d) {
  using W = wide_t<T>;
  if constexpr (std::numeric_limits<W>::digits >= 2 * std::numeric_limits<T>::digits) {
    return W(a) * W(b) - W(c) * W(d);
  } else if constexpr (wide_two_product<T>) {
    W p1, e1, p2, e2;
    two_product_w(a, b, p1, e1);
    two_product_w(c, d, p2, e2);
    return (p1 - p2) + (e1 - e2);
  } else {
    const T p1 = a * b, p2 = c * d;
    const T e1 = std::fma(a, b, -p1), e2 = std::fma(c, d, -p2);
    return (W(p1) - W(p2)) + (W(e1) - W(e2));
  }
}

// s + e == a + b exactly (Knuth TwoSum; any order of magnitudes).
template <class W>
inline void two_sum(W a, W b, W& s, W& e) {
  s = a + b;
  const W bb = s - a;
  e = (a - (s - bb)) + (b - bb);
}
// s = (t0 + t1) + (t2 + t3); true when that sum is exact (TwoSum's error
// zero at each of its three additions), so s is the exact sum of the t_i
// (no overflow: products of T values, say). dot_exact's and the nlerp
// kernel's exact shortcut for structured inputs.
template <class W>
inline bool exact_pairwise_sum(const W (&t)[4], W& s) {
  W s01, e01, s23, e23, e;
  two_sum(t[0], t[1], s01, e01);
  two_sum(t[2], t[3], s23, e23);
  two_sum(s01, s23, s, e);
  return e01 == W(0) && e23 == W(0) && e == W(0);
}

// Nonoverlapping expansion of the exact sum of N values exact in W
// (Shewchuk's grow-expansion with zero elimination): h[0..m) in increasing
// magnitude, sum(h) == sum(t) exactly, so the sign of the sum is the sign of
// h[m-1]. (No overflow: the terms must be far enough below W's max, e.g.
// products of T values.)
template <class W, std::size_t N>
inline std::size_t grow_expansion(const W (&t)[N], W (&h)[N + 1], std::size_t n = N) {
  std::size_t m = 0;
  for (std::size_t j = 0; j < n; ++j) {
    W q = t[j];
    std::size_t k = 0;
    for (std::size_t i = 0; i < m; ++i) {
      W s, e;
      two_sum(q, h[i], s, e);
      if (e != W(0)) h[k++] = e;
      q = s;
    }
    if (q != W(0)) h[k++] = q;
    m = k;
  }
  return m;
}

// The exact sum rounded to W with a relative error of a few units of W's last
// place whatever the cancellation: the expansion's components added from the
// smallest.
template <class W, std::size_t N>
inline W exact_sum(const W (&t)[N]) {
  W h[N + 1];
  const std::size_t m = grow_expansion(t, h);
  W r = W(0);
  for (std::size_t i = 0; i < m; ++i) r += h[i];
  return r;
}

// Sign (-1, 0, 1) of sum(t) - x, exactly.
template <class W, std::size_t N>
inline int sign_of_sum_minus(const W (&t)[N], W x) {
  W u[N + 1];
  for (std::size_t i = 0; i < N; ++i) u[i] = t[i];
  u[N] = -x;
  W h[N + 2];
  const std::size_t m = grow_expansion(u, h);
  return m == 0 ? 0 : (h[m - 1] > W(0) ? 1 : -1);
}

// T has an even last significand bit (+-0 and +-Inf count as even: a tie at the
// overflow threshold rounds to Inf, as IEEE overflow does).
template <class T>
inline bool is_even(T c) {
  if (c == T(0) || std::isinf(c)) return true;
  const int ex = std::max(std::ilogb(c), std::numeric_limits<T>::min_exponent - 1);
  return std::fmod(std::ldexp(c, std::numeric_limits<T>::digits - 1 - ex), T(2)) == T(0);
}

// The exact sum of N values exact in W, correctly rounded to T (ties to even),
// subnormal results included. Rounding the W approximation to T can be wrong
// when the exact sum lies within a few W ulps of a midpoint between two T
// values: rounding twice (e.g. the float dot 2^-150-ish below a subnormal
// midpoint, found by the fuzzer). So the candidate c = T(exact_sum) is checked:
// the exact sum lies within about half an ulp of T of c, so the answer is c or
// its neighbour n toward the sum, decided by the exact sign of sum - midpoint
// (the midpoint of two T values is exact in W: digits(W) > digits(T)).
template <class T, class W, std::size_t N>
inline T round_exact_sum(const W (&t)[N]) {
  constexpr T big = std::numeric_limits<T>::max();
  T c = T(exact_sum(t));
  // Near overflow the wide approximation may round to +-Inf while the exact sum
  // is just below the overflow threshold max + ulp(max)/2: decide against it.
  if (std::isinf(c)) c = std::copysign(big, c);
  const int d = sign_of_sum_minus(t, W(c));
  if (d == 0) return c;
  const T n = std::nextafter(c, d > 0 ? std::numeric_limits<T>::infinity() : -std::numeric_limits<T>::infinity());
  // n == +-Inf: the threshold max + ulp(max)/2 plays the midpoint (a tie
  // rounds to Inf, as IEEE overflow does).
  const W mid = std::isinf(n) ? W(c) + (W(c) - W(std::nextafter(c, T(0)))) / W(2) : (W(c) + W(n)) / W(2);
  const int e = sign_of_sum_minus(t, mid);
  if (e == 0 && std::isinf(n)) return n;
  if (e == 0) return is_even(c) ? c : n;  // exact tie: the even one
  return e == d ? n : c;
}

template <class T>
inline Vec3<wide_t<T>> cross_accurate(const Vec3<T>& a, const Vec3<T>& b) {
  return {diff_of_products(a.y, b.z, a.z, b.y), diff_of_products(a.z, b.x, a.x, b.z),
          diff_of_products(a.x, b.y, a.y, b.x)};
}

template <class T>
inline Vec3<T> scale_by_pow2(const Vec3<T>& v, int e) {
  return {std::ldexp(v.x, e), std::ldexp(v.y, e), std::ldexp(v.z, e)};
}

template <class W>
inline W dot3(const Vec3<W>& a, const Vec3<W>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class W>
inline Vec3<W> cross3(const Vec3<W>& a, const Vec3<W>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <class W>
inline constexpr W pi = W(3.14159265358979323846264338327950288L);

}  // namespace qc::detail
