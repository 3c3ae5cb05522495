// Built (not run) with __SSE2__ undefined: the library must compile on targets
// without SSE2 (aarch64, MSVC x64, i386), taking its scalar paths.
#include "qc/qc.hpp"

static_assert(!qc::detail::have_sse2, "this translation unit is built with -U__SSE2__");

qc::Quat<float> nosse2_mul(const qc::Quat<float>& p, const qc::Quat<float>& q) { return qc::mul(p, q); }
float nosse2_dot(const qc::Quat<float>& p, const qc::Quat<float>& q) { return qc::dot(p, q); }
qc::Quat<float> nosse2_conjugate(const qc::Quat<float>& q) { return qc::conjugate(q); }
qc::Quat<float> nosse2_from_matrix(const qc::Mat3<float>& m) { return qc::from_matrix(m); }
void nosse2_rotate_batch(const qc::Quat<float>& q, qc::Vec3SoaConst<float> v, qc::Vec3Soa<float> o) {
  qc::rotate_batch(q, v, o);
}
