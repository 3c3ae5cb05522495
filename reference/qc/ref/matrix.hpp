// qc::ref matrix: to_matrix, to_matrix4, from_matrix.
#pragma once

#include <cstddef>

#include "qc/ref/algebra.hpp"
#include "qc/ref/real.hpp"

namespace qc::ref {

namespace detail {

// N = |q|^2 R(q/|q|): the numerators of the rotation matrix (each entry one
// rounding of an exact polynomial in q, hence exact for ordinary double q).
inline void rotation_numerators(const Scratch<9>& N, const RQuat& q) {
  Scratch<3> ng;
  neg(ng[0], q.x), neg(ng[1], q.y), neg(ng[2], q.z);
  sop(N[0], q.w, q.w, q.x, q.x, ng[1], q.y, ng[2], q.z);
  sop(N[4], q.w, q.w, ng[0], q.x, q.y, q.y, ng[2], q.z);
  sop(N[8], q.w, q.w, ng[0], q.x, ng[1], q.y, q.z, q.z);
  fmms(N[1], q.x, q.y, q.w, q.z), mul_2si(N[1], N[1], 1);
  fmma(N[3], q.x, q.y, q.w, q.z), mul_2si(N[3], N[3], 1);
  fmma(N[2], q.x, q.z, q.w, q.y), mul_2si(N[2], N[2], 1);
  fmms(N[6], q.x, q.z, q.w, q.y), mul_2si(N[6], N[6], 1);
  fmms(N[5], q.y, q.z, q.w, q.x), mul_2si(N[5], N[5], 1);
  fmma(N[7], q.y, q.z, q.w, q.x), mul_2si(N[7], N[7], 1);
}

// q = (a, b, c, d) / |(a, b, c, d)| with the sign making w = d >= 0 (d == 0:
// first nonzero of a, b, c positive).
inline void finish_eigenvector(RQuat& q, const real& a, const real& b, const real& c, const real& d) {
  Scratch<5> e;
  set(e[0], a), set(e[1], b), set(e[2], c), set(e[3], d);
  sop(e[4], e[0], e[0], e[1], e[1], e[2], e[2], e[3], e[3]);
  sqrt(e[4], e[4]);
  int sign = sgn(e[3]);
  for (std::size_t i = 0; i < 3 && sign == 0; ++i) sign = sgn(e[i]);
  if (sign < 0) neg(e[4], e[4]);
  for (std::size_t i = 0; i < 4; ++i) div(e[i], e[i], e[4]);
  store(q, e[0], e[1], e[2], e[3]);
}

// Fast path of dominant_eigenvector (A read, not modified): Rayleigh-quotient
// iteration from a start vector, accepted only with a certificate; false ->
// the caller runs Jacobi, which alone decides the hard cases.
//
// Start: column j of A + s I, j = argmax of A's diagonal, s = |A|_F / sqrt(12)
// (for A = s (4 q q^T - I), 3K of s times an exact rotation, that column is
// 4 s q_j q: the exact eigenvector; near a rotation it is off by ~|M - R|).
// Iteration: y = A v, rho = v.y / v.v, r = y - rho v; stop once
// |r| <= 2^(8-bits) |A|_F |v| (the floor of the computed residual is a few
// ulps of |A|_F), else v <- (A - rho I)^-1 v (Gaussian elimination with
// partial pivoting; converges cubically), at most 8 steps.
// Certificate (symmetric A, unit v): some eigenvalue lambda_k lies within
// |r| of rho; the other three have sum S = tr A - lambda_k and sum of squares
// Q = |A|_F^2 - lambda_k^2, so each is <= S/3 + sqrt(2/3 (Q - S^2/3)) =: B
// (Cauchy-Schwarz on their deviations from the mean). B is evaluated at rho
// with |r| and rounding slack added (|r| is bounded by the computed residual
// plus 2^(4-bits) |A|_F; 2^(12-bits) |A|_F^2 inside the square root covers
// the change of Q and S^2/3 from rho to lambda_k, <= 2^(10-bits) |A|_F^2,
// and their rounding).
// If rho - |r| - B > 2^gap_exp |A|_F, gap_exp >= 4 - bits/2, then lambda_k is the largest
// eigenvalue (were it not, the largest would be one of the others, <= B <
// lambda_k), it is simple with a gap > 16 times Jacobi's ambiguity threshold
// (so Jacobi would not call it ambiguous either), and v is its eigenvector to
// within |r| / gap (Davis-Kahan): a few ulps of the working precision times
// |A|_F / gap, the accuracy of the Jacobi result.
// r = a0 x0 + a1 x1 + a2 x2 + a3 x3 (a mul and three fmas; not correctly rounded).
inline void dot4(real& r, const real& a0, const real& a1, const real& a2, const real& a3, const Scratch<4>& x) {
  mpfr_mul(m(r), m(a0), m(x[0]), rn);
  mpfr_fma(m(r), m(a1), m(x[1]), m(r), rn);
  mpfr_fma(m(r), m(a2), m(x[2]), m(r), rn);
  mpfr_fma(m(r), m(a3), m(x[3]), m(r), rn);
}

inline bool dominant_eigenvector_fast(RQuat& q, const Scratch<16>& A, const real& fro2, long gap_exp) {
  const int bits = precision();
  auto at = [](std::size_t r, std::size_t col) { return 4 * r + col; };
  Scratch<16> W;
  Scratch<4> v, y, z;
  Scratch<8> t;
  real &fro = t[0], &rho = t[1], &vv = t[2], &rr = t[3], &tol = t[4], &u1 = t[5], &u2 = t[6], &tr = t[7];
  sqrt(fro, fro2);
  std::size_t j = 0;
  for (std::size_t i = 1; i < 4; ++i)
    if (cmp(A[at(i, i)], A[at(j, j)]) > 0) j = i;
  mpfr_div_ui(m(u1), m(fro2), 12, rn);
  sqrt(u1, u1);  // |A|_F / sqrt(12) (only a start vector)
  for (std::size_t i = 0; i < 4; ++i) set(v[i], A[at(i, j)]);
  add(v[j], v[j], u1);
  bool converged = false;
  for (int it = 0; it <= 8; ++it) {
    // y = A v, rho = v.y / v.v, r = y - rho v (into z)
    // (fma chains: the iteration needs accuracy, not correct rounding)
    for (std::size_t i = 0; i < 4; ++i) dot4(y[i], A[at(i, 0)], A[at(i, 1)], A[at(i, 2)], A[at(i, 3)], v);
    dot4(vv, v[0], v[1], v[2], v[3], v);
    if (is_zero(vv)) return false;
    dot4(rho, y[0], y[1], y[2], y[3], v);
    div(rho, rho, vv);
    neg(u2, rho);
    for (std::size_t i = 0; i < 4; ++i) mpfr_fma(m(z[i]), m(u2), m(v[i]), m(y[i]), rn);
    dot4(rr, z[0], z[1], z[2], z[3], z);
    // converged: |r|^2 <= 2^(16 - 2 bits) |A|_F^2 |v|^2
    mul(tol, fro2, vv);
    mul_2si(tol, tol, 16 - 2L * bits);
    if (cmp(rr, tol) <= 0) {
      converged = true;
      break;
    }
    if (it == 8) break;
    // z = (A - rho I)^-1 v
    for (std::size_t i = 0; i < 16; ++i) set(W[i], A[i]);
    for (std::size_t i = 0; i < 4; ++i) sub(W[at(i, i)], W[at(i, i)], rho), set(z[i], v[i]);
    for (std::size_t k = 0; k < 4; ++k) {
      std::size_t p = k;
      for (std::size_t i = k + 1; i < 4; ++i)
        if (mpfr_cmpabs(m(W[at(i, k)]), m(W[at(p, k)])) > 0) p = i;
      if (p != k) {
        for (std::size_t c = k; c < 4; ++c) mpfr_swap(m(W[at(k, c)]), m(W[at(p, c)]));
        mpfr_swap(m(z[k]), m(z[p]));
      }
      if (is_zero(W[at(k, k)])) mul_2si(W[at(k, k)], fro, -2L * bits);  // exactly singular: tiny pivot
      for (std::size_t i = k + 1; i < 4; ++i) {
        if (is_zero(W[at(i, k)])) continue;
        div(u1, W[at(i, k)], W[at(k, k)]);
        neg(u1, u1);
        for (std::size_t c = k + 1; c < 4; ++c) mpfr_fma(m(W[at(i, c)]), m(u1), m(W[at(k, c)]), m(W[at(i, c)]), rn);
        mpfr_fma(m(z[i]), m(u1), m(z[k]), m(z[i]), rn);
      }
    }
    for (std::size_t k = 4; k-- > 0;) {
      for (std::size_t c = k + 1; c < 4; ++c) neg(u1, W[at(k, c)]), mpfr_fma(m(z[k]), m(u1), m(z[c]), m(z[k]), rn);
      div(z[k], z[k], W[at(k, k)]);
    }
    // v = z scaled by a power of 2 to |v| ~ 1 (keeps the exponents tame)
    dot4(u1, z[0], z[1], z[2], z[3], z);
    if (is_zero(u1) || !finite(u1)) return false;
    const long sh = -(mpfr_get_exp(m(u1)) / 2);
    for (std::size_t i = 0; i < 4; ++i) mul_2si(v[i], z[i], sh);
  }
  if (!converged) return false;
  // certificate, with v.v = vv, |r|^2 |v|^2 = rr (r unnormalized): |r| = sqrt(rr / vv)
  div(rr, rr, vv);
  sqrt(rr, rr);  // |r| for unit v, computed
  mul_2si(u1, fro, 4 - bits);
  add(rr, rr, u1);  // + the rounding error of the computed residual: a bound on the true |r|
  add(tr, A[0], A[5]), add(tr, tr, A[10]), add(tr, tr, A[15]);
  sub(u1, tr, rho);             // S
  sqr(u2, u1);
  mpfr_div_ui(m(u2), m(u2), 3, rn);  // S^2 / 3
  fmms(tol, fro, fro, rho, rho);  // Q = |A|_F^2 - rho^2
  sub(tol, tol, u2);             // Q - S^2/3
  mul_2si(u2, fro2, 12 - bits);
  add(tol, tol, u2);  // + slack
  if (sgn(tol) < 0) mpfr_set_zero(m(tol), 1);
  mul_2si(tol, tol, 1);
  mpfr_div_ui(m(tol), m(tol), 3, rn);
  sqrt(tol, tol);
  mpfr_div_ui(m(u1), m(u1), 3, rn);
  add(tol, tol, u1);  // B
  add(tol, tol, rr);  // B + |r|
  sub(u1, rho, rr);
  sub(u1, u1, tol);  // rho - |r| - B - |r|  (the lower end of the gap)
  mul_2si(u2, fro, gap_exp);
  if (cmp(u1, u2) <= 0) return false;
  finish_eigenvector(q, v[0], v[1], v[2], v[3]);
  return true;
}

// Dominant eigenvector of the symmetric 4x4 matrix K (row-major in A[0..15],
// destroyed) by cyclic Jacobi rotations at the working precision (after the
// certified fast path above, which returns the same eigenvector when it
// applies). On ok,
// q = the unit eigenvector of the largest eigenvalue as [x y z w] (K's index
// order), with w >= 0 (w == 0: first nonzero of x, y, z positive).
// ambiguous: K == 0 or the largest eigenvalue is repeated to within
// 2^(-bits/2) |K|_F.
inline Status dominant_eigenvector(RQuat& q, const Scratch<16>& A) {
  Scratch<16> V;
  Scratch<12> t;
  real &fro2 = t[0], &off = t[1], &th = t[2], &tn = t[3], &c = t[4], &s = t[5];
  real &u1 = t[6], &u2 = t[7], &lim = t[8];
  for (std::size_t i = 0; i < 16; ++i) set_si(V[i], i % 5 == 0);
  mpfr_set_zero(m(fro2), 1);
  for (std::size_t i = 0; i < 16; ++i) mpfr_fma(m(fro2), m(A[i]), m(A[i]), m(fro2), rn);
  if (is_zero(fro2)) return Status::ambiguous;
  const int bits = precision();
  if (dominant_eigenvector_fast(q, A, fro2, 4L - bits / 2)) return Status::ok;
  mul_2si(lim, fro2, -2L * bits + 8);  // stop once off(A)^2 <= 2^8 u^2 |A|^2
  auto at = [](std::size_t r, std::size_t col) { return 4 * r + col; };
  for (int sweep = 0; sweep < 60; ++sweep) {
    mpfr_set_zero(m(off), 1);
    for (std::size_t p = 0; p < 4; ++p)
      for (std::size_t r = p + 1; r < 4; ++r) mpfr_fma(m(off), m(A[at(p, r)]), m(A[at(p, r)]), m(off), rn);
    if (is_zero(off) || cmp(off, lim) <= 0) break;
    for (std::size_t p = 0; p < 4; ++p) {
      for (std::size_t r = p + 1; r < 4; ++r) {
        const real& apq = A[at(p, r)];
        if (is_zero(apq)) continue;
        // theta = (a_rr - a_pp) / (2 a_pr); t = sgn(theta) / (|theta| + sqrt(theta^2 + 1))
        sub(th, A[at(r, r)], A[at(p, p)]);
        div(th, th, apq);
        mul_2si(th, th, -1);
        if (is_zero(th)) {
          set_si(tn, 1);
        } else {
          sqr(tn, th);
          mpfr_add_ui(m(tn), m(tn), 1, rn);
          sqrt(tn, tn);
          abs(u1, th);
          add(tn, tn, u1);
          ui_div(tn, 1, tn);
          if (sgn(th) < 0) neg(tn, tn);
        }
        sqr(c, tn);
        mpfr_add_ui(m(c), m(c), 1, rn);
        mpfr_rec_sqrt(m(c), m(c), rn);
        mul(s, tn, c);
        // A <- J^T A J, V <- V J, with J_pp = J_rr = c, J_pr = s, J_rp = -s.
        for (std::size_t k = 0; k < 4; ++k) {
          fmms(u1, c, A[at(k, p)], s, A[at(k, r)]);
          fmma(u2, s, A[at(k, p)], c, A[at(k, r)]);
          set(A[at(k, p)], u1), set(A[at(k, r)], u2);
          fmms(u1, c, V[at(k, p)], s, V[at(k, r)]);
          fmma(u2, s, V[at(k, p)], c, V[at(k, r)]);
          set(V[at(k, p)], u1), set(V[at(k, r)], u2);
        }
        for (std::size_t k = 0; k < 4; ++k) {
          fmms(u1, c, A[at(p, k)], s, A[at(r, k)]);
          fmma(u2, s, A[at(p, k)], c, A[at(r, k)]);
          set(A[at(p, k)], u1), set(A[at(r, k)], u2);
        }
        mpfr_set_zero(m(A[at(p, r)]), 1);
        mpfr_set_zero(m(A[at(r, p)]), 1);
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < 4; ++i)
    if (cmp(A[at(i, i)], A[at(best, best)]) > 0) best = i;
  std::size_t second = best == 0 ? 1 : 0;
  for (std::size_t i = 0; i < 4; ++i)
    if (i != best && cmp(A[at(i, i)], A[at(second, second)]) > 0) second = i;
  sub(u1, A[at(best, best)], A[at(second, second)]);
  sqrt(u2, fro2);
  mul_2si(u2, u2, -(bits / 2));
  if (cmp(u1, u2) <= 0) return Status::ambiguous;
  finish_eigenvector(q, V[at(0, best)], V[at(1, best)], V[at(2, best)], V[at(3, best)]);
  return Status::ok;
}

// K = 3 times Bar-Itzhack's K(M), row-major, index order x y z w (K(M) q = q
// for an exact rotation of q, and q^T (3K) q = trace(R(q)^T M) for every unit
// q). The quaternion of the rotation nearest (Frobenius) to M is its dominant
// eigenvector.
inline void bar_itzhack(const Scratch<16>& K, const RMat3& M) {
  auto e = [&](int r, int c) -> const real& { return M(r, c); };
  sub(K[0], e(0, 0), e(1, 1)), sub(K[0], K[0], e(2, 2));
  sub(K[5], e(1, 1), e(0, 0)), sub(K[5], K[5], e(2, 2));
  sub(K[10], e(2, 2), e(0, 0)), sub(K[10], K[10], e(1, 1));
  add(K[15], e(0, 0), e(1, 1)), add(K[15], K[15], e(2, 2));
  add(K[1], e(0, 1), e(1, 0)), set(K[4], K[1]);
  add(K[2], e(0, 2), e(2, 0)), set(K[8], K[2]);
  add(K[6], e(1, 2), e(2, 1)), set(K[9], K[6]);
  sub(K[3], e(2, 1), e(1, 2)), set(K[12], K[3]);
  sub(K[7], e(0, 2), e(2, 0)), set(K[13], K[7]);
  sub(K[11], e(1, 0), e(0, 1)), set(K[14], K[11]);
}

// The eigenvector's error is ~ 2^-bits |K| / gap, so the working precision P
// is used only where the certified gap exceeds 2^-16 |K|_F (every matrix near
// a rotation: gap ~ 1.15 |K|_F; error <~ 2^(24-P)). Otherwise (nearly
// repeated largest eigenvalue, e.g. one huge entry among unit ones) the whole
// solve, ambiguity decision included, runs at 2P bits: ambiguous within
// 2^-P |K|_F, eigenvector to 2^-2P |K| / gap.
inline Status quat_from_matrix(RQuat& q, const RMat3& M) {
  {
    Scratch<16> K;
    Scratch<1> f;
    bar_itzhack(K, M);
    mpfr_set_zero(m(f[0]), 1);
    for (std::size_t i = 0; i < 16; ++i) mpfr_fma(m(f[0]), m(K[i]), m(K[i]), m(f[0]), rn);
    if (is_zero(f[0])) return Status::ambiguous;
    if (dominant_eigenvector_fast(q, K, f[0], -16)) return Status::ok;
  }
  const Precision guard(2 * precision());
  Scratch<16> K;
  bar_itzhack(K, M);
  return dominant_eigenvector(q, K);
}

}  // namespace detail

// to_matrix(q) = rotation matrix of q/|q| (row-major, M v = rotate(q, v));
// entries: exact numerator / |q|^2, one rounding each. q == 0 -> undefined.
inline Status to_matrix(RMat3& r, const RQuat& q) {
  if (!finite(q)) return set_nan(r), Status::nan;
  if (is_zero(q)) return set_nan(r), Status::undefined;
  Scratch<9> N;
  Scratch<1> n;
  detail::rotation_numerators(N, q);
  detail::norm2(n[0], q);
  for (std::size_t i = 0; i < 9; ++i) {
    real& o = r.m[i / 3][i % 3];
    fit(o);
    div(o, N[i], n[0]);
  }
  return Status::ok;
}

// to_matrix4(q) = affine 4x4 of to_matrix(q) (last row and column 0 0 0 1).
inline Status to_matrix4(RMat4& r, const RQuat& q) {
  if (!finite(q)) return set_nan(r), Status::nan;
  if (is_zero(q)) return set_nan(r), Status::undefined;
  Scratch<9> N;
  Scratch<1> n;
  detail::rotation_numerators(N, q);
  detail::norm2(n[0], q);
  for (std::size_t i = 0; i < 16; ++i) {
    real& o = r.m[i / 4][i % 4];
    fit(o);
    if (i / 4 < 3 && i % 4 < 3)
      div(o, N[3 * (i / 4) + i % 4], n[0]);
    else
      set_si(o, i == 15);
  }
  return Status::ok;
}

// from_matrix(M) = quaternion of the rotation nearest to M in the Frobenius
// norm: dominant eigenvector of Bar-Itzhack's symmetric 4x4 K(M) at the
// working precision (certified Rayleigh-quotient iteration, else Jacobi; not
// Shepperd's branches). Sign: w >= 0
// (w == 0: first nonzero of x, y, z positive). Largest eigenvalue repeated
// (e.g. M == 0) -> ambiguous.
inline Status from_matrix(RQuat& r, const RMat3& M) {
  if (!finite(M)) return set_nan(r), Status::nan;
  const Status st = detail::quat_from_matrix(r, M);
  if (st != Status::ok) set_nan(r);
  return st;
}

}  // namespace qc::ref
