// Rotations from vectors: from_two_vectors, look_rotation.
//
// Bad-input contract: NaN/Inf in any input -> every output component NaN.
#pragma once

#include <cmath>

#include "qc/detail.hpp"
#include "qc/matrix.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
// Rescale v so its largest |component| is in [1, 2) when the accurate cross
// product works on T (FMA fallback: products must not overflow or underflow).
// Direction-only ops are invariant under this power-of-two scaling. Not done
// when the products are exact in wide_t<T> (float) or split exactly there
// (double with x87 long double): the scaling would push small components into
// T's subnormal range and round them, which is not negligible for the cross
// product of nearly (anti)parallel vectors.
template <class T>
inline Vec3<T> prescale(const Vec3<T>& v) {
  if constexpr (std::numeric_limits<wide_t<T>>::digits >= 2 * std::numeric_limits<T>::digits ||
                wide_two_product<T>) {
    return v;
  } else {
    return scale_by_pow2(v, -unit_exponent(v.x, v.y, v.z));
  }
}
template <class T>
inline bool is_zero(const Vec3<T>& v) {
  return v.x == T(0) && v.y == T(0) && v.z == T(0);
}
template <class T>
inline Vec3<wide_t<T>> widen3(const Vec3<T>& v) {
  using W = wide_t<T>;
  return {W(v.x), W(v.y), W(v.z)};
}
}  // namespace detail

// Shortest rotation taking direction a/|a| to direction b/|b| (inputs need not
// be unit): q = normalize([a x b, |a||b| + a.b]).
// Numerics (in wide_t<T>):
//   * a x b is computed accurately even when a, b are nearly (anti)parallel
//     (exact products; see detail::cross_accurate);
//   * w = |a||b| + a.b cancels when a, b are nearly antiparallel; then it is
//     evaluated as |a x b|^2 / (|a||b| - a.b) (same value, since
//     (|a||b|)^2 - (a.b)^2 = |a x b|^2), with no cancellation.
// Contract:
//   * NaN/Inf -> all NaN.
//   * a == 0 or b == 0 -> identity.
//   * exactly antiparallel -> 180 degrees about normalize(a x e), e the
//     coordinate axis of the smallest |a_i| (lowest index on ties); w == 0.
//   * exactly parallel -> identity.
template <class T>
inline Quat<T> from_two_vectors(const Vec3<T>& a_in, const Vec3<T>& b_in) {
  if (!detail::finite(a_in.x, a_in.y, a_in.z, b_in.x, b_in.y, b_in.z)) [[unlikely]]
    return detail::nan_quat<T>();
  if (detail::is_zero(a_in) || detail::is_zero(b_in)) [[unlikely]]
    return Quat<T>::identity();
  using W = detail::wide_t<T>;
  const Vec3<T> a = detail::prescale(a_in), b = detail::prescale(b_in);
  const Vec3<W> c = detail::cross_accurate(a, b);
  const Vec3<W> aw = detail::widen3(a), bw = detail::widen3(b);
  const W ab = detail::dot3(aw, bw);
  const W nab = std::sqrt(detail::dot3(aw, aw) * detail::dot3(bw, bw));
  if (ab < W(0) && detail::is_zero(c)) [[unlikely]] {
    // Exactly antiparallel: half-turn about an axis perpendicular to a.
    const W ax = std::abs(aw.x), ay = std::abs(aw.y), az = std::abs(aw.z);
    Vec3<W> n;
    if (ax <= ay && ax <= az)
      n = {W(0), aw.z, -aw.y};  // a x e_x
    else if (ay <= az)
      n = {-aw.z, W(0), aw.x};  // a x e_y
    else
      n = {aw.y, -aw.x, W(0)};  // a x e_z
    const W nn = std::sqrt(detail::dot3(n, n));
    return detail::canonical_sign(Quat<T>{T(n.x / nn), T(n.y / nn), T(n.z / nn), T(0)});
  }
  const W w = ab >= W(0) ? nab + ab : detail::dot3(c, c) / (nab - ab);
  return detail::narrow<T>(detail::normalize_w(detail::QuatW<W>{c.x, c.y, c.z, w}));
}

// Orientation q whose forward (+z) is forward/|forward| and whose up (+y) is
// the normalized component of `up` orthogonal to forward (Unity LookRotation,
// GLM quatLookAtLH): right = up x f, up' = f x right, and q is the quaternion
// of the matrix with columns [right, up', f]. right is formed from the exact
// inputs with the accurate cross product, so nearly parallel up/forward keep
// full accuracy. Result sign as from_matrix (w >= 0).
// Contract:
//   * NaN/Inf -> all NaN.
//   * forward == 0 -> identity.
//   * up == 0 or up parallel to forward (up x forward == 0 exactly) ->
//     from_two_vectors({0,0,1}, forward).
template <class T>
inline Quat<T> look_rotation(const Vec3<T>& forward_in, const Vec3<T>& up_in) {
  if (!detail::finite(forward_in.x, forward_in.y, forward_in.z, up_in.x, up_in.y, up_in.z)) [[unlikely]]
    return detail::nan_quat<T>();
  if (detail::is_zero(forward_in)) [[unlikely]]
    return Quat<T>::identity();
  using W = detail::wide_t<T>;
  const Vec3<T> f = detail::prescale(forward_in), u = detail::prescale(up_in);
  const Vec3<W> r = detail::cross_accurate(u, f);
  if (detail::is_zero(r)) [[unlikely]]
    return from_two_vectors(Vec3<T>{T(0), T(0), T(1)}, forward_in);
  const Vec3<W> fw = detail::widen3(f);
  // Reciprocal norms (two divisions, not six): the columns are then unit to
  // ~2 eps_W, and m orthonormal to a few eps_W -- which is all
  // from_orthonormal_w needs: ~2^-27 of a float ulp, ~2^-9 of a double's
  // (eps_W of x87 long double is 2^-63).
  const W rf = W(1) / std::sqrt(detail::dot3(fw, fw)), rr = W(1) / std::sqrt(detail::dot3(r, r));
  const Vec3<W> fn{fw.x * rf, fw.y * rf, fw.z * rf}, rn{r.x * rr, r.y * rr, r.z * rr};
  const Vec3<W> un = detail::cross3(fn, rn);
  const std::array<std::array<W, 3>, 3> m{{{rn.x, un.x, fn.x}, {rn.y, un.y, fn.y}, {rn.z, un.z, fn.z}}};
  return detail::canonical_sign(detail::narrow<T>(detail::from_orthonormal_w(m)));
}

}  // namespace qc
