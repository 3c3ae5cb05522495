// Rotating vectors: rotate, and the basis directions forward (+z), up (+y),
// right (+x) of an orientation (the seed's game-engine example).
//
// Non-unit q: every op here applies the rotation of q/|q|, i.e. exactly
// v' = q v q^-1 (the 1/|q|^2 factor is folded in, computed in wide_t<T>), so a
// unit quaternion that carries rounding error still rotates without scaling v.
//
// Bad-input contract: NaN/Inf in any input -> every output component NaN.
// Zero quaternion -> the identity rotation (consistent with normalize(0) ==
// identity, and with what GLM and Eigen return).
#pragma once

#include "qc/detail.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
// 2 / |q|^2 in W, 0 for the zero quaternion (which then yields the identity).
template <class W>
inline W two_over_norm2(const QuatW<W>& q) {
  const W n2 = norm2_w(q);
  return n2 == W(0) ? W(0) : W(2) / n2;
}
}  // namespace detail

// v' = q v q^-1. With u = vec(q), s = 1/|q|^2, t = 2 (u x v):
//   v' = v + s (w t + u x t)
// (for unit q the classic FMA-friendly form). Evaluated in wide_t<T>: the sum
// v + (...) is where cancellation can occur, so it is rounded only once.
template <class T>
inline Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& v) {
  if (!(detail::finite(q) && detail::finite(v))) [[unlikely]]
    return detail::nan_vec<T>();
  using W = detail::wide_t<T>;
  const auto qw = detail::widen<W>(q);
  const W h = detail::two_over_norm2(qw) / W(2);
  const Vec3<W> u{qw.x, qw.y, qw.z}, vw{W(v.x), W(v.y), W(v.z)};
  const Vec3<W> c = detail::cross3(u, vw);
  const Vec3<W> t{W(2) * c.x, W(2) * c.y, W(2) * c.z};
  const Vec3<W> ut = detail::cross3(u, t);
  return {T(vw.x + h * (qw.w * t.x + ut.x)), T(vw.y + h * (qw.w * t.y + ut.y)), T(vw.z + h * (qw.w * t.z + ut.z))};
}

// Columns of to_matrix(q), computed directly from q (s = 2/|q|^2):
//   right   = column 0 = (1 - s(y^2+z^2), s(xy+zw),        s(xz-yw))
//   up      = column 1 = (s(xy-zw),        1 - s(x^2+z^2), s(yz+xw))
//   forward = column 2 = (s(xz+yw),        s(yz-xw),        1 - s(x^2+y^2))
template <class T>
inline Vec3<T> forward(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_vec<T>();
  using W = detail::wide_t<T>;
  const auto a = detail::widen<W>(q);
  const W s = detail::two_over_norm2(a);
  return {T(s * (a.x * a.z + a.y * a.w)), T(s * (a.y * a.z - a.x * a.w)), T(W(1) - s * (a.x * a.x + a.y * a.y))};
}

template <class T>
inline Vec3<T> up(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_vec<T>();
  using W = detail::wide_t<T>;
  const auto a = detail::widen<W>(q);
  const W s = detail::two_over_norm2(a);
  return {T(s * (a.x * a.y - a.z * a.w)), T(W(1) - s * (a.x * a.x + a.z * a.z)), T(s * (a.y * a.z + a.x * a.w))};
}

template <class T>
inline Vec3<T> right(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_vec<T>();
  using W = detail::wide_t<T>;
  const auto a = detail::widen<W>(q);
  const W s = detail::two_over_norm2(a);
  return {T(W(1) - s * (a.y * a.y + a.z * a.z)), T(s * (a.x * a.y + a.z * a.w)), T(s * (a.x * a.z - a.y * a.w))};
}

}  // namespace qc
