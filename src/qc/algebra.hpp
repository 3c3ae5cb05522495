// Quaternion algebra: mul, conjugate, inverse, norm, normalize, dot.
//
// Bad-input contract (all ops in this header): if any input component is NaN
// or +-Inf, every output component is NaN (one [[unlikely]] check per op).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "qc/detail.hpp"
#include "qc/exact.hpp"
#include "qc/fma.hpp"
#include "qc/simd.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
// The four components of p*q as exact expansions (sums of four exact products).
template <class T>
inline std::array<Expansion<8>, 4> mul_exact_terms(const Quat<T>& p, const Quat<T>& q) {
  return {prod(p.w, q.x) + prod(q.w, p.x) + prod(p.y, q.z) - prod(p.z, q.y),
          prod(p.w, q.y) + prod(q.w, p.y) + prod(p.z, q.x) - prod(p.x, q.z),
          prod(p.w, q.z) + prod(q.w, p.z) + prod(p.x, q.y) - prod(p.y, q.x),
          prod(p.w, q.w) - prod(p.x, q.x) - prod(p.y, q.y) - prod(p.z, q.z)};
}

// Scalar mul with certified rounding. Each component is four products summed
// in W: at most one rounding per product and three per sum, so |r - X| <= 4u S
// (u = 2^-digits(W), S = sum of |products|, no underflow in W); 8u (dot_err)
// also covers rounding r -+ err. The slow path is the exact expansion.
template <class T>
inline Quat<T> mul_certified(const Quat<T>& p, const Quat<T>& q);
}  // namespace detail

// Hamilton/Grassmann product p*q = [p_s q_v + q_s p_v + p_v x q_v, p_s q_s - p_v.q_v]
// ("rotation q, then rotation p"). Computed in wide_t<T> with an error bound:
// every component is within half an ulp of |p*q| of the exact product (normwise
// 0.5 ulp; correctly rounded wherever the bound decides it, i.e. always for
// float in practice), the rare undecided ones by exact arithmetic.
// Contract: NaN/Inf in p or q -> all NaN. Overflow of the true result -> Inf.
template <class T>
inline Quat<T> mul(const Quat<T>& p, const Quat<T>& q) {
  if constexpr (detail::have_sse2 && std::is_same_v<T, float>) {
    Quat<T> r;
    int s = 0;
    if constexpr (detail::have_fma_kernel)
      s = detail::use_fma_kernels() ? detail::mul_avx2(p, q, r) : detail::mul_ps(p, q, r);
    else
      s = detail::mul_ps(p, q, r);
    if (s > 0) [[likely]]
      return r;
    if (s < 0) [[unlikely]]
      return detail::nan_quat<T>();
    if constexpr (detail::have_fma_kernel)
      if (detail::use_fma_kernels() && detail::mul_avx2_open(p, q, r)) return r;
    return detail::mul_certified(p, q);
  }
  if constexpr (detail::have_fma_kernel && std::is_same_v<T, double>) {
    Quat<T> r;
    if (detail::use_fma_kernels() && detail::mul_fma(p, q, r)) [[likely]]
      return r;
  }
  if (!detail::finite(p, q)) [[unlikely]]
    return detail::nan_quat<T>();
  if constexpr (detail::certified<T>) {
    return detail::mul_certified(p, q);
  } else {
    using W = detail::wide_t<T>;
    return detail::narrow<T>(detail::mul_w(detail::widen<W>(p), detail::widen<W>(q)));
  }
}

// q* = [-v, w]. Exact. Contract: NaN/Inf -> all NaN.
template <class T>
inline Quat<T> conjugate(const Quat<T>& q) {
  if constexpr (detail::have_sse2 && std::is_same_v<T, float>) {
    if (!detail::finite(q)) [[unlikely]]
      return detail::nan_quat<T>();
    return detail::conjugate_ps(q);
  }
  if constexpr (detail::have_sse2 && std::is_same_v<T, double>) return detail::conjugate_pd(q);
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_quat<T>();
  return {-q.x, -q.y, -q.z, q.w};
}

namespace detail {
// Slow path of dot: the exact sum of the four exact products, correctly
// rounded to T (detail::round_exact_sum). Structured inputs (exact zeros and
// exact values, which Ziv's test cannot decide) mostly sum exactly in W:
// where TwoSum's error is zero in all three additions, s is the exact sum
// and T(s) its one rounding -- ties included, and the sign of a sum that
// underflows to zero. (An exact zero of nonzero products is +0, as
// round_exact_sum's; zero products do not come here: dot's fast test
// returns their IEEE sum itself.)
template <class T>
[[gnu::noinline]] inline T dot_exact(const Quat<T>& p, const Quat<T>& q) {
  using W = wide_t<T>;
  if constexpr (std::numeric_limits<W>::digits >= 2 * std::numeric_limits<T>::digits) {
    const W t[4] = {W(p.x) * W(q.x), W(p.y) * W(q.y), W(p.z) * W(q.z), W(p.w) * W(q.w)};  // exact
    W s;
    if (exact_pairwise_sum(t, s)) return T(s);
    return round_exact_sum<T>(t);
  } else if constexpr (wide_two_product<T>) {
    W t[8];
    two_product_w(p.x, q.x, t[0], t[1]);
    two_product_w(p.y, q.y, t[2], t[3]);
    two_product_w(p.z, q.z, t[4], t[5]);
    two_product_w(p.w, q.w, t[6], t[7]);
    return round_exact_sum<T>(t);
  } else {
    // No wide type (long double == double): compensated in W only.
    return T(W(p.x) * W(q.x) + W(p.y) * W(q.y) + W(p.z) * W(q.z) + W(p.w) * W(q.w));
  }
}
// Exact sign (-1, 0, 1) of p.q: the products summed in W with dot's error
// bound, and when that cannot decide (|s| <= err, e.g. terms that cancel
// exactly next to a tiny one), the sign of the exact expansion. Rounding the
// sum, or even correctly rounding it to T, can lose a tiny sign (underflow to
// -0) -- and nlerp/slerp's shorter-arc choice flips the answer on it.
template <class T>
inline int dot_sign(const Quat<T>& p, const Quat<T>& q);
// Bound factor for the fast dot: |s - p.q| <= dot_err<T> * sum |p_i q_i|, with
// u = 2^-digits(W): at most one rounding per product (none for float) and two
// for the pairwise sum, so <= 3u; 8u leaves the margin that makes the rounded
// s +- err still enclose p.q.
template <class T>
inline constexpr wide_t<T> dot_err = wide_t<T>(4) * std::numeric_limits<wide_t<T>>::epsilon();

template <class T>
[[gnu::noinline]] inline void mul_settle(Rounded<T, 4>& g, const Quat<T>& p, const Quat<T>& q) {
  const auto x = mul_exact_terms(p, q);
  settle(g, [&](std::size_t i, exact_t m) { return sign_minus(x[i], m); });
}
template <class T>
inline Quat<T> mul_certified(const Quat<T>& p, const Quat<T>& q) {
  using W = wide_t<T>;
  const auto a = widen<W>(p), b = widen<W>(q);
  const auto r = mul_w(a, b);
  const QuatW<W> aa{std::abs(a.x), std::abs(a.y), std::abs(a.z), std::abs(a.w)},
      ab{std::abs(b.x), std::abs(b.y), std::abs(b.z), std::abs(b.w)};
  const W k = dot_err<T>;
  const W sx = aa.w * ab.x + ab.w * aa.x + (aa.y * ab.z + aa.z * ab.y),
          sy = aa.w * ab.y + ab.w * aa.y + (aa.z * ab.x + aa.x * ab.z),
          sz = aa.w * ab.z + ab.w * aa.z + (aa.x * ab.y + aa.y * ab.x),
          sw = aa.w * ab.w + (aa.x * ab.x + aa.y * ab.y + aa.z * ab.z);
  const auto v = certify<T>(std::array<W, 4>{r.x, r.y, r.z, r.w}, std::array<W, 4>{k * sx, k * sy, k * sz, k * sw},
                            [&](Rounded<T, 4>& g) { mul_settle(g, p, q); });
  return {v[0], v[1], v[2], v[3]};
}
}  // namespace detail

// 4-D dot product, correctly rounded to T for all finite inputs, including
// cancellation and subnormal results. Fast path: the sum of
// products in wide_t<T> with a rigorous error bound; if rounding s - err and
// s + err to T gives the same value, that is the correctly rounded result
// (Ziv's test; fails only when p.q is within err of a rounding boundary, i.e.
// rarely for ordinary inputs); for double on a CPU with FMA, the same in
// double-double first (detail::dot_fma), x87 only for what that leaves open.
// Otherwise the products are split exactly
// (detail::two_product_w, no FMA) and summed exactly (detail::exact_sum).
// Contract: NaN/Inf -> NaN.
template <class T>
inline T dot(const Quat<T>& p, const Quat<T>& q) {
  if constexpr (detail::have_fma_kernel && std::is_same_v<T, double>) {
    T r;  // (declines NaN and Inf)
    if (detail::use_fma_kernels() && detail::dot_fma(p, q, r)) [[likely]]
      return r;
  }
  if (!detail::finite(p, q)) [[unlikely]]
    return detail::nan<T>();
  using W = detail::wide_t<T>;
  W s, abs_sum;
  if constexpr (detail::have_sse2 && std::is_same_v<T, float>) {
    detail::dot_terms_ps(p, q, s, abs_sum);
  } else {
    const W t0 = W(p.x) * W(q.x), t1 = W(p.y) * W(q.y), t2 = W(p.z) * W(q.z), t3 = W(p.w) * W(q.w);
    s = (t0 + t1) + (t2 + t3);
    abs_sum = (std::abs(t0) + std::abs(t1)) + (std::abs(t2) + std::abs(t3));
  }
  const W err = detail::dot_err<T> * abs_sum;
  const T lo = T(s - err), hi = T(s + err);
  if (lo == hi) [[likely]]
    return lo;
  return detail::dot_exact(p, q);
}

namespace detail {
// x * 2^e; a no-op when the wide type needs no rescaling.
template <class T, class W>
inline W unscale(W x, int e) {
  if constexpr (wide_covers_squares<T>) {
    (void)e;
    return x;
  } else {
    return std::ldexp(x, e);
  }
}
// q scaled by 2^-e (exactly) so that |q|^2 neither overflows nor underflows in
// W, with e returned; e == 0 when W's exponent range already covers T's squares.
template <class T>
inline QuatW<wide_t<T>> scaled_wide(const Quat<T>& q, int& e) {
  using W = wide_t<T>;
  if constexpr (wide_covers_squares<T>) {
    e = 0;
    return widen<W>(q);
  } else {
    e = unit_exponent(q.x, q.y, q.z, q.w);
    return {W(std::ldexp(q.x, -e)), W(std::ldexp(q.y, -e)), W(std::ldexp(q.z, -e)), W(std::ldexp(q.w, -e))};
  }
}
}  // namespace detail

namespace detail {
template <class T>
inline int dot_sign(const Quat<T>& p, const Quat<T>& q) {
  using W = wide_t<T>;
  const W t0 = W(p.x) * W(q.x), t1 = W(p.y) * W(q.y), t2 = W(p.z) * W(q.z), t3 = W(p.w) * W(q.w);
  const W s = (t0 + t1) + (t2 + t3);
  const W err = dot_err<T> * ((std::abs(t0) + std::abs(t1)) + (std::abs(t2) + std::abs(t3)));
  if (s > err) return 1;
  if (s < -err) return -1;
  if constexpr (std::numeric_limits<W>::digits >= 2 * std::numeric_limits<T>::digits) {
    const W t[4] = {t0, t1, t2, t3};  // exact
    return sign_of_sum_minus(t, W(0));
  } else {
    W t[8];
    two_product_w(p.x, q.x, t[0], t[1]);
    two_product_w(p.y, q.y, t[2], t[3]);
    two_product_w(p.z, q.z, t[4], t[5]);
    two_product_w(p.w, q.w, t[6], t[7]);
    return sign_of_sum_minus(t, W(0));
  }
}
}  // namespace detail

// |q| for any finite q, without overflow or underflow (components up to
// numeric_limits<T>::max() and down to subnormals): the sum of squares is formed
// in wide_t<T>, whose exponent range holds the squares of all finite T (else the
// input is rescaled by an exact power of two).
// Contract: NaN/Inf -> NaN; zero -> 0.
namespace detail {
// Slow path of norm: |q| lies between the adjacent T values lo < hi; decide by
// the exact sign of |q|^2 - m^2, m the midpoint of lo and hi (exact in W).
template <class T>
[[gnu::noinline]] inline T norm_round(const Quat<T>& q, T lo, T hi) {
  using W = wide_t<T>;
  const W m = std::isinf(hi) ? W(lo) + (W(lo) - W(std::nextafter(lo, T(0)))) / 2 : (W(lo) + W(hi)) / 2;
  W d;
  if constexpr (std::numeric_limits<W>::digits >= 2 * std::numeric_limits<T>::digits + 2) {
    const W t[5] = {W(q.x) * W(q.x), W(q.y) * W(q.y), W(q.z) * W(q.z), W(q.w) * W(q.w), -(m * m)};  // exact
    d = exact_sum(t);
  } else {
    W t[10];
    two_product_w(q.x, q.x, t[0], t[1]);
    two_product_w(q.y, q.y, t[2], t[3]);
    two_product_w(q.z, q.z, t[4], t[5]);
    two_product_w(q.w, q.w, t[6], t[7]);
    two_product_ww<T>(-m, m, t[8], t[9]);
    d = exact_sum(t);
  }
  if (d > W(0)) return hi;
  if (d < W(0)) return lo;
  return is_even(lo) ? lo : hi;  // exact tie: the even one
}
template <class T>
inline constexpr bool norm_exact_rounding =
    wide_covers_squares<T> && (std::numeric_limits<wide_t<T>>::digits >= 2 * std::numeric_limits<T>::digits + 2 ||
                               wide_two_product<T>);
}  // namespace detail

// (Correctly rounded when wide_t<T> covers T's squares, as on x86-64: the
// wide result carries <= 3 units of wide rounding; if T(r - err) != T(r + err)
// the rounding is decided exactly by detail::norm_round — rare, predictable.)
template <class T>
inline T norm(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan<T>();
  int e = 0;
  const auto s = detail::scaled_wide(q, e);
  using W = detail::wide_t<T>;
  const W r = detail::unscale<T>(std::sqrt(detail::norm2_w(s)), e);
  if constexpr (detail::norm_exact_rounding<T>) {
    const W err = r * (W(4) * std::numeric_limits<W>::epsilon());
    const T lo = T(r - err), hi = T(r + err);
    if (lo == hi) [[likely]]
      return lo;
    return detail::norm_round(q, lo, hi);
  } else {
    return T(r);
  }
}

namespace detail {
// |q|^2 as an exact expansion.
template <class T>
inline Expansion<8> norm2_exact(const Quat<T>& q) {
  return prod(q.x, q.x) + prod(q.y, q.y) + prod(q.z, q.z) + prod(q.w, q.w);
}
template <class T>
inline T at(const Quat<T>& q, std::size_t i) {
  return i == 0 ? q.x : i == 1 ? q.y : i == 2 ? q.z : q.w;
}
// Relative error bound of the quotients of normalize and inverse: |q|^2 summed
// from four rounded squares (<= 4u), sqrt (<= 1.5u more) and the division (u):
// <= 6.5u; 8u (= 4 eps_W) also covers rounding r -+ err.
template <class T>
inline constexpr wide_t<T> quotient_err = wide_t<T>(4) * std::numeric_limits<wide_t<T>>::epsilon();

// Certified rounding of a quaternion of quotients (relative bound quotient_err).
template <class T, class W, class F>
[[gnu::always_inline]] inline Quat<T> certify_quotients(const QuatW<W>& r, const F& settle_exact) {
  const W k = quotient_err<T>;
  const auto v = certify<T>(std::array<W, 4>{r.x, r.y, r.z, r.w},
                            std::array<W, 4>{k * std::abs(r.x), k * std::abs(r.y), k * std::abs(r.z), k * std::abs(r.w)},
                            settle_exact);
  return {v[0], v[1], v[2], v[3]};
}

template <class T>
[[gnu::noinline]] inline void normalize_settle(Rounded<T, 4>& g, const Quat<T>& q) {
  const auto d = norm2_exact(q);
  settle(g, [&](std::size_t i, exact_t m) { return sign_sqrt_quotient_minus(ex(at(q, i)), d, m); });
}
template <class T>
[[gnu::noinline]] inline void inverse_settle(Rounded<T, 4>& g, const Quat<T>& q) {
  const auto d = norm2_exact(q);
  settle(g, [&](std::size_t i, exact_t m) { return sign_quotient_minus(ex(i == 3 ? q.w : -at(q, i)), d, m); });
}
}  // namespace detail

// q / |q| for any finite nonzero q, without overflow or underflow (see norm),
// normwise within half an ulp (certified: Ziv's test, exact slow path).
// Contract: NaN/Inf -> all NaN; zero quaternion -> identity (as GLM).
template <class T>
inline Quat<T> normalize(const Quat<T>& q) {
  if constexpr (detail::have_fma_kernel && std::is_same_v<T, double>) {
    Quat<T> r;  // double-double by FMA (qc/fma.hpp); declines NaN/Inf, zero, undecided
    if (detail::use_fma_kernels() && detail::normalize_fma(q, r)) [[likely]]
      return r;
  }
  if constexpr (detail::have_sse2 && detail::have_fma_kernel && std::is_same_v<T, float>) {
    Quat<T> r;  // four double lanes (qc/simd.hpp); declines NaN/Inf, zero, undecided
    if (detail::use_fma_kernels() && detail::quotients_avx2(q, false, r)) [[likely]]
      return r;
  }
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_quat<T>();
  int e = 0;
  const auto r = detail::normalize_w(detail::scaled_wide(q, e));
  if constexpr (detail::certified<T>) {
    return detail::certify_quotients<T>(r, [&](detail::Rounded<T, 4>& g) { detail::normalize_settle(g, q); });
  } else {
    return detail::narrow<T>(r);
  }
}

// q^-1 = q* / |q|^2 for any finite nonzero q. |q|^2 is formed in wide_t<T>
// (no intermediate overflow/underflow); the result itself overflows to Inf only
// when the true inverse is out of T's range (|q| below ~1/max). Normwise within
// half an ulp (certified, as normalize).
// Contract: NaN/Inf -> all NaN; zero quaternion -> all NaN (no inverse).
template <class T>
inline Quat<T> inverse(const Quat<T>& q) {
  if constexpr (detail::have_fma_kernel && std::is_same_v<T, double>) {
    Quat<T> r;  // double-double by FMA (qc/fma.hpp); declines NaN/Inf, zero, undecided
    if (detail::use_fma_kernels() && detail::inverse_fma(q, r)) [[likely]]
      return r;
  }
  if constexpr (detail::have_sse2 && detail::have_fma_kernel && std::is_same_v<T, float>) {
    Quat<T> r;  // four double lanes (qc/simd.hpp); declines NaN/Inf, zero, undecided
    if (detail::use_fma_kernels() && detail::quotients_avx2(q, true, r)) [[likely]]
      return r;
  }
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_quat<T>();
  using W = detail::wide_t<T>;
  int e = 0;
  const auto s = detail::scaled_wide(q, e);
  const W n2 = detail::norm2_w(s);
  if (n2 == W(0)) [[unlikely]]
    return detail::nan_quat<T>();
  // q^-1 = 2^-e * s* / |s|^2
  const detail::QuatW<W> r{detail::unscale<T>(-s.x / n2, -e), detail::unscale<T>(-s.y / n2, -e),
                           detail::unscale<T>(-s.z / n2, -e), detail::unscale<T>(s.w / n2, -e)};
  if constexpr (detail::certified<T>) {
    return detail::certify_quotients<T>(r, [&](detail::Rounded<T, 4>& g) { detail::inverse_settle(g, q); });
  } else {
    return detail::narrow<T>(r);
  }
}

}  // namespace qc
