// Subject: the seed document's formulas taken literally, in float
// (/work/shared/seed/rotation-representations.txt). A NEGATIVE CONTROL: the
// suite must catch it (inverse = conjugate for any q, overflowing norm, the
// trace-only matrix-to-quaternion formula, LERP without shorter-arc choice).
//
// The formulas stay naive; only conventions are translated: the seed prints
// the transpose of our M (its R01 = 2xy + 2zw is our M(1, 0)) and indexes its
// matrix 1-based.
#include <cmath>

#include "subjects/pack.hpp"

namespace qc::subjects::naive {
namespace {

using Q = Quat<float>;
using V = Vec3<float>;
using M3 = Mat3<float>;

// ---- the seed's formulas ----------------------------------------------------
// pq = [(ps qv + qs pv + pv x qv)  (ps qs - pv . qv)]
Q grassmann(Q p, Q q) {
  return {p.w * q.x + q.w * p.x + (p.y * q.z - p.z * q.y),
          p.w * q.y + q.w * p.y + (p.z * q.x - p.x * q.z),
          p.w * q.z + q.w * p.z + (p.x * q.y - p.y * q.x),
          p.w * q.w - (p.x * q.x + p.y * q.y + p.z * q.z)};
}
Q conj(Q q) { return {-q.x, -q.y, -q.z, q.w}; }
float length(Q q) { return std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w); }
Q scaled(Q q, float s) { return {q.x * s, q.y * s, q.z * s, q.w * s}; }
Q divided(Q q, float s) { return {q.x / s, q.y / s, q.z / s, q.w / s}; }
// q = [a sin(t/2)  cos(t/2)]
Q axis_angle_quat(V a, float t) {
  const float s = std::sin(t / 2), c = std::cos(t / 2);
  return {a.x * s, a.y * s, a.z * s, c};
}
// The matrix exactly as the seed prints it (the transpose of our M).
M3 seed_matrix(Q q) {
  const float x = q.x, y = q.y, z = q.z, w = q.w;
  M3 r;
  r.m = {{{1 - 2 * y * y - 2 * z * z, 2 * x * y + 2 * z * w, 2 * x * z - 2 * y * w},
          {2 * x * y - 2 * z * w, 1 - 2 * x * x - 2 * z * z, 2 * y * z + 2 * x * w},
          {2 * x * z + 2 * y * w, 2 * y * z - 2 * x * w, 1 - 2 * x * x - 2 * y * y}}};
  return r;
}
M3 transposed(const M3& a) {
  M3 t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t(r, c) = a(c, r);
  return t;
}
M3 product(const M3& a, const M3& b) {
  M3 p;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p(r, c) = a(r, 0) * b(0, c) + a(r, 1) * b(1, c) + a(r, 2) * b(2, c);
  return p;
}
// Rotation about one coordinate axis, in our convention (v' = M v).
M3 axis_matrix(int axis, float t) {
  const float c = std::cos(t), s = std::sin(t);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  M3 m;
  m(axis, axis) = 1;
  m(i, i) = c;
  m(j, j) = c;
  m(j, i) = s;
  m(i, j) = -s;
  return m;
}
V unit(int axis) {
  V e;
  (axis == 0 ? e.x : axis == 1 ? e.y : e.z) = 1;
  return e;
}

// ---- one function per op ----------------------------------------------------
Q mul(Q p, Q q) { return grassmann(p, q); }
Q conjugate(Q q) { return conj(q); }
Q inverse(Q q) { return conj(q); }  // "q^-1 = q*", used for any q
float norm(Q q) { return length(q); }
Q normalize(Q q) { return divided(q, length(q)); }
float dot(Q p, Q q) { return p.x * q.x + p.y * q.y + p.z * q.z + p.w * q.w; }
V rotate(Q q, V v) {
  const Q r = grassmann(grassmann(q, {v.x, v.y, v.z, 0}), conj(q));
  return {r.x, r.y, r.z};
}
M3 to_matrix(Q q) { return transposed(seed_matrix(q)); }
Mat4<float> to_matrix4(Q q) {
  const M3 m = to_matrix(q);
  Mat4<float> a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a(r, c) = m(r, c);
  a(3, 3) = 1;
  return a;
}
// w = sqrt(1 + tr(R)) / 2, x = (R23 - R32) / (4w), ... in the seed's
// transposed, 1-based indexing: R(i, j) below is the seed's R_(i+1)(j+1).
Q from_matrix(M3 m) {
  const M3 R = transposed(m);
  const float w = std::sqrt(1 + R(0, 0) + R(1, 1) + R(2, 2)) / 2;
  return {(R(1, 2) - R(2, 1)) / (4 * w), (R(2, 0) - R(0, 2)) / (4 * w), (R(0, 1) - R(1, 0)) / (4 * w), w};
}
Q from_axis_angle(V axis, float angle) { return axis_angle_quat(axis, angle); }
AxisAngle<float> to_axis_angle(Q q) {
  const float angle = 2 * std::acos(q.w);
  const float s = std::sin(angle / 2);
  return {{q.x / s, q.y / s, q.z / s}, angle};
}
// "sequentially combining" the three axis rotations of the order.
Q from_euler(V t, EulerOrder o) {
  const Q q0 = axis_angle_quat(unit(int(o.a0)), t.x), q1 = axis_angle_quat(unit(int(o.a1)), t.y),
          q2 = axis_angle_quat(unit(int(o.a2)), t.z);
  return o.frame == Frame::intrinsic ? grassmann(grassmann(q0, q1), q2) : grassmann(grassmann(q2, q1), q0);
}
M3 euler_to_matrix(V t, EulerOrder o) {
  const M3 m0 = axis_matrix(int(o.a0), t.x), m1 = axis_matrix(int(o.a1), t.y), m2 = axis_matrix(int(o.a2), t.z);
  return o.frame == Frame::intrinsic ? product(product(m0, m1), m2) : product(product(m2, m1), m0);
}
// q(t) = normalize((1 - t) q1 + t q2), no shorter-arc selection.
Q nlerp(Q q1, Q q2, float t) {
  const Q a = scaled(q1, 1 - t), b = scaled(q2, t);
  return normalize({a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w});
}
V forward(Q q) { return rotate(q, unit(2)); }
V up(Q q) { return rotate(q, unit(1)); }
V right(Q q) { return rotate(q, unit(0)); }

}  // namespace
}  // namespace qc::subjects::naive

qc::harness::Subject make_subject_naive_float() {
  using namespace qc::subjects;
  using namespace qc::subjects::naive;
  return Subject{
      .library = "naive",
      .precision = qc::harness::Precision::f32,
      .version = "seed rotation-representations.txt",
      .entries =
          {
              entry<Op::mul, &mul>("Grassmann product [(ps qv + qs pv + pv x qv) (ps qs - pv . qv)]"),
              entry<Op::conjugate, &conjugate>("[-qv qs]"),
              entry<Op::inverse, &inverse>("q* (the seed's q^-1 = q*)", {.notes = "right for unit q only"}),
              entry<Op::norm, &norm>("sqrtf(x^2 + y^2 + z^2 + w^2)", {.notes = "overflows and underflows"}),
              entry<Op::normalize, &normalize>("q / norm(q)"),
              entry<Op::dot, &dot>("x1 x2 + y1 y2 + z1 z2 + w1 w2"),
              entry<Op::rotate, &rotate>("vector part of q [v 0] q*"),
              entry<Op::to_matrix, &to_matrix>("the seed's printed matrix, transposed to v' = M v"),
              entry<Op::to_matrix4, &to_matrix4>("to_matrix in the upper 3x3, (0, 0, 0, 1) last"),
              entry<Op::from_matrix, &from_matrix>("w = sqrt(1 + tr R) / 2, x = (R23 - R32) / (4w), ...",
                                                   {.notes = "trace formula alone: fails near 180 degrees"}),
              entry<Op::from_axis_angle, &from_axis_angle>("[a sin(t/2) cos(t/2)]"),
              entry<Op::to_axis_angle, &to_axis_angle>("angle 2 acos(w), axis v / sin(angle / 2)"),
              entry<Op::from_euler, &from_euler>("product of the three axis quaternions"),
              entry<Op::euler_to_matrix, &euler_to_matrix>("product of the three axis matrices"),
              entry<Op::nlerp, &nlerp>("normalize((1 - t) q1 + t q2)", {.notes = "no shorter-arc selection"}),
              entry<Op::forward, &forward>("rotate(q, +z)"),
              entry<Op::up, &up>("rotate(q, +y)"),
              entry<Op::right, &right>("rotate(q, +x)"),
          },
      .unsupported =
          {
              {Op::to_euler, "the seed gives no formula for quaternion to Euler angles"},
              {Op::slerp, "the seed names SLERP but gives no formula"},
              {Op::from_two_vectors, "not in the seed"},
              {Op::look_rotation, "not in the seed"},
          },
      .gating = false,
  };
}
