// qc::ref rotate: rotate, forward, up, right.
#pragma once

#include "qc/ref/algebra.hpp"
#include "qc/ref/real.hpp"

namespace qc::ref {

// rotate(q, v) = vector part of q v q^-1 = rotation of v by q/|q| (a non-unit
// q still means a rotation):
//   v' = ((w^2 - u.u) v + 2 (u.v) u + 2 w (u x v)) / |q|^2,  u = (x, y, z).
// q == 0 -> undefined. Error: a few ulps of the working precision of |v|.
inline Status rotate(RVec3& r, const RQuat& q, const RVec3& v) {
  if (!finite(q) || !finite(v)) return set_nan(r), Status::nan;
  if (is_zero(q)) return set_nan(r), Status::undefined;
  Scratch<14> s;
  real &n = s[0], &a = s[1], &b = s[2], &w2 = s[3];
  real &cx = s[4], &cy = s[5], &cz = s[6];
  detail::norm2(n, q);
  neg(s[7], q.x), neg(s[8], q.y), neg(s[9], q.z);
  sop(a, q.w, q.w, s[7], q.x, s[8], q.y, s[9], q.z);  // w^2 - u.u
  sop(b, q.x, v.x, q.y, v.y, q.z, v.z);
  mul_2si(b, b, 1);  // 2 u.v
  mul_2si(w2, q.w, 1);
  fmms(cx, q.y, v.z, q.z, v.y);
  fmms(cy, q.z, v.x, q.x, v.z);
  fmms(cz, q.x, v.y, q.y, v.x);
  sop(s[10], a, v.x, b, q.x, w2, cx), div(s[10], s[10], n);
  sop(s[11], a, v.y, b, q.y, w2, cy), div(s[11], s[11], n);
  sop(s[12], a, v.z, b, q.z, w2, cz), div(s[12], s[12], n);
  store(r, s[10], s[11], s[12]);
  return Status::ok;
}

namespace detail {
inline Status rotate_axis(RVec3& r, const RQuat& q, int axis) {
  static thread_local RVec3 e;
  fit(e);
  set_si(e.x, axis == 0), set_si(e.y, axis == 1), set_si(e.z, axis == 2);
  return rotate(r, q, e);
}
}  // namespace detail

// forward/up/right(q) = rotate(q, +z / +y / +x).
inline Status forward(RVec3& r, const RQuat& q) { return detail::rotate_axis(r, q, 2); }
inline Status up(RVec3& r, const RQuat& q) { return detail::rotate_axis(r, q, 1); }
inline Status right(RVec3& r, const RQuat& q) { return detail::rotate_axis(r, q, 0); }

}  // namespace qc::ref
