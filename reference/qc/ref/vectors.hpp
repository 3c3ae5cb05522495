// qc::ref vectors: from_two_vectors, look_rotation.
#pragma once

#include <cstddef>

#include "qc/ref/algebra.hpp"
#include "qc/ref/matrix.hpp"
#include "qc/ref/real.hpp"

namespace qc::ref {

namespace detail {
// (x, y, z) = a x b, each component one rounding of the exact value.
inline void cross(real& x, real& y, real& z, const real& ax, const real& ay, const real& az, const real& bx,
                  const real& by, const real& bz) {
  fmms(x, ay, bz, az, by);
  fmms(y, az, bx, ax, bz);
  fmms(z, ax, by, ay, bx);
}
}  // namespace detail

// from_two_vectors(a, b): the shortest rotation taking a/|a| to b/|b|: axis
// a x b, angle atan2(|a x b|, a.b) (a x b and a.b from exact products).
// Exactly parallel -> identity; exactly antiparallel -> ambiguous; a zero
// vector -> undefined.
inline Status from_two_vectors(RQuat& r, const RVec3& a, const RVec3& b) {
  if (!finite(a) || !finite(b)) return set_nan(r), Status::nan;
  if (is_zero(a) || is_zero(b)) return set_nan(r), Status::undefined;
  Scratch<8> s;
  real &cx = s[0], &cy = s[1], &cz = s[2], &cn = s[3], &d = s[4], &h = s[5], &sn = s[6], &cs = s[7];
  detail::cross(cx, cy, cz, a.x, a.y, a.z, b.x, b.y, b.z);
  sop(d, a.x, b.x, a.y, b.y, a.z, b.z);
  sop(cn, cx, cx, cy, cy, cz, cz);
  if (is_zero(cn)) {
    if (sgn(d) < 0) return set_nan(r), Status::ambiguous;
    set_si(cx, 0), set_si(cs, 1);
    store(r, cx, cx, cx, cs);
    return Status::ok;
  }
  sqrt(cn, cn);
  atan2(h, cn, d);
  mul_2si(h, h, -1);
  sin_cos(sn, cs, h);
  div(sn, sn, cn);
  mul(cx, cx, sn), mul(cy, cy, sn), mul(cz, cz, sn);
  store(r, cx, cy, cz, cs);
  return Status::ok;
}

// look_rotation(f, u): the rotation whose matrix has columns [right, up', fwd]
// with fwd = f/|f|, right = normalize(u x fwd), up' = fwd x right (maps +z to
// f and +y to the part of u orthogonal to f); its quaternion by from_matrix's
// eigenvector method (w >= 0). Zero f, zero u, or u parallel to f -> ambiguous.
inline Status look_rotation(RQuat& r, const RVec3& f, const RVec3& u) {
  if (!finite(f) || !finite(u)) return set_nan(r), Status::nan;
  Scratch<9> s;
  real &rx = s[0], &ry = s[1], &rz = s[2], &ux = s[3], &uy = s[4], &uz = s[5], &nf = s[6], &nr = s[7], &nu = s[8];
  detail::norm2(nf, f);
  if (is_zero(nf)) return set_nan(r), Status::ambiguous;
  detail::cross(rx, ry, rz, u.x, u.y, u.z, f.x, f.y, f.z);  // |f| right
  sop(nr, rx, rx, ry, ry, rz, rz);
  if (is_zero(nr)) return set_nan(r), Status::ambiguous;
  detail::cross(ux, uy, uz, f.x, f.y, f.z, rx, ry, rz);  // |f|^2 |right| up'
  sop(nu, ux, ux, uy, uy, uz, uz);
  sqrt(nf, nf), sqrt(nr, nr), sqrt(nu, nu);
  static thread_local RMat3 M;
  for (int i = 0; i < 3; ++i) {
    fit(M(i, 0)), fit(M(i, 1)), fit(M(i, 2));
    div(M(i, 0), s[static_cast<std::size_t>(i)], nr);
    div(M(i, 1), s[static_cast<std::size_t>(3 + i)], nu);
    div(M(i, 2), at(f, i), nf);
  }
  const Status st = detail::quat_from_matrix(r, M);
  if (st != Status::ok) set_nan(r);
  return st;
}

}  // namespace qc::ref
