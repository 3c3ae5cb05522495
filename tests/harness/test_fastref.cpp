// Validation of the fast double-double reference path (harness/fastref.hpp)
// against the MPFR reference. For every op the fast path handles, over
// >= 100k inputs per op (every applicable input class of harness::generate,
// float and double, plus edge inputs: exact values, ties, tiny/huge scales,
// half turns, near-cancellation, near-orthogonal nlerp pairs, t edges):
// whenever the fast path returns a result,
//   * its status is ok and so is MPFR's (128 bits, reference_mpfr_only);
//   * hi equals MPFR's hi bit for bit (what the fast path certifies);
//   * hi + lo is within 2^-100 of MPFR's hi + lo, relative to the norm of
//     the result group (quaternion, vector, scalar, matrix column), and exact
//     zeros are exact; and within 2^-100 of the 256-bit MPFR value (truth);
//   * harness::measure of the qc subject's result gives the same ulps (to
//     1e-9), status and finding with the fast path as with MPFR forced.
// A negative control shows the comparison flags a 2^-90 perturbation.
// Prints, per op, the inputs checked, the fraction that fell back to MPFR and
// the worst disagreement (log2 of the relative difference).
#include <gtest/gtest.h>
#include <mpfr.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "harness/check.hpp"
#include "harness/fastref.hpp"
#include "harness/generators.hpp"
#include "harness/reference.hpp"
#include "harness/subject.hpp"

using namespace qc::harness;

namespace {

// Result groups of an op's result: {first, count} (matrices per column).
std::vector<std::vector<int>> groups(Op op) {
  const Kind k = spec(op).result;
  std::vector<std::vector<int>> g;
  if (k == Kind::mat3 || k == Kind::mat4) {
    const int n = k == Kind::mat3 ? 3 : 4;
    for (int c = 0; c < n; ++c) {
      std::vector<int> col;
      for (int r = 0; r < n; ++r) col.push_back(r * n + c);
      g.push_back(col);
    }
  } else {
    std::vector<int> all;
    for (int i = 0; i < width(k); ++i) all.push_back(i);
    g.push_back(all);
  }
  return g;
}

double group_norm(const RefResult& m, const std::vector<int>& g) {
  double s = 0;
  for (int i : g) s += m.hi[i] * m.hi[i];
  return std::sqrt(s);
}

struct Verdict {
  bool ok = true;
  double worst = 0;  // max relative (to the group norm) difference
  std::string why;
};

// The checker: fast result f against MPFR result m.
Verdict compare(Op op, const RefResult& f, const RefResult& m) {
  Verdict v;
  if (f.status != Status::ok || m.status != Status::ok) {
    v.ok = false;
    v.why = std::string("status fast=") + std::string(status_name(f.status)) + " mpfr=" + std::string(status_name(m.status));
    return v;
  }
  if (f.hi.n != m.hi.n) return {false, 0, "width"};
  for (const auto& g : groups(op)) {
    const double n = group_norm(m, g);
    for (int i : g) {
      if (m.hi[i] == 0 && m.lo[i] == 0) {
        if (f.hi[i] != 0 || f.lo[i] != 0) v.ok = false, v.why = "nonzero where MPFR is exactly 0 at " + std::to_string(i);
        continue;
      }
      const double d = std::fabs((f.hi[i] - m.hi[i]) + (f.lo[i] - m.lo[i]));
      const double rel = n > 0 ? d / n : INFINITY;
      v.worst = std::max(v.worst, rel);
      if (!(rel <= 0x1p-100)) v.ok = false, v.why = "component " + std::to_string(i) + " off by 2^" + std::to_string(std::log2(rel));
    }
  }
  return v;
}

// |f - truth| relative to the group norm, truth at 256 bits.
double truth_error(const Call& c, const RefResult& f) {
  static thread_local std::array<mpfr_t, 16> out;
  static thread_local bool init = [] {
    for (auto& x : out) mpfr_init2(x, 400);
    return true;
  }();
  (void)init;
  std::array<mpfr_ptr, 16> ptr{};
  for (std::size_t i = 0; i < 16; ++i) ptr[i] = out[i];
  if (reference_mpfr(c, 256, ptr.data()) != Status::ok) return INFINITY;
  double worst = 0;
  mpfr_t d;
  mpfr_init2(d, 400);
  for (const auto& g : groups(c.op)) {
    double s = 0;
    for (int i : g) {
      const double t = mpfr_get_d(out[static_cast<std::size_t>(i)], MPFR_RNDN);
      s += t * t;
    }
    const double n = std::sqrt(s);
    for (int i : g) {
      mpfr_sub_d(d, out[static_cast<std::size_t>(i)], f.hi[i], MPFR_RNDN);
      mpfr_sub_d(d, d, f.lo[i], MPFR_RNDN);
      const double e = std::fabs(mpfr_get_d(d, MPFR_RNDN));
      if (n == 0) {
        if (e != 0) worst = INFINITY;
      } else {
        worst = std::max(worst, e / n);
      }
    }
  }
  mpfr_clear(d);
  return worst;
}

Call make(Op op, std::vector<double> v) {
  Call c{op, {}, {}};
  for (double x : v) c.in.push(x);
  return c;
}

// Edge inputs for op (exact values, ties, scales, half turns, cancellation).
std::vector<Call> edge_calls(Op op, Rng& r) {
  const double h = 0.5, s = 0x1.6a09e667f3bcdp-1, sf = static_cast<float>(s);
  const std::vector<std::array<double, 4>> qs = {
      {0, 0, 0, 1}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, -1}, {h, h, h, h}, {-h, h, -h, h},
      {s, 0, 0, s}, {0, s, 0, s}, {0, 0, s, -s}, {sf, 0, 0, sf}, {0, sf, sf, 0}, {s, s, 0, 0},
      {0, 0, 2, 0}, {0, 0, 3, 0}, {1, 1, 0, 0}, {1, 2, 3, 4}, {-3, 1, 2, -1},
      {1 + 0x1p-26, 0, 0, 1 + 0x1p-27}, {0, 0, 0, 1 + 0x1p-52}, {1 + 0x1p-26, 1 + 0x1p-27, 1, 1},
      {0x1p-190, 0, 0, 0x1p-190}, {0x1p190, 0x1p189, 0, 0}, {0x1p-199, 0x1p199, 0, 0},
      {0x1p-250, 0, 0, 1}, {0x1p250, 0, 0, 1}, {1e-30, 0, 0, 1}, {0, 1e-30, 0, -1}, {0x1p-60, 0, 0, 1},
      {0.6, 0.8, 0, 0}, {0.36, 0.48, 0.64, 0.48}, {0x1.fffffep-1, 0x1p-12, 0, 0}, {0, 0, 0, 0},
  };
  auto rq = [&r] {  // small integers over a power of two: exact zeros, ties
    std::array<double, 4> q{};
    const double sc = std::ldexp(1.0, static_cast<int>(r.next() % 9) - 4);
    for (auto& x : q) x = static_cast<double>(static_cast<int>(r.next() % 7) - 3) * sc;
    return q;
  };
  std::vector<Call> out;
  auto q4 = [](std::vector<double>& v, const std::array<double, 4>& q) { v.insert(v.end(), q.begin(), q.end()); };
  const auto& sp = spec(op);
  auto one_quat = [&](const std::array<double, 4>& q) {
    std::vector<double> v;
    q4(v, q);
    if (op == Op::rotate) {
      for (const std::array<double, 3>& w : std::vector<std::array<double, 3>>{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 2, 3}, {0x1p-100, 1, 0}, {3e20, -1e-20, 7}}) {
        std::vector<double> x = v;
        x.insert(x.end(), w.begin(), w.end());
        out.push_back(make(op, x));
      }
      return;
    }
    out.push_back(make(op, v));
  };
  if (sp.nargs == 1 || op == Op::rotate) {
    for (const auto& q : qs) one_quat(q);
    for (int k = 0; k < 400; ++k) one_quat(rq());
  } else if (op == Op::mul || op == Op::dot) {
    for (const auto& p : qs)
      for (const auto& q : qs) {
        std::vector<double> v;
        q4(v, p), q4(v, q);
        out.push_back(make(op, v));
      }
    for (int k = 0; k < 400; ++k) {
      std::vector<double> v;
      q4(v, rq()), q4(v, rq());
      out.push_back(make(op, v));
    }
    // near-cancellation: p . q ~ 0 (dot, and mul's w)
    for (int k = 0; k < 200; ++k) {
      const double a = r.uniform(-1, 1), b = r.uniform(-1, 1), e = std::ldexp(r.uniform(-1, 1), -static_cast<int>(r.next() % 100));
      std::vector<double> v{a, b, 0.25, 0.5, b, -a + e, 1, -0.5};
      out.push_back(make(op, v));
    }
  } else if (op == Op::nlerp) {
    const std::vector<double> ts = {0, 1, 0.5, 0x1p-24, 1 - 0x1p-24, 0x1p-53, 1 - 0x1p-53, 0x1p-149, 0x1p-70, 0x1p-71, -0.25, 1.5, 2, 0x1p59, 0x1p61, -3};
    for (const auto& p : qs)
      for (const auto& q : {qs[0], qs[1], qs[5], qs[7], qs[17], qs[30]})
        for (double t : ts) {
          std::vector<double> v;
          q4(v, p), q4(v, q);
          v.push_back(t);
          out.push_back(make(op, v));
        }
    // nearly orthogonal pairs: the shorter-arc sign is close to call
    for (int k = 0; k < 400; ++k) {
      const double e = (r.next() & 1 ? 1 : -1) * std::ldexp(1.0, -static_cast<int>(r.next() % 120));
      std::vector<double> v{0.5, 0.5, 0.5, 0.5, 0.5, -0.5, 0.5 + e, -0.5, r.uniform()};
      out.push_back(make(op, v));
    }
    for (int k = 0; k < 400; ++k) {  // antipodal-ish with exact integers
      std::vector<double> v;
      const auto p = rq(), q = rq();
      q4(v, p), q4(v, q);
      v.push_back(ts[r.next() % ts.size()]);
      out.push_back(make(op, v));
    }
  }
  return out;
}

struct Tally {
  std::uint64_t checked = 0, fast = 0, hi_mismatch = 0, kernel_mismatch = 0, lo_not_zero = 0, lo_differs = 0;
  double worst_mpfr = 0, worst_truth = 0, worst_metric = 0;
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> per_class;  // class -> (inputs, fell back)
};

const Subject& subject_for(Precision p) {
  const Subject* s = find_subject(p == Precision::f32 ? "qc<float>" : "qc<double>");
  EXPECT_NE(s, nullptr);
  return *s;
}

void check_one(const Call& c, Precision p, const std::string& cls, Tally& t, bool truth) {
  ++t.checked;
  auto& pc = t.per_class[cls];
  ++pc.first;
  const auto f = fast_reference(c);
  if (!f) {
    ++pc.second;
    if (fast_reference(c, FastKernel::dekker)) ++t.kernel_mismatch;  // the two kernels decline alike too
    return;
  }
  ++t.fast;
  EXPECT_EQ(f->path, RefPath::fast);
  {  // the Dekker kernel gives the same bits as the hardware-fma one
    const auto d = fast_reference(c, FastKernel::dekker);
    bool same = d.has_value();
    for (int i = 0; same && i < f->hi.n; ++i)
      same = std::bit_cast<std::uint64_t>(d->hi[i]) == std::bit_cast<std::uint64_t>(f->hi[i]) &&
             std::bit_cast<std::uint64_t>(d->lo[i]) == std::bit_cast<std::uint64_t>(f->lo[i]);
    if (!same) ++t.kernel_mismatch;
  }
  const RefResult m = reference_mpfr_only(c);
  const Verdict v = compare(c.op, *f, m);
  EXPECT_TRUE(v.ok) << spec(c.op).name << " " << cls << ": " << v.why << " inputs " << describe_inputs(c);
  t.worst_mpfr = std::max(t.worst_mpfr, v.worst);
  for (int i = 0; i < m.hi.n; ++i) {
    if (m.status == Status::ok && f->hi[i] != m.hi[i]) ++t.hi_mismatch;
    // MPFR's value exactly a double (lo == 0): the fast path knows it too
    // (else a metric of an exact answer would read tiny instead of 0).
    if (m.status == Status::ok && m.lo[i] == 0 && f->lo[i] != 0) {
      ++t.lo_not_zero;
      ADD_FAILURE() << spec(c.op).name << " " << cls << ": MPFR lo 0, fast lo " << f->lo[i] << " at " << i << " inputs " << describe_inputs(c);
    }
    if (m.status == Status::ok && std::bit_cast<std::uint64_t>(m.lo[i]) != std::bit_cast<std::uint64_t>(f->lo[i]) &&
        !(m.lo[i] == 0 && f->lo[i] == 0))
      ++t.lo_differs;
  }
  if (truth) {
    const double te = truth_error(c, *f);
    EXPECT_LE(te, 0x1p-100) << spec(c.op).name << " " << cls << " vs 256-bit truth, inputs " << describe_inputs(c);
    t.worst_truth = std::max(t.worst_truth, te);
  }
  // The metric of qc's answer is the same from either path.
  const Subject& s = subject_for(p);
  const Entry* e = s.find(spec(c.op).name);
  if (!e) return;
  Call cp = c;  // the subject sees inputs of its precision
  if (p == Precision::f32)
    for (int i = 0; i < cp.in.n; ++i)
      if (cp.in[i] != static_cast<double>(static_cast<float>(cp.in[i]))) return;
  const Values got = e->fn(cp);
  set_reference_mode(RefMode::automatic);
  const Measurement a = measure(cp, got, p, s.gating);
  set_reference_mode(RefMode::mpfr);
  const Measurement b = measure(cp, got, p, s.gating);
  set_reference_mode(RefMode::automatic);
  EXPECT_EQ(a.exact.path, RefPath::fast);
  EXPECT_EQ(b.exact.path, RefPath::mpfr);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.finding, b.finding) << describe_inputs(c);
  const double dm = (std::isinf(a.ulps) && a.ulps == b.ulps) ? 0.0 : std::fabs(a.ulps - b.ulps);
  EXPECT_LE(dm, 1e-9) << spec(c.op).name << " " << cls << " ulps " << a.ulps << " vs " << b.ulps << " inputs " << describe_inputs(c);
  t.worst_metric = std::max(t.worst_metric, dm);
}

double lg(double x) { return x > 0 ? std::log2(x) : -INFINITY; }

class FastRef : public ::testing::TestWithParam<Op> {};

TEST_P(FastRef, AgreesWithMpfr) {
  const Op op = GetParam();
  ASSERT_TRUE(fast_reference_handles(op));
  Tally t;
  const auto classes = classes_for(op);
  const std::uint64_t per_cell = (100000 + 2 * classes.size() - 1) / (2 * classes.size());
  for (Precision p : {Precision::f32, Precision::f64})
    for (InputClass c : classes)
      for (std::uint64_t k = 0; k < per_cell; ++k) {
        Rng r = rng_for(0xfa57, op, c, 0, k);
        const Call call = generate(op, c, p, r, 0);
        check_one(call, p, std::string(class_name(c)) + (p == Precision::f32 ? "/f" : "/d"), t, k % 4 == 0);
      }
  Rng er(0xed6e);
  for (const Call& c : edge_calls(op, er)) check_one(c, Precision::f64, "edge", t, true);
  EXPECT_EQ(t.hi_mismatch, 0u);
  EXPECT_EQ(t.kernel_mismatch, 0u);
  EXPECT_GE(t.checked, 100000u);
  std::printf("[fastref] %-10s kernel %s (dekker compared bit for bit)\n", std::string(spec(op).name).c_str(),
              fast_reference_fma() ? "hardware fma" : "dekker");
  std::printf("[fastref] %-10s inputs %7llu  fast %7llu  fell back %.4f%%  worst vs MPFR-128 2^%.1f  vs 256-bit 2^%.1f  metric diff %.2g ulp\n",
              std::string(spec(op).name).c_str(), static_cast<unsigned long long>(t.checked), static_cast<unsigned long long>(t.fast),
              100.0 * static_cast<double>(t.checked - t.fast) / static_cast<double>(t.checked), lg(t.worst_mpfr), lg(t.worst_truth), t.worst_metric);
  std::printf("[fastref] %-10s hi identical to MPFR in every component; lo identical in %.2f%% of components\n",
              std::string(spec(op).name).c_str(), 100.0 - 100.0 * static_cast<double>(t.lo_differs) / static_cast<double>(std::max<std::uint64_t>(1, t.fast * static_cast<std::uint64_t>(width(spec(op).result)))));
  std::string fb;
  for (const auto& [cls, n] : t.per_class)
    if (n.second) fb += " " + cls + " " + std::to_string(100.0 * static_cast<double>(n.second) / static_cast<double>(n.first)).substr(0, 5) + "%";
  std::printf("[fastref] %-10s fall-back by class:%s\n", std::string(spec(op).name).c_str(), fb.empty() ? " none" : fb.c_str());
}

INSTANTIATE_TEST_SUITE_P(Ops, FastRef,
                         ::testing::Values(Op::mul, Op::conjugate, Op::inverse, Op::norm, Op::normalize, Op::dot, Op::rotate,
                                           Op::to_matrix, Op::to_matrix4, Op::nlerp, Op::forward, Op::up, Op::right),
                         [](const ::testing::TestParamInfo<Op>& i) { return std::string(spec(i.param).name); });

// The comparison can fail: a fast result perturbed by 2^-90 of its norm, or
// with hi moved by one ulp, is flagged; so is a lost exact zero.
TEST(FastRefControl, PerturbationIsFlagged) {
  Rng r(42);
  int flagged = 0, total = 0;
  for (Op op : {Op::mul, Op::rotate, Op::to_matrix, Op::nlerp, Op::inverse}) {
    for (int k = 0; k < 200; ++k) {
      const Call c = generate(op, InputClass::uniform, Precision::f64, r, 0);
      auto f = fast_reference(c);
      if (!f) continue;
      const RefResult m = reference_mpfr_only(c);
      ASSERT_TRUE(compare(op, *f, m).ok);
      RefResult bad = *f;
      const int i = k % bad.hi.n;
      const auto g = groups(op);
      double n = 0;
      for (const auto& grp : g)
        if (std::find(grp.begin(), grp.end(), i) != grp.end()) n = group_norm(m, grp);
      bad.lo[i] += 0x1p-90 * n;
      ++total;
      if (!compare(op, bad, m).ok) ++flagged;
    }
  }
  EXPECT_GT(total, 500);
  EXPECT_EQ(flagged, total);
  // a lost exact zero
  const Call z = make(Op::to_matrix, {0, 0, 1, 0});
  auto f = fast_reference(z);
  ASSERT_TRUE(f.has_value());
  RefResult bad = *f;
  bad.lo[1] = 0x1p-300;
  EXPECT_FALSE(compare(Op::to_matrix, bad, reference_mpfr_only(z)).ok);
}

// Declines what it must leave to MPFR: non-finite, zero quaternion, ops it
// does not implement, out-of-range magnitudes, an undecidable nlerp sign.
TEST(FastRefControl, DeclinesOutsideItsDomain) {
  EXPECT_FALSE(fast_reference(make(Op::inverse, {0, 0, 0, 0})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::normalize, {0, 0, 0, 0})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::rotate, {0, 0, 0, 0, 1, 2, 3})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::mul, {NAN, 0, 0, 1, 0, 0, 0, 1})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::conjugate, {INFINITY, 0, 0, 1})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::mul, {0x1p300, 0, 0, 1, 0, 0, 0, 1})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::slerp, {0, 0, 0, 1, 0, 0, 0, 1, 0.5})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::nlerp, {1, 0, 0, 0, 0, 1, 0, 0x1p-1000, 0.5})).has_value());
  EXPECT_FALSE(fast_reference(make(Op::nlerp, {0, 0, 0, 1, 0, 0, 0, 1, 0x1p70})).has_value());
  // exact zero dot: no flip, certified
  const auto f = fast_reference(make(Op::nlerp, {1, 0, 0, 0, 0, 1, 0, 0, 0.5}));
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->hi[0], f->hi[1]);
  // the environment / thread mode forces MPFR
  set_reference_mode(RefMode::mpfr);
  EXPECT_EQ(reference(make(Op::mul, {0, 0, 0, 1, 0, 0, 0, 1})).path, RefPath::mpfr);
  set_reference_mode(RefMode::automatic);
  EXPECT_EQ(reference(make(Op::mul, {0, 0, 0, 1, 0, 0, 0, 1})).path, RefPath::fast);
}

}  // namespace

// The four-lane accumulator of the hardware-fma pass against the dekker
// pass's four scalar accumulators: values and error bounds bit for bit, on
// sums whose terms span 2^+-60 (so TwoSum's second-level errors are
// nonzero, and more than one of them, which is where the error bound
// counts: its m and sum |e2| terms), with zeros and signed zeros mixed in.
TEST(FastRefAcc4, LanesEqualScalarAccumulatorsBitForBit) {
  if (!fast_reference_fma()) GTEST_SKIP() << "no hardware fma: both kernels are the dekker one";
  Rng r(0xacc4);
  auto term = [&](int span) {
    const std::uint64_t k = r.next();
    if (k % 16 == 0) return k & 16 ? -0.0 : 0.0;
    const int e = static_cast<int>(r.next() % (2 * span + 1)) - span;
    return (k & 32 ? -1.0 : 1.0) * std::ldexp(1.0 + r.uniform(), e);
  };
  std::uint64_t lanes = 0, many_errors = 0;
  for (const bool prod : {false, true})
    for (int trial = 0; trial < 20000; ++trial) {
      std::vector<std::array<double, 8>> rows(1 + r.next() % 6);
      for (auto& row : rows)
        for (auto& x : row) x = term(prod ? 30 : 60);
      const auto a = acc4_probe(rows, prod, FastKernel::automatic), d = acc4_probe(rows, prod, FastKernel::dekker);
      for (std::size_t i = 0; i < 4; ++i) {
        ++lanes;
        many_errors += d[i].err != 0;  // an inexact sum: a dropped bit or several second-level errors
        ASSERT_EQ(std::bit_cast<std::uint64_t>(a[i].h), std::bit_cast<std::uint64_t>(d[i].h)) << "trial " << trial << " lane " << i;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(a[i].l), std::bit_cast<std::uint64_t>(d[i].l)) << "trial " << trial << " lane " << i;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(a[i].err), std::bit_cast<std::uint64_t>(d[i].err)) << "trial " << trial << " lane " << i;
      }
    }
  std::printf("[fastref] Acc4: %llu lanes equal, %llu of them with a nonzero error bound\n",
              static_cast<unsigned long long>(lanes), static_cast<unsigned long long>(many_errors));
  EXPECT_GT(many_errors, lanes / 10);
}
