// NOT part of qc: the batch kernel we propose for src/qc/batch.hpp, measured
// here only to show what a batch API buys (docs/performance.md "Batch API").
//
//   qc::rotate_batch(q, std::span<const Vec3<T>> in, std::span<Vec3<T>> out)
//
// The rotation matrix of q/|q| is formed ONCE in wide_t<T> (as qc::to_matrix
// does, without the final rounding), then each vector costs 9 multiply-adds in
// wide_t<T> and one rounding per component: the same accuracy class as
// qc::rotate (error a few ulps of wide_t<T> before the final rounding), and a
// loop the compiler can vectorise. Bad-input contract, as qc::rotate: a
// non-finite q gives all-NaN outputs; a non-finite v[i] gives an all-NaN out[i].
#pragma once

#include <cstddef>

#include "qc/matrix.hpp"

namespace qc::bench::proposal {

template <class T>
inline void rotate_batch(const Quat<T>& q, const Vec3<T>* in, Vec3<T>* out, std::size_t n) {
  using W = detail::wide_t<T>;
  if (!detail::finite(q)) [[unlikely]] {
    for (std::size_t i = 0; i < n; ++i) out[i] = detail::nan_vec<T>();
    return;
  }
  const auto m = detail::to_matrix_w(detail::widen<W>(q));
  const W m00 = m[0][0], m01 = m[0][1], m02 = m[0][2], m10 = m[1][0], m11 = m[1][1], m12 = m[1][2], m20 = m[2][0],
          m21 = m[2][1], m22 = m[2][2];
  for (std::size_t i = 0; i < n; ++i) {
    const W x = in[i].x, y = in[i].y, z = in[i].z;
    // 0 for finite input, NaN otherwise (qc's finite() trick, branch-free so
    // the loop vectorises): a non-finite v[i] gives an all-NaN out[i].
    const W s = (x - x) + (y - y) + (z - z);
    out[i] = {T(m00 * x + m01 * y + m02 * z + s), T(m10 * x + m11 * y + m12 * z + s), T(m20 * x + m21 * y + m22 * z + s)};
  }
}

}  // namespace qc::bench::proposal
