// The two error bounds of src/ that are validated rather than proven -- slerp's
// (transcendental: detail::slerp_err_eps) and from_matrix's (a converged power
// iteration: detail::from_matrix_err_eps) -- against the MPFR reference: over
// every applicable input class, float and double, the fast wide result's
// actual error per component is at most half its bound (a factor 2 to spare).
// Negative control: the same comparison with the bound shrunk 2^14 times
// reports violations, so the check can fail. Prints the worst ratio per op.
// Also qc<double> slerp's double-double kernel (detail::slerp_dd4, qc/
// simd_interpolate.hpp), whose bound is derived rather than validated: its
// error against MPFR within half the bound over the same classes, and every
// component it decides equal to the reference's correct rounding.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "harness/generators.hpp"
#include "harness/reference.hpp"
#include "qc/qc.hpp"

using namespace qc::harness;

namespace {

constexpr InputClass all_classes[] = {
    InputClass::uniform,       InputClass::near_identity, InputClass::near_half_turn, InputClass::half_turn,
    InputClass::branch_tie,    InputClass::near_parallel, InputClass::near_antipodal, InputClass::antipodal,
    InputClass::t_edges,       InputClass::drifted,       InputClass::non_orthonormal};

template <class T>
qc::Quat<T> quat_at(const Values& v, int i) {
  return {T(v[i]), T(v[i + 1]), T(v[i + 2]), T(v[i + 3])};
}

// Worst |r_i - X_i| / err_i over the inputs of op (slerp or from_matrix).
template <class T>
long double worst_ratio(Op op, long double shrink, int per_class) {
  using W = qc::detail::wide_t<T>;
  const Precision p = std::is_same_v<T, float> ? Precision::f32 : Precision::f64;
  long double worst = 0;
  for (InputClass c : all_classes) {
    if (!applies(op, c)) continue;
    Rng rng(0x5eedULL + unsigned(c));
    for (int i = 0; i < per_class; ++i) {
      const Call call = generate(op, c, p, rng);
      std::array<W, 4> r{}, err{};
      if (op == Op::slerp) {
        qc::detail::slerp_wide(quat_at<T>(call.in, 0), quat_at<T>(call.in, 4), T(call.in[8]), r, err);
      } else {
        std::array<std::array<W, 3>, 3> m;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) m[a][b] = W(T(call.in[a * 3 + b]));
        const auto q = qc::detail::from_matrix_w(m);
        r = {q.x, q.y, q.z, q.w};
        const W e = W(qc::detail::from_matrix_err_eps) * std::numeric_limits<W>::epsilon();
        err = {e, e, e, e};
      }
      const RefResult x = reference(call);
      if (x.status != Status::ok) continue;
      // from_matrix's reference has w >= 0; the wide result either sign.
      long double d = 0;
      for (int k = 0; k < 4; ++k) d += (long double)r[k] * x.hi[k];
      const long double s = (op == Op::from_matrix && d < 0) ? -1 : 1;
      for (int k = 0; k < 4; ++k) {
        const long double diff = std::abs(s * (long double)r[k] - (long double)x.hi[k] - (long double)x.lo[k]);
        const long double bound = (long double)err[k] * shrink;
        if (diff == 0) continue;
        worst = std::max(worst, bound > 0 ? diff / bound : INFINITY);
      }
    }
  }
  return worst;
}

TEST(CertifiedBounds, SlerpAndFromMatrixHoldWithMargin) {
  for (Op op : {Op::slerp, Op::from_matrix}) {
    const long double wf = worst_ratio<float>(op, 1, 4000), wd = worst_ratio<double>(op, 1, 4000);
    std::printf("%s: worst error / bound  float %.3Lg  double %.3Lg\n", op == Op::slerp ? "slerp" : "from_matrix", wf, wd);
    EXPECT_LE(wf, 0.5L);
    EXPECT_LE(wd, 0.5L);
  }
}

TEST(CertifiedBounds, NegativeControlShrunkBoundIsViolated) {
  for (Op op : {Op::slerp, Op::from_matrix}) {
    EXPECT_GT(worst_ratio<double>(op, 0x1p-14L, 500), 1.0L);
  }
}

// slerp_dd4 against the reference over every slerp input class: the worst
// |hi + lo - X_i| / (err_i shrink); the decided and declined counts; and
// `bad`, the components slerp_dd decides to anything but X_i correctly
// rounded (`edit` alters its results: negative control).
struct SlerpDdCount {
  long double worst = 0;
  long decided = 0, declined = 0, uniform_decided = 0, uniform = 0, bad = 0;
  std::string breakdown;  // "class:declined " where any were, and the hard families' decided counts
  std::array<long, 8> hard_decided{};  // per family of slerp_hard_call
};
// One call (skipped where the reference has no exact result).
void slerp_dd_one(const Call& call, long double shrink, const std::function<void(qc::Quat<double>&)>& edit,
                  SlerpDdCount& c) {
  const auto q0 = quat_at<double>(call.in, 0), q1 = quat_at<double>(call.in, 4);
  const double t = call.in[8];
  const RefResult x = reference(call);
  if (x.status != Status::ok) return;
  const qc::Quat<double> b = qc::detail::dot_sign(q0, q1) < 0 ? qc::Quat<double>{-q1.x, -q1.y, -q1.z, -q1.w} : q1;
  qc::detail::SlerpDD r;
  const bool in = qc::detail::slerp_dd4(q0, b, t, r);
  qc::Quat<double> out;
  const bool decided = qc::detail::slerp_dd(q0, b, t, out);
  EXPECT_TRUE(in || !decided);
  if (!decided) {
    ++c.declined;
  } else {
    ++c.decided;
    if (edit) edit(out);
    const double got[4] = {out.x, out.y, out.z, out.w};
    for (int k = 0; k < 4; ++k) {
      // got[k] is X's correct rounding iff neither neighbour is nearer.
      const auto dist = [&](double v) { return std::abs(((long double)x.hi[k] - (long double)v) + (long double)x.lo[k]); };
      const long double d = dist(got[k]);
      c.bad += d > dist(std::nextafter(got[k], INFINITY)) || d > dist(std::nextafter(got[k], -INFINITY));
    }
  }
  if (!in) return;
  for (int k = 0; k < 4; ++k) {
    const long double diff =
        std::abs(((long double)r.hi[k] - (long double)x.hi[k]) + ((long double)r.lo[k] - (long double)x.lo[k]));
    if (diff != 0) c.worst = std::max(c.worst, diff / ((long double)r.err[k] * shrink));
  }
}

// The hard cases the classes reach rarely, by family (i % 8): 0 q1 a few
// ulps from q0 (ang ~ 2^-52); 1 nearly perpendicular pairs (ang next to
// pi/2, where sincos_dd4 declines within 2^-60); 2 a component zero in both
// inputs, of either sign (exact, decided); 3 components near 2^-800
// (decided); 4 q0 scaled by 2^440; 5 q1 scaled by 2^-449 (|q1|^2 inside the
// range) or 2^-452 (outside); 6 |q| ~
// 2^-300 with one component near 2^-1040 (declined: the quotient's FMA
// remainder is not exact there; an independent review found misroundings
// up to 8e5 times err before the kernel checked it); 7 random pairs. t
// (i / 8 % 11) at 0, -0, 1 and next to them, tiny, outside [0, 1], and with
// 1 - t inexact (the classes' t are multiples of 2^-53, so 1 - t is exact
// there; 0.1 + 0.3 u is not).
constexpr int hard_families = 8;
Call slerp_hard_call(Rng& rng, int i) {
  const auto unit = [&] {
    double v[4], n = 0;
    for (double& e : v) e = rng.normal(), n += e * e;
    n = std::sqrt(n);
    return qc::Quat<double>{v[0] / n, v[1] / n, v[2] / n, v[3] / n};
  };
  const auto scaled = [](const qc::Quat<double>& q, int e) {
    return qc::Quat<double>{std::ldexp(q.x, e), std::ldexp(q.y, e), std::ldexp(q.z, e), std::ldexp(q.w, e)};
  };
  qc::Quat<double> q0 = unit(), q1 = unit();
  switch (i % hard_families) {
    case 0: q1 = {std::nextafter(q0.x, 2.0), q0.y, q0.z, std::nextafter(q0.w, -2.0)}; break;
    case 1: q1 = {-q0.y, q0.x, -q0.w, std::nextafter(q0.z, rng.uniform() < 0.5 ? 2.0 : -2.0)}; break;
    case 2: q0.x = i % 32 == 2 ? -0.0 : 0.0, q1.x = i % 16 == 2 ? -0.0 : 0.0; break;
    case 3: q0.x = 0x1p-800 * (1 + rng.uniform()), q1.x = -0x1p-800 * (1 + rng.uniform()); break;
    case 4: q0 = scaled(q0, 440); break;
    case 5: q1 = scaled(q1, i % 16 == 5 ? -452 : -449); break;
    case 6:
      q0 = scaled(q0, -300), q1 = scaled(q1, -300);
      q0.x = 0x1p-1040 * (1 + rng.uniform()), q1.x = -0x1p-1040 * (1 + rng.uniform());
      break;
    default: break;
  }
  const double ts[] = {rng.uniform(), 0.1 + 0.3 * rng.uniform(), 0.0, 1.0, 0x1p-1074, 0x1p-600, 1 - 0x1p-53, 0.5,
                       -0x1p-60, 1 + 0x1p-52, -0.0};
  Call call{Op::slerp, {}, {}};
  for (double v : {q0.x, q0.y, q0.z, q0.w, q1.x, q1.y, q1.z, q1.w, ts[i / hard_families % 11]}) call.in.push(v);
  return call;
}

// slerp_dd4 over every slerp input class and the hard cases.
SlerpDdCount slerp_dd_check(long double shrink, int per_class, const std::function<void(qc::Quat<double>&)>& edit = {}) {
  SlerpDdCount c;
  for (InputClass cls : all_classes) {
    if (!applies(Op::slerp, cls)) continue;
    Rng rng(0xd0d0ULL + unsigned(cls));
    const long declined_before = c.declined, decided_before = c.decided;
    for (int i = 0; i < per_class; ++i) slerp_dd_one(generate(Op::slerp, cls, Precision::f64, rng), shrink, edit, c);
    if (cls == InputClass::uniform) c.uniform = per_class, c.uniform_decided = c.decided - decided_before;
    if (c.declined > declined_before)
      c.breakdown += std::string(class_name(cls)) + ":" + std::to_string(c.declined - declined_before) + " ";
  }
  Rng rng(0x4a5dULL);
  const long declined_before = c.declined;
  for (int i = 0; i < per_class; ++i) {
    const long before = c.decided;
    slerp_dd_one(slerp_hard_call(rng, i), shrink, edit, c);
    c.hard_decided[std::size_t(i % hard_families)] += c.decided - before;
  }
  c.breakdown += "hard:" + std::to_string(c.declined - declined_before) + " (decided by family:";
  for (long n : c.hard_decided) c.breakdown += " " + std::to_string(n);
  c.breakdown += ")";
  return c;
}

TEST(CertifiedBounds, SlerpDdKernelHoldsWithMarginAndRoundsCorrectly) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: no slerp kernel";
  const SlerpDdCount c = slerp_dd_check(1, 20000);
  std::printf("slerp_dd4: worst error / bound %.3Lg; decided %ld, declined %ld (%s; uniform decided: %ld of %ld)\n",
              c.worst, c.decided, c.declined, c.breakdown.c_str(), c.uniform_decided, c.uniform);
  EXPECT_LE(c.worst, 0.5L);
  EXPECT_EQ(c.bad, 0);
  EXPECT_GT(c.decided, 100000);
  EXPECT_GE(c.uniform_decided, c.uniform - 4);  // all but ~2^-17 of ordinary inputs
  EXPECT_GT(c.declined, 20000);                 // ang = 0 (antipodal), t outside [0, 1] or -0
  // Each hard family reaches the kernel's rounding, but those it must decline.
  const long per_family = 20000 / hard_families;
  for (int f : {0, 1, 4, 7}) EXPECT_GT(c.hard_decided[std::size_t(f)], per_family / 2) << "family " << f;
  EXPECT_GT(c.hard_decided[3], per_family / 4);  // |r_x| ~ 2^-800: decided
  EXPECT_GT(c.hard_decided[5], per_family / 4);  // the half inside the range
  EXPECT_GT(c.hard_decided[2], per_family / 2);  // zero in both inputs: exact zeros
  EXPECT_EQ(c.hard_decided[6], 0);               // inputs below 2^-960 are declined
}

TEST(CertifiedBounds, SlerpDdNegativeControls) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: no slerp kernel";
  EXPECT_GT(slerp_dd_check(0x1p-14L, 500).worst, 1.0L);
  int n = 0;  // one result in 1000 one ulp off in y
  EXPECT_GE(slerp_dd_check(1, 500, [&n](qc::Quat<double>& q) {
              if (++n % 1000 == 0) q.y = std::nextafter(q.y, INFINITY);
            }).bad,
            2);
}

}  // namespace
