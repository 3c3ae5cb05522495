// Quaternion algebra: mul, conjugate, inverse, norm, normalize, dot.
//
// Bad-input contract (all ops in this header): if any input component is NaN
// or +-Inf, every output component is NaN (one [[unlikely]] check per op).
#pragma once

#include <cmath>

#include "qc/detail.hpp"
#include "qc/types.hpp"

namespace qc {

// Hamilton/Grassmann product p*q = [p_s q_v + q_s p_v + p_v x q_v, p_s q_s - p_v.q_v]
// ("rotation q, then rotation p"). Computed in wide_t<T>, rounded once.
// Contract: NaN/Inf in p or q -> all NaN. Overflow of the true result -> Inf.
template <class T>
inline Quat<T> mul(const Quat<T>& p, const Quat<T>& q) {
  if (!detail::finite(p.x, p.y, p.z, p.w, q.x, q.y, q.z, q.w)) [[unlikely]]
    return detail::nan_quat<T>();
  using W = detail::wide_t<T>;
  return detail::narrow<T>(detail::mul_w(detail::widen<W>(p), detail::widen<W>(q)));
}

// q* = [-v, w]. Exact. Contract: NaN/Inf -> all NaN.
template <class T>
inline Quat<T> conjugate(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_quat<T>();
  return {-q.x, -q.y, -q.z, q.w};
}

// 4-D dot product, computed in wide_t<T>. Contract: NaN/Inf -> NaN.
template <class T>
inline T dot(const Quat<T>& p, const Quat<T>& q) {
  if (!detail::finite(p.x, p.y, p.z, p.w, q.x, q.y, q.z, q.w)) [[unlikely]]
    return detail::nan<T>();
  using W = detail::wide_t<T>;
  return T(W(p.x) * W(q.x) + W(p.y) * W(q.y) + W(p.z) * W(q.z) + W(p.w) * W(q.w));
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

// |q| for any finite q, without overflow or underflow (components up to
// numeric_limits<T>::max() and down to subnormals): the sum of squares is formed
// in wide_t<T>, whose exponent range holds the squares of all finite T (else the
// input is rescaled by an exact power of two).
// Contract: NaN/Inf -> NaN; zero -> 0.
template <class T>
inline T norm(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan<T>();
  int e = 0;
  const auto s = detail::scaled_wide(q, e);
  return T(detail::unscale<T>(std::sqrt(detail::norm2_w(s)), e));
}

// q / |q| for any finite nonzero q, without overflow or underflow (see norm).
// Contract: NaN/Inf -> all NaN; zero quaternion -> identity (as GLM).
template <class T>
inline Quat<T> normalize(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_quat<T>();
  int e = 0;
  return detail::narrow<T>(detail::normalize_w(detail::scaled_wide(q, e)));
}

// q^-1 = q* / |q|^2 for any finite nonzero q. |q|^2 is formed in wide_t<T>
// (no intermediate overflow/underflow); the result itself overflows to Inf only
// when the true inverse is out of T's range (|q| below ~1/max).
// Contract: NaN/Inf -> all NaN; zero quaternion -> all NaN (no inverse).
template <class T>
inline Quat<T> inverse(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_quat<T>();
  using W = detail::wide_t<T>;
  int e = 0;
  const auto s = detail::scaled_wide(q, e);
  const W n2 = detail::norm2_w(s);
  if (n2 == W(0)) [[unlikely]]
    return detail::nan_quat<T>();
  // q^-1 = 2^-e * s* / |s|^2
  return {T(detail::unscale<T>(-s.x / n2, -e)), T(detail::unscale<T>(-s.y / n2, -e)),
          T(detail::unscale<T>(-s.z / n2, -e)), T(detail::unscale<T>(s.w / n2, -e))};
}

}  // namespace qc
