// Euler angles: from_euler, euler_to_matrix, to_euler, for all 24 orders
// (12 axis sequences x intrinsic/extrinsic; see EulerOrder in types.hpp).
//
// Angles live in a Vec3 as (x = angle0, y = angle1, z = angle2); angle i belongs
// to axis i of the order's name. Intrinsic "XYZ"(a,b,c): R = Rx(a) Ry(b) Rz(c);
// extrinsic "xyz"(a,b,c): R = Rz(c) Ry(b) Rx(a).
//
// Bad-input contract: NaN/Inf in any input -> every output component NaN.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "qc/detail.hpp"
#include "qc/matrix.hpp"
#include "qc/simd_euler.hpp"
#include "qc/trig.hpp"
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

// Half-angle quaternion of a rotation about coordinate axis `axis`, from the
// sine and cosine of the half angle.
template <class W>
inline QuatW<W> axis_quat(int axis, W sin_h, W cos_h) {
  QuatW<W> q{W(0), W(0), W(0), cos_h};
  comp(q, axis) = sin_h;
  return q;
}
template <class W>
inline QuatW<W> axis_quat(int axis, W angle) {
  W s, c;
  sincos_x(angle / W(2), s, c);
  return axis_quat(axis, s, c);
}

// q = q0 q1 q2 (intrinsic) or q2 q1 q0 (extrinsic), in W. The three half
// angles' sines and cosines in one four-lane call (qc/trig.hpp).
template <class T>
inline QuatW<wide_t<T>> from_euler_w(const Vec3<T>& ang, EulerOrder o) {
  using W = wide_t<T>;
  const W h[4] = {W(ang.x) / W(2), W(ang.y) / W(2), W(ang.z) / W(2), W(0)};
  W s[4], c[4];
  sincos4_x(h, s, c);
  const QuatW<W> q0 = axis_quat(int(o.a0), s[0], c[0]), q1 = axis_quat(int(o.a1), s[1], c[1]),
                 q2 = axis_quat(int(o.a2), s[2], c[2]);
  return o.frame == Frame::intrinsic ? mul_w(mul_w(q0, q1), q2) : mul_w(mul_w(q2, q1), q0);
}

template <class W>
inline W wrap_pi(W a) {
  if (a < -pi<W>) a += W(2) * pi<W>;
  else if (a > pi<W>) a -= W(2) * pi<W>;
  return a;
}

// e_axis q (left) or q e_axis (right) for a coordinate axis as a pure
// quaternion: the Hamilton product with one unit term, a signed permutation.
inline QuatW<double> axis_times(int axis, const QuatW<double>& q, bool left) {
  if (left) {
    if (axis == 0) return {q.w, -q.z, q.y, -q.x};
    if (axis == 1) return {q.z, q.w, -q.x, -q.y};
    return {-q.y, q.x, q.w, -q.z};
  }
  if (axis == 0) return {q.w, q.z, -q.y, -q.x};
  if (axis == 1) return {-q.z, q.w, q.x, -q.y};
  return {q.y, -q.x, q.w, -q.z};
}

// Rounds the three wide angles to T so that they reproduce the rotation best.
// Rounding each angle correctly is not enough: every angle's error delta_k
// moves the reproduced quaternion by J_k delta_k / 2, with |J_k| = |q|, and the
// three moves add, so correctly rounded angles can miss q by up to 3/4 of an
// ulp (the gate measured 0.5074 ulp for a correctly rounded qc<float> triple).
// Per angle the candidates are the nearest T and its neighbour on the other
// side of theta_k; of the 8 combinations the one whose linearised residual
// sum_k delta_k J_k has the smallest max-norm wins (ties keep the nearest).
// The nearest triple is kept at once when its residual is already below 0.3
// of the metric's unit max(ulp(1)/2, ulp(largest angle)) (most inputs).
// The linearisation is exact to second order in delta (~ulp^2) and the
// wide angles carry ~ulp(W) errors, both far below the ulp(T) steps compared;
// so the search runs in double whatever T (for double, the deltas are formed
// in W and then are small numbers that double holds to 2^-53 relative).
// J_k = d q / d theta_k (times 2): for intrinsic q = q0 q1 q2,
// J0 = e_a0 q, J1 = n q, J2 = q e_a2 with n = q0 e_a1 q0* (axis a1 turned by
// theta0 about a0); extrinsic q = q2 q1 q0 mirrors it (n: a1 turned by theta2
// about a2). cos_n, sin_n are the cosine and sine of that angle.
template <class T, class W>
inline Vec3<T> round_reproducing(const W (&theta)[3], const Quat<T>& qt, EulerOrder o, W cos_n, W sin_n) {
  const bool proper = o.proper();
  T cand[3][2];
  double delta[3][2];
  T largest = T(0);
  for (int k = 0; k < 3; ++k) {
    const T nearest = T(theta[k]);
    cand[k][0] = nearest;
    delta[k][0] = double(W(nearest) - theta[k]);
    largest = std::max(largest, std::abs(nearest));
  }
  // The neighbours, formed only when the nearest triple is not kept at once
  // (below): on most inputs it is, and forming them every time was a third
  // of qc<float> to_euler (bench: 125.7 -> 82.3 ns, GLM 104.5).
  const auto neighbours = [&] {
    for (int k = 0; k < 3; ++k) {
      const T nearest = cand[k][0];
      const W d = W(nearest) - theta[k];
      // The neighbour on the other side of theta_k (order keys step one T
      // value), unless it leaves the angle's range: T(pi) of double is below
      // pi, so a theta in (T(pi), pi] would offer the double above T(pi).
      cand[k][1] = d == W(0) ? nearest : from_order_key<T>(order_key(nearest) + (d > W(0) ? -1 : 1));
      const T top = T(k != 1 || proper ? pi<W> : pi<W> / W(2)), bottom = k == 1 && proper ? T(0) : -top;
      if (!(cand[k][1] >= bottom && cand[k][1] <= top)) cand[k][1] = nearest;
      delta[k][1] = double(W(cand[k][1]) - theta[k]);
    }
  };
  const QuatW<double> q{double(qt.x), double(qt.y), double(qt.z), double(qt.w)};
  const int a0 = int(o.a0), a1 = int(o.a1), a2 = int(o.a2);
  const bool intrinsic = o.frame == Frame::intrinsic;
  const int an = intrinsic ? a0 : a2, across = 3 - an - a1;
  const double cross_sign = a1 == (an + 1) % 3 ? 1.0 : -1.0;  // e_an x e_a1 = cross_sign e_across
  // n q = cos_n (e_a1 q) + sin_n cross_sign (e_across q); axis products are
  // signed permutations of q (axis_times).
  const QuatW<double> u = axis_times(a1, q, true), v = axis_times(across, q, true);
  const double c = double(cos_n), sn = double(sin_n) * cross_sign;
  const QuatW<double> J[3] = {axis_times(a0, q, intrinsic),
                              {c * u.x + sn * v.x, c * u.y + sn * v.y, c * u.z + sn * v.z, c * u.w + sn * v.w},
                              axis_times(a2, q, !intrinsic)};
  const auto residual = [&](int c) {
    const double d0 = delta[0][c & 1], d1 = delta[1][(c >> 1) & 1], d2 = delta[2][(c >> 2) & 1];
    return std::max({std::fabs(d0 * J[0].x + d1 * J[1].x + d2 * J[2].x), std::fabs(d0 * J[0].y + d1 * J[1].y + d2 * J[2].y),
                     std::fabs(d0 * J[0].z + d1 * J[1].z + d2 * J[2].z), std::fabs(d0 * J[0].w + d1 * J[1].w + d2 * J[2].w)});
  };
  // The metric error of a triple is residual / (2 |q| unit); max |q_i| <= |q|.
  // unit = max(ulp(|q/|q||), ulp(largest)), taking ulp(|q/|q||) as ulp(1)/2:
  // the measured norm of a unit quaternion may land just below 1.
  const double unit =
      double(std::numeric_limits<T>::epsilon()) * (largest >= T(1) ? double(pow2_floor(largest)) : 0.5);
  const double qmax = std::max({std::fabs(q.x), std::fabs(q.y), std::fabs(q.z), std::fabs(q.w)});
  int best = 0;
  double best_err = residual(0);
  if (best_err > 0.6 * unit * qmax) {
    neighbours();
    for (int c = 1; c < 8; ++c) {
      const double err = residual(c);
      if (err < best_err) {
        best_err = err;
        best = c;
      }
    }
  }
  return {cand[0][best & 1], cand[1][(best >> 1) & 1], cand[2][(best >> 2) & 1]};
}
}  // namespace detail

// Quaternion of the Euler-angle rotation: the product of the three half-angle
// axis quaternions, with sin/cos and the products in wide_t<T>. The sign is
// whatever the product gives (q and -q are the same rotation).
// Any three axes are accepted (a degenerate sequence such as XXY composes
// as written); an order outside its enums (qc::in_range) gives all NaN.
template <class T>
inline Quat<T> from_euler(const Vec3<T>& angles, EulerOrder order) {
  if (!in_range(order)) [[unlikely]]
    return detail::nan_quat<T>();
  if constexpr (detail::have_euler_kernel && std::is_same_v<T, float>) {
    Quat<T> q;  // (the kernel declines NaN and Inf)
    if (detail::use_fma_kernels() && detail::from_euler_avx2(angles, order, q)) [[likely]]
      return q;
  }
  if (!detail::finite(angles)) [[unlikely]]
    return detail::nan_quat<T>();
  return detail::narrow<T>(detail::from_euler_w(angles, order));
}

// The product of the three axis matrices (e.g. intrinsic "XYZ": Rx(a) Ry(b)
// Rz(c)), row-major; evaluated as the matrix of from_euler in wide_t<T>
// (qc<float> with AVX2+FMA: as the expanded product of the axis matrices,
// qc/simd_euler.hpp).
// Orders as from_euler's (outside its enums: all NaN).
template <class T>
inline Mat3<T> euler_to_matrix(const Vec3<T>& angles, EulerOrder order) {
  Mat3<T> r;
  const bool valid = in_range(order);  // checked once, ahead of every path
  if constexpr (detail::have_euler_kernel && std::is_same_v<T, float>) {
    if (valid && detail::use_fma_kernels() && detail::euler_to_matrix_avx2(angles, order, r)) [[likely]]
      return r;
  }
  if (!(valid && detail::finite(angles))) [[unlikely]] {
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
// Gimbal lock (SciPy's convention for the angles; the test is exact): when the
// vanishing pair (a,b) or (c,d) of the paper is exactly zero, the middle angle
// is at its singular value (0 or pi proper; -+pi/2 Tait-Bryan), the THIRD angle
// is set to 0, and the first is solved from q and that middle angle (residual
// rotation about the first axis), so the angles still reproduce the rotation.
// Why exactly zero and not "small": the locked form drops the pair, which moves
// the reproduced rotation by about |pair| / |q|; a threshold of eps(T) relative
// (the old rule) lost up to 1 ulp (fuzz/regressions/euler/
// to_euler-qc-double-gimbal-b79d34c4: 0.98 ulp at a middle angle of 2^-51),
// while the split form stays accurate arbitrarily close to the lock (atan2 of
// the tiny pair is well conditioned as an angle and the first and third
// angles' errors enter the rotation only through their sum).
// The pair is tested member by member, not through its norm (whose squares
// could underflow where wide_covers_squares<T> is false): each member is one
// sum or difference of two T values, and a nonzero sum never rounds to zero.
// Contract: NaN/Inf -> all NaN; zero quaternion -> (0, 0, 0) (the identity, as
// normalize(0)); an order outside its enums (qc::in_range) or a degenerate
// sequence (a repeated adjacent axis, e.g. XXY, which spans only two degrees
// of freedom: no angles reproduce a general rotation) -> all NaN.
template <class T>
inline Vec3<T> to_euler(const Quat<T>& q, EulerOrder order) {
  if (!(in_range(order) && order.a0 != order.a1 && order.a1 != order.a2 && detail::finite(q))) [[unlikely]]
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
  // The middle angle and the half sum and half difference of the outer two
  // in one four-lane call (qc/trig.hpp); with the angle locked the latter two
  // are not used.
  const W ys[4] = {hcd, b, d, W(0)}, xs[4] = {hab, a, c, W(1)};
  W at[4];
  detail::atan2_4_x(ys, xs, at);
  const W mid = W(2) * at[0] - lambda;
  const bool lock_low = c == W(0) && d == W(0), lock_high = a == W(0) && b == W(0);
  const T mid_t = lock_low ? T(-lambda) : lock_high ? T(detail::pi<W> - lambda) : T(mid);
  W out[3];
  out[1] = mid;
  if (!lock_low && !lock_high) [[likely]] {
    const W half_sum = at[1], half_diff = at[2];
    const int first = extrinsic ? 0 : 2, third = extrinsic ? 2 : 0;
    out[first] = half_sum - half_diff;
    out[third] = half_sum + half_diff;
    if (!proper) out[third] *= W(sign);
    out[0] = detail::wrap_pi(out[0]);
    out[2] = detail::wrap_pi(out[2]);
    // cos/sin of the third angle = half_sum + half_diff (times sign), from the
    // pairs themselves: (a + ib)(c + id) / (|a,b| |c,d|).
    const W r = W(1) / (hab * hcd);
    const W cos_n = (a * c - b * d) * r, sin_n = (b * c + a * d) * r * (proper ? W(1) : W(sign));
    return detail::round_reproducing<T>(out, q, order, cos_n, sin_n);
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
