// qc::ref axis_angle: from_axis_angle, to_axis_angle.
#pragma once

#include "qc/ref/algebra.hpp"
#include "qc/ref/real.hpp"

namespace qc::ref {

// from_axis_angle(a, t) = [a sin(t/2), cos(t/2)] with the axis AS GIVEN (not
// normalized: the formula every library uses; a unit axis gives a unit q).
inline Status from_axis_angle(RQuat& r, const RVec3& a, const real& t) {
  if (!finite(a) || !finite(t)) return set_nan(r), Status::nan;
  Scratch<5> s;
  mul_2si(s[0], t, -1);
  sin_cos(s[1], s[2], s[0]);
  mul(s[3], a.x, s[1]), mul(s[4], a.y, s[1]), mul(s[0], a.z, s[1]);
  store(r, s[3], s[4], s[0], s[2]);
  return Status::ok;
}

// to_axis_angle(q): of q/|q|, taking -q if w < 0; angle = 2 atan2(|v|, w) in
// [0, pi], axis = v/|v|. v == 0 (incl. identity): axis (1, 0, 0), angle 0
// (the axis is arbitrary there). q == 0 -> undefined.
inline Status to_axis_angle(RVec3& axis, real& angle, const RQuat& q) {
  if (!finite(q)) return set_nan(axis), set_nan(angle, 0), Status::nan;
  if (is_zero(q)) return set_nan(axis), set_nan(angle, 0), Status::undefined;
  Scratch<6> s;
  sop(s[0], q.x, q.x, q.y, q.y, q.z, q.z);
  sqrt(s[0], s[0]);  // |v|
  if (is_zero(s[0])) {
    set_si(s[1], 1), set_si(s[2], 0), set_si(s[3], 0), set_si(s[4], 0);
  } else {
    if (sgn(q.w) < 0) neg(s[0], s[0]);  // -q: axis -v/|v|
    div(s[1], q.x, s[0]), div(s[2], q.y, s[0]), div(s[3], q.z, s[0]);
    abs(s[0], s[0]);
    abs(s[5], q.w);
    atan2(s[4], s[0], s[5]);
    mul_2si(s[4], s[4], 1);
  }
  store(axis, s[1], s[2], s[3]);
  store(angle, s[4]);
  return Status::ok;
}

}  // namespace qc::ref
