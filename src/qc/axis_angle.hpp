// Axis-angle <-> quaternion: from_axis_angle, to_axis_angle.
#pragma once

#include <cmath>
#include <type_traits>

#include "qc/detail.hpp"
#include "qc/simd_axis_angle.hpp"
#include "qc/trig.hpp"
#include "qc/types.hpp"

namespace qc {

template <class T>
struct AxisAngle {
  Vec3<T> axis;
  T angle;
};

// [axis sin(angle/2), cos(angle/2)], with the axis AS GIVEN (as Eigen and GLM):
// the caller passes a unit axis; a non-unit axis gives a non-unit quaternion.
// sin/cos of angle/2 are evaluated in wide_t<T> (angle/2 is exact; qc/trig.hpp).
// Contract: NaN/Inf in axis or angle -> all NaN.
template <class T>
inline Quat<T> from_axis_angle(const Vec3<T>& axis, T angle) {
  if constexpr (detail::have_axis_angle_kernel && std::is_same_v<T, float>) {
    Quat<T> q;  // (the kernel declines NaN and Inf)
    if (detail::use_fma_kernels() && detail::from_axis_angle_avx2(axis, angle, q)) [[likely]]
      return q;
  }
  if (!detail::finite(axis.x, axis.y, axis.z, angle)) [[unlikely]]
    return detail::nan_quat<T>();
  using W = detail::wide_t<T>;
  const W h = W(angle) / W(2);
  W s, c;
  detail::sincos_x(h, s, c);
  return {T(W(axis.x) * s), T(W(axis.y) * s), T(W(axis.z) * s), T(c)};
}

// Unit axis and angle in [0, pi] of the rotation of q/|q| (q and -q give the
// same answer: if w < 0, -q is used). angle = 2 atan2(|v|, w), accurate both for
// tiny angles and near pi (unlike 2 acos(w)); axis = v/|v|. Both in wide_t<T>.
// Contract:
//   * NaN/Inf in q -> axis and angle all NaN.
//   * v == 0 (identity, any scale) or q == 0 -> axis {1,0,0}, angle 0.
//   * Non-unit q: scale-invariant, the rotation of q/|q|.
template <class T>
inline AxisAngle<T> to_axis_angle(const Quat<T>& q) {
  if (!detail::finite(q)) [[unlikely]]
    return {detail::nan_vec<T>(), detail::nan<T>()};
  using W = detail::wide_t<T>;
  const W sg = q.w < T(0) ? W(-1) : W(1);
  const W x = sg * W(q.x), y = sg * W(q.y), z = sg * W(q.z), w = sg * W(q.w);
  const W n2 = x * x + y * y + z * z;  // no overflow/underflow in W (wide_covers_squares)
  if (n2 == W(0)) [[unlikely]]
    return {{T(1), T(0), T(0)}, T(0)};
  const W n = std::sqrt(n2);
  return {{T(x / n), T(y / n), T(z / n)}, T(W(2) * detail::atan2_x(n, w))};
}

}  // namespace qc
