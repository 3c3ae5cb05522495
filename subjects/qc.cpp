// Subject: quatcheck's production library, src/qc (our conventions: no
// translation). Gating: its findings fail a run.
#include "qc/batch.hpp"
#include "qc/qc.hpp"
#include "subjects/pack.hpp"

#ifndef QC_PROJECT_VERSION
#error "QC_PROJECT_VERSION is set by subjects/CMakeLists.txt"
#endif

namespace qc::subjects::qc_subject {
namespace {

template <class T> Quat<T> mul(Quat<T> p, Quat<T> q) { return ::qc::mul(p, q); }
template <class T> Quat<T> conjugate(Quat<T> q) { return ::qc::conjugate(q); }
template <class T> Quat<T> inverse(Quat<T> q) { return ::qc::inverse(q); }
template <class T> T norm(Quat<T> q) { return ::qc::norm(q); }
template <class T> Quat<T> normalize(Quat<T> q) { return ::qc::normalize(q); }
template <class T> T dot(Quat<T> p, Quat<T> q) { return ::qc::dot(p, q); }
template <class T> Vec3<T> rotate(Quat<T> q, Vec3<T> v) { return ::qc::rotate(q, v); }
// The batch kernels of src/qc/batch.hpp on one (q, v), repeated over 8
// elements so that the vector kernels run (AoS and SoA: AVX-512 blocks of 8
// or AVX blocks of 4 where the CPU has them, else SSE2 (SoA) or the scalar
// loop; double: AVX-512 double-double blocks of 8; N x N: AVX-512 blocks of
// 8, else AVX2+FMA blocks of 4), and the gate, the fuzzers and the report
// measure them against the reference like any entry.
template <class T> Vec3<T> rotate_batch(Quat<T> q, Vec3<T> v) {
  Vec3<T> in[8], o[8];
  std::fill_n(in, 8, v);
  ::qc::rotate_batch(q, std::span<const Vec3<T>>(in), std::span<Vec3<T>>(o));
  return o[0];
}
template <class T> Vec3<T> rotate_batch_soa(Quat<T> q, Vec3<T> v) {
  T x[8], y[8], z[8], ox[8], oy[8], oz[8];
  std::fill_n(x, 8, v.x), std::fill_n(y, 8, v.y), std::fill_n(z, 8, v.z);
  ::qc::rotate_batch(q, ::qc::Vec3SoaConst<T>{x, y, z, 8}, ::qc::Vec3Soa<T>{ox, oy, oz, 8});
  return {ox[0], oy[0], oz[0]};
}
template <class T> Vec3<T> rotate_batch_nxn(Quat<T> q, Vec3<T> v) {
  Quat<T> qs[8];
  Vec3<T> in[8], o[8];
  std::fill_n(qs, 8, q), std::fill_n(in, 8, v);
  ::qc::rotate_batch(std::span<const Quat<T>>(qs), std::span<const Vec3<T>>(in), std::span<Vec3<T>>(o));
  return o[0];
}
// mul_batch on one (p, q) repeated over 8 elements (AVX-512 blocks of 8
// where the CPU has them, else the loop of qc::mul).
template <class T> Quat<T> mul_batch(Quat<T> p, Quat<T> q) {
  Quat<T> ps[8], qs[8], o[8];
  std::fill_n(ps, 8, p), std::fill_n(qs, 8, q);
  ::qc::mul_batch(std::span<const Quat<T>>(ps), std::span<const Quat<T>>(qs), std::span<Quat<T>>(o));
  return o[0];
}
// from_matrix_batch on one m repeated over 8 elements (float with AVX2+FMA:
// blocks of 4, else the loop of qc::from_matrix).
template <class T> Quat<T> from_matrix_batch(Mat3<T> m) {
  Mat3<T> ms[8];
  Quat<T> o[8];
  std::fill_n(ms, 8, m);
  ::qc::from_matrix_batch(std::span<const Mat3<T>>(ms), std::span<Quat<T>>(o));
  return o[0];
}
template <class T> Mat3<T> to_matrix(Quat<T> q) { return ::qc::to_matrix(q); }
template <class T> Mat4<T> to_matrix4(Quat<T> q) { return ::qc::to_matrix4(q); }
template <class T> Quat<T> from_matrix(Mat3<T> m) { return ::qc::from_matrix(m); }
template <class T> Quat<T> from_axis_angle(Vec3<T> axis, T angle) { return ::qc::from_axis_angle(axis, angle); }
template <class T> AxisAngle<T> to_axis_angle(Quat<T> q) {
  const ::qc::AxisAngle<T> a = ::qc::to_axis_angle(q);
  return {a.axis, a.angle};
}
template <class T> Quat<T> from_euler(Vec3<T> angles, EulerOrder o) { return ::qc::from_euler(angles, o); }
template <class T> Vec3<T> to_euler(Quat<T> q, EulerOrder o) { return ::qc::to_euler(q, o); }
template <class T> Mat3<T> euler_to_matrix(Vec3<T> angles, EulerOrder o) { return ::qc::euler_to_matrix(angles, o); }
template <class T> Quat<T> nlerp(Quat<T> q0, Quat<T> q1, T t) { return ::qc::nlerp(q0, q1, t); }
template <class T> Quat<T> slerp(Quat<T> q0, Quat<T> q1, T t) { return ::qc::slerp(q0, q1, t); }
template <class T> Quat<T> from_two_vectors(Vec3<T> a, Vec3<T> b) { return ::qc::from_two_vectors(a, b); }
template <class T> Quat<T> look_rotation(Vec3<T> f, Vec3<T> u) { return ::qc::look_rotation(f, u); }
template <class T> Vec3<T> forward(Quat<T> q) { return ::qc::forward(q); }
template <class T> Vec3<T> up(Quat<T> q) { return ::qc::up(q); }
template <class T> Vec3<T> right(Quat<T> q) { return ::qc::right(q); }

template <class T>
Subject make(harness::Precision precision) {
  return Subject{
      .library = "qc",
      .precision = precision,
      .version = QC_PROJECT_VERSION,
      .entries =
          {
              entry<Op::mul, &mul<T>>("qc::mul(p, q)"),
              entry<Op::mul, &mul_batch<T>>("qc::mul_batch(span p, span q, span out), 8 elements",
                                            {.variant = "batch"}),
              entry<Op::conjugate, &conjugate<T>>("qc::conjugate(q)"),
              entry<Op::inverse, &inverse<T>>("qc::inverse(q)"),
              entry<Op::norm, &norm<T>>("qc::norm(q)"),
              entry<Op::normalize, &normalize<T>>("qc::normalize(q)"),
              entry<Op::dot, &dot<T>>("qc::dot(p, q)"),
              entry<Op::rotate, &rotate<T>>("qc::rotate(q, v)"),
              entry<Op::rotate, &rotate_batch<T>>("qc::rotate_batch(q, span v, span out), 8 elements", {.variant = "batch"}),
              entry<Op::rotate, &rotate_batch_soa<T>>("qc::rotate_batch(q, Vec3SoaConst v, Vec3Soa out), 8 lanes",
                                                      {.variant = "batch_soa"}),
              entry<Op::rotate, &rotate_batch_nxn<T>>("qc::rotate_batch(span q, span v, span out), 8 elements",
                                                      {.variant = "batch_nxn"}),
              entry<Op::to_matrix, &to_matrix<T>>("qc::to_matrix(q)"),
              entry<Op::to_matrix4, &to_matrix4<T>>("qc::to_matrix4(q)"),
              entry<Op::from_matrix, &from_matrix<T>>("qc::from_matrix(m)"),
              entry<Op::from_matrix, &from_matrix_batch<T>>("qc::from_matrix_batch(span m, span out), 8 elements",
                                                            {.variant = "batch"}),
              entry<Op::from_axis_angle, &from_axis_angle<T>>("qc::from_axis_angle(axis, angle)"),
              entry<Op::to_axis_angle, &to_axis_angle<T>>("qc::to_axis_angle(q)"),
              entry<Op::from_euler, &from_euler<T>>("qc::from_euler(angles, order)"),
              entry<Op::to_euler, &to_euler<T>>("qc::to_euler(q, order)"),
              entry<Op::euler_to_matrix, &euler_to_matrix<T>>("qc::euler_to_matrix(angles, order)"),
              entry<Op::nlerp, &nlerp<T>>("qc::nlerp(q0, q1, t)"),
              entry<Op::slerp, &slerp<T>>("qc::slerp(q0, q1, t)"),
              entry<Op::from_two_vectors, &from_two_vectors<T>>("qc::from_two_vectors(a, b)"),
              entry<Op::look_rotation, &look_rotation<T>>("qc::look_rotation(forward, up)"),
              entry<Op::forward, &forward<T>>("qc::forward(q)"),
              entry<Op::up, &up<T>>("qc::up(q)"),
              entry<Op::right, &right<T>>("qc::right(q)"),
          },
      .unsupported = {},
      .gating = true,
  };
}

}  // namespace
}  // namespace qc::subjects::qc_subject

qc::harness::Subject make_subject_qc_float() {
  return qc::subjects::qc_subject::make<float>(qc::harness::Precision::f32);
}
qc::harness::Subject make_subject_qc_double() {
  return qc::subjects::qc_subject::make<double>(qc::harness::Precision::f64);
}
