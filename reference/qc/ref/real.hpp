// qc::ref number type, per-thread working precision, and the MPFR primitives
// every reference op is written in.
//
// real = Boost.Multiprecision's variable-precision MPFR number (expression
// templates off). Boost 1.74 keeps its default precision in a process-global
// static, so the reference never relies on it: the working precision is a
// per-thread value (qc::ref::precision(), set with the RAII guard
// qc::ref::Precision), every intermediate lives in a per-thread pool of
// pre-allocated registers (Scratch<N>) sized to that precision, and all
// arithmetic goes through the MPFR functions below (correctly rounded to the
// destination's precision, no allocation per call). Outputs of an op are
// re-sized to the working precision and written last, so they may alias the
// inputs.
#pragma once

#include <mpfr.h>

#include <array>
#include <cmath>
#include <boost/multiprecision/mpfr.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "qc/types.hpp"

namespace qc::ref {

using real = boost::multiprecision::number<boost::multiprecision::mpfr_float_backend<0>,
                                           boost::multiprecision::et_off>;
using RQuat = qc::Quat<real>;
using RVec3 = qc::Vec3<real>;
using RMat3 = qc::Mat3<real>;
using RMat4 = qc::Mat4<real>;

// Outcome of a reference op (mirrors qc::harness::Status).
enum class Status : std::uint8_t {
  ok,         // the outputs hold the result, correctly rounded or within a few ulps of the working precision
  nan,        // an input is NaN or Inf
  ambiguous,  // no unique answer (e.g. antiparallel from_two_vectors)
  undefined,  // outside the domain (e.g. inverse of zero)
};

inline constexpr int default_bits = 128;

namespace detail {
inline thread_local int bits = default_bits;
}  // namespace detail

// Working precision of the calling thread, in bits.
inline int precision() { return detail::bits; }

// RAII: set the calling thread's working precision, restore it on exit.
class Precision {
 public:
  explicit Precision(int bits) : saved_(detail::bits) { detail::bits = bits < 2 ? 2 : bits; }
  ~Precision() { detail::bits = saved_; }
  Precision(const Precision&) = delete;
  Precision& operator=(const Precision&) = delete;

 private:
  int saved_;
};

// ---- raw access and primitives (round to nearest into the destination) ----
inline mpfr_ptr m(real& x) { return x.backend().data(); }
inline mpfr_srcptr m(const real& x) { return x.backend().data(); }
inline mpfr_ptr mp(const real& x) { return const_cast<mpfr_ptr>(x.backend().data()); }  // for MPFR arrays

constexpr mpfr_rnd_t rn = MPFR_RNDN;

// Give x the working precision (destroys its value if the precision changes).
inline void fit(real& x) {
  const auto p = static_cast<mpfr_prec_t>(detail::bits);
  if (mpfr_get_prec(m(x)) != p) mpfr_set_prec(m(x), p);
}

inline void set(real& r, const real& a) { mpfr_set(m(r), m(a), rn); }
inline void set(real& r, double a) { mpfr_set_d(m(r), a, rn); }
inline void set_si(real& r, long a) { mpfr_set_si(m(r), a, rn); }
inline void set_nan(real& r) { mpfr_set_nan(m(r)); }
inline void add(real& r, const real& a, const real& b) { mpfr_add(m(r), m(a), m(b), rn); }
inline void sub(real& r, const real& a, const real& b) { mpfr_sub(m(r), m(a), m(b), rn); }
inline void mul(real& r, const real& a, const real& b) { mpfr_mul(m(r), m(a), m(b), rn); }
inline void div(real& r, const real& a, const real& b) { mpfr_div(m(r), m(a), m(b), rn); }
inline void neg(real& r, const real& a) { mpfr_neg(m(r), m(a), rn); }
inline void abs(real& r, const real& a) { mpfr_abs(m(r), m(a), rn); }
inline void sqr(real& r, const real& a) { mpfr_sqr(m(r), m(a), rn); }
inline void sqrt(real& r, const real& a) { mpfr_sqrt(m(r), m(a), rn); }
inline void mul_2si(real& r, const real& a, long e) { mpfr_mul_2si(m(r), m(a), e, rn); }
inline void ui_sub(real& r, unsigned long a, const real& b) { mpfr_ui_sub(m(r), a, m(b), rn); }
inline void ui_div(real& r, unsigned long a, const real& b) { mpfr_ui_div(m(r), a, m(b), rn); }
// r = a*b + c*d and r = a*b - c*d, one rounding.
inline void fmma(real& r, const real& a, const real& b, const real& c, const real& d) {
  mpfr_fmma(m(r), m(a), m(b), m(c), m(d), rn);
}
inline void fmms(real& r, const real& a, const real& b, const real& c, const real& d) {
  mpfr_fmms(m(r), m(a), m(b), m(c), m(d), rn);
}
inline void sin(real& r, const real& a) { mpfr_sin(m(r), m(a), rn); }
inline void cos(real& r, const real& a) { mpfr_cos(m(r), m(a), rn); }
inline void sin_cos(real& s, real& c, const real& a) { mpfr_sin_cos(m(s), m(c), m(a), rn); }
inline void pi(real& r) { mpfr_const_pi(m(r), rn); }
// +0 for any zero (atan2 of a signed zero would pick +-pi).
inline void unsign_zero(real& r) {
  if (mpfr_zero_p(m(r))) mpfr_set_zero(m(r), 1);
}

inline int sgn(const real& a) { return mpfr_sgn(m(a)); }
inline bool is_zero(const real& a) { return mpfr_zero_p(m(a)) != 0; }
inline bool finite(const real& a) { return mpfr_number_p(m(a)) != 0; }
inline int cmp(const real& a, const real& b) { return mpfr_cmp(m(a), m(b)); }

namespace detail {
// Per-thread registers for the exact products of sop (never shrunk, so
// mpfr_set_prec does not reallocate once warm).
struct Products {
  static constexpr std::size_t cap = 9;
  std::array<mpfr_t, cap> p;
  std::array<mpfr_ptr, cap> ptr{};
  Products() {
    for (std::size_t i = 0; i < cap; ++i) mpfr_init2(p[i], 2 * 256 + 64), ptr[i] = p[i];
  }
  ~Products() {
    for (auto& x : p) mpfr_clear(x);
  }
  Products(const Products&) = delete;
  Products& operator=(const Products&) = delete;
};
inline Products& products() {
  static thread_local Products p;
  return p;
}
}  // namespace detail

// r = sum a_i * b_i over pairs (a0, b0, a1, b1, ...), correctly rounded: the
// products are formed exactly (precision prec(a) + prec(b)) and summed with
// one rounding by mpfr_sum -- what mpfr_dot does, without its per-call
// allocation of the product temporaries.
template <class... R>
inline void sop(real& r, const R&... ab) {
  constexpr std::size_t n = sizeof...(R) / 2;
  static_assert(sizeof...(R) % 2 == 0 && n > 0 && n <= detail::Products::cap);
  const std::array<mpfr_srcptr, 2 * n> all{m(ab)...};
  auto& pr = detail::products();
  for (std::size_t i = 0; i < n; ++i) {
    const mpfr_prec_t p = mpfr_get_prec(all[2 * i]) + mpfr_get_prec(all[2 * i + 1]);
    if (mpfr_get_prec(pr.p[i]) != p) mpfr_set_prec(pr.p[i], p);
    mpfr_mul(pr.p[i], all[2 * i], all[2 * i + 1], rn);  // exact
  }
  mpfr_sum(m(r), pr.ptr.data(), n, rn);
}

// ---- per-thread register pool ----
namespace detail {
struct Pool {
  std::vector<std::unique_ptr<real>> regs;
  std::size_t top = 0;
};
inline Pool& pool() {
  static thread_local Pool p;
  return p;
}
}  // namespace detail

// N registers of the working precision, checked out of the thread's pool for
// the lifetime of the object (stack discipline; nothing allocated once warm).
template <std::size_t N>
class Scratch {
 public:
  Scratch() {
    auto& p = detail::pool();
    base_ = p.top;
    while (p.regs.size() < base_ + N) p.regs.push_back(std::make_unique<real>());
    for (std::size_t i = 0; i < N; ++i) {
      r_[i] = p.regs[base_ + i].get();
      fit(*r_[i]);
    }
    p.top = base_ + N;
  }
  ~Scratch() { detail::pool().top = base_; }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  real& operator[](std::size_t i) const { return *r_[i]; }

 private:
  std::size_t base_ = 0;
  std::array<real*, N> r_{};
};

// r = atan2(y, x) at r's precision, within a few ulps (mpfr_atan2 is the
// reference's most expensive call; this costs one mpfr_sin_cos):
//   theta0 = the double atan2 of y, x (scaled to a common exponent), exact
//   theta  = theta0 + atan(d),  d = tan(theta - theta0) = (y c - x s) / (x c + y s),
// c, s = cos, sin(theta0) at r's precision -- an identity. Numerator and
// denominator are one rounding each (fmms/fmma); with y = h sin(theta), x =
// h cos(theta), the rounding of c and s perturbs the numerator by <= u h
// |sin(2 theta)| <= 2 u h |theta|, so theta0 + atan(d) is within a few ulps
// of theta (relative), while |d| <~ 2^-50 |theta|.
// atan(d) = d - d^3/3 + d^5/5 - ... is summed until the next term is below
// 2^-(prec + 8) |d| (one term at 128 bits, two at 256): the truncation depends
// on the precision, so the two-precision self-check sees it. Zeros, non-finite
// values, and any seed that is not that close (|d| > 2^-30) go to mpfr_atan2.
inline void atan2(real& r, const real& y, const real& x) {
  if (!mpfr_regular_p(m(y)) || !mpfr_regular_p(m(x))) {
    mpfr_atan2(m(r), m(y), m(x), rn);
    return;
  }
  long ey = 0, ex = 0;
  const double my = mpfr_get_d_2exp(&ey, m(y), rn), mx = mpfr_get_d_2exp(&ex, m(x), rn);
  const long e = ey > ex ? ey : ex;
  auto scaled = [e](double mant, long ee) { return std::ldexp(mant, static_cast<int>(ee - e < -4000 ? -4000 : ee - e)); };
  const double t0 = std::atan2(scaled(my, ey), scaled(mx, ex));
  Scratch<7> s;
  real &th0 = s[0], &c = s[1], &sn = s[2], &d = s[3], &den = s[4], &d2 = s[5], &term = s[6];
  const mpfr_prec_t p = mpfr_get_prec(m(r));
  for (std::size_t i = 0; i < 7; ++i)
    if (mpfr_get_prec(m(s[i])) != p) mpfr_set_prec(m(s[i]), p);
  mpfr_set_d(m(th0), t0, rn);  // exact (p >= 53)
  sin_cos(sn, c, th0);
  fmms(d, y, c, x, sn);
  fmma(den, x, c, y, sn);
  if (sgn(den) <= 0 || p < 53) {
    mpfr_atan2(m(r), m(y), m(x), rn);
    return;
  }
  div(d, d, den);
  if (!is_zero(d)) {
    if (mpfr_get_exp(m(d)) > -30) {
      mpfr_atan2(m(r), m(y), m(x), rn);
      return;
    }
    sqr(d2, d);
    set(term, d);
    set(den, d);  // the sum
    const mpfr_exp_t stop = mpfr_get_exp(m(d)) - static_cast<mpfr_exp_t>(p) - 8;
    for (unsigned long k = 1;; ++k) {
      mul(term, term, d2), neg(term, term);  // (-1)^k d^(2k+1)
      if (is_zero(term) || mpfr_get_exp(m(term)) <= stop) break;
      mpfr_div_ui(m(c), m(term), 2 * k + 1, rn);
      add(den, den, c);
    }
    set(d, den);
  }
  add(r, th0, d);
}

// ---- value helpers ----
inline void store(real& out, const real& v) {
  fit(out);
  set(out, v);
}
inline bool finite(const RQuat& q) { return finite(q.x) && finite(q.y) && finite(q.z) && finite(q.w); }
inline bool finite(const RVec3& v) { return finite(v.x) && finite(v.y) && finite(v.z); }
inline bool finite(const RMat3& a) {
  for (const auto& row : a.m)
    for (const auto& e : row)
      if (!finite(e)) return false;
  return true;
}
inline bool is_zero(const RQuat& q) { return is_zero(q.x) && is_zero(q.y) && is_zero(q.z) && is_zero(q.w); }
inline bool is_zero(const RVec3& v) { return is_zero(v.x) && is_zero(v.y) && is_zero(v.z); }

inline void fit(RQuat& q) { fit(q.x), fit(q.y), fit(q.z), fit(q.w); }
inline void fit(RVec3& v) { fit(v.x), fit(v.y), fit(v.z); }
inline void set_nan(RQuat& q) { fit(q), set_nan(q.x), set_nan(q.y), set_nan(q.z), set_nan(q.w); }
inline void set_nan(RVec3& v) { fit(v), set_nan(v.x), set_nan(v.y), set_nan(v.z); }
inline void set_nan(RMat3& a) {
  for (auto& row : a.m)
    for (auto& e : row) fit(e), set_nan(e);
}
inline void set_nan(RMat4& a) {
  for (auto& row : a.m)
    for (auto& e : row) fit(e), set_nan(e);
}
inline void set_nan(real& r, int) { fit(r), set_nan(r); }

inline void store(RQuat& q, const real& x, const real& y, const real& z, const real& w) {
  store(q.x, x), store(q.y, y), store(q.z, z), store(q.w, w);
}
inline void store(RVec3& v, const real& x, const real& y, const real& z) { store(v.x, x), store(v.y, y), store(v.z, z); }

// Exact values of doubles at the working precision (exact when bits >= 53).
inline real make(double x) {
  real r;
  fit(r);
  set(r, x);
  return r;
}
inline RQuat make_quat(double x, double y, double z, double w) { return {make(x), make(y), make(z), make(w)}; }
inline RVec3 make_vec3(double x, double y, double z) { return {make(x), make(y), make(z)}; }
inline RMat3 make_mat3(const std::array<double, 9>& a) {
  RMat3 r;
  for (int i = 0; i < 9; ++i) r.m[static_cast<std::size_t>(i / 3)][static_cast<std::size_t>(i % 3)] = make(a[static_cast<std::size_t>(i)]);
  return r;
}

// Component i (0..2) of a vector.
inline real& at(RVec3& v, int i) { return i == 0 ? v.x : i == 1 ? v.y : v.z; }
inline const real& at(const RVec3& v, int i) { return i == 0 ? v.x : i == 1 ? v.y : v.z; }
inline real& at(RQuat& q, int i) { return i == 0 ? q.x : i == 1 ? q.y : i == 2 ? q.z : q.w; }
inline const real& at(const RQuat& q, int i) { return i == 0 ? q.x : i == 1 ? q.y : i == 2 ? q.z : q.w; }

}  // namespace qc::ref
