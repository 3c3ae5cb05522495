// qc::ref algebra: mul, conjugate, inverse, norm, normalize, dot.
// Inputs are exact numbers; every output component is correctly rounded to
// the working precision unless stated otherwise.
#pragma once

#include "qc/ref/real.hpp"

namespace qc::ref {

// mul(p, q) = Hamilton product p*q (rotation q, then p); exact algebra, each
// component one correctly rounded 4-term dot product.
inline Status mul(RQuat& r, const RQuat& p, const RQuat& q) {
  if (!finite(p) || !finite(q)) return set_nan(r), Status::nan;
  Scratch<7> s;
  neg(s[0], p.x), neg(s[1], p.y), neg(s[2], p.z);
  sop(s[3], p.w, q.x, p.x, q.w, p.y, q.z, s[2], q.y);
  sop(s[4], p.w, q.y, s[0], q.z, p.y, q.w, p.z, q.x);
  sop(s[5], p.w, q.z, p.x, q.y, s[1], q.x, p.z, q.w);
  sop(s[6], p.w, q.w, s[0], q.x, s[1], q.y, s[2], q.z);
  store(r, s[3], s[4], s[5], s[6]);
  return Status::ok;
}

// conjugate(q) = [-v, w]; exact.
inline Status conjugate(RQuat& r, const RQuat& q) {
  if (!finite(q)) return set_nan(r), Status::nan;
  Scratch<4> s;
  neg(s[0], q.x), neg(s[1], q.y), neg(s[2], q.z), set(s[3], q.w);
  store(r, s[0], s[1], s[2], s[3]);
  return Status::ok;
}

namespace detail {
// n = |q|^2, correctly rounded.
inline void norm2(real& n, const RQuat& q) { sop(n, q.x, q.x, q.y, q.y, q.z, q.z, q.w, q.w); }
inline void norm2(real& n, const RVec3& v) { sop(n, v.x, v.x, v.y, v.y, v.z, v.z); }
}  // namespace detail

// inverse(q) = q* / |q|^2; q == 0 -> undefined.
inline Status inverse(RQuat& r, const RQuat& q) {
  if (!finite(q)) return set_nan(r), Status::nan;
  if (is_zero(q)) return set_nan(r), Status::undefined;
  Scratch<6> s;  // each component: one correctly rounded division
  detail::norm2(s[0], q);
  div(s[5], q.w, s[0]);
  div(s[2], q.x, s[0]), neg(s[2], s[2]);
  div(s[3], q.y, s[0]), neg(s[3], s[3]);
  div(s[4], q.z, s[0]), neg(s[4], s[4]);
  store(r, s[2], s[3], s[4], s[5]);
  return Status::ok;
}

// norm(q) = sqrt(x^2 + y^2 + z^2 + w^2); no overflow or underflow (MPFR's
// exponent range).
inline Status norm(real& r, const RQuat& q) {
  if (!finite(q)) return set_nan(r, 0), Status::nan;
  Scratch<1> s;
  detail::norm2(s[0], q);
  sqrt(s[0], s[0]);
  store(r, s[0]);
  return Status::ok;
}

// normalize(q) = q / |q|; q == 0 -> undefined.
inline Status normalize(RQuat& r, const RQuat& q) {
  if (!finite(q)) return set_nan(r), Status::nan;
  if (is_zero(q)) return set_nan(r), Status::undefined;
  Scratch<5> s;
  detail::norm2(s[0], q);
  sqrt(s[0], s[0]);
  div(s[1], q.x, s[0]), div(s[2], q.y, s[0]), div(s[3], q.z, s[0]), div(s[4], q.w, s[0]);
  store(r, s[1], s[2], s[3], s[4]);
  return Status::ok;
}

// dot(p, q) = 4-D dot product, correctly rounded (exact cancellation handled).
inline Status dot(real& r, const RQuat& p, const RQuat& q) {
  if (!finite(p) || !finite(q)) return set_nan(r, 0), Status::nan;
  Scratch<1> s;
  sop(s[0], p.x, q.x, p.y, q.y, p.z, q.z, p.w, q.w);
  store(r, s[0]);
  return Status::ok;
}

}  // namespace qc::ref
