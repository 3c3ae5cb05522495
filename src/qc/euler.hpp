// Euler angles: from_euler, euler_to_matrix, to_euler, for all 24 orders
// (12 axis sequences x intrinsic/extrinsic; see EulerOrder in types.hpp).
//
// Angles live in a Vec3 as (x = angle0, y = angle1, z = angle2); angle i belongs
// to axis i of the order's name. Intrinsic "XYZ"(a,b,c): R = Rx(a) Ry(b) Rz(c);
// extrinsic "xyz"(a,b,c): R = Rz(c) Ry(b) Rx(a).
//
// Bad-input contract: NaN/Inf in any input -> every output component NaN.
#pragma once

#include <cmath>

#include "qc/detail.hpp"
#include "qc/matrix.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
template <class W>
inline W& comp(QuatW<W>& q, int axis) {
  return axis == 0 ? q.x : axis == 1 ? q.y : q.z;
}
template <class W>
inline W comp(const QuatW<W>& q, int axis) {
  return axis == 0 ? q.x : axis == 1 ? q.y : q.z;
}

// Half-angle quaternion of a rotation by `angle` about coordinate axis `axis`.
template <class W>
inline QuatW<W> axis_quat(int axis, W angle) {
  const W h = angle / W(2);
  QuatW<W> q{W(0), W(0), W(0), std::cos(h)};
  comp(q, axis) = std::sin(h);
  return q;
}

// q = q0 q1 q2 (intrinsic) or q2 q1 q0 (extrinsic), in W.
template <class T>
inline QuatW<wide_t<T>> from_euler_w(const Vec3<T>& ang, EulerOrder o) {
  using W = wide_t<T>;
  const QuatW<W> q0 = axis_quat(int(o.a0), W(ang.x)), q1 = axis_quat(int(o.a1), W(ang.y)),
                 q2 = axis_quat(int(o.a2), W(ang.z));
  return o.frame == Frame::intrinsic ? mul_w(mul_w(q0, q1), q2) : mul_w(mul_w(q2, q1), q0);
}

template <class W>
inline W wrap_pi(W a) {
  if (a < -pi<W>) a += W(2) * pi<W>;
  else if (a > pi<W>) a -= W(2) * pi<W>;
  return a;
}
}  // namespace detail

// Quaternion of the Euler-angle rotation: the product of the three half-angle
// axis quaternions, with sin/cos and the products in wide_t<T>. The sign is
// whatever the product gives (q and -q are the same rotation).
template <class T>
inline Quat<T> from_euler(const Vec3<T>& angles, EulerOrder order) {
  if (!detail::finite(angles)) [[unlikely]]
    return detail::nan_quat<T>();
  return detail::narrow<T>(detail::from_euler_w(angles, order));
}

// The product of the three axis matrices (e.g. intrinsic "XYZ": Rx(a) Ry(b)
// Rz(c)), row-major; evaluated as the matrix of from_euler in wide_t<T>.
template <class T>
inline Mat3<T> euler_to_matrix(const Vec3<T>& angles, EulerOrder order) {
  Mat3<T> r;
  if (!detail::finite(angles)) [[unlikely]] {
    for (auto& row : r.m) row.fill(detail::nan<T>());
    return r;
  }
  const auto mw = detail::to_matrix_w(detail::from_euler_w(angles, order));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = T(mw[i][j]);
  return r;
}

// Euler angles of the rotation of q/|q| in the given order, such that
// from_euler(to_euler(q, o), o) == +-q/|q|.
// Ranges: first and third angle in [-pi, pi]; middle angle in [-pi/2, pi/2]
// (Tait-Bryan) or [0, pi] (proper Euler).
// Algorithm: Bernardes & Viollet 2022 (PLoS ONE 17(11): e0276302), as in SciPy:
// one code path for all 12 sequences, all angles from atan2 of well-conditioned
// quaternion combinations, evaluated in wide_t<T>. The middle angle is
// 2 atan2(|(c,d)|, |(a,b)|), accurate everywhere including near gimbal lock.
// Gimbal lock (SciPy's convention): when the middle angle is at its singular
// value (0 or pi proper; -+pi/2 Tait-Bryan) or numerically indistinguishable
// from it (the vanishing pair (a,b) or (c,d) of the paper is below eps(T)
// relative to the other, i.e. within the rounding of q to T), the middle angle
// is set to its singular value (rounded to T), the THIRD angle to 0, and the
// first is solved from q and that middle angle (residual rotation about the
// first axis), so the angles still reproduce the rotation.
// Contract: NaN/Inf -> all NaN; zero quaternion -> (0, 0, 0) (the identity, as
// normalize(0)).
template <class T>
inline Vec3<T> to_euler(const Quat<T>& q, EulerOrder order) {
  if (!detail::finite(q)) [[unlikely]]
    return detail::nan_vec<T>();
  if (q.x == T(0) && q.y == T(0) && q.z == T(0) && q.w == T(0)) [[unlikely]]
    return {T(0), T(0), T(0)};
  using W = detail::wide_t<T>;
  const W qa[4] = {W(q.x), W(q.y), W(q.z), W(q.w)};
  const bool extrinsic = order.frame == Frame::extrinsic;
  // The paper is written for extrinsic sequences; an intrinsic sequence is the
  // extrinsic one reversed (with the angles reversed).
  int i = int(extrinsic ? order.a0 : order.a2), j = int(order.a1), k = int(extrinsic ? order.a2 : order.a0);
  const bool proper = i == k;
  if (proper) k = 3 - i - j;
  const int sign = (i - j) * (j - k) * (k - i) / 2;  // +1 even, -1 odd permutation
  W a, b, c, d;
  if (proper) {
    a = qa[3];
    b = qa[i];
    c = qa[j];
    d = qa[k] * W(sign);
  } else {
    a = qa[3] - qa[j];
    b = qa[i] + qa[k] * W(sign);
    c = qa[j] + qa[3];
    d = qa[k] * W(sign) - qa[i];
  }
  const W hab = std::sqrt(a * a + b * b), hcd = std::sqrt(c * c + d * d);
  const W lambda = proper ? W(0) : detail::pi<W> / W(2);
  const W mid = W(2) * std::atan2(hcd, hab) - lambda;
  // Gimbal lock: (a, b) resp. (c, d) vanishes. "Numerically indistinguishable"
  // = below eps(T) relative, i.e. within the rounding of q to T; then the
  // middle angle is snapped to its singular value.
  constexpr W tol = W(std::numeric_limits<T>::epsilon());
  const bool lock_low = hcd <= tol * hab, lock_high = hab <= tol * hcd;
  const T mid_t = lock_low ? T(-lambda) : lock_high ? T(detail::pi<W> - lambda) : T(mid);
  W out[3];
  out[1] = mid;
  if (!lock_low && !lock_high) [[likely]] {
    const W half_sum = std::atan2(b, a), half_diff = std::atan2(d, c);
    const int first = extrinsic ? 0 : 2, third = extrinsic ? 2 : 0;
    out[first] = half_sum - half_diff;
    out[third] = half_sum + half_diff;
    if (!proper) out[third] *= W(sign);
    out[0] = detail::wrap_pi(out[0]);
    out[2] = detail::wrap_pi(out[2]);
  } else {
    // Third angle 0: q = q0(o0) q1(o1) (intrinsic) or q1(o1) q0(o0) (extrinsic);
    // solve o0 from the residual p = q0(o0), using the middle angle as rounded.
    const detail::QuatW<W> qw{qa[0], qa[1], qa[2], qa[3]};
    detail::QuatW<W> q1 = detail::axis_quat(int(order.a1), W(mid_t));
    q1 = {-q1.x, -q1.y, -q1.z, q1.w};
    const detail::QuatW<W> p = extrinsic ? detail::mul_w(q1, qw) : detail::mul_w(qw, q1);
    out[0] = detail::wrap_pi(W(2) * std::atan2(detail::comp(p, int(order.a0)), p.w));
    out[2] = W(0);
  }
  return {T(out[0]), mid_t, T(out[2])};
}

}  // namespace qc
