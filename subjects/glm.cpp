// Subject: GLM's quaternion and Euler-angle functions (glm::qua<T>).
//
// Conventions of GLM, verified by tests/subjects: qua(w, x, y, z), stored
// x y z w; Hamilton product, p * q = rotation q then p; q * v rotates a column
// vector actively; mat3/mat4 are column-major, m[col][row]; eulerAngleABC(t1,
// t2, t3) and extractEulerAngleABC are intrinsic A(t1) * B(t2) * C(t3) for all
// 12 sequences; quat(vec3) and eulerAngles(q) mean extrinsic "xyz" only;
// quatLookAtLH maps +z to the direction and +y towards up (our convention).
//
// GLM requires this switch before any gtx header; it is the only macro here.
#define GLM_ENABLE_EXPERIMENTAL

#include <array>
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/euler_angles.hpp>
#include <glm/gtx/quaternion.hpp>

#include "subjects/pack.hpp"

namespace qc::subjects::glm_subject {
namespace {

template <class T> using GQuat = glm::qua<T, glm::defaultp>;
template <class T> using GVec3 = glm::vec<3, T, glm::defaultp>;
template <class T> using GMat3 = glm::mat<3, 3, T, glm::defaultp>;
template <class T> using GMat4 = glm::mat<4, 4, T, glm::defaultp>;

// ---- conventions: qc value types <-> GLM ------------------------------------
template <class T> GQuat<T> in(Quat<T> q) { return GQuat<T>(q.w, q.x, q.y, q.z); }
template <class T> GVec3<T> in(Vec3<T> v) { return GVec3<T>(v.x, v.y, v.z); }
template <class T> GMat3<T> in(const Mat3<T>& m) {
  GMat3<T> g;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g[c][r] = m(r, c);  // column-major
  return g;
}
template <class T> Quat<T> out(const GQuat<T>& q) { return {q.x, q.y, q.z, q.w}; }
template <class T> Vec3<T> out(const GVec3<T>& v) { return {v.x, v.y, v.z}; }
template <class T> Mat3<T> out(const GMat3<T>& g) {
  Mat3<T> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = g[c][r];
  return m;
}
template <class T> Mat4<T> out(const GMat4<T>& g) {
  Mat4<T> m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = g[c][r];
  return m;
}
template <class T> Mat3<T> upper3(const GMat4<T>& g) { return out<T>(GMat3<T>(g)); }
template <class T> GVec3<T> unit(int axis) {
  GVec3<T> e(T(0));
  e[axis] = T(1);
  return e;
}

// GLM's one function per axis sequence, in qc::euler_sequences order.
template <class T> using MakeFn = GMat4<T> (*)(T const&, T const&, T const&);
template <class T> using ExtractFn = void (*)(GMat4<T> const&, T&, T&, T&);
template <class T>
constexpr std::array<MakeFn<T>, 12> make_fns{
    &glm::eulerAngleXYZ<T>, &glm::eulerAngleXZY<T>, &glm::eulerAngleYXZ<T>, &glm::eulerAngleYZX<T>,
    &glm::eulerAngleZXY<T>, &glm::eulerAngleZYX<T>, &glm::eulerAngleXYX<T>, &glm::eulerAngleXZX<T>,
    &glm::eulerAngleYXY<T>, &glm::eulerAngleYZY<T>, &glm::eulerAngleZXZ<T>, &glm::eulerAngleZYZ<T>,
};
template <class T>
constexpr std::array<ExtractFn<T>, 12> extract_fns{
    &glm::extractEulerAngleXYZ<T>, &glm::extractEulerAngleXZY<T>, &glm::extractEulerAngleYXZ<T>,
    &glm::extractEulerAngleYZX<T>, &glm::extractEulerAngleZXY<T>, &glm::extractEulerAngleZYX<T>,
    &glm::extractEulerAngleXYX<T>, &glm::extractEulerAngleXZX<T>, &glm::extractEulerAngleYXY<T>,
    &glm::extractEulerAngleYZY<T>, &glm::extractEulerAngleZXZ<T>, &glm::extractEulerAngleZYZ<T>,
};
constexpr std::size_t sequence_of(EulerOrder o) { return static_cast<std::size_t>(sequence_index(intrinsic_axes(o))); }

// ---- one function per op ----------------------------------------------------
template <class T> Quat<T> mul(Quat<T> p, Quat<T> q) { return out<T>(in(p) * in(q)); }
template <class T> Quat<T> conjugate(Quat<T> q) { return out<T>(glm::conjugate(in(q))); }
template <class T> Quat<T> inverse(Quat<T> q) { return out<T>(glm::inverse(in(q))); }
template <class T> T norm(Quat<T> q) { return glm::length(in(q)); }
template <class T> Quat<T> normalize(Quat<T> q) { return out<T>(glm::normalize(in(q))); }
template <class T> T dot(Quat<T> p, Quat<T> q) { return glm::dot(in(p), in(q)); }
template <class T> Vec3<T> rotate(Quat<T> q, Vec3<T> v) { return out<T>(in(q) * in(v)); }
template <class T> Mat3<T> to_matrix(Quat<T> q) { return out<T>(glm::mat3_cast(in(q))); }
template <class T> Mat4<T> to_matrix4(Quat<T> q) { return out<T>(glm::mat4_cast(in(q))); }
template <class T> Quat<T> from_matrix(Mat3<T> m) { return out<T>(glm::quat_cast(in(m))); }
template <class T> Quat<T> from_axis_angle(Vec3<T> axis, T angle) { return out<T>(glm::angleAxis(angle, in(axis))); }
// glm::angle is in [0, 2 pi]; passed through, the metric canonicalises.
template <class T> AxisAngle<T> to_axis_angle(Quat<T> q) {
  const GQuat<T> g = in(q);
  return {out<T>(glm::axis(g)), glm::angle(g)};
}
template <class T> Quat<T> quat_of_vec3(Vec3<T> angles, EulerOrder) { return out<T>(GQuat<T>(in(angles))); }
template <class T> Mat3<T> euler_to_matrix(Vec3<T> angles, EulerOrder o) {
  const auto t = reversed(o, angles);
  return upper3<T>(make_fns<T>[sequence_of(o)](t.x, t.y, t.z));
}
template <class T> Vec3<T> to_euler(Quat<T> q, EulerOrder o) {
  Vec3<T> t;
  extract_fns<T>[sequence_of(o)](glm::mat4_cast(in(q)), t.x, t.y, t.z);
  return reversed(o, t);
}
template <class T> Vec3<T> euler_angles(Quat<T> q, EulerOrder) { return out<T>(glm::eulerAngles(in(q))); }
// glm::lerp asserts 0 <= t <= 1 (when NDEBUG is off); outside, the identical
// expression of its body is evaluated instead, so no input can abort a run.
template <class T> Quat<T> lerp(Quat<T> q0, Quat<T> q1, T t) {
  const GQuat<T> x = in(q0), y = in(q1);
  const GQuat<T> l = (t >= T(0) && t <= T(1)) ? glm::lerp(x, y, t) : x * (T(1) - t) + (y * t);
  return out<T>(glm::normalize(l));
}
template <class T> Quat<T> slerp(Quat<T> q0, Quat<T> q1, T t) { return out<T>(glm::slerp(in(q0), in(q1), t)); }
template <class T> Quat<T> mix(Quat<T> q0, Quat<T> q1, T t) { return out<T>(glm::mix(in(q0), in(q1), t)); }
template <class T> Quat<T> from_two_vectors(Vec3<T> a, Vec3<T> b) { return out<T>(glm::rotation(in(a), in(b))); }
template <class T> Quat<T> look_rotation(Vec3<T> f, Vec3<T> u) { return out<T>(glm::quatLookAtLH(in(f), in(u))); }
template <class T> Vec3<T> forward(Quat<T> q) { return out<T>(in(q) * unit<T>(2)); }
template <class T> Vec3<T> up(Quat<T> q) { return out<T>(in(q) * unit<T>(1)); }
template <class T> Vec3<T> right(Quat<T> q) { return out<T>(in(q) * unit<T>(0)); }

template <class T>
Subject make(harness::Precision precision) {
  constexpr std::uint32_t xyz = order_bit("xyz");
  return Subject{
      .library = "glm",
      .precision = precision,
      .version = std::to_string(GLM_VERSION_MAJOR) + "." + std::to_string(GLM_VERSION_MINOR) + "." +
                 std::to_string(GLM_VERSION_PATCH) + "." + std::to_string(GLM_VERSION_REVISION),
      .entries =
          {
              entry<Op::mul, &mul<T>>("p * q"),
              entry<Op::conjugate, &conjugate<T>>("glm::conjugate(q)"),
              entry<Op::inverse, &inverse<T>>("glm::inverse(q)"),
              entry<Op::norm, &norm<T>>("glm::length(q)"),
              entry<Op::normalize, &normalize<T>>("glm::normalize(q)",
                                                  {.notes = "returns the identity when length(q) <= 0"}),
              entry<Op::dot, &dot<T>>("glm::dot(p, q)"),
              entry<Op::rotate, &rotate<T>>("q * v"),
              entry<Op::to_matrix, &to_matrix<T>>("glm::mat3_cast(q)"),
              entry<Op::to_matrix4, &to_matrix4<T>>("glm::mat4_cast(q)"),
              entry<Op::from_matrix, &from_matrix<T>>("glm::quat_cast(mat3)"),
              entry<Op::from_axis_angle, &from_axis_angle<T>>("glm::angleAxis(angle, axis)"),
              entry<Op::to_axis_angle, &to_axis_angle<T>>("glm::axis(q), glm::angle(q)",
                                                          {.notes = "angle in [0, 2 pi], passed through"}),
              entry<Op::from_euler, &quat_of_vec3<T>>("glm::qua<T>(vec3 angles)",
                                                      {.orders = xyz, .notes = "qz * qy * qx: extrinsic xyz only"}),
              entry<Op::to_euler, &to_euler<T>>(
                  "glm::extractEulerAngleABC(glm::mat4_cast(q), t1, t2, t3)",
                  {.notes = "intrinsic sequences; extrinsic orders by reversing axes and angles"}),
              entry<Op::to_euler, &euler_angles<T>>(
                  "glm::eulerAngles(q)",
                  {.variant = "eulerAngles", .orders = xyz, .notes = "(pitch, yaw, roll): extrinsic xyz only"}),
              entry<Op::euler_to_matrix, &euler_to_matrix<T>>(
                  "glm::eulerAngleABC(t1, t2, t3)",
                  {.notes = "intrinsic sequences; extrinsic orders by reversing axes and angles"}),
              entry<Op::nlerp, &lerp<T>>(
                  "glm::normalize(glm::lerp(q0, q1, t))",
                  {.variant = "lerp",
                   .notes = "GLM has no shorter-arc nlerp: no sign selection; glm::lerp asserts t in [0, 1], "
                            "outside it its body's expression is evaluated"}),
              entry<Op::slerp, &slerp<T>>("glm::slerp(q0, q1, t)"),
              entry<Op::slerp, &mix<T>>("glm::mix(q0, q1, t)",
                                        {.variant = "mix", .notes = "no shorter-arc selection"}),
              entry<Op::from_two_vectors, &from_two_vectors<T>>("glm::rotation(a, b)",
                                                                {.notes = "expects unit vectors; passed as given"}),
              entry<Op::look_rotation, &look_rotation<T>>("glm::quatLookAtLH(f, u)"),
              entry<Op::forward, &forward<T>>("q * vec3(0, 0, 1)"),
              entry<Op::up, &up<T>>("q * vec3(0, 1, 0)"),
              entry<Op::right, &right<T>>("q * vec3(1, 0, 0)"),
          },
      .unsupported = {},
      .gating = false,
  };
}

}  // namespace
}  // namespace qc::subjects::glm_subject

qc::harness::Subject make_subject_glm_float() {
  return qc::subjects::glm_subject::make<float>(qc::harness::Precision::f32);
}
qc::harness::Subject make_subject_glm_double() {
  return qc::subjects::glm_subject::make<double>(qc::harness::Precision::f64);
}
