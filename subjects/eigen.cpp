// Subject: Eigen's Geometry module (Eigen::Quaternion, AngleAxis, Transform).
//
// Conventions of Eigen, verified by tests/subjects: Quaternion(w, x, y, z),
// coeffs() stored x y z w; Hamilton product, p * q = rotation q then p; active
// rotation of column vectors (q * v, toRotationMatrix() M with M v); Matrix3
// m(r, c) is logical row/column whatever the storage order; eulerAngles(a0, a1,
// a2) means the intrinsic product AngleAxis(e0) * AngleAxis(e1) * AngleAxis(e2),
// with e0 in [0, pi].
#include <string>

#include <Eigen/Geometry>

#include "subjects/pack.hpp"

namespace qc::subjects::eigen {
namespace {

template <class T> using EQuat = Eigen::Quaternion<T>;
template <class T> using EVec3 = Eigen::Matrix<T, 3, 1>;
template <class T> using EMat3 = Eigen::Matrix<T, 3, 3>;
template <class T> using EAngleAxis = Eigen::AngleAxis<T>;

// ---- conventions: qc value types <-> Eigen ----------------------------------
template <class T> EQuat<T> in(Quat<T> q) { return EQuat<T>(q.w, q.x, q.y, q.z); }
template <class T> EVec3<T> in(Vec3<T> v) { return EVec3<T>(v.x, v.y, v.z); }
template <class T> EMat3<T> in(const Mat3<T>& m) {
  EMat3<T> e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  return e;
}
template <class T> Quat<T> out(const EQuat<T>& q) { return {q.x(), q.y(), q.z(), q.w()}; }
template <class T> Vec3<T> out(const EVec3<T>& v) { return {v.x(), v.y(), v.z()}; }
template <class T> Mat3<T> out(const EMat3<T>& e) {
  Mat3<T> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = e(r, c);
  return m;
}
template <class T> Mat4<T> out(const Eigen::Matrix<T, 4, 4>& e) {
  Mat4<T> m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = e(r, c);
  return m;
}
template <class T> EVec3<T> unit(int axis) { return EVec3<T>::Unit(axis); }

// ---- one function per op ----------------------------------------------------
template <class T> Quat<T> mul(Quat<T> p, Quat<T> q) { return out<T>(in(p) * in(q)); }
template <class T> Quat<T> conjugate(Quat<T> q) { return out<T>(in(q).conjugate()); }
template <class T> Quat<T> inverse(Quat<T> q) { return out<T>(in(q).inverse()); }
template <class T> T norm(Quat<T> q) { return in(q).norm(); }
template <class T> Quat<T> normalize(Quat<T> q) { return out<T>(in(q).normalized()); }
template <class T> T dot(Quat<T> p, Quat<T> q) { return in(p).dot(in(q)); }
template <class T> Vec3<T> rotate(Quat<T> q, Vec3<T> v) { return out<T>(in(q) * in(v)); }
template <class T> Mat3<T> to_matrix(Quat<T> q) { return out<T>(in(q).toRotationMatrix()); }
template <class T> Mat4<T> to_matrix4(Quat<T> q) {
  return out<T>(Eigen::Transform<T, 3, Eigen::Affine>(in(q)).matrix());
}
template <class T> Quat<T> from_matrix(Mat3<T> m) { return out<T>(EQuat<T>(in(m))); }
template <class T> Quat<T> from_axis_angle(Vec3<T> axis, T angle) {
  return out<T>(EQuat<T>(EAngleAxis<T>(angle, in(axis))));
}
template <class T> AxisAngle<T> to_axis_angle(Quat<T> q) {
  const EAngleAxis<T> aa(in(q));
  return {out<T>(aa.axis()), aa.angle()};
}
// The Eigen-documented idiom, as a quaternion product of three AngleAxis.
template <class T> Quat<T> from_euler(Vec3<T> angles, EulerOrder o) {
  const auto ax = intrinsic_axes(o);
  const auto t = reversed(o, angles);
  const EQuat<T> q = EAngleAxis<T>(t.x, unit<T>(ax[0])) * EAngleAxis<T>(t.y, unit<T>(ax[1])) *
                     EAngleAxis<T>(t.z, unit<T>(ax[2]));
  return out<T>(q);
}
// The same idiom as a product of the three AngleAxis matrices.
template <class T> Mat3<T> euler_to_matrix(Vec3<T> angles, EulerOrder o) {
  const auto ax = intrinsic_axes(o);
  const auto t = reversed(o, angles);
  const EMat3<T> m = EAngleAxis<T>(t.x, unit<T>(ax[0])).toRotationMatrix() *
                     EAngleAxis<T>(t.y, unit<T>(ax[1])).toRotationMatrix() *
                     EAngleAxis<T>(t.z, unit<T>(ax[2])).toRotationMatrix();
  return out<T>(m);
}
template <class T> Vec3<T> to_euler(Quat<T> q, EulerOrder o) {
  const auto ax = intrinsic_axes(o);
  const EVec3<T> e = in(q).toRotationMatrix().eulerAngles(ax[0], ax[1], ax[2]);
  return reversed(o, out<T>(e));
}
template <class T> Quat<T> slerp(Quat<T> q0, Quat<T> q1, T t) { return out<T>(in(q0).slerp(t, in(q1))); }
template <class T> Quat<T> from_two_vectors(Vec3<T> a, Vec3<T> b) {
  return out<T>(EQuat<T>::FromTwoVectors(in(a), in(b)));
}
template <class T> Vec3<T> forward(Quat<T> q) { return out<T>(in(q) * unit<T>(2)); }
template <class T> Vec3<T> up(Quat<T> q) { return out<T>(in(q) * unit<T>(1)); }
template <class T> Vec3<T> right(Quat<T> q) { return out<T>(in(q) * unit<T>(0)); }

template <class T>
Subject make(harness::Precision precision) {
  return Subject{
      .library = "eigen",
      .precision = precision,
      .version = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                 std::to_string(EIGEN_MINOR_VERSION),
      .entries =
          {
              entry<Op::mul, &mul<T>>("p * q"),
              entry<Op::conjugate, &conjugate<T>>("q.conjugate()"),
              entry<Op::inverse, &inverse<T>>("q.inverse()"),
              entry<Op::norm, &norm<T>>("q.norm()"),
              entry<Op::normalize, &normalize<T>>("q.normalized()"),
              entry<Op::dot, &dot<T>>("p.dot(q)"),
              entry<Op::rotate, &rotate<T>>("q * v (_transformVector)",
                                            {.notes = "assumes a unit q: not q v q^-1 for |q| != 1"}),
              entry<Op::to_matrix, &to_matrix<T>>("q.toRotationMatrix()"),
              entry<Op::to_matrix4, &to_matrix4<T>>("Transform<T, 3, Affine>(q).matrix()"),
              entry<Op::from_matrix, &from_matrix<T>>("Quaternion(Matrix3)"),
              entry<Op::from_axis_angle, &from_axis_angle<T>>("Quaternion(AngleAxis(angle, axis))"),
              entry<Op::to_axis_angle, &to_axis_angle<T>>("AngleAxis(q).axis(), .angle()"),
              entry<Op::from_euler, &from_euler<T>>(
                  "AngleAxis(a, e0) * AngleAxis(b, e1) * AngleAxis(c, e2)",
                  {.notes = "intrinsic idiom; extrinsic orders by reversing axes and angles"}),
              entry<Op::to_euler, &to_euler<T>>(
                  "q.toRotationMatrix().eulerAngles(a0, a1, a2)",
                  {.notes = "intrinsic, first angle in [0, pi]; extrinsic orders by reversing axes and angles"}),
              entry<Op::euler_to_matrix, &euler_to_matrix<T>>(
                  "AngleAxis(a, e0).toRotationMatrix() * ... * AngleAxis(c, e2).toRotationMatrix()",
                  {.notes = "extrinsic orders by reversing axes and angles"}),
              entry<Op::slerp, &slerp<T>>("q0.slerp(t, q1)"),
              entry<Op::from_two_vectors, &from_two_vectors<T>>("Quaternion::FromTwoVectors(a, b)"),
              entry<Op::forward, &forward<T>>("q * Vector3::UnitZ()"),
              entry<Op::up, &up<T>>("q * Vector3::UnitY()"),
              entry<Op::right, &right<T>>("q * Vector3::UnitX()"),
          },
      .unsupported =
          {
              {Op::nlerp, "Eigen has no normalized LERP of quaternions (only slerp)"},
              {Op::look_rotation, "Eigen has no look-at rotation for quaternions"},
          },
      .gating = false,
  };
}

}  // namespace
}  // namespace qc::subjects::eigen

qc::harness::Subject make_subject_eigen_float() {
  return qc::subjects::eigen::make<float>(qc::harness::Precision::f32);
}
qc::harness::Subject make_subject_eigen_double() {
  return qc::subjects::eigen::make<double>(qc::harness::Precision::f64);
}
