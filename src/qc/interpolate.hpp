// Interpolation of rotations: nlerp, slerp (both along the shorter arc).
//
// Bad-input contract: NaN/Inf in q0, q1 or t -> every output component NaN.
// t outside [0, 1] extrapolates (along the same great circle for slerp, along
// the same chord for nlerp).
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

#include "qc/algebra.hpp"
#include "qc/detail.hpp"
#include "qc/simd_interpolate.hpp"
#include "qc/types.hpp"

namespace qc {

namespace detail {
// q1' = -q1 if dot(q0, q1) < 0 (shorter arc), in W. The sign is exact
// (detail::dot_sign): near dot == 0 the two arcs give rotations a half turn
// apart, so a rounded dot that cancels to 0 next to a tiny negative term (a
// fuzz finding: qc<double> nlerp off by pi) must not decide.
template <class X = void, class T>
inline auto shorter_arc(const Quat<T>& q0, const Quat<T>& q1) {
  using W = std::conditional_t<std::is_void_v<X>, wide_t<T>, X>;  // the working type, W by default
  auto b = widen<W>(q1);
  if (dot_sign(q0, q1) < 0) b = {-b.x, -b.y, -b.z, -b.w};
  return b;
}

// q / |q| in W (zero stays zero: no direction to normalize to). Always applied:
// a float quaternion rounded from a unit one is off unit by up to ~2 eps, and
// using it as given would already cost slerp ~1.7 ulp at t = 0.
template <class T>
inline QuatW<wide_t<T>> unitize(const QuatW<wide_t<T>>& q) {
  using W = wide_t<T>;
  if (norm2_w(q) == W(0)) return q;
  return normalize_w(q);
}
}  // namespace detail

namespace detail {
// The blend c_j = q0_j - t q0_j + t q1'_j exactly (five terms each).
template <class T>
inline std::array<Expansion<5>, 4> nlerp_exact_blend(const Quat<T>& q0, const Quat<T>& q1, T t) {
  const T f = dot_sign(q0, q1) < 0 ? T(-1) : T(1);
  std::array<Expansion<5>, 4> c;
  for (std::size_t j = 0; j < 4; ++j) c[j] = ex(at(q0, j)) - prod(t, at(q0, j)) + prod(t, f * at(q1, j));
  return c;
}
// The nlerp evaluation in a working type X with its error bound per
// component (the bound of nlerp below, with u that of X); false when the
// blend rounds to zero in X.
template <class X, class T>
[[gnu::always_inline]] inline bool nlerp_x(const Quat<T>& q0, const Quat<T>& q1, T t, std::array<X, 4>& r, std::array<X, 4>& err) {
  const auto a = widen<X>(q0);
  const auto b = shorter_arc<X>(q0, q1);
  const X s = X(1) - X(t), u = X(t);
  const QuatW<X> c{s * a.x + u * b.x, s * a.y + u * b.y, s * a.z + u * b.z, s * a.w + u * b.w};
  const X n2 = norm2_w(c);
  if (n2 == X(0)) return false;
  const X n = sqrt_x(n2);
  constexpr X eps = eps_x<X>;
  const X as = abs_x(s), au = abs_x(u);
  const std::array<X, 4> d{X(2) * eps * (as * abs_x(a.x) + au * abs_x(b.x)),
                           X(2) * eps * (as * abs_x(a.y) + au * abs_x(b.y)),
                           X(2) * eps * (as * abs_x(a.z) + au * abs_x(b.z)),
                           X(2) * eps * (as * abs_x(a.w) + au * abs_x(b.w))};
  const X d1 = (d[0] + d[1]) + (d[2] + d[3]);
  r = {c.x / n, c.y / n, c.z / n, c.w / n};
  for (std::size_t i = 0; i < 4; ++i) err[i] = (d[i] + d1) / n + X(4) * eps;
  return true;
}

// Decides g's open components as c_i / |c| exactly, c the exact blend
// (both exact stages below). round_by_sign's guess for each is taken from
// the expansions' leading components, the norm sqrt(approx(d)) formed once
// per blend; none (NaN) where d is 0 (an exact blend that cancels to zero
// though the wide one did not): no division of zeros, so no flag.
template <class T, class C>
inline void settle_normalized(Rounded<T, 4>& g, const C& c) {
  const auto d = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3];
  const exact_t norm = std::sqrt(approx(d));
  settle(
      g, [&](std::size_t i, exact_t m) { return sign_sqrt_quotient_minus(c[i], d, m); },
      [&](std::size_t i) { return norm > 0 ? T(approx(c[i]) / norm) : std::numeric_limits<T>::quiet_NaN(); });
}

// Slow path of nlerp, in two stages. First the same evaluation in the wider
// type (__float128 where available): for qc<double>, whose long double fast
// path leaves several per cent of the results undecided, it decides all but
// ~2^-50 of them at a fraction of the exact stage's cost (nlerp<double>
// 450 -> 290 ns a call on the bench machine; most of the rest is the long
// double evaluation itself). Then, for what is still open, exactly: the
// blend c_j = q0_j - t q0_j + t q1'_j as an expansion of five terms and
// component i = c_i / sqrt(sum c_j^2).
template <class T>
[[gnu::noinline]] inline void nlerp_settle(Rounded<T, 4>& g, const Quat<T>& q0, const Quat<T>& q1, T t) {
  using X = wider_t<T>;
  if constexpr (digits_x<X> > digits_x<wide_t<T>>) {
    std::array<X, 4> r, err;
    if (nlerp_x<X>(q0, q1, t, r, err))
      for (std::size_t i = 0; i < 4; ++i) {
        T lo, hi;
        if ((g.open >> i & 1u) && ziv_bounds(r[i], err[i], lo, hi)) g.v[i] = lo, g.open &= ~(1u << i);
      }
    if (g.open == 0) return;
  }
  const auto c = nlerp_exact_blend(q0, q1, t);
  settle_normalized(g, c);
}
}  // namespace detail

namespace detail {
// The wide blend rounded to zero (e.g. 1 - t lost a tiny t, or terms cancelled
// exactly in W): decide from the exact blend; a blend that is exactly zero
// gives the identity. The result is a unit vector, so each component lies in
// [-1, 1] and round_by_sign bisects that bracket.
template <class T>
[[gnu::noinline]] inline Quat<T> nlerp_zero_blend(const Quat<T>& q0, const Quat<T>& q1, T t) {
  const auto c = nlerp_exact_blend(q0, q1, t);
  if (sign(c[0]) == 0 && sign(c[1]) == 0 && sign(c[2]) == 0 && sign(c[3]) == 0) return Quat<T>::identity();
  Rounded<T, 4> g;
  g.v = {T(-1), T(-1), T(-1), T(-1)};
  g.hi = {T(1), T(1), T(1), T(1)};
  g.open = 0xF;
  settle_normalized(g, c);
  return {g.v[0], g.v[1], g.v[2], g.v[3]};
}
}  // namespace detail

// normalize((1-t) q0 + t q1'), q1' = -q1 if dot(q0, q1) < 0. Computed in
// wide_t<T> with an error bound and certified (normwise within half an ulp;
// qc/exact.hpp decides what the bound cannot). nlerp(q0, q1, 0) == normalize(q0)
// but in a component below half the largest that one of them rounds
// normwise (qc<double>'s nlerp_fma and normalize_fma round componentwise
// and decline different tiny components).
// Bound: with s = 1 - t rounded and C_j = |s q0_j| + |t q1_j|, each blend
// component is within 3u C_j of the exact one (u = 2^-digits(W): s, two
// products, one sum); dividing by the computed norm n (relative error <= 4u)
// gives |r_i - X_i| <= (d_i + |d|_1) / n + 6u for d_j = 4u C_j and |X_i| <= 1;
// 8u (4 eps_W) also covers rounding r -+ err.
// Contract: NaN/Inf -> all NaN; an exactly zero blend (zero inputs, or e.g.
// t = 2 with q1 = q0/2) -> identity.
template <class T>
inline Quat<T> nlerp(const Quat<T>& q0, const Quat<T>& q1, T t) {
  if constexpr (detail::have_interpolate_kernel && std::is_same_v<T, float> && detail::certified<T>) {
    Quat<T> r;  // (the kernel declines NaN and Inf)
    if (detail::use_fma_kernels() && detail::nlerp_avx2(q0, q1, t, r)) [[likely]]
      return r;
  }
  if constexpr (detail::have_interpolate_kernel && std::is_same_v<T, double> && detail::certified<T>) {
    Quat<T> r;  // (declines NaN and Inf too)
    if (detail::use_fma_kernels() && detail::nlerp_fma(q0, q1, t, r)) [[likely]]
      return r;
  }
  if (!(detail::finite(q0, q1) && detail::finite(t))) [[unlikely]]
    return detail::nan_quat<T>();
  using W = detail::wide_t<T>;
  if constexpr (detail::certified<T>) {
    std::array<W, 4> r, err;
    if (!detail::nlerp_x<W>(q0, q1, t, r, err)) [[unlikely]]
      return detail::nlerp_zero_blend(q0, q1, t);
    const auto v = detail::certify<T>(r, err, [&](detail::Rounded<T, 4>& g) { detail::nlerp_settle(g, q0, q1, t); });
    return {v[0], v[1], v[2], v[3]};
  } else {
    const auto a = detail::widen<W>(q0);
    const auto b = detail::shorter_arc(q0, q1);
    const W s = W(1) - W(t), u = W(t);
    const detail::QuatW<W> c{s * a.x + u * b.x, s * a.y + u * b.y, s * a.z + u * b.z, s * a.w + u * b.w};
    return detail::narrow<T>(detail::normalize_w(c));
  }
}

// Spherical linear interpolation along the shorter arc of q0/|q0|, q1/|q1|:
//   slerp = sin((1-t) a)/sin(a) q0 + sin(t a)/sin(a) q1'
// with a = 2 atan2(|q0 - q1'|, |q0 + q1'|) the angle between q0 and q1' in 4-D
// (accurate for tiny a, unlike acos(dot)), a in [0, pi/2] after the shorter-arc
// flip, so sin(a) is never near a zero other than a == 0. For a > 0 the ratio
// sin(t a)/sin(a) is relatively accurate however small a is (sin is relatively
// accurate near 0); a == 0 uses the limit (1-t, t). Everything in wide_t<T>.
// The inputs are normalized first (in wide_t<T>): slerp is defined on
// q0/|q0| and q1/|q1|, so the result is always unit, and the endpoints are
// exact in that sense: slerp(q0,q1,0) == normalize(q0) and
// slerp(q0,q1,1) == normalize(q1') bit for bit.
// Exactly antipodal inputs (q1 == -q0): the shorter arc makes them equal, the
// result is q0. t outside [0, 1] extrapolates along the same great circle.
// Zero inputs are left as is (no direction to normalize to).
// Contract: NaN/Inf in q0, q1 or t (including NaN t) -> all NaN.
namespace detail {
// The slerp formula in a working type X (W for the fast path; a wider type for
// the slow path), with the coefficient magnitudes for the error bound
// (sin_x, atan2_x, sqrt_x: qc/trig.hpp, and qc/exact.hpp for __float128).

template <class X>
inline QuatW<X> unit_x(const QuatW<X>& q) {
  const X n2 = norm2_w(q);
  if (n2 == X(0)) return q;
  const X n = sqrt_x(n2);
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

template <class X, class T>
inline QuatW<X> slerp_x(const Quat<T>& q0, const Quat<T>& q1, T t, X& c0, X& c1, QuatW<X>& a, QuatW<X>& b) {
  a = unit_x(widen<X>(q0));
  b = unit_x(shorter_arc<X>(q0, q1));
  const QuatW<X> d{a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w};
  const QuatW<X> s{a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
  const X ang = X(2) * atan2_x(sqrt_x(norm2_w(d)), sqrt_x(norm2_w(s)));
  const X tw = X(t), sw = X(1) - tw;
  c0 = sw, c1 = tw;
  if (ang != X(0)) [[likely]] {
    X sines[3];
    if constexpr (std::is_same_v<X, double> || std::is_same_v<X, long double>) {
      // The three sines in one four-lane call (qc/trig.hpp: the double
      // kernels for the float ops, the double-double one for the double ops).
      const X args[4] = {ang, sw * ang, tw * ang, X(0)};
      X cosines[4], s4[4];
      sincos4_x(args, s4, cosines);
      sines[0] = s4[0], sines[1] = s4[1], sines[2] = s4[2];
    } else {
      sines[0] = sin_x(ang), sines[1] = sin_x(sw * ang), sines[2] = sin_x(tw * ang);
    }
    c0 = sines[1] / sines[0];
    c1 = sines[2] / sines[0];
  }
  return {c0 * a.x + c1 * b.x, c0 * a.y + c1 * b.y, c0 * a.z + c1 * b.z, c0 * a.w + c1 * b.w};
}

// Error allowance of the slerp evaluation in X, in units of eps_X per unit
// of (|c0 a_i| + |c1 b_i|) (1 + |t|): the inputs normalised, the angle from two
// norms and atan2, two sin and two quotients (qc/trig.hpp's double kernels
// are within 1-2 ulp, its long double ones within 0.5 + 2^-10 and libm's,
// where they decline, within 1), the blend; the |t| factor carries the
// angle's error through sin(t a). The worst observed is 1.9 eps (float and
// double, every slerp input class). Validated, not proven (transcendental
// functions): tests/harness/test_certified_bounds.cpp requires the observed
// error to stay within half of this allowance against the MPFR reference.
inline constexpr int slerp_err_eps = 12;
// The angle's own error, which the allowance above does not carry when |t|
// is large: the angle a is computed with an absolute error of about 4 eps a
// (two norms and atan2), and sin(t a) moves by up to |t| times that, divided
// by sin a (a / sin a <= pi/2 for a <= pi/2) -- an absolute error of
// 4 (pi/2) eps |t| |b_i| (and |1 - t| |a_i| for the other sine), not
// proportional to |c1 b_i| when sin(t a) is near a zero. Found by an
// independent review: t = 0x1.7bdcc4p+19 gave a wrongly decided component
// at 7.7 times the old allowance (tests/src/test_interpolate.cpp).
inline constexpr int slerp_angle_err_eps = 8;

// The fast evaluation in W and its error bound per component.
template <class T>
inline void slerp_wide(const Quat<T>& q0, const Quat<T>& q1, T t, std::array<wide_t<T>, 4>& r,
                       std::array<wide_t<T>, 4>& err) {
  using W = wide_t<T>;
  W c0, c1;
  QuatW<W> a, b;
  const auto s = slerp_x<W>(q0, q1, t, c0, c1, a, b);
  constexpr W eps = std::numeric_limits<W>::epsilon();
  const W scale = W(slerp_err_eps) * eps * (W(1) + std::abs(W(t)));
  const W ac0 = std::abs(c0), ac1 = std::abs(c1), asw = std::abs(W(1) - W(t)), atw = std::abs(W(t));
  r = {s.x, s.y, s.z, s.w};
  const W av[4] = {a.x, a.y, a.z, a.w}, bv[4] = {b.x, b.y, b.z, b.w};
  for (std::size_t i = 0; i < 4; ++i)
    err[i] = scale * (ac0 * std::abs(av[i]) + ac1 * std::abs(bv[i])) +
             W(slerp_angle_err_eps) * eps * (asw * std::abs(av[i]) + atw * std::abs(bv[i])) + W(2) * eps * std::abs(r[i]);
}

// Slow path: the same formula in the wider type (__float128 for double,
// long double for float); components the wider bound still cannot decide
// (probability ~2^-50) are rounded from the wider value.
template <class T>
[[gnu::noinline]] inline void slerp_settle(Rounded<T, 4>& g, const Quat<T>& q0, const Quat<T>& q1, T t) {
  using X = std::conditional_t<std::is_same_v<T, float>, long double, wider_t<T>>;
  X c0, c1;
  QuatW<X> a, b;
  const auto r = slerp_x<X>(q0, q1, t, c0, c1, a, b);
  const X rr[4] = {r.x, r.y, r.z, r.w}, aa[4] = {a.x, a.y, a.z, a.w}, bb[4] = {b.x, b.y, b.z, b.w};
  const X scale = X(slerp_err_eps) * eps_x<X> * (X(1) + abs_x(X(t)));
  const X asw = abs_x(X(1) - X(t)), atw = abs_x(X(t));
  for (std::size_t i = 0; i < 4; ++i) {
    if (!(g.open >> i & 1u)) continue;
    const X mag = abs_x(c0) * abs_x(aa[i]) + abs_x(c1) * abs_x(bb[i]);
    const X e = scale * mag + X(slerp_angle_err_eps) * eps_x<X> * (asw * abs_x(aa[i]) + atw * abs_x(bb[i])) +
                X(2) * eps_x<X> * abs_x(rr[i]);
    T lo, hi;
    g.v[i] = ziv_bounds(rr[i], e, lo, hi) ? lo : T(rr[i]);
  }
  g.open = 0;
}
}  // namespace detail

// Spherical linear interpolation along the shorter arc of q0/|q0|, q1/|q1|:
//   slerp = sin((1-t) a)/sin(a) q0 + sin(t a)/sin(a) q1'
// with a = 2 atan2(|q0 - q1'|, |q0 + q1'|) the angle between q0 and q1' in 4-D
// (accurate for tiny a, unlike acos(dot)), a in [0, pi/2] after the shorter-arc
// flip, so sin(a) is never near a zero other than a == 0. For a > 0 the ratio
// sin(t a)/sin(a) is relatively accurate however small a is (sin is relatively
// accurate near 0); a == 0 uses the limit (1-t, t). Everything in wide_t<T>,
// with an error bound (detail::slerp_err_eps) and Ziv's test; undecided
// components are recomputed in a wider type (__float128 for double where
// available, long double for float). For double on a CPU with AVX2 and FMA,
// a double-double evaluation with a derived bound (detail::slerp_dd,
// qc/simd_interpolate.hpp) comes first and decides ordinary inputs with t
// in [0, 1] (not -0); what it declines takes the path above.
// The inputs are normalized first (in wide_t<T>): slerp is defined on
// q0/|q0| and q1/|q1|, so the result is always unit, and the endpoints are
// exact in that sense: slerp(q0,q1,0) == normalize(q0) and
// slerp(q0,q1,1) == normalize(q1') up to the final rounding.
// Exactly antipodal inputs (q1 == -q0): the shorter arc makes them equal, the
// result is q0. t outside [0, 1] extrapolates along the same great circle.
// Zero inputs are left as is (no direction to normalize to).
// Contract: NaN/Inf in q0, q1 or t (including NaN t) -> all NaN.
template <class T>
inline Quat<T> slerp(const Quat<T>& q0, const Quat<T>& q1, T t) {
  if (!(detail::finite(q0, q1) && detail::finite(t))) [[unlikely]]
    return detail::nan_quat<T>();
  if constexpr (detail::have_interpolate_kernel && std::is_same_v<T, double>) {
    // The double-double kernel (qc/simd_interpolate.hpp) on q0 and the
    // shorter arc's q1; it declines what it cannot decide.
    if (detail::use_fma_kernels()) {
      const Quat<T> b = detail::dot_sign(q0, q1) < 0 ? Quat<T>{-q1.x, -q1.y, -q1.z, -q1.w} : q1;
      Quat<T> r;
      if (detail::slerp_dd(q0, b, t, r)) [[likely]]
        return r;
    }
  }
  using W = detail::wide_t<T>;
  std::array<W, 4> r, err;
  detail::slerp_wide(q0, q1, t, r, err);
  if constexpr (detail::certified<T>) {
    const auto v = detail::certify<T>(r, err, [&](detail::Rounded<T, 4>& g) { detail::slerp_settle(g, q0, q1, t); });
    return {v[0], v[1], v[2], v[3]};
  } else {
    return {T(r[0]), T(r[1]), T(r[2]), T(r[3])};
  }
}

}  // namespace qc
