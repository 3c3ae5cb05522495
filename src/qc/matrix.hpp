// Quaternion <-> rotation matrix: to_matrix, to_matrix4, from_matrix.
//
// Matrices are row-major, m[r][c], acting on column vectors: to_matrix(q) * v ==
// rotate(q, v). (The seed document prints the transpose of this matrix.)
//
// Bad-input contract: NaN/Inf in any input -> every output component NaN.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "qc/detail.hpp"
#include "qc/exact.hpp"
#include "qc/fma.hpp"
#include "qc/rotate.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
// Quaternion of (the rotation nearest to) a row-major matrix, in W, unit, not
// sign-canonicalised.
//
// K is Shepperd's symmetric 4x4 matrix (x, y, z, w order)
//   K = [[1+m00-m11-m22, m01+m10,       m02+m20,       m21-m12],
//        [m01+m10,       1-m00+m11-m22, m12+m21,       m02-m20],
//        [m02+m20,       m12+m21,       1-m00-m11+m22, m10-m01],
//        [m21-m12,       m02-m20,       m10-m01,       1+m00+m11+m22]]
// For a rotation, K = 4 q q^T exactly, so every column is 4 q_i q. K = 3 B + I
// with B Bar-Itzhack's matrix, whose dominant eigenvector is the quaternion of
// the orthogonal-Procrustes (polar-decomposition) nearest rotation.
//
// Shepperd: take the column of the largest diagonal entry, i.e. the largest of
// (tr, m00, m11, m22) (4 q_i^2 = 1 + 2 m_ii - tr, 4 w^2 = 1 + tr). That q_i^2 is
// >= 1/4, so the column is far from zero and free of cancellation: this is what
// keeps the method exact near and at 180 degrees, where the seed's trace
// formula (w = sqrt(1+tr)/2, divide by 4w) divides by ~0.
// Power iteration K*c (normalized) from that column, repeated until it
// converges, then removes the error a non-orthonormal input (e.g. a rotation
// matrix rounded to T, or one off orthonormal by d) puts into c: each step
// multiplies it by ~d, so the result is the nearest rotation's quaternion to
// O(eps) for d up to ~1e-3.
// About cbrt(eps_W) / 16, rounded down to a power of two: double 2^-22 (cbrt
// 2^-52 / 16 = 2^-21.3), x87 long double 2^-25 (see from_matrix_w). Constants,
// so no dynamic initialisation.
template <class W>
inline constexpr W fast_orthonormal_gap = std::numeric_limits<W>::digits >= 64 ? W(0x1p-25) : W(0x1p-22);

// K's ten distinct entries and Shepperd's column c of a row-major matrix.
template <class W>
struct ShepperdW {
  W kxx, kyy, kzz, kww, kxy, kxz, kyz, kxw, kyw, kzw;
  QuatW<W> c;
};
template <class W>
inline ShepperdW<W> shepperd_w(const std::array<std::array<W, 3>, 3>& m) {
  const W m00 = m[0][0], m11 = m[1][1], m22 = m[2][2];
  const W tr = m00 + m11 + m22;
  const W kxx = W(1) + m00 - m11 - m22, kyy = W(1) - m00 + m11 - m22, kzz = W(1) - m00 - m11 + m22,
          kww = W(1) + tr;
  const W kxy = m[0][1] + m[1][0], kxz = m[0][2] + m[2][0], kyz = m[1][2] + m[2][1];
  const W kxw = m[2][1] - m[1][2], kyw = m[0][2] - m[2][0], kzw = m[1][0] - m[0][1];
  // The column is selected arithmetically (weights 0 or 1, so every product and
  // sum is exact), not by branches or an indexed load: for random rotations the
  // largest diagonal entry is unpredictable (a mispredicted branch costs more
  // than a power step), and a load from a just-written array stalls on store
  // forwarding. Non-short-circuit & so the compiler emits setcc, not jumps.
  const int t_max = int(tr >= m00) & int(tr >= m11) & int(tr >= m22);
  const int x_max = (1 - t_max) & int(m00 >= m11) & int(m00 >= m22);
  const int y_max = (1 - t_max) & (1 - x_max) & int(m11 >= m22);
  const W wt = W(t_max), wx = W(x_max), wy = W(y_max), wz = W(1 - t_max - x_max - y_max);
  return {kxx, kyy, kzz, kww, kxy, kxz, kyz, kxw, kyw, kzw,
          QuatW<W>{wt * kxw + wx * kxx + wy * kxy + wz * kxz, wt * kyw + wx * kxy + wy * kyy + wz * kyz,
                   wt * kzw + wx * kxz + wy * kyz + wz * kzz, wt * kww + wx * kxw + wy * kyw + wz * kzw}};
}

template <class W>
inline QuatW<W> from_matrix_w(const std::array<std::array<W, 3>, 3>& m) {
  auto [kxx, kyy, kzz, kww, kxy, kxz, kyz, kxw, kyw, kzw, c] = shepperd_w(m);
  // Fast path: m within g of orthonormal, g = max |(m^T m - I)_ij| <= g_fast.
  // For det(m) > 0, K's other eigenvalues are then O(g) next to ~4, so the
  // column's direction error (O(g)) shrinks by O(g) per power step: two
  // unnormalised steps leave O(g^3) <= eps_W / 16, and one normalisation ends
  // it. Every rotation matrix rounded to T (g ~ eps_T) takes it; the loop below
  // is for the rest. (A reflection, det = -1, also has g ~ 0 but K ~ 2I - 4qq^T
  // with eigenvalues -2, 2, 2, 2: the steps do not converge and the result is
  // the normalised starting column -- deterministic and unit, which is all the
  // contract promises for det < 0.)
  {
    W g = W(0);
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        const W e = m[0][i] * m[0][j] + m[1][i] * m[1][j] + m[2][i] * m[2][j] - (i == j ? W(1) : W(0));
        g = std::max(g, std::abs(e));
      }
    if (g <= fast_orthonormal_gap<W>) {
      for (int it = 0; it < 2; ++it)
        c = {kxx * c.x + kxy * c.y + kxz * c.z + kxw * c.w, kxy * c.x + kyy * c.y + kyz * c.z + kyw * c.w,
             kxz * c.x + kyz * c.y + kzz * c.z + kzw * c.w, kxw * c.x + kyw * c.y + kzw * c.z + kww * c.w};
      return normalize_w(c);
    }
  }
  // Power iteration c <- normalize(K c) until the step changes c by at most
  // 4 eps_W (inf-norm), or stops shrinking (rounding noise), at most 12 steps.
  // K's eigenvalue ratio is ~d for m within d of a rotation, so each step gains
  // ~log2(1/d) bits: 1-3 steps for a rotation rounded to T, ~5-6 for d = 1e-3.
  // NaN-safe: a NaN change ends the loop.
  c = normalize_w(c);
  const W tol = W(4) * std::numeric_limits<W>::epsilon();
  W prev = std::numeric_limits<W>::infinity();
  for (int it = 0; it < 12; ++it) {
    const QuatW<W> p{kxx * c.x + kxy * c.y + kxz * c.z + kxw * c.w, kxy * c.x + kyy * c.y + kyz * c.z + kyw * c.w,
                     kxz * c.x + kyz * c.y + kzz * c.z + kzw * c.w, kxw * c.x + kyw * c.y + kzw * c.z + kww * c.w};
    // p == 0 only for grossly non-orthonormal input; keep the current c.
    if (norm2_w(p) == W(0)) break;
    const QuatW<W> n = normalize_w(p);
    const W delta = std::max(std::max(std::abs(n.x - c.x), std::abs(n.y - c.y)),
                             std::max(std::abs(n.z - c.z), std::abs(n.w - c.w)));
    c = n;
    if (!(delta > tol) || !(delta < prev)) break;
    prev = delta;
  }
  return c;
}

// Quaternion of a matrix orthonormal by construction (within d of a rotation
// R, d a few eps_W: look_rotation's normalised, mutually orthogonal columns),
// unit, not sign-canonicalised: Shepperd's column normalised, with no power
// step. K(m) = 4 q q^T + K(m - R), each entry of the second term at most 3 d,
// and the selected column has |c| = 4 |q_i| >= 2, so c / |c| is within about
// 3 d (plus its own roundings, a few eps_W) of q -- as close as m's nearest
// rotation, which the power iteration would converge to, is to R itself.
template <class W>
inline QuatW<W> from_orthonormal_w(const std::array<std::array<W, 3>, 3>& m) {
  return normalize_w(shepperd_w(m).c);
}

// Absolute error allowance of from_matrix_w's unit result, in eps_W. The
// converged power iteration stops at a step change <= 4 eps_W or at the
// rounding noise floor, and the error it leaves is that noise: the worst
// observed is 1.3 eps_W (float and double, every from_matrix input class).
// Validated, not proven (convergence depends on the eigengap):
// tests/harness/test_certified_bounds.cpp requires the observed error to stay
// within half of this allowance against the MPFR reference.
inline constexpr int from_matrix_err_eps = 6;

// Slow path of from_matrix: the power iteration continued from the W result c
// in a wider type (__float128 where available; each step multiplies the
// error by ~d for m within d of a rotation), then Ziv's test at that
// precision, else the wider value rounded.
template <class T, class W>
[[gnu::noinline]] inline void from_matrix_settle(Rounded<T, 4>& g, const Mat3<T>& mt, const QuatW<W>& c0) {
  using X = std::conditional_t<std::is_same_v<T, float>, long double, wider_t<T>>;
  auto m = [&](int i, int j) { return X(mt(i, j)); };
  const X kxx = X(1) + m(0, 0) - m(1, 1) - m(2, 2), kyy = X(1) - m(0, 0) + m(1, 1) - m(2, 2),
          kzz = X(1) - m(0, 0) - m(1, 1) + m(2, 2), kww = X(1) + m(0, 0) + m(1, 1) + m(2, 2);
  const X kxy = m(0, 1) + m(1, 0), kxz = m(0, 2) + m(2, 0), kyz = m(1, 2) + m(2, 1);
  const X kxw = m(2, 1) - m(1, 2), kyw = m(0, 2) - m(2, 0), kzw = m(1, 0) - m(0, 1);
  QuatW<X> c{X(c0.x), X(c0.y), X(c0.z), X(c0.w)};
  auto absx = [](X v) { return v < 0 ? -v : v; };
  const X tol = X(4) * eps_x<X>;
  X prev = X(1);
  for (int it = 0; it < 16; ++it) {
    const QuatW<X> p{kxx * c.x + kxy * c.y + kxz * c.z + kxw * c.w, kxy * c.x + kyy * c.y + kyz * c.z + kyw * c.w,
                     kxz * c.x + kyz * c.y + kzz * c.z + kzw * c.w, kxw * c.x + kyw * c.y + kzw * c.z + kww * c.w};
    const X n2 = norm2_w(p);
    if (!(n2 > X(0))) break;
    const X n = sqrt_x(n2);
    const QuatW<X> nc{p.x / n, p.y / n, p.z / n, p.w / n};
    const X delta = std::max(std::max(absx(nc.x - c.x), absx(nc.y - c.y)), std::max(absx(nc.z - c.z), absx(nc.w - c.w)));
    c = nc;
    if (!(delta > tol) || !(delta < prev)) break;
    prev = delta;
  }
  const X r[4] = {c.x, c.y, c.z, c.w};
  const X e = X(from_matrix_err_eps) * eps_x<X>;
  for (std::size_t i = 0; i < 4; ++i) {
    if (!(g.open >> i & 1u)) continue;
    T lo, hi;
    g.v[i] = ziv_bounds(r[i], e, lo, hi) ? lo : T(r[i]);
  }
  g.open = 0;
}

}  // namespace detail

// M with M v == rotate(q, v), row-major. Non-unit q: the matrix of q/|q|
// (entries computed as 1 - s(..) and s(..) with s = 2/|q|^2 in wide_t<T>),
// each column normwise within half an ulp (detail::column).
// Contract: NaN/Inf -> all NaN; zero quaternion -> identity.
template <class T>
inline Mat3<T> to_matrix(const Quat<T>& q) {
  Mat3<T> r;
  if (!detail::finite(q)) [[unlikely]] {
    for (auto& row : r.m) row.fill(detail::nan<T>());
    return r;
  }
  if constexpr (detail::have_rotation_kernel && std::is_same_v<T, float>) {
    if (detail::use_fma_kernels() && detail::to_matrix_avx2(q, r)) [[likely]]
      return r;
  }
  if constexpr (detail::have_fma_kernel && std::is_same_v<T, double>) {
    // Column by column as forward/up/right (detail::column_dd), so they agree.
    detail::RotationDD m;
    if (detail::use_fma_kernels() && detail::rotation_dd(q, m)) {
      Vec3<T> c[3];
      bool ok[3] = {detail::round_column_dd(m, 0, c[0]), detail::round_column_dd(m, 1, c[1]),
                    detail::round_column_dd(m, 2, c[2])};
      if (!(ok[0] && ok[1] && ok[2])) [[unlikely]] {
        for (int j = 0; j < 3; ++j) ok[j] = ok[j] || detail::decide_column_dd(m.hi[j], m.lo[j], c[j]);
      }
      if (!(ok[0] && ok[1] && ok[2])) [[unlikely]] {
        const auto a = detail::widen<detail::wide_t<T>>(q);
        const auto s = detail::two_over_norm2(a);
        if (!ok[0]) c[0] = detail::column<0>(q, a, s);
        if (!ok[1]) c[1] = detail::column<1>(q, a, s);
        if (!ok[2]) c[2] = detail::column<2>(q, a, s);
      }
      for (int j = 0; j < 3; ++j) r(0, j) = c[j].x, r(1, j) = c[j].y, r(2, j) = c[j].z;
      return r;
    }
  }
  const auto a = detail::widen<detail::wide_t<T>>(q);
  const auto s = detail::two_over_norm2(a);
  const Vec3<T> c[3] = {detail::column<0>(q, a, s), detail::column<1>(q, a, s), detail::column<2>(q, a, s)};
  for (int j = 0; j < 3; ++j) r(0, j) = c[j].x, r(1, j) = c[j].y, r(2, j) = c[j].z;
  return r;
}

// Affine 4x4 form: to_matrix(q) in the upper 3x3 block, last row and column
// (0, 0, 0, 1). Contract: NaN/Inf -> all 16 entries NaN; zero q -> identity.
template <class T>
inline Mat4<T> to_matrix4(const Quat<T>& q) {
  Mat4<T> r;
  if (!detail::finite(q)) [[unlikely]] {
    for (auto& row : r.m) row.fill(detail::nan<T>());
    return r;
  }
  const Mat3<T> m = to_matrix(q);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  r(3, 3) = T(1);
  return r;
}

// Unit quaternion of the rotation matrix m (Shepperd's method plus power
// iteration to convergence, see detail::from_matrix_w), computed in wide_t<T>
// -- for double on a CPU with AVX2 and FMA first in double-double
// (detail::from_matrix_dd, every component correctly rounded).
//
// Output sign: w >= 0, and when w == 0 the first nonzero of x, y, z is
// positive. Exact half-turns about coordinate axes give exact results (e.g.
// diag(1,-1,-1) -> (1,0,0,0)); no NaN and no accuracy loss near 180 degrees.
// Contract:
//   * NaN/Inf in m -> all NaN.
//   * Non-orthonormal m: the result is always unit; for m within d of a rotation
//     R (d small, up to ~1e-3), it is the quaternion of the nearest rotation
//     (orthogonal Procrustes / polar factor) to O(eps), the power iteration
//     being run to convergence (at most 12 steps). For grossly non-orthonormal m (or det < 0)
//     it is a deterministic unit quaternion with no further guarantee.
template <class T>
inline Quat<T> from_matrix(const Mat3<T>& m) {
  using W = detail::wide_t<T>;
  if constexpr (detail::have_rotation_kernel && std::is_same_v<T, float> && detail::certified<T>) {
    Quat<T> q;  // (the kernel declines non-finite m)
    if (detail::use_fma_kernels() &&
        detail::from_matrix_avx2(m, detail::fast_orthonormal_gap<W>,
                                 W(detail::from_matrix_err_eps) * std::numeric_limits<W>::epsilon(), q)) [[likely]]
      return q;
  }
  if constexpr (detail::have_rotation_kernel && std::is_same_v<T, double> && detail::certified<T>) {
    Quat<T> q;  // (the kernel declines non-finite m)
    if (detail::use_fma_kernels() && detail::from_matrix_dd(m, q)) [[likely]]
      return q;
  }
  if (!detail::finite(m)) [[unlikely]]
    return detail::nan_quat<T>();
  std::array<std::array<W, 3>, 3> mw;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) mw[i][j] = W(m(i, j));
  const auto c = detail::from_matrix_w(mw);
  if constexpr (detail::certified<T>) {
    constexpr W e = W(detail::from_matrix_err_eps) * std::numeric_limits<W>::epsilon();
    const auto v = detail::certify<T>(std::array<W, 4>{c.x, c.y, c.z, c.w}, std::array<W, 4>{e, e, e, e},
                                      [&](detail::Rounded<T, 4>& g) { detail::from_matrix_settle(g, m, c); });
    return detail::canonical_sign(Quat<T>{v[0], v[1], v[2], v[3]});
  } else {
    return detail::canonical_sign(detail::narrow<T>(c));
  }
}

}  // namespace qc
