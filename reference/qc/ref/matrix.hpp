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

// Dominant eigenvector of the symmetric 4x4 matrix K (row-major in A[0..15],
// destroyed) by cyclic Jacobi rotations at the working precision. On ok,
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
  // normalize the column and fix the sign
  Scratch<5> e;
  for (std::size_t i = 0; i < 4; ++i) set(e[i], V[at(i, best)]);
  sop(e[4], e[0], e[0], e[1], e[1], e[2], e[2], e[3], e[3]);
  sqrt(e[4], e[4]);
  int sign = sgn(e[3]);
  for (std::size_t i = 0; i < 3 && sign == 0; ++i) sign = sgn(e[i]);
  if (sign < 0) neg(e[4], e[4]);
  for (std::size_t i = 0; i < 4; ++i) div(e[i], e[i], e[4]);
  store(q, e[0], e[1], e[2], e[3]);
  return Status::ok;
}

// Quaternion of the rotation nearest (Frobenius) to M: dominant eigenvector of
// Bar-Itzhack's K(M) (3K below; K q = q for an exact rotation of q, and
// q^T (3K) q = trace(R(q)^T M) for every unit q).
inline Status quat_from_matrix(RQuat& q, const RMat3& M) {
  Scratch<16> K;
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
// norm: dominant eigenvector of Bar-Itzhack's symmetric 4x4 K(M), by Jacobi
// iteration at the working precision (not Shepperd's branches). Sign: w >= 0
// (w == 0: first nonzero of x, y, z positive). Largest eigenvalue repeated
// (e.g. M == 0) -> ambiguous.
inline Status from_matrix(RQuat& r, const RMat3& M) {
  if (!finite(M)) return set_nan(r), Status::nan;
  const Status st = detail::quat_from_matrix(r, M);
  if (st != Status::ok) set_nan(r);
  return st;
}

}  // namespace qc::ref
