// The fast exact reference path (harness/fastref.hpp).
//
// This file is compiled once but holds the implementation twice: it includes
// itself (QC_FASTREF_BODY) into namespace dekker (TwoProduct by Veltkamp's
// split: baseline x86-64 has no fma) and, on x86-64 with GCC or Clang, into
// namespace hw_fma under a target("fma") pragma (TwoProduct = one hardware
// fma). fast_reference() picks hw_fma when the CPU has FMA (cpuid) unless
// QC_FASTREF_NO_FMA is set. Both are exact transformations, and every other
// operation is the same IEEE operation (no contraction, -ffp-contract=off),
// so the two give bit-identical results (tests/harness/test_fastref checks it).
//
// Building blocks (u = 2^-53, round-to-nearest double, no FMA contraction:
// this file is compiled with -ffp-contract=off, see harness/CMakeLists.txt):
//   two_sum       Knuth's TwoSum: s + e == a + b exactly.
//   two_prod      Dekker's product with Veltkamp's split (hardware fma when
//                 the build targets it): p + e == a * b exactly while
//                 |a|, |b| < 2^996 and |a b| >= 2^-969 -- guaranteed here by
//                 the input range [2^-200, 2^200] (every product of two
//                 values formed below lies in [2^-900, 2^900]).
//   Acc           a running sum of doubles in three levels: s (TwoSum), the
//                 TwoSum errors accumulated by TwoSum again into ch, their
//                 errors summed plainly into cl. s + ch + (exact sum of the
//                 second-level errors) is the exact sum; the only inexact
//                 step is cl, bounded by 2 m u sum|e2| (m = number of
//                 nonzero second-level errors; at most 1 for most sums: then
//                 the sum is exact), plus the final renormalisation's dropped
//                 bit |b.l|, known exactly.
//   mul_dd_d      DWTimesFP1 (Joldes, Muller, Popescu, "Tight and rigorous
//                 error bounds for basic building blocks of double-word
//                 arithmetic", ACM TOMS 2017, Alg. 7): rel. error <= 1.5u^2 + 4u^3.
//   mul_dd        DWTimesDW1 (Alg. 10): rel. error <= 7u^2.
//   div_dd        DWDivDW2 (Alg. 17): rel. error <= 15u^2 + 56u^3.
//   sqrt_dd       Lefevre, Louvet, Muller, Picot, Rideau (2022), SQRTDWtoDW
//                 without fma: rel. error <= 25/8 u^2 (+ the no-fma residual
//                 rounding, u^3): counted as 4u^2.
// The bounds below use 8u^2 for mul_dd, 2u^2 for mul_dd_d, 16u^2 for div_dd,
// 4u^2 for sqrt_dd, each then inflated by 2% for second-order terms.
//
// Certification of each output component y = h + l with bound E (fast
// error + MPFR's own error at 128 bits): the MPFR reference's hi is
// RN_double(its 128-bit value v); v lies within E of y, so when no rounding
// boundary (midpoint between doubles) lies within E of y, MPFR's hi is h.
// MPFR's own error: 2^-126 |y| for the ops that are one correctly rounded
// sum of products at 128 bits (mul, dot); 2^-118 times the group norm for the
// compound ops (a few roundings at 128 bits, see reference/qc/ref/*.hpp).
// MPFR's lo is RN_double(v - hi); ours matches it as follows:
//   * mul, dot with an exact sum (E = 0): v = RN_128(exact) is reproduced bit
//     for bit (round_lo_128), ties included;
//   * a component whose value may be exactly a double (|l| within E): MPFR's
//     lo may be 0; it is proved (an exact residual, and every MPFR step
//     exact at 128 bits) and then lo = 0, or the call is declined -- so an
//     exact answer never reads as a tiny error, nor the reverse;
//   * otherwise both lo's are nonzero and within E of each other (the metric
//     moves by < 2^-45 ulp).
#ifndef QC_FASTREF_BODY
#define QC_FASTREF_BODY 1
#include "harness/fastref.hpp"

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

namespace qc::harness {

namespace dekker {
#include "fastref.cpp"  // NOLINT(bugprone-suspicious-include)
}  // namespace dekker

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define QC_FASTREF_HAVE_FMA_PASS 1
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("fma")
#endif
#define QC_FASTREF_FMA 1
namespace hw_fma {
#include "fastref.cpp"  // NOLINT(bugprone-suspicious-include)
}  // namespace hw_fma
#undef QC_FASTREF_FMA
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif


bool fast_reference_handles(Op op) {
  switch (op) {
    case Op::mul: case Op::conjugate: case Op::inverse: case Op::norm: case Op::normalize: case Op::dot:
    case Op::rotate: case Op::to_matrix: case Op::to_matrix4: case Op::nlerp:
    case Op::forward: case Op::up: case Op::right:
      return true;
    default:
      return false;
  }
}

bool fast_reference_fma() {
#if defined(QC_FASTREF_HAVE_FMA_PASS)
  static const bool use = __builtin_cpu_supports("fma") && !std::getenv("QC_FASTREF_NO_FMA");
  return use;
#else
  return false;
#endif
}

bool fast_reference(const Call& call, RefResult& out, FastKernel k) {
  if (!fast_reference_handles(call.op)) return false;
#if defined(QC_FASTREF_HAVE_FMA_PASS)
  if (k == FastKernel::automatic && fast_reference_fma()) return hw_fma::evaluate(call, out);
#endif
  (void)k;
  return dekker::evaluate(call, out);
}

std::array<AccLane, 4> acc4_probe(std::span<const std::array<double, 8>> rows, bool prod, FastKernel k) {
#if defined(QC_FASTREF_HAVE_FMA_PASS)
  if (k == FastKernel::automatic && fast_reference_fma()) return hw_fma::acc4_probe(rows, prod);
#endif
  (void)k;
  return dekker::acc4_probe(rows, prod);
}

std::optional<RefResult> fast_reference(const Call& call, FastKernel k) {
  RefResult r;
  if (!fast_reference(call, r, k)) return std::nullopt;
  return r;
}

}  // namespace qc::harness

#else  // QC_FASTREF_BODY: the implementation, included twice above

#ifndef QC_FASTREF_INLINE
#define QC_FASTREF_INLINE [[gnu::always_inline]] inline
#endif

namespace {

constexpr double u = 0x1p-53;
constexpr double uu = 0x1p-106;
constexpr double slack = 1.02;
// Largest fast error accepted, relative to the group norm (leaves room for
// MPFR's 2^-118 so |hi + lo - exact| < 2^-100 of it).
constexpr double accept = 0x1.fcp-101;
constexpr double mpfr_compound = 0x1p-118;
constexpr double mpfr_sop = 0x1p-126;

struct DD {
  double h = 0, l = 0;
};

QC_FASTREF_INLINE DD two_sum(double a, double b) {
  const double s = a + b, bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}
// |a| >= |b| or a == 0.
QC_FASTREF_INLINE DD fast_two_sum(double a, double b) {
  const double s = a + b;
  return {s, b - (s - a)};
}
#if defined(QC_FASTREF_FMA)
QC_FASTREF_INLINE DD two_prod(double a, double b) {
  const double p = a * b;
  return {p, std::fma(a, b, -p)};
}
#else
QC_FASTREF_INLINE void split(double a, double& hi, double& lo) {
  const double t = 134217729.0 * a;  // 2^27 + 1
  hi = t - (t - a);
  lo = a - hi;
}
QC_FASTREF_INLINE DD two_prod(double a, double b) {
  const double p = a * b;
  double ah, al, bh, bl;
  split(a, ah, al);
  split(b, bh, bl);
  return {p, ((ah * bh - p) + ah * bl + al * bh) + al * bl};
}
#endif

// Whether y is 0 or a power of two (then x * y is exact for any x in range).
QC_FASTREF_INLINE bool pow2_or_zero(double y) { return (std::bit_cast<std::uint64_t>(y) & 0x000fffffffffffffull) == 0; }

// x * y (exact when x.l == 0 or y is a power of two, also in this algorithm).
QC_FASTREF_INLINE DD mul_dd_d(DD x, double y) {
  const DD c = two_prod(x.h, y);
  const double cl2 = x.l * y;
  const DD t = fast_two_sum(c.h, cl2);
  const double tl2 = t.l + c.l;
  return fast_two_sum(t.h, tl2);
}
QC_FASTREF_INLINE DD mul_dd(DD x, DD y) {
  const DD c = two_prod(x.h, y.h);
  const double tl1 = x.h * y.l, tl2 = x.l * y.h;
  const double cl3 = c.l + (tl1 + tl2);
  return fast_two_sum(c.h, cl3);
}
QC_FASTREF_INLINE DD div_dd(DD x, DD y) {
  const double th = x.h / y.h;
  const DD r = mul_dd_d(y, th);
  const DD pi = two_sum(x.h, -r.h);
  const double dh = pi.l - r.l;
  const double dl = dh + x.l;
  const double d = pi.h + dl;
  const double tl = d / y.h;
  return fast_two_sum(th, tl);
}
QC_FASTREF_INLINE DD sqrt_dd(DD x) {
  const double sh = std::sqrt(x.h);
  const DD p = two_prod(sh, sh);
  const double r = x.l - ((p.h - x.h) + p.l);
  return fast_two_sum(sh, r / (2 * sh));
}

// A value with an absolute error bound against the exact mathematical value.
struct Comp {
  DD v;
  double err = 0;
};

QC_FASTREF_INLINE std::uint64_t bits_of(double x) { return std::bit_cast<std::uint64_t>(x); }
QC_FASTREF_INLINE int biased_exponent(double x) { return static_cast<int>((bits_of(x) >> 52) & 0x7ff); }

// Whether h + l (normal, nonoverlapping) has at most 128 significant bits.
QC_FASTREF_INLINE bool fits_128(DD v) {
  return v.l == 0 || biased_exponent(v.h) - biased_exponent(v.l) <= 74;
}

struct Acc {
  double s = 0, ch = 0, cl = 0, ae = 0;
  int m = 0;
  // (branch-free: the branches on zero errors mispredict on random data)
  QC_FASTREF_INLINE void add(double x) {
    const DD a = two_sum(s, x);
    s = a.h;
    const DD b = two_sum(ch, a.l);
    ch = b.h;
    cl += b.l;
    ae += std::fabs(b.l);
    m += b.l != 0;
  }
  QC_FASTREF_INLINE void add(DD x) {
    add(x.h);
    if (x.l != 0) add(x.l);
  }
  QC_FASTREF_INLINE void prod(double a, double b) {
    if (a == 0 || b == 0) return;
    add(two_prod(a, b));
  }
  // As prod, for operands that may be lo parts (arbitrarily small): a
  // product below 2^-900 may lose its error term, so the sum is then not
  // claimed exact.
  bool lossy = false;
  void prod_checked(double a, double b) {
    if (a == 0 || b == 0) return;
    const DD p = two_prod(a, b);
    lossy = lossy || std::fabs(p.h) < 0x1p-900;
    add(p);
  }
  // Whether the sum is exactly zero (false when unknown).
  bool exactly_zero() const {
    const Comp c = get();
    return !lossy && c.err == 0 && c.v.h == 0;
  }
  QC_FASTREF_INLINE Comp get() const {
    // (the two small levels first: then any sum that fits in a double-double
    // comes out exact, with b.l == 0)
    const DD c = two_sum(ch, cl);
    const DD a = two_sum(s, c.h);
    const DD b = two_sum(a.l, c.l);
    const DD r = two_sum(a.h, b.h);
    // cl = fl(sum of m terms): exact for m <= 1, else within gamma_(m-1) sum|e2|.
    const double e = std::fabs(b.l) + (m > 1 ? 2.0 * m * u * ae : 0.0);
    return {r, e};
  }
};

// Four Accs side by side (lane i is Acc i), for the ops whose components
// are independent sums (mul's four, to_matrix's numerators, nlerp's blend,
// rotate's first sums). In the hardware-fma pass the lanes are one AVX
// vector and every lane runs Acc's operations in Acc's order; the dekker
// pass is four scalar Accs. Two differences, neither changes a bit: prod
// does not skip a zero factor, and add(h, l) adds l even when it is zero.
// Adding +-0 leaves s, ch, cl, ae and m as they are, because none of them is
// ever -0: each starts at +0, and a round-to-nearest sum is -0 only when
// both its terms are, while every term added here is nonzero, +0 (TwoSum's
// error of an exact sum, fma's of an exact product) or -0 (a product with a
// zero factor) added to a state that is not -0. tests/harness/test_fastref
// compares the two passes bit for bit, declines included.
#if defined(QC_FASTREF_FMA)
using V4 = __m256d;
QC_FASTREF_INLINE V4 v4(double a, double b, double c, double d) { return _mm256_setr_pd(a, b, c, d); }
QC_FASTREF_INLINE V4 v4(double a) { return _mm256_set1_pd(a); }
struct Acc4 {
  V4 s, ch, cl, ae, m;  // m counted in doubles (exact small integers)
  // (a user-provided constructor: an implicit one would not be compiled
  // under this pass's target pragma)
  QC_FASTREF_INLINE Acc4() : s(_mm256_setzero_pd()), ch(s), cl(s), ae(s), m(s) {}
  QC_FASTREF_INLINE static void two_sum(V4 a, V4 b, V4& h, V4& l) {
    h = _mm256_add_pd(a, b);
    const V4 bb = _mm256_sub_pd(h, a);
    l = _mm256_add_pd(_mm256_sub_pd(a, _mm256_sub_pd(h, bb)), _mm256_sub_pd(b, bb));
  }
  QC_FASTREF_INLINE void add(V4 x) {
    V4 al, bl;
    two_sum(s, x, s, al);
    two_sum(ch, al, ch, bl);
    cl = _mm256_add_pd(cl, bl);
    ae = _mm256_add_pd(ae, _mm256_andnot_pd(_mm256_set1_pd(-0.0), bl));
    m = _mm256_add_pd(m, _mm256_and_pd(_mm256_cmp_pd(bl, _mm256_setzero_pd(), _CMP_NEQ_UQ), _mm256_set1_pd(1.0)));
  }
  QC_FASTREF_INLINE void add(V4 h, V4 l) { add(h), add(l); }
  QC_FASTREF_INLINE void prod(V4 a, V4 b) {
    const V4 p = _mm256_mul_pd(a, b);
    add(p, _mm256_fmsub_pd(a, b, p));
  }
  // Every lane's Acc::get(), the state stored once.
  QC_FASTREF_INLINE std::array<Comp, 4> get() const {
    alignas(32) double w[5][4];
    _mm256_store_pd(w[0], s), _mm256_store_pd(w[1], ch), _mm256_store_pd(w[2], cl), _mm256_store_pd(w[3], ae);
    _mm256_store_pd(w[4], m);
    std::array<Comp, 4> out;
    for (int i = 0; i < 4; ++i) {
      Acc a;
      a.s = w[0][i], a.ch = w[1][i], a.cl = w[2][i], a.ae = w[3][i], a.m = static_cast<int>(w[4][i]);
      out[static_cast<std::size_t>(i)] = a.get();
    }
    return out;
  }
};
#else
struct V4 {
  double v[4];
};
QC_FASTREF_INLINE V4 v4(double a, double b, double c, double d) { return {{a, b, c, d}}; }
QC_FASTREF_INLINE V4 v4(double a) { return {{a, a, a, a}}; }
struct Acc4 {
  Acc a[4];
  QC_FASTREF_INLINE void add(V4 h, V4 l) {
    for (int i = 0; i < 4; ++i) a[i].add(DD{h.v[i], l.v[i]});
  }
  QC_FASTREF_INLINE void prod(V4 x, V4 y) {
    for (int i = 0; i < 4; ++i) a[i].prod(x.v[i], y.v[i]);
  }
  QC_FASTREF_INLINE std::array<Comp, 4> get() const { return {a[0].get(), a[1].get(), a[2].get(), a[3].get()}; }
};
#endif

// Whether every value within E of h + l (normalized: h = RN(h + l)) rounds
// to h in double.
QC_FASTREF_INLINE bool certain(DD v, double E) {
  if (E == 0) return true;
  const double a = std::fabs(v.h);
  if (!(a >= 0x1p-900 && a <= 0x1p900)) return false;
  const double b = v.h > 0 ? v.l : -v.l;  // deviation away from zero
  const std::uint64_t ab = bits_of(a);
  const double up = std::bit_cast<double>(ab & 0x7ff0000000000000ull) * 0x1p-52;  // ulp(a)
  const double down = (ab & 0x000fffffffffffffull) == 0 ? up / 2 : up;            // ulp below a
  // up/2 - b and b + down/2 are exact when small (Sterbenz), else >= a
  // quarter ulp, far above E.
  return (up * 0.5 - b) > E * slack && (b + down * 0.5) > E * slack;
}

bool in_range(const Values& in, int n) {
  for (int i = 0; i < n; ++i) {
    const double a = std::fabs(in[i]);
    if (!(a == 0 || (a >= 0x1p-200 && a <= 0x1p200))) return false;  // NaN fails too
  }
  return true;
}

// The ops that are one correctly rounded sum of products at 128 bits (mul,
// dot): MPFR holds v = RN_128(x), x the exact value, and returns hi =
// RN_53(v), lo = v - hi. With y = h + l within E of x: the 128-bit quantum
// of x is g (h is a multiple of it), so v = h + k g with k = RN_int(l / g)
// (ties to even: h / g is even) whenever every value within E of l rounds to
// the same multiple of g; then hi = h as long as |k g| is below half an ulp
// of h on its side. Sets v.l = k g (MPFR's lo, bit for bit); false (decline)
// when any of this is not certain.
bool round_lo_128(DD& v, double E) {
  const double a = std::fabs(v.h);
  if (!(a >= 0x1p-800 && a <= 0x1p900)) return false;
  const std::uint64_t ab = std::bit_cast<std::uint64_t>(a);
  const double p2 = std::bit_cast<double>(ab & 0x7ff0000000000000ull);  // 2^e, e = exponent of h
  const bool pow2 = (ab & 0x000fffffffffffffull) == 0;
  if (pow2 && E > 0 && std::fabs(v.l) <= E) return false;  // x may lie in either binade
  const bool down = pow2 && (v.h > 0) != (v.l > 0) && v.l != 0;  // x in the binade below h's
  const double g = p2 * (down ? 0x1p-128 : 0x1p-127);            // 128-bit quantum of x
  const double t = v.l / g;                                       // exact: a power-of-two scaling
  const double k = std::nearbyint(t);
  if (E > 0 && !(std::fabs(t - k) + E / g < 0.5)) return false;
  const double l = k * g;
  const double half = p2 * (down ? 0x1p-54 : 0x1p-53);  // half an ulp of h on l's side
  // |l| == half: a tie in MPFR's value; fine when it is the exact value's own
  // (l unchanged: h is then the even neighbour, by TwoSum, as MPFR's rounding
  // picks), not one made by the 128-bit rounding.
  if (!(std::fabs(l) < half) && !(std::fabs(l) == half && l == v.l)) return false;
  v.l = l;
  return true;
}

// Output of one result group (a quaternion, a vector, a matrix column, a
// scalar): components with their fast error bounds, then certified together.
struct Group {
  static constexpr int cap = 4;
  DD v[cap];
  double err[cap] = {};
  bool exact_zero[cap] = {};  // the component is exactly 0 and so is MPFR's
  bool exact[cap] = {};       // the component is exactly the double v.h, and MPFR's value is too (lo = 0)
  int n = 0;
  void put(Comp c, bool zero_is_exact = true) {
    v[n] = c.v;
    err[n] = c.err;
    exact_zero[n] = zero_is_exact && c.v.h == 0 && c.err == 0;
    ++n;
  }
  // The group's norm from the hi parts (computed once, after the last put;
  // set_exact does not change a hi).
  double cached_norm = -1;
  double norm() {
    if (cached_norm < 0) {
      double ss = 0;
      for (int i = 0; i < n; ++i) ss += v[i].h * v[i].h;
      cached_norm = std::sqrt(ss);
    }
    return cached_norm;
  }
  // Whether MPFR's value of component i may be exactly the double v.h (then
  // its lo is 0): |l| within the fast error plus MPFR's own (compound ops).
  // The caller proves it exact (set_exact) or declines: a lo of 0 must not
  // come out as a tiny number, nor the reverse.
  bool may_be_double(int i, double gnorm) const {
    return !exact_zero[i] && std::fabs(v[i].l) <= (err[i] + mpfr_compound * gnorm) * slack;
  }
  void set_exact(int i) {
    v[i].l = 0;
    err[i] = 0;
    exact[i] = true;
  }
  // compound: MPFR's error is mpfr_compound x the group norm; else the op is
  // one correctly rounded sum at 128 bits (mpfr_sop x |component|, or none
  // when the exact value fits in 128 bits).
  bool certify(bool compound) {
    const double norm = this->norm();
    for (int i = 0; i < n; ++i) {
      if (exact_zero[i] || exact[i]) continue;
      if (err[i] > accept * norm) return false;
      if (!compound && err[i] == 0) {  // exact: MPFR's 128-bit rounding reproduced bit for bit
        if (!round_lo_128(v[i], 0)) return false;
        continue;
      }
      const double E = err[i] + (compound ? mpfr_compound * norm : mpfr_sop * std::fabs(v[i].h));
      if (v[i].h == 0) return false;
      // MPFR's lo may be exactly 0 (its value a double): decline rather than
      // answer a tiny lo (compound ops prove or decline this before).
      if (!compound && std::fabs(v[i].l) <= E * slack) return false;
      if (!certain(v[i], E)) return false;
    }
    return true;
  }
};

struct Builder {
  RefResult& r;
  // Stores a certified group at the result's flat positions idx[0..g.n).
  void store(const Group& g, const int* idx) {
    for (int i = 0; i < g.n; ++i) {
      r.hi[idx[i]] = g.exact_zero[i] ? 0.0 : g.v[i].h;
      r.lo[idx[i]] = g.exact_zero[i] ? 0.0 : g.v[i].l;
    }
  }
};

void init(RefResult& r, int n) {
  r.hi.n = r.lo.n = n;
  r.status = Status::ok;
  r.path = RefPath::fast;
}

constexpr int seq[4] = {0, 1, 2, 3};

// ---- exact algebra ----

bool f_mul(RefResult& out, const Values& in) {
  const double px = in[0], py = in[1], pz = in[2], pw = in[3], qx = in[4], qy = in[5], qz = in[6], qw = in[7];
  // Lane k is component k: (pw qx + px qw + py qz - pz qy, ...), in this order.
  Acc4 a;
  a.prod(v4(pw), v4(qx, qy, qz, qw));
  a.prod(v4(px, -px, px, -px), v4(qw, qz, qy, qx));
  a.prod(v4(py, py, -py, -py), v4(qz, qw, qx, qy));
  a.prod(v4(-pz, pz, pz, -pz), v4(qy, qx, qw, qz));
  Group g;
  for (const Comp& c : a.get()) g.put(c);
  if (!g.certify(false)) return false;
  Builder b{out};
  init(out, 4);
  b.store(g, seq);
  return true;
}

bool f_dot(RefResult& out, const Values& in) {
  Acc a;
  for (int i = 0; i < 4; ++i) a.prod(in[i], in[4 + i]);
  Group g;
  g.put(a.get());
  if (!g.certify(false)) return false;
  Builder b{out};
  init(out, 1);
  b.store(g, seq);
  return true;
}

bool f_conjugate(RefResult& out, const Values& in) {
  RefResult& r = out;
  init(r, 4);
  for (int i = 0; i < 3; ++i) r.hi[i] = -in[i], r.lo[i] = 0.0;
  r.hi[3] = in[3], r.lo[3] = 0.0;
  return true;
}

// |q|^2 (nonnegative terms).
Comp norm2(const double* q) {
  Acc a;
  for (int i = 0; i < 4; ++i) a.prod(q[i], q[i]);
  return a.get();
}

bool f_inverse(RefResult& out, const Values& in) {
  const Comp n = norm2(&in[0]);
  if (n.v.h == 0) return false;  // zero quaternion: undefined
  const double rel = (18 * uu + n.err / n.v.h) * slack;
  const DD inv = div_dd({1.0, 0.0}, n.v);
  Group g;
  for (int i = 0; i < 4; ++i) {
    const DD y = mul_dd_d(inv, i < 3 ? -in[i] : in[i]);
    g.put({y, std::fabs(y.h) * rel});
  }
  // Exactly a double (MPFR: n exact at 128 bits, one division): lo = 0.
  const double gn = g.norm();
  for (int i = 0; i < 4; ++i)
    if (g.may_be_double(i, gn)) {
      Acc r;
      r.prod_checked(g.v[i].h, n.v.h), r.prod_checked(g.v[i].h, n.v.l), r.add(i < 3 ? in[i] : -in[i]);
      if (!(n.err == 0 && fits_128(n.v) && r.exactly_zero())) return false;
      g.set_exact(i);
    }
  if (!g.certify(true)) return false;
  Builder b{out};
  init(out, 4);
  b.store(g, seq);
  return true;
}

bool f_norm(RefResult& out, const Values& in) {
  const Comp n = norm2(&in[0]);
  Group g;
  if (n.v.h == 0) {
    g.put({{0.0, 0.0}, 0.0});
  } else {
    const DD r = sqrt_dd(n.v);
    g.put({r, std::fabs(r.h) * (4 * uu + 0.5 * n.err / n.v.h) * slack});
    if (g.may_be_double(0, g.norm())) {  // sqrt exactly a double?
      Acc e;
      e.prod_checked(r.h, r.h), e.add(-n.v.h), e.add(-n.v.l);
      if (!(n.err == 0 && fits_128(n.v) && e.exactly_zero())) return false;
      g.set_exact(0);
    }
  }
  if (!g.certify(true)) return false;
  Builder b{out};
  init(out, 1);
  b.store(g, seq);
  return true;
}

bool f_normalize(RefResult& out, const Values& in) {
  const Comp n = norm2(&in[0]);
  if (n.v.h == 0) return false;
  const DD inv = div_dd({1.0, 0.0}, sqrt_dd(n.v));
  const double rel = (22 * uu + 0.5 * n.err / n.v.h) * slack;
  Group g;
  for (int i = 0; i < 4; ++i) {
    const DD y = mul_dd_d(inv, in[i]);
    g.put({y, std::fabs(y.h) * rel});
  }
  // Exactly a double: h^2 n == q_i^2 (then sqrt(n) is dyadic of <= 65 bits:
  // MPFR's sqrt and division are exact too).
  const double gn = g.norm();
  for (int i = 0; i < 4; ++i)
    if (g.may_be_double(i, gn)) {
      const DD p = two_prod(g.v[i].h, g.v[i].h);
      Acc e;
      e.prod_checked(p.h, n.v.h), e.prod_checked(p.h, n.v.l), e.prod_checked(p.l, n.v.h), e.prod_checked(p.l, n.v.l);
      e.prod_checked(-in[i], in[i]);
      if (!(n.err == 0 && fits_128(n.v) && e.exactly_zero())) return false;
      g.set_exact(i);
    }
  if (!g.certify(true)) return false;
  Builder b{out};
  init(out, 4);
  b.store(g, seq);
  return true;
}

// ---- rotation matrix and rotate ----

// The numerators N = |q|^2 R(q/|q|) (row-major) and |q|^2, as in
// reference/qc/ref/matrix.hpp rotation_numerators.
struct Numerators {
  Comp N[9];
  Comp n;
};

Numerators numerators(const double* q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const DD xx = two_prod(x, x), yy = two_prod(y, y), zz = two_prod(z, z), ww = two_prod(w, w);
  const DD xy = two_prod(x, y), xz = two_prod(x, z), yz = two_prod(y, z);
  const DD wx = two_prod(w, x), wy = two_prod(w, y), wz = two_prod(w, z);
  // Each sum's terms in lanes, in this order (lane by lane the sums
  // n = xx + yy + zz + ww, N0 = ww + xx - yy - zz, ... of the matrix).
  auto add = [](Acc4& a, DD t0, DD t1, DD t2, DD t3) {
    a.add(v4(t0.h, t1.h, t2.h, t3.h), v4(t0.l, t1.l, t2.l, t3.l));
  };
  auto neg = [](DD a) { return DD{-a.h, -a.l}; };
  const DD zero{};
  Acc4 d;  // n, N0, N4, N8
  add(d, xx, ww, ww, ww);
  add(d, yy, xx, neg(xx), neg(xx));
  add(d, zz, neg(yy), yy, neg(yy));
  add(d, ww, neg(zz), neg(zz), zz);
  Acc4 o1, o2;  // N1, N3, N2, N6 and N5, N7 (halved)
  add(o1, xy, xy, xz, xz);
  add(o1, neg(wz), wz, wy, neg(wy));
  add(o2, yz, yz, zero, zero);
  add(o2, neg(wx), wx, zero, zero);
  auto twice = [](Comp c) {
    c.v.h *= 2, c.v.l *= 2, c.err *= 2;
    return c;
  };
  Numerators r;
  const auto dn = d.get(), e1 = o1.get(), e2 = o2.get();
  r.n = dn[0], r.N[0] = dn[1], r.N[4] = dn[2], r.N[8] = dn[3];
  r.N[1] = twice(e1[0]), r.N[3] = twice(e1[1]), r.N[2] = twice(e1[2]), r.N[6] = twice(e1[3]);
  r.N[5] = twice(e2[0]), r.N[7] = twice(e2[1]);
  return r;
}

// entry = N * (1/n): relative 8u^2 (mul_dd) + 16u^2 (div_dd) + the error of n.
QC_FASTREF_INLINE Comp divide(const Comp& N, DD inv, double rel) {
  const DD y = mul_dd(N.v, inv);
  return {y, std::fabs(y.h) * rel + N.err * std::fabs(inv.h) * slack};
}

bool f_to_matrix(RefResult& out, const Values& in, bool four) {
  const Numerators nm = numerators(&in[0]);
  if (nm.n.v.h == 0) return false;
  const DD inv = div_dd({1.0, 0.0}, nm.n.v);
  const double rel = (24 * uu + nm.n.err / nm.n.v.h) * slack;
  const int w = four ? 4 : 3;
  const bool chain = nm.n.err == 0 && fits_128(nm.n.v);
  Builder b{out};
  init(out, w * w);
  for (int c = 0; c < 3; ++c) {
    Group g;
    int idx[4];
    for (int row = 0; row < 3; ++row) {
      g.put(divide(nm.N[3 * row + c], inv, rel));
      idx[row] = row * w + c;
    }
    // Exactly a double (MPFR: N and n exact at 128 bits, one division)?
    const double gn = g.norm();
    for (int row = 0; row < 3; ++row)
      if (g.may_be_double(row, gn)) {
        const Comp& N = nm.N[3 * row + c];
        Acc e;
        e.prod_checked(g.v[row].h, nm.n.v.h), e.prod_checked(g.v[row].h, nm.n.v.l), e.add(-N.v.h), e.add(-N.v.l);
        if (!(chain && N.err == 0 && fits_128(N.v) && e.exactly_zero())) return false;
        g.set_exact(row);
      }
    if (four) g.put({{0.0, 0.0}, 0.0}), idx[3] = 12 + c;
    if (!g.certify(true)) return false;
    b.store(g, idx);
  }
  if (four) {
    for (int row = 0; row < 3; ++row) b.r.hi[row * 4 + 3] = b.r.lo[row * 4 + 3] = 0.0;
    b.r.hi[15] = 1.0, b.r.lo[15] = 0.0;
  }
  return true;
}

// rotate(q, v) = ((w^2 - u.u) v + 2 (u.v) u + 2 w (u x v)) / |q|^2, the
// reference's formula (reference/qc/ref/rotate.hpp). MPFR rounds a = w^2 -
// u.u, b = u.v and c = u x v to 128 bits before the final sum; a component
// whose exact numerator is 0 is MPFR's exact 0 only when those that enter it
// are exact at 128 bits (else it declines).
bool f_rotate(RefResult& out, const double* q, const double* v) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double uq[3] = {x, y, z};
  // Lanes (a = w^2 - u.u, |q|^2, u.v, (u x v)_0) and ((u x v)_1, (u x v)_2),
  // each sum's products in this order (a zero product adds nothing).
  Acc4 p, pc;
  p.prod(v4(w, x, x, y), v4(w, x, v[0], v[2]));
  p.prod(v4(-x, y, y, -z), v4(x, y, v[1], v[1]));
  p.prod(v4(-y, z, z, 0), v4(y, z, v[2], 0));
  p.prod(v4(-z, w, 0, 0), v4(z, w, 0, 0));
  pc.prod(v4(z, x, 0, 0), v4(v[0], v[1], 0, 0));
  pc.prod(v4(-x, -y, 0, 0), v4(v[2], v[0], 0, 0));
  const auto pl = p.get(), pcl = pc.get();
  const Comp a = pl[0], n = pl[1];
  Comp b = pl[2];
  b.v.h *= 2, b.v.l *= 2, b.err *= 2;
  Comp c[3] = {pl[3], pcl[0], pcl[1]};
  if (n.v.h == 0) return false;
  const double w2 = 2 * w;
  const DD inv = div_dd({1.0, 0.0}, n.v);
  const double rel = (24 * uu + n.err / n.v.h) * slack;
  auto exact128 = [](const Comp& k) { return k.err == 0 && fits_128(k.v); };
  bool chain[3] = {};
  Group g;
  for (int i = 0; i < 3; ++i) {
    const DD t0 = mul_dd_d(a.v, v[i]), t1 = mul_dd_d(b.v, uq[i]), t2 = mul_dd_d(c[i].v, w2);
    Acc s;
    s.add(t0), s.add(t1), s.add(t2);
    Comp N = s.get();
    auto rounding = [](DD x, double y, DD t) { return x.l == 0 || pow2_or_zero(y) ? 0.0 : std::fabs(t.h); };
    N.err += (2 * uu * slack) * (rounding(a.v, v[i], t0) + rounding(b.v, uq[i], t1) + rounding(c[i].v, w2, t2)) +
             (a.err * std::fabs(v[i]) + b.err * std::fabs(uq[i]) + c[i].err * std::fabs(w2)) * slack;
    const bool mpfr_exact = (v[i] == 0 || exact128(a)) && (uq[i] == 0 || exact128(b)) && (w == 0 || exact128(c[i]));
    g.put(divide(N, inv, rel), mpfr_exact);
    chain[i] = mpfr_exact && exact128(n);
  }
  // Exactly a double? Only when MPFR's a, b, c, its numerator and n are
  // exact at 128 bits and h n == the exact numerator; else decline.
  const double gn = g.norm();
  for (int i = 0; i < 3; ++i)
    if (g.may_be_double(i, gn)) {
      if (!chain[i]) return false;
      Acc x;
      x.prod_checked(a.v.h, v[i]), x.prod_checked(a.v.l, v[i]), x.prod_checked(b.v.h, uq[i]), x.prod_checked(b.v.l, uq[i]);
      x.prod_checked(c[i].v.h, w2), x.prod_checked(c[i].v.l, w2);
      const Comp NX = x.get();
      if (x.lossy || NX.err != 0 || !fits_128(NX.v)) return false;
      Acc e;
      e.prod_checked(g.v[i].h, n.v.h), e.prod_checked(g.v[i].h, n.v.l), e.add(-NX.v.h), e.add(-NX.v.l);
      if (!e.exactly_zero()) return false;
      g.set_exact(i);
    }
  if (!g.certify(true)) return false;
  Builder bl{out};
  init(out, 3);
  bl.store(g, seq);
  return true;
}

// ---- nlerp ----

// normalize((1 - t) q0 + t' q1), t' = -t when dot(q0, q1) < 0
// (reference/qc/ref/interpolate.hpp). 1 - t is exact at 128 bits for |t| in
// [2^-70, 2^60], so MPFR's blend components are correctly rounded sums.
bool f_nlerp(RefResult& out, const Values& in) {
  const double t = in[8];
  const double at = std::fabs(t);
  if (!(t == 0 || (at >= 0x1p-70 && at <= 0x1p60))) return false;
  const double* q0 = &in[0];
  const double* q1 = &in[4];
  Acc ad;
  for (int i = 0; i < 4; ++i) ad.prod(q0[i], q1[i]);
  const Comp d = ad.get();
  bool flip = false;
  if (!(d.v.h == 0 && d.err == 0)) {
    if (!(std::fabs(d.v.h) * (1 - 0x1p-50) > d.err)) return false;  // sign too close to call
    flip = d.v.h < 0;
  }
  const double tt = flip ? -t : t;
  const DD om = two_sum(1.0, -t);  // 1 - t, exact
  Comp s[4];
  Acc4 blend;  // lane i: (1 - t) q0_i + t' q1_i as om.h q0_i + om.l q0_i + t' q1_i
  const V4 a0 = v4(q0[0], q0[1], q0[2], q0[3]);
  blend.prod(v4(om.h), a0);
  blend.prod(v4(om.l), a0);
  blend.prod(v4(tt), v4(q1[0], q1[1], q1[2], q1[3]));
  const auto blended = blend.get();
  Acc an;
  double nerr = 0;
  for (int i = 0; i < 4; ++i) {
    s[i] = blended[static_cast<std::size_t>(i)];
    const DD sq = mul_dd(s[i].v, s[i].v);
    an.add(sq);
    nerr += std::fabs(sq.h) * 8 * uu * slack + (2 * std::fabs(s[i].v.h) + s[i].err) * s[i].err * slack;
  }
  Comp n = an.get();
  n.err += nerr;
  if (n.v.h == 0) return false;  // zero blend: undefined (or beyond the fast path)
  const double reln = n.err / n.v.h;
  if (!(reln < 0x1p-90)) return false;
  const DD inv = div_dd({1.0, 0.0}, sqrt_dd(n.v));
  const double rel = (28 * uu + 0.5 * reln) * slack;
  Group g;
  for (int i = 0; i < 4; ++i) {
    const DD y = mul_dd(s[i].v, inv);
    g.put({y, std::fabs(y.h) * rel + s[i].err * std::fabs(inv.h) * slack});
  }
  // Exactly a double: MPFR's blend s (one rounding each) and |s|^2 exact at
  // 128 bits, and h^2 |s|^2 == s_i^2 (sqrt and division then exact as well).
  const double gn = g.norm();
  bool any = false;
  for (int i = 0; i < 4; ++i) any = any || g.may_be_double(i, gn);
  if (any) {
    for (int j = 0; j < 4; ++j)
      if (s[j].err != 0 || !fits_128(s[j].v)) return false;
    Acc nx;
    for (int j = 0; j < 4; ++j)
      nx.prod_checked(s[j].v.h, s[j].v.h), nx.prod_checked(2 * s[j].v.h, s[j].v.l), nx.prod_checked(s[j].v.l, s[j].v.l);
    const Comp N2 = nx.get();
    if (nx.lossy || N2.err != 0 || !fits_128(N2.v)) return false;
    for (int i = 0; i < 4; ++i)
      if (g.may_be_double(i, gn)) {
        const DD p = two_prod(g.v[i].h, g.v[i].h);
        Acc e;
        e.prod_checked(p.h, N2.v.h), e.prod_checked(p.h, N2.v.l), e.prod_checked(p.l, N2.v.h), e.prod_checked(p.l, N2.v.l);
        e.prod_checked(-s[i].v.h, s[i].v.h), e.prod_checked(-2 * s[i].v.h, s[i].v.l), e.prod_checked(-s[i].v.l, s[i].v.l);
        if (!e.exactly_zero()) return false;
        g.set_exact(i);
      }
  }
  if (!g.certify(true)) return false;
  Builder b{out};
  init(out, 4);
  b.store(g, seq);
  return true;
}

}  // namespace

std::array<AccLane, 4> acc4_probe(std::span<const std::array<double, 8>> rows, bool prod) {
  Acc4 a;
  for (const auto& r : rows) {
    const V4 x = v4(r[0], r[1], r[2], r[3]), y = v4(r[4], r[5], r[6], r[7]);
    prod ? a.prod(x, y) : a.add(x, y);
  }
  std::array<AccLane, 4> out;
  const auto lanes = a.get();
  for (std::size_t i = 0; i < 4; ++i) out[i] = {lanes[i].v.h, lanes[i].v.l, lanes[i].err};
  return out;
}

bool evaluate(const Call& call, RefResult& out) {
  const Values& in = call.in;
  const int n = input_width(spec(call.op));
  if (call.op == Op::conjugate) {
    for (int i = 0; i < 4; ++i)
      if (!std::isfinite(in[i])) return false;
    return f_conjugate(out, in);
  }
  if (!in_range(in, n)) return false;
  switch (call.op) {
    case Op::mul: return f_mul(out, in);
    case Op::dot: return f_dot(out, in);
    case Op::inverse: return f_inverse(out, in);
    case Op::norm: return f_norm(out, in);
    case Op::normalize: return f_normalize(out, in);
    case Op::rotate: return f_rotate(out, &in[0], &in[4]);
    case Op::to_matrix: return f_to_matrix(out, in, false);
    case Op::to_matrix4: return f_to_matrix(out, in, true);
    case Op::nlerp: return f_nlerp(out, in);
    case Op::forward:
    case Op::up:
    case Op::right: {
      double e[3] = {0, 0, 0};
      e[call.op == Op::forward ? 2 : call.op == Op::up ? 1 : 0] = 1;
      return f_rotate(out, &in[0], e);
    }
    default: return false;
  }
}

#endif  // QC_FASTREF_BODY
