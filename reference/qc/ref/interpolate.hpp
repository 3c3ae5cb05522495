// qc::ref interpolate: nlerp, slerp (shorter arc).
#pragma once

#include "qc/ref/algebra.hpp"
#include "qc/ref/real.hpp"

namespace qc::ref {

// nlerp(q0, q1, t) = normalize((1 - t) q0 + t q1'), q1' = -q1 if
// dot(q0, q1) < 0 (shorter arc; dot == 0: no flip); inputs as given (not
// normalized first). Zero sum -> undefined.
inline Status nlerp(RQuat& r, const RQuat& q0, const RQuat& q1, const real& t) {
  if (!finite(q0) || !finite(q1) || !finite(t)) return set_nan(r), Status::nan;
  Scratch<7> s;
  real &d = s[0], &u = s[1], &tt = s[2];
  sop(d, q0.x, q1.x, q0.y, q1.y, q0.z, q1.z, q0.w, q1.w);
  ui_sub(u, 1, t);
  if (sgn(d) < 0) neg(tt, t); else set(tt, t);
  for (int i = 0; i < 4; ++i) fmma(s[static_cast<std::size_t>(3 + i)], u, at(q0, i), tt, at(q1, i));
  sop(d, s[3], s[3], s[4], s[4], s[5], s[5], s[6], s[6]);
  if (is_zero(d)) return set_nan(r), Status::undefined;
  sqrt(d, d);
  for (int i = 0; i < 4; ++i) div(s[static_cast<std::size_t>(3 + i)], s[static_cast<std::size_t>(3 + i)], d);
  store(r, s[3], s[4], s[5], s[6]);
  return Status::ok;
}

// slerp(q0, q1, t), of the normalized inputs u = q0/|q0|, v = +-q1/|q1|
// (shorter arc, flip as nlerp):
//   th = 2 atan2(|u - v|, |u + v|)   (angle between u and v in 4-D)
//   slerp = sin((1 - t) th)/sin(th) u + sin(t th)/sin(th) v,  th == 0 -> u.
// (sin(th) is evaluated algebraically from |u - v| and |u + v|, the two
// partial angles by sin.)
// t outside [0, 1] extrapolates along the great circle. A zero input -> undefined.
// |t| = 2^e > 4 (extrapolation far along the circle): sin(t th) needs t th
// to 2^-bits absolute, so the whole evaluation runs at bits + e + 8.
inline Status slerp(RQuat& r, const RQuat& q0, const RQuat& q1, const real& t) {
  if (!finite(q0) || !finite(q1) || !finite(t)) return set_nan(r), Status::nan;
  if (is_zero(q0) || is_zero(q1)) return set_nan(r), Status::undefined;
  const long et = is_zero(t) ? 0 : static_cast<long>(mpfr_get_exp(m(t)));
  const Precision guard(et > 3 ? precision() + static_cast<int>(et) + 8 : precision());
  Scratch<20> s;
  real &d = s[0], &n0 = s[1], &n1 = s[2], &th = s[3], &sth = s[4], &ca = s[5], &cb = s[6], &w = s[7];
  sop(d, q0.x, q1.x, q0.y, q1.y, q0.z, q1.z, q0.w, q1.w);
  detail::norm2(n0, q0), sqrt(n0, n0);
  detail::norm2(n1, q1), sqrt(n1, n1);
  if (sgn(d) < 0) neg(n1, n1);
  for (int i = 0; i < 4; ++i) {
    div(s[static_cast<std::size_t>(8 + i)], at(q0, i), n0);   // u
    div(s[static_cast<std::size_t>(12 + i)], at(q1, i), n1);  // v
    sub(s[static_cast<std::size_t>(16 + i)], s[static_cast<std::size_t>(8 + i)], s[static_cast<std::size_t>(12 + i)]);
  }
  sop(ca, s[16], s[16], s[17], s[17], s[18], s[18], s[19], s[19]);
  sqrt(ca, ca);  // |u - v|
  if (is_zero(ca)) {
    store(r, s[8], s[9], s[10], s[11]);
    return Status::ok;
  }
  for (int i = 0; i < 4; ++i) add(s[static_cast<std::size_t>(16 + i)], s[static_cast<std::size_t>(8 + i)], s[static_cast<std::size_t>(12 + i)]);
  sop(cb, s[16], s[16], s[17], s[17], s[18], s[18], s[19], s[19]);
  sqrt(cb, cb);  // |u + v|
  atan2(th, ca, cb);
  mul_2si(th, th, 1);
  // sin(th) = sin(2 atan2(ca, cb)) = 2 ca cb / (ca^2 + cb^2) exactly (no
  // cancellation: a few ulps, one transcendental call fewer)
  sop(sth, ca, ca, cb, cb);
  mul(w, ca, cb);
  mul_2si(w, w, 1);
  div(sth, w, sth);
  ui_sub(w, 1, t);
  mul(w, w, th);
  sin(ca, w), div(ca, ca, sth);
  mul(w, t, th);
  sin(cb, w), div(cb, cb, sth);
  for (int i = 0; i < 4; ++i)
    fmma(s[static_cast<std::size_t>(16 + i)], ca, s[static_cast<std::size_t>(8 + i)], cb, s[static_cast<std::size_t>(12 + i)]);
  store(r, s[16], s[17], s[18], s[19]);
  return Status::ok;
}

}  // namespace qc::ref
