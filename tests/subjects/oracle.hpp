// Hand-written textbook formulas in double, independent of every subject and
// of src/qc, for the expected values of the convention cases (our
// conventions, src/qc/types.hpp: x y z w, Hamilton product, active rotation,
// row-major M with v' = M v, intrinsic "XYZ" = Rx Ry Rz, extrinsic "xyz" =
// Rz Ry Rx).
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include "qc/types.hpp"

namespace oracle {

using Q = std::array<double, 4>;  // x y z w
using V = std::array<double, 3>;
using M = std::array<std::array<double, 3>, 3>;

inline constexpr double pi = std::numbers::pi;
inline const double s = std::sqrt(0.5);

inline Q mul(const Q& p, const Q& q) {
  return {p[3] * q[0] + q[3] * p[0] + p[1] * q[2] - p[2] * q[1],
          p[3] * q[1] + q[3] * p[1] + p[2] * q[0] - p[0] * q[2],
          p[3] * q[2] + q[3] * p[2] + p[0] * q[1] - p[1] * q[0],
          p[3] * q[3] - p[0] * q[0] - p[1] * q[1] - p[2] * q[2]};
}
inline Q axis_angle(const V& a, double t) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double k = std::sin(t / 2) / n;
  return {a[0] * k, a[1] * k, a[2] * k, std::cos(t / 2)};
}
inline V unit(int axis) {
  V e{};
  e[static_cast<std::size_t>(axis)] = 1;
  return e;
}
inline Q normalized(Q q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (auto& c : q) c /= n;
  return q;
}
inline M matrix(const Q& q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}
inline V apply(const M& m, const V& v) {
  V r{};
  for (std::size_t i = 0; i < 3; ++i) r[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
  return r;
}
// The quaternion of Euler angles (angle i for axis i of the order's name).
inline Q euler(const V& t, qc::EulerOrder o) {
  const Q q0 = axis_angle(unit(int(o.a0)), t[0]), q1 = axis_angle(unit(int(o.a1)), t[1]),
          q2 = axis_angle(unit(int(o.a2)), t[2]);
  return o.frame == qc::Frame::intrinsic ? mul(mul(q0, q1), q2) : mul(mul(q2, q1), q0);
}

}  // namespace oracle
