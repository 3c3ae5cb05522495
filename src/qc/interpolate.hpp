// Interpolation of rotations: nlerp, slerp (both along the shorter arc).
//
// Bad-input contract: NaN/Inf in q0, q1 or t -> every output component NaN.
// t outside [0, 1] extrapolates (along the same great circle for slerp, along
// the same chord for nlerp).
#pragma once

#include <cmath>
#include <limits>

#include "qc/algebra.hpp"
#include "qc/detail.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
// q1' = -q1 if dot(q0, q1) < 0 (shorter arc), in W. The sign is exact
// (detail::dot_sign): near dot == 0 the two arcs give rotations a half turn
// apart, so a rounded dot that cancels to 0 next to a tiny negative term (a
// fuzz finding: qc<double> nlerp off by pi) must not decide.
template <class T>
inline QuatW<wide_t<T>> shorter_arc(const Quat<T>& q0, const Quat<T>& q1) {
  using W = wide_t<T>;
  auto b = widen<W>(q1);
  if (dot_sign(q0, q1) < 0) b = {-b.x, -b.y, -b.z, -b.w};
  return b;
}

// q / |q| in W (zero stays zero: no direction to normalize to). Always applied:
// a float quaternion rounded from a unit one is off unit by up to ~2 eps, and
// using it as given would already cost slerp ~1.7 ulp at t = 0.
template <class T>
inline QuatW<wide_t<T>> unitize(const QuatW<wide_t<T>>& q) {
  using W = wide_t<T>;
  if (norm2_w(q) == W(0)) return q;
  return normalize_w(q);
}
}  // namespace detail

// normalize((1-t) q0 + t q1'), q1' = -q1 if dot(q0, q1) < 0. Computed in
// wide_t<T>, rounded once. nlerp(q0, q1, 0) == normalize(q0).
// Contract: NaN/Inf -> all NaN; a zero blend (only for zero inputs) -> identity.
template <class T>
inline Quat<T> nlerp(const Quat<T>& q0, const Quat<T>& q1, T t) {
  if (!(detail::finite(q0, q1) && detail::finite(t))) [[unlikely]]
    return detail::nan_quat<T>();
  using W = detail::wide_t<T>;
  const auto a = detail::widen<W>(q0);
  const auto b = detail::shorter_arc(q0, q1);
  const W s = W(1) - W(t), u = W(t);
  return detail::narrow<T>(
      detail::normalize_w(detail::QuatW<W>{s * a.x + u * b.x, s * a.y + u * b.y, s * a.z + u * b.z, s * a.w + u * b.w}));
}

// Spherical linear interpolation along the shorter arc of q0/|q0|, q1/|q1|:
//   slerp = sin((1-t) a)/sin(a) q0 + sin(t a)/sin(a) q1'
// with a = 2 atan2(|q0 - q1'|, |q0 + q1'|) the angle between q0 and q1' in 4-D
// (accurate for tiny a, unlike acos(dot)), a in [0, pi/2] after the shorter-arc
// flip, so sin(a) is never near a zero other than a == 0. For a > 0 the ratio
// sin(t a)/sin(a) is relatively accurate however small a is (sin is relatively
// accurate near 0); a == 0 uses the limit (1-t, t). Everything in wide_t<T>.
// The inputs are normalized first (in wide_t<T>): slerp is defined on
// q0/|q0| and q1/|q1|, so the result is always unit, and the endpoints are
// exact in that sense: slerp(q0,q1,0) == normalize(q0) and
// slerp(q0,q1,1) == normalize(q1') bit for bit.
// Exactly antipodal inputs (q1 == -q0): the shorter arc makes them equal, the
// result is q0. t outside [0, 1] extrapolates along the same great circle.
// Zero inputs are left as is (no direction to normalize to).
// Contract: NaN/Inf in q0, q1 or t (including NaN t) -> all NaN.
template <class T>
inline Quat<T> slerp(const Quat<T>& q0, const Quat<T>& q1, T t) {
  if (!(detail::finite(q0, q1) && detail::finite(t))) [[unlikely]]
    return detail::nan_quat<T>();
  using W = detail::wide_t<T>;
  const auto a = detail::unitize<T>(detail::widen<W>(q0));
  const auto b = detail::unitize<T>(detail::shorter_arc(q0, q1));
  const detail::QuatW<W> d{a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w};
  const detail::QuatW<W> s{a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
  const W ang = W(2) * std::atan2(std::sqrt(detail::norm2_w(d)), std::sqrt(detail::norm2_w(s)));
  const W tw = W(t), sw = W(1) - tw;
  W c0 = sw, c1 = tw;
  if (ang != W(0)) [[likely]] {
    const W sa = std::sin(ang);
    c0 = std::sin(sw * ang) / sa;
    c1 = std::sin(tw * ang) / sa;
  }
  return {T(c0 * a.x + c1 * b.x), T(c0 * a.y + c1 * b.y), T(c0 * a.z + c1 * b.z), T(c0 * a.w + c1 * b.w)};
}

}  // namespace qc
