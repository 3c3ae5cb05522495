// AVX2+FMA kernel of qc<float> from_axis_angle: the scalar path's
// operations -- sin and cos of angle/2 in double from trig::sincos4_v (what
// sincos_x takes), the axis times the sine in double, each lane rounded to
// float once -- in four lanes with the axis loaded in one conversion, where
// the scalar path checks finiteness by a tree of sums, passes the angle
// through sincos4's arrays and converts lane by lane. Same results bit for
// bit (tests/src/test_axis_angle.cpp: AxisAngleKernel). Declined (the op
// takes the scalar path): a non-finite axis or angle, and the half angles
// sincos4_v declines (|angle/2| > 2^19, within 2^-44 of a nonzero multiple
// of pi/2: no float is), for which sincos_x calls libm. Internal to qc/axis_angle.hpp; callers
// check have_axis_angle_kernel and use_fma_kernels().
#pragma once

#include "qc/simd.hpp"
#include "qc/trig.hpp"
#include "qc/types.hpp"

namespace qc::detail {

#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__)
inline constexpr bool have_axis_angle_kernel = true;

__attribute__((target("avx2,fma"))) inline bool from_axis_angle_avx2(const Vec3<float>& axis, float angle,
                                                                    Quat<float>& out) {
  const __m256d v = vec3_pd(axis);
  const __m256d d = _mm256_sub_pd(v, v);  // NaN exactly in a NaN or Inf lane (quiet on a quiet NaN)
  if (_mm256_movemask_pd(cmp_pd<_CMP_UNORD_Q>(d, d)) != 0) return false;
  trig::f64x4 s, c;
  // (set1, not trig::splat: 0 + -0 would lose the sign of sin(-0).)
  if ((trig::sincos4_v(trig::f64x4(_mm256_set1_pd(double(angle) / 2)), s, c) & 1) == 0) return false;  // (NaN, Inf)
  out = store(_mm256_cvtpd_ps(_mm256_blend_pd(_mm256_mul_pd(v, __m256d(s)), __m256d(c), 0x8)));
  return true;
}
#else
// Elsewhere the op takes its scalar path (the tests call this directly).
inline constexpr bool have_axis_angle_kernel = false;
inline bool from_axis_angle_avx2(const Vec3<float>&, float, Quat<float>&) { return false; }
#endif

}  // namespace qc::detail
