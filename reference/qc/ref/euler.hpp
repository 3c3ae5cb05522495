// qc::ref euler: from_euler, to_euler, euler_to_matrix (all 24 orders).
// Angles: angle i belongs to axis i of the order's name (qc/types.hpp).
//   intrinsic "ABC"(a, b, c): R = R_A(a) R_B(b) R_C(c)
//   extrinsic "abc"(a, b, c): R = R_C(c) R_B(b) R_A(a)
#pragma once

#include <cstddef>

#include "qc/ref/algebra.hpp"
#include "qc/ref/matrix.hpp"
#include "qc/ref/real.hpp"

namespace qc::ref {

namespace detail {

inline int ax(Axis a) { return static_cast<int>(a); }

// Unit quaternion of the rotation by t about basis axis a.
inline void axis_quat(RQuat& q, int a, const real& t) {
  Scratch<3> s;
  mul_2si(s[0], t, -1);
  sin_cos(s[1], s[2], s[0]);
  fit(q);
  set_si(q.x, 0), set_si(q.y, 0), set_si(q.z, 0);
  set(at(q, a), s[1]);
  set(q.w, s[2]);
}

// Matrix of the rotation by t about basis axis a: with (a, p, q) cyclic,
// R[p][p] = R[q][q] = cos, R[p][q] = -sin, R[q][p] = sin, R[a][a] = 1.
inline void axis_matrix(RMat3& R, int a, const real& t) {
  Scratch<2> s;
  sin_cos(s[0], s[1], t);
  for (auto& row : R.m)
    for (auto& e : row) fit(e), set_si(e, 0);
  const int p = (a + 1) % 3, q = (a + 2) % 3;
  set_si(R(a, a), 1);
  set(R(p, p), s[1]), set(R(q, q), s[1]);
  neg(R(p, q), s[0]), set(R(q, p), s[0]);
}

inline void matmul(RMat3& r, const RMat3& a, const RMat3& b) {
  Scratch<9> s;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) sop(s[static_cast<std::size_t>(3 * i + j)], a(i, 0), b(0, j), a(i, 1), b(1, j), a(i, 2), b(2, j));
  for (int i = 0; i < 9; ++i) store(r(i / 3, i % 3), s[static_cast<std::size_t>(i)]);
}

// Axes and angles in the order the rotations multiply (left to right).
struct Factors {
  int axis[3];
  int angle[3];
};
inline Factors factors(EulerOrder o) {
  if (o.frame == Frame::intrinsic) return {{ax(o.a0), ax(o.a1), ax(o.a2)}, {0, 1, 2}};
  return {{ax(o.a2), ax(o.a1), ax(o.a0)}, {2, 1, 0}};
}

// +1 if (i, j, k) is a cyclic permutation of (0, 1, 2), else -1.
inline int parity(int i, int j, int k) { return ((j - i + 3) % 3 == 1 && (k - j + 3) % 3 == 1) ? 1 : -1; }

}  // namespace detail

// from_euler(angles, order) = explicit product of the three axis quaternions in
// the order's meaning. Error: a few ulps of the working precision.
inline Status from_euler(RQuat& r, const RVec3& angles, EulerOrder order) {
  if (!finite(angles)) return set_nan(r), Status::nan;
  static thread_local RQuat f0, f1, f2, p;
  const auto F = detail::factors(order);
  detail::axis_quat(f0, F.axis[0], at(angles, F.angle[0]));
  detail::axis_quat(f1, F.axis[1], at(angles, F.angle[1]));
  detail::axis_quat(f2, F.axis[2], at(angles, F.angle[2]));
  mul(p, f0, f1);
  mul(r, p, f2);
  return Status::ok;
}

// euler_to_matrix(angles, order) = explicit product of the three axis matrices.
inline Status euler_to_matrix(RMat3& r, const RVec3& angles, EulerOrder order) {
  if (!finite(angles)) return set_nan(r), Status::nan;
  static thread_local RMat3 f0, f1, f2, p;
  const auto F = detail::factors(order);
  detail::axis_matrix(f0, F.axis[0], at(angles, F.angle[0]));
  detail::axis_matrix(f1, F.axis[1], at(angles, F.angle[1]));
  detail::axis_matrix(f2, F.axis[2], at(angles, F.angle[2]));
  detail::matmul(p, f0, f1);
  detail::matmul(r, p, f2);
  return Status::ok;
}

// to_euler(q, order): Euler angles of the rotation of q/|q|, from the rotation
// matrix entries (their exact numerators |q|^2 R) with atan2 at the working
// precision. Tait-Bryan middle angle in [-pi/2, pi/2], proper-Euler middle in
// [0, pi], first and third in [-pi, pi]. Exactly at gimbal lock (the middle
// angle's cosine, resp. sine, exactly 0 -- only for exact inputs) the angle
// listed third in the name is 0 (SciPy's convention). q == 0 -> undefined.
inline Status to_euler(RVec3& r, const RQuat& q, EulerOrder order) {
  if (!finite(q)) return set_nan(r), Status::nan;
  if (is_zero(q)) return set_nan(r), Status::undefined;
  Scratch<9> N;
  detail::rotation_numerators(N, q);
  // Solve R = R_i(a) R_j(b) R_k(c) (intrinsic form); extrinsic "abc" is
  // intrinsic "cba" with the angles reversed, and its lock zero is then a.
  const auto F = detail::factors(order);
  const int i = F.axis[0], j = F.axis[1];
  const bool proper = F.axis[0] == F.axis[2];
  const int k = proper ? 3 - i - j : F.axis[2];
  const bool zero_first = order.frame == Frame::extrinsic;
  const int sg = detail::parity(i, j, k);
  auto e = [&](int row, int col) -> real& { return N[static_cast<std::size_t>(3 * row + col)]; };
  Scratch<6> s;
  real &a = s[0], &b = s[1], &c = s[2], &y = s[3], &x = s[4], &h = s[5];
  auto at2 = [&](real& out, int ysign, const real& yv, int xsign, const real& xv) {
    if (ysign < 0) neg(y, yv); else set(y, yv);
    if (xsign < 0) neg(x, xv); else set(x, xv);
    unsign_zero(y), unsign_zero(x);
    atan2(out, y, x);
  };
  bool lock;
  if (!proper) {
    lock = is_zero(e(i, i)) && is_zero(e(i, j));
    sop(h, e(i, i), e(i, i), e(i, j), e(i, j));
    sqrt(h, h);
    at2(b, sg, e(i, k), 1, h);
    if (!lock) {
      at2(a, -sg, e(j, k), 1, e(k, k));
      at2(c, -sg, e(i, j), 1, e(i, i));
    }
  } else {
    lock = is_zero(e(i, j)) && is_zero(e(i, k));
    sop(h, e(i, j), e(i, j), e(i, k), e(i, k));
    sqrt(h, h);
    at2(b, 1, h, 1, e(i, i));
    if (!lock) {
      at2(a, 1, e(j, i), -sg, e(k, i));
      at2(c, 1, e(i, j), sg, e(i, k));
    }
  }
  if (lock) {
    if (!zero_first) {  // R = R_i(a) R_j(b): column j of R is R_i(a) e_j
      set_si(c, 0);
      at2(a, sg, e(k, j), 1, e(j, j));
    } else if (!proper) {  // R = R_j(b) R_k(c): row j of R is row j of R_k(c)
      set_si(a, 0);
      at2(c, sg, e(j, i), 1, e(j, j));
    } else {  // R = R_j(b) R_i(c)
      set_si(a, 0);
      at2(c, -sg, e(j, k), 1, e(j, j));
    }
  }
  if (order.frame == Frame::intrinsic)
    store(r, a, b, c);
  else
    store(r, c, b, a);
  return Status::ok;
}

}  // namespace qc::ref
