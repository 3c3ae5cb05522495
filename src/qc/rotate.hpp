// Rotating vectors: rotate, and the basis directions forward (+z), up (+y),
// right (+x) of an orientation (the seed's game-engine example).
//
// Non-unit q: every op here applies the rotation of q/|q|, i.e. exactly
// v' = q v q^-1 (the 1/|q|^2 factor is folded in, computed in wide_t<T>), so a
// unit quaternion that carries rounding error still rotates without scaling v.
//
// Bad-input contract: NaN/Inf in any input -> every output component NaN.
// Zero quaternion -> the identity rotation (consistent with normalize(0) ==
// identity, and with what GLM and Eigen return).
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

#include "qc/detail.hpp"
#include "qc/exact.hpp"
#include "qc/fma.hpp"
#include "qc/simd_rotation.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
// 2 / |q|^2 in W, 0 for the zero quaternion (which then yields the identity).
template <class W>
inline W two_over_norm2(const QuatW<W>& q) {
  const W n2 = norm2_w(q);
  return n2 == W(0) ? W(0) : W(2) / n2;
}

// Row-major rotation matrix of q/|q| in the working type (s = 2/|q|^2; zero q
// gives the identity).
template <class W>
inline std::array<std::array<W, 3>, 3> to_matrix_w(const QuatW<W>& a) {
  const W s = two_over_norm2(a);
  const W xx = a.x * a.x, yy = a.y * a.y, zz = a.z * a.z;
  const W xy = a.x * a.y, xz = a.x * a.z, yz = a.y * a.z;
  const W xw = a.x * a.w, yw = a.y * a.w, zw = a.z * a.w;
  return {{{W(1) - s * (yy + zz), s * (xy - zw), s * (xz + yw)},
           {s * (xy + zw), W(1) - s * (xx + zz), s * (yz - xw)},
           {s * (xz - yw), s * (yz + xw), W(1) - s * (xx + yy)}}};
}

// Entry (i, j) of the rotation matrix of q/|q| is P_ij(q) / |q|^2 with the
// exact quadratic numerators (j, k = j+1, l = j+2 cyclic):
//   P_jj = w^2 + q_j^2 - q_k^2 - q_l^2,  P_kj = 2 (q_j q_k + q_l w),
//   P_lj = 2 (q_j q_l - q_k w).
template <class T>
inline Expansion<8> matrix_numerator(const Quat<T>& q, int i, int j) {
  const T c[3] = {q.x, q.y, q.z};
  const int k = (j + 1) % 3, l = (j + 2) % 3;
  if (i == j) return prod(q.w, q.w) + prod(c[j], c[j]) - prod(c[k], c[k]) - prod(c[l], c[l]);
  const Expansion<4> p = i == k ? prod(c[j], c[k]) + prod(c[l], q.w) : prod(c[j], c[l]) - prod(c[k], q.w);
  const Expansion<4> p2 = scale2(p, 1);
  Expansion<8> r;
  for (std::size_t t = 0; t < p2.n; ++t) r.t[t] = p2.t[t];
  r.n = p2.n;
  return r;
}

// Exact slow path of a matrix column (qc::to_matrix, forward, up, right).
template <class T>
[[gnu::noinline]] inline void column_settle(Rounded<T, 3>& g, const Quat<T>& q, int j) {
  const auto d = prod(q.x, q.x) + prod(q.y, q.y) + prod(q.z, q.z) + prod(q.w, q.w);
  settle(g, [&](std::size_t i, exact_t m) { return sign_quotient_minus(matrix_numerator(q, int(i), j), d, m); });
}

// Column J of the rotation matrix of q/|q| (right = 0, up = 1, forward = 2),
// normwise within half an ulp. In W, with s = 2/|q|^2 (relative error <= 5u:
// four rounded squares, three sums, one division) and u = 2^-digits(W):
//   diagonal  1 - A, A = s (q_k^2 + q_l^2): |err| <= 8u A + u |r|
//   off       s (q_j q_k +- q_l w):         |err| <= 8u s (|q_j q_k| + |q_l w|)
// plus u |r| for rounding r -+ err (eps_W = 2u; the bounds below add margin).
// (a = q widened, s = two_over_norm2(a): passed in so to_matrix divides once.)
template <int J, class T>
inline Vec3<T> column(const Quat<T>& q, const QuatW<wide_t<T>>& a, wide_t<T> s) {
  using W = wide_t<T>;
  constexpr int K = (J + 1) % 3, L = (J + 2) % 3;
  const W c[3] = {a.x, a.y, a.z};
  const W A = s * (c[K] * c[K] + c[L] * c[L]);
  const W pk = c[J] * c[K], pl = c[J] * c[L], lw = c[L] * a.w, kw = c[K] * a.w;
  std::array<W, 3> r{}, err{};
  r[J] = W(1) - A;
  r[K] = s * (pk + lw);
  r[L] = s * (pl - kw);
  constexpr W eps = std::numeric_limits<W>::epsilon();
  err[J] = W(5) * eps * A + W(2) * eps * std::abs(r[J]);
  err[K] = W(5) * eps * (s * (std::abs(pk) + std::abs(lw))) + eps * std::abs(r[K]);
  err[L] = W(5) * eps * (s * (std::abs(pl) + std::abs(kw))) + eps * std::abs(r[L]);
  if constexpr (certified<T>) {
    const auto v = certify<T>(r, err, [&](Rounded<T, 3>& g) { column_settle(g, q, J); });
    return {v[0], v[1], v[2]};
  } else {
    return {T(r[0]), T(r[1]), T(r[2])};
  }
}
// (forward, up, right.) q is checked after column_ps, which declines NaN
// and Inf itself, raising no flag on a NaN (its Inf times 0 raises
// FE_INVALID on an Inf that comes without a NaN). Checking first cost ~1 ns
// of 6 (bench).
template <int J, class T>
inline Vec3<T> column(const Quat<T>& q) {
  if constexpr (have_rotation_kernel && std::is_same_v<T, float>) {
    Vec3<T> out;
    if (column_ps<J>(q, out)) [[likely]]
      return out;
  }
  if (!finite(q)) [[unlikely]]
    return nan_vec<T>();
  if constexpr (have_rotation_kernel && std::is_same_v<T, float>) {
    Vec3<T> out;
    if (use_fma_kernels() && column_avx2_decided<J>(q, out)) return out;
  }
  if constexpr (have_fma_kernel && std::is_same_v<T, double>) {
    Vec3<T> out;
    if (use_fma_kernels() && column_dd_decided<J>(q, out)) [[likely]]
      return out;
  }
  const auto a = widen<wide_t<T>>(q);
  return column<J>(q, a, two_over_norm2(a));
}

// Exact slow path of rotate: component i of M v is N_i / |q|^2 with
// N_i = sum_j P_ij v_j (cubic in the inputs).
template <class T>
[[gnu::noinline]] inline void rotate_settle(Rounded<T, 3>& g, const Quat<T>& q, const Vec3<T>& v) {
  const auto d = prod(q.x, q.x) + prod(q.y, q.y) + prod(q.z, q.z) + prod(q.w, q.w);
  settle(g, [&](std::size_t i, exact_t m) {
    const int r = int(i);
    const auto n = matrix_numerator(q, r, 0) * ex(v.x) + matrix_numerator(q, r, 1) * ex(v.y) +
                   matrix_numerator(q, r, 2) * ex(v.z);
    return sign_quotient_minus(n, d, m);
  });
}

// The rotation of q/|q| as a matrix in wide_t<T>, formed once (qc::rotate, and
// once per batch in qc::rotate_batch); each vector then costs nine wide
// multiply-adds and a certified rounding per component. Error of M v in W:
// every entry of M is within 17u of the exact one (u = eps_W/2; bounds of
// column(): 8u A + u|r| with A <= 2 on the diagonal), the three products and
// two sums add <= 3u sum |M_ij v_j| and rounding r -+ err u |r|, all
// <= 21u |v|_1 < 16 eps_W |v|_1 (|M_ij| <= 1).
template <class T>
struct RotationW {
  using W = wide_t<T>;
  static constexpr W err_per_l1 = W(16) * std::numeric_limits<W>::epsilon();
  Quat<T> q;
  W m00, m01, m02, m10, m11, m12, m20, m21, m22;
  explicit RotationW(const Quat<T>& qq) : q(qq) {
    const auto m = to_matrix_w(widen<W>(q));
    m00 = m[0][0], m01 = m[0][1], m02 = m[0][2];
    m10 = m[1][0], m11 = m[1][1], m12 = m[1][2];
    m20 = m[2][0], m21 = m[2][1], m22 = m[2][2];
  }
  // Branch-free contract: s is 0 for finite (x, y, z) and NaN otherwise (x - x
  // is NaN exactly for NaN and +-Inf), so a non-finite vector gives all NaN.
  // (The AVX-512, AVX and SSE2 kernels of qc/batch.hpp compute the same r and
  // err, in the same order; the AVX2+FMA ones contract the products and test
  // a wider bound, which decides the same floats; all hand undecided lanes
  // to this function.)
  Vec3<T> apply(T xt, T yt, T zt) const {
    const W x = xt, y = yt, z = zt;
    const W s = (x - x) + (y - y) + (z - z);
    const std::array<W, 3> r{m00 * x + m01 * y + m02 * z + s, m10 * x + m11 * y + m12 * z + s,
                             m20 * x + m21 * y + m22 * z + s};
    if constexpr (certified<T>) {
      if (s != W(0)) [[unlikely]]
        return nan_vec<T>();
      const W e = err_per_l1 * ((std::abs(x) + std::abs(y)) + std::abs(z));
      const auto v = certify<T>(r, std::array<W, 3>{e, e, e},
                                [&](Rounded<T, 3>& g) { rotate_settle(g, q, Vec3<T>{xt, yt, zt}); });
      return {v[0], v[1], v[2]};
    } else {
      return {T(r[0]), T(r[1]), T(r[2])};
    }
  }
};

// The rotation of q/|q| as qc::rotate and rotate_batch apply it: for double
// on a CPU with FMA, the double-double matrix and product first (qc/fma.hpp,
// certified to ~2^-98 |v|_1), then the double-double cross-product form
// (rotate_fma); RotationW (x87, built only when first needed) for what those
// leave open, and for float. The two double-double forms round every
// component they decide correctly, so in whichever order they are tried
// (qc::rotate takes rotate_fma first: no matrix) the results are the same.
template <class T>
struct Rotation {
  explicit Rotation(const Quat<T>& qq) : q(qq) {
    if constexpr (have_fma_kernel && std::is_same_v<T, double>) use_dd = use_fma_kernels() && rotation_dd(q, dd);
  }
  const RotationW<T>& wide() const {
    if (!w) w.emplace(q);
    return *w;
  }
  // The double-double matrix apply() tries first, or null (float; no FMA;
  // q outside rotation_dd's range): for the batch kernels of qc/batch.hpp.
  const RotationDD* dd_matrix() const {
    if constexpr (have_fma_kernel && std::is_same_v<T, double>) return use_dd ? &dd : nullptr;
    return nullptr;
  }
  // cross_tried: the caller has run rotate_fma on this vector already.
  Vec3<T> apply(T x, T y, T z, bool cross_tried = false) const {
    if constexpr (have_fma_kernel && std::is_same_v<T, double>) {
      Vec3<T> o;
      if (use_dd && apply_dd(dd, x, y, z, o)) [[likely]]
        return o;
      if (use_fma_kernels() && rotate_fma_normwise(q, Vec3<T>{x, y, z}, o, cross_tried)) return o;
    }
    return wide().apply(x, y, z);
  }

 private:
  Quat<T> q;
  RotationDD dd;
  bool use_dd = false;
  mutable std::optional<RotationW<T>> w;
};
}  // namespace detail

// v' = q v q^-1 = M v, M the rotation matrix of q/|q| formed in wide_t<T>
// (detail::RotationW): normwise within half an ulp of |v'|, certified by an
// error bound and decided exactly where the bound cannot (qc/exact.hpp).
// (The matrix form costs about what v + 2w(u x v) + 2u x (u x v) does and has a
// simple rigorous bound -- in wide_t<T>. In double-double, where forming the
// matrix costs nearly three times its product with v, qc<double> takes the cross
// product form first: detail::rotate_fma.)
template <class T>
inline Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& v) {
  if (!(detail::finite(q) && detail::finite(v))) [[unlikely]]
    return detail::nan_vec<T>();
  if constexpr (detail::have_rotation_kernel && std::is_same_v<T, float>) {
    Vec3<T> out;
    if (detail::use_fma_kernels() && detail::rotate_avx2(q, v, detail::RotationW<T>::err_per_l1, out)) [[likely]]
      return out;
  }
  if constexpr (detail::have_rotation_kernel && std::is_same_v<T, double>) {
    Vec3<T> out;
    if (detail::use_fma_kernels() && detail::rotate_fma(q, v, out)) [[likely]]
      return out;
    return detail::Rotation<T>(q).apply(v.x, v.y, v.z, true);
  }
  return detail::Rotation<T>(q).apply(v.x, v.y, v.z);
}

// Columns of to_matrix(q), computed directly from q (s = 2/|q|^2):
//   right   = column 0 = (1 - s(y^2+z^2), s(xy+zw),        s(xz-yw))
//   up      = column 1 = (s(xy-zw),        1 - s(x^2+z^2), s(yz+xw))
//   forward = column 2 = (s(xz+yw),        s(yz-xw),        1 - s(x^2+y^2))
// each normwise within half an ulp (detail::column).
template <class T>
inline Vec3<T> forward(const Quat<T>& q) {
  return detail::column<2>(q);
}

template <class T>
inline Vec3<T> up(const Quat<T>& q) {
  return detail::column<1>(q);
}

template <class T>
inline Vec3<T> right(const Quat<T>& q) {
  return detail::column<0>(q);
}

}  // namespace qc
