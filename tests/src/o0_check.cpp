// Built (not run) at -O0: every op and batch form instantiated for float and
// double. GCC expands the SSE/AVX shuffle intrinsics as macros at -O0, which
// need their immediates as integer constant expressions: a value read from a
// constexpr array compiles at -O2 and fails here (found by review: column_ps).
#include <span>

#include "qc/qc.hpp"

volatile unsigned char o0_sink;
template <class R>
void sink(const R& r) {
  o0_sink = *reinterpret_cast<const unsigned char*>(&r);
}

template <class T>
struct O0AllOps {
  static void run(const qc::Quat<T>& p, const qc::Quat<T>& q, const qc::Vec3<T>& v, const qc::Vec3<T>& w,
                  const qc::Mat3<T>& m, T t, std::span<const qc::Quat<T>> qs, std::span<const qc::Vec3<T>> vs,
                  std::span<const qc::Mat3<T>> ms, std::span<qc::Vec3<T>> vo, std::span<qc::Quat<T>> qo,
                  qc::Vec3SoaConst<T> soa, qc::Vec3Soa<T> soa_out);
};
template <class T>
void O0AllOps<T>::run(const qc::Quat<T>& p, const qc::Quat<T>& q, const qc::Vec3<T>& v, const qc::Vec3<T>& w,
                      const qc::Mat3<T>& m, T t, std::span<const qc::Quat<T>> qs, std::span<const qc::Vec3<T>> vs,
                      std::span<const qc::Mat3<T>> ms, std::span<qc::Vec3<T>> vo, std::span<qc::Quat<T>> qo,
                      qc::Vec3SoaConst<T> soa, qc::Vec3Soa<T> soa_out) {
  const qc::EulerOrder o{};
  sink(qc::mul(p, q)), sink(qc::conjugate(p)), sink(qc::inverse(p)), sink(qc::norm(p)), sink(qc::normalize(p));
  sink(qc::dot(p, q)), sink(qc::rotate(p, v)), sink(qc::to_matrix(p)), sink(qc::to_matrix4(p));
  sink(qc::from_matrix(m)), sink(qc::from_axis_angle(v, t)), sink(qc::to_axis_angle(p));
  sink(qc::from_euler(v, o)), sink(qc::to_euler(p, o)), sink(qc::euler_to_matrix(v, o));
  sink(qc::nlerp(p, q, t)), sink(qc::slerp(p, q, t)), sink(qc::from_two_vectors(v, w)), sink(qc::look_rotation(v, w));
  sink(qc::forward(p)), sink(qc::up(p)), sink(qc::right(p));
  qc::rotate_batch(p, vs, vo);
  qc::rotate_batch(p, soa, soa_out);
  qc::rotate_batch(qs, vs, vo);
  qc::mul_batch(qs, qs, qo);
  qc::from_matrix_batch(ms, qo);
}
template struct O0AllOps<float>;
template struct O0AllOps<double>;
