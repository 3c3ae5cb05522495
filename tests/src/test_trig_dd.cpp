// The double-double sin and cos of qc/trig_dd.hpp (the long double working
// type of the double ops) against __float128 sinq/cosq (about 2^-112 from the
// truth, 2^38 times finer than the 2^-74 the kernel is held to): the half
// angles the ops pass, slerp's angles, random long doubles with all 64 bits
// set, arguments next to multiples of pi/64 (the table's points) and of pi/2
// (where sin or cos vanishes), tiny, huge and special values. Then the
// wrappers of qc/trig.hpp (the kernel, libm for its declined lanes) and the
// table itself. Perturbed results, a perturbed table entry and the libm
// fallback's bits show each measurement can fail.
#include <gtest/gtest.h>
#include <quadmath.h>

#include <algorithm>
#include <bit>
#include <cfenv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "qc/trig.hpp"

namespace {

using LD = long double;
using Q = __float128;
namespace dd = qc::detail::trig_dd;

constexpr double kBound = 0x1p-74;    // relative, the bound trig_dd.hpp proves
constexpr LD kLdBar = 0.5L + 0x1p-10L;  // long double ulps after the conversion
// pi to __float128's precision, from three doubles (M_PIq needs GNU literals).
const Q kPi = Q(0x1.921fb54442d18p+1) + Q(0x1.1a62633145c07p-53) + Q(-0x1.f1976b7ed8fbcp-109);

double rel(Q got, Q truth) {
  if (truth == 0) return got == 0 ? 0.0 : 1.0;
  return double(fabsq((got - truth) / truth));
}

// The kernel on four arguments, split as qc/trig.hpp splits them.
struct Out {
  double sh[4], sl[4], ch[4], cl[4];
  int ok;
};
__attribute__((target("avx2,fma"))) Out run(const LD (&x)[4]) {
  double h[4], l[4];
  for (int i = 0; i < 4; ++i) dd::split(x[i], h[i], l[i]);
  __m256d sh, sl, ch, cl;
  Out o;
  o.ok = dd::sincos_dd4(_mm256_loadu_pd(h), _mm256_loadu_pd(l), sh, sl, ch, cl);
  _mm256_storeu_pd(o.sh, sh), _mm256_storeu_pd(o.sl, sl), _mm256_storeu_pd(o.ch, ch), _mm256_storeu_pd(o.cl, cl);
  return o;
}

// Distance from x to the nearest multiple of pi/2, and whether that
// multiple is 0 (the kernel declines |r| < 2^-60 from a nonzero one).
Q axis_distance(LD x, bool& at_zero) {
  const Q n = roundq(Q(x) / (kPi / 2));
  at_zero = n == 0;
  return fabsq(Q(x) - n * (kPi / 2));
}
// What the kernel declines whatever r: the bounds apply to x's high half
// (x rounded to double), and a nonzero x that double rounds to zero.
bool out_of_range(LD x) {
  const double a = std::fabs(double(x));
  return !(a <= 0x1p20) || (x != 0 && a < 0x1p-900);
}

std::vector<LD> arguments() {
  std::mt19937_64 g(20261220);
  std::vector<LD> v;
  auto uni = [&](double lo, double hi, int n) {
    std::uniform_real_distribution<double> u(lo, hi);
    for (int i = 0; i < n; ++i) v.push_back(u(g));
  };
  // The half angles of from_axis_angle and from_euler (|angle| <= pi, and
  // beyond), as the ops form them: a double over 2, exact.
  std::uniform_real_distribution<double> ang(-M_PI, M_PI);
  for (int i = 0; i < 100000; ++i) v.push_back(LD(ang(g)) / 2);
  uni(-1e4, 1e4, 50000);
  // slerp's angles a and t a (a in (0, pi], t in [0, 1] and beyond), long
  // double products with a full low half.
  std::uniform_real_distribution<LD> a(0, 3.2), t(-2, 3);
  for (int i = 0; i < 100000; ++i) v.push_back(a(g) * t(g));
  // Random long doubles with all 64 bits, log-uniform magnitudes up to the
  // covered range's edge and past it.
  std::uniform_int_distribution<int> e(-960, 22);
  for (int i = 0; i < 100000; ++i) {
    const LD m = LD(g() | (1ULL << 63)) * 0x1p-64L;  // in [1/2, 1)
    v.push_back(std::ldexp(g() & 1 ? m : -m, e(g)));
  }
  // Next to k pi/64 (the table's points: r near 0 and near +-pi/128 at each
  // k), as long doubles and as doubles.
  std::uniform_int_distribution<int> kk(-40000, 40000), off(1, 70);
  for (int i = 0; i < 100000; ++i) {
    const Q p = Q(kk(g)) * (kPi / 64) + (g() & 1 ? 1 : -1) * ldexpq(1, -off(g));
    v.push_back(LD(p));
    v.push_back(double(p));
  }
  // Next to nonzero multiples of pi/2 (sin or cos near 0): the nearest long
  // doubles and doubles and a few ulps around them, both sides of 2^-60.
  std::uniform_int_distribution<int> mm(-600000, 600000);
  for (int i = 0; i < 20000; ++i) {
    const Q p = Q(mm(g)) * (kPi / 2);
    LD l = LD(p);
    double d = double(p);
    for (int s = 0; s < 4; ++s) {
      v.push_back(l), v.push_back(d);
      l = std::nextafter(l, LD(1e30)), d = std::nextafter(d, 1e30);
    }
  }
  for (int p = -1100; p <= 24; ++p) v.push_back(std::ldexp(1.0L, p)), v.push_back(-std::ldexp(1.5L, p));
  const LD inf = std::numeric_limits<LD>::infinity();
  for (LD s : {0.0L, -0.0L, inf, -inf, LD(NAN), 0x1p20L, -0x1p20L, std::nextafter(0x1p20L, inf), 0x1p-900L,
               std::nextafter(0x1p-900L, LD(0)), 1e-4000L, -1e-4940L, LD(M_PI), LD(M_PI / 2), M_PIl / 2})
    v.push_back(s);
  while (v.size() % 4) v.push_back(0.5L);
  return v;
}

struct Measure {
  double worst = 0;
  LD worst_x = 0;
  std::size_t decided = 0, declined = 0, wrongly_declined = 0, wrongly_kept = 0;
};
// `perturb` edits a lane's sine (hi, lo) before it is measured (the negative
// control).
Measure measure(const std::vector<LD>& xs, const std::function<void(double&, double&)>& perturb = {}) {
  Measure m;
  for (std::size_t k = 0; k + 4 <= xs.size(); k += 4) {
    const LD x[4] = {xs[k], xs[k + 1], xs[k + 2], xs[k + 3]};
    Out o = run(x);
    for (int i = 0; i < 4; ++i) {
      bool at_zero;
      const Q r = axis_distance(x[i], at_zero);
      const bool must_decline = out_of_range(x[i]) || std::isnan(x[i]);
      const bool may_decline = must_decline || (!at_zero && r < ldexpq(1, -60) * (1 + ldexpq(1, -20)));
      if (!(o.ok >> i & 1)) {
        ++m.declined;
        if (!may_decline) ++m.wrongly_declined;
        continue;
      }
      ++m.decided;
      if (must_decline) {
        ++m.wrongly_kept;
        continue;
      }
      if (perturb) perturb(o.sh[i], o.sl[i]);
      const Q s = Q(o.sh[i]) + Q(o.sl[i]), c = Q(o.ch[i]) + Q(o.cl[i]);
      const double err = std::max(rel(s, sinq(Q(x[i]))), rel(c, cosq(Q(x[i]))));
      if (err > m.worst || std::isnan(err)) m.worst = std::isnan(err) ? 1.0 : err, m.worst_x = x[i];
    }
  }
  return m;
}

bool have_kernel() { return qc::detail::cpu_has_fma(); }

TEST(TrigDD, KernelWithinItsBound) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  const auto xs = arguments();
  const Measure m = measure(xs);
  std::printf("sincos_dd4: worst 2^%.2f relative (at %La), %zu decided, %zu declined\n", std::log2(m.worst),
              m.worst_x, m.decided, m.declined);
  EXPECT_LE(m.worst, kBound);
  EXPECT_EQ(m.wrongly_declined, 0u);  // only what trig_dd.hpp says it declines
  EXPECT_EQ(m.wrongly_kept, 0u);      // and all of that
  EXPECT_GT(m.declined, 100u);        // the near-axis and out-of-range arguments are there
}

TEST(TrigDD, KernelNegativeControl) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  // One sine in 1000 moved by 2^-72 of itself (in its low part): the
  // measurement must see it.
  const auto xs = arguments();
  int n = 0;
  const Measure m = measure(xs, [&n](double& hi, double& lo) {
    if (++n % 1000 == 0) lo += hi * 0x1p-72;
  });
  EXPECT_GT(m.worst, kBound);
}

// The lanes it declines are computed on 0: Inf or NaN in, no FE_INVALID out
// (libm's sinl(Inf) raises it itself). A 0 * Inf shows the check can fail.
TEST(TrigDD, DeclinedLanesRaiseNothing) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  const LD inf = std::numeric_limits<LD>::infinity();
  volatile double zero = 0.0;
  std::feclearexcept(FE_ALL_EXCEPT);
  const Out o = run({inf, -inf, LD(NAN), 1e300L});
  EXPECT_EQ(o.ok, 0);
  EXPECT_EQ(std::fetestexcept(FE_INVALID), 0);
  std::feclearexcept(FE_ALL_EXCEPT);
  EXPECT_TRUE(std::isnan(zero * double(inf)));
  EXPECT_NE(std::fetestexcept(FE_INVALID), 0);
}

// The wrappers: within kLdBar long double ulps of the truth where the kernel
// decides, libm's bits where it declines (and for every lane with the
// kernels switched off); signed zeros as libm's.
LD ld_ulps(LD got, Q truth) {
  if (truth == 0) return got == 0 ? 0 : std::numeric_limits<LD>::infinity();
  const Q ulp = ldexpq(1, ilogbq(truth) - 63);
  return LD(fabsq(Q(got) - truth) / ulp);
}
bool same_bits(LD a, LD b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, 10) == 0;
}
struct WrapperResult {
  LD worst = 0;
  std::size_t not_libm = 0;  // declined lanes (or all, kernels off) whose bits differ from libm's
};
WrapperResult measure_wrappers(const std::vector<LD>& xs, const std::function<void(LD&)>& perturb = {}) {
  WrapperResult w;
  for (std::size_t k = 0; k + 4 <= xs.size(); k += 4) {
    const LD x[4] = {xs[k], xs[k + 1], xs[k + 2], xs[k + 3]};
    LD s[4], c[4];
    qc::detail::sincos4_x(x, s, c);
    int ok = 0;
    if (qc::detail::use_fma_kernels()) ok = run(x).ok;
    for (int i = 0; i < 4; ++i) {
      LD s1, c1;
      qc::detail::sincos_x(x[i], s1, c1);
      if (perturb) perturb(s[i]);
      if (!same_bits(s1, s[i]) || !same_bits(c1, c[i]) || !same_bits(qc::detail::sin_x(x[i]), s1)) ++w.not_libm;
      if (ok >> i & 1) {
        w.worst = std::max({w.worst, ld_ulps(s[i], sinq(Q(x[i]))), ld_ulps(c[i], cosq(Q(x[i])))});
        if (x[i] == 0 && !(same_bits(s[i], x[i]) && c[i] == 1)) ++w.not_libm;  // sin(-0) = -0
      } else if (!same_bits(s[i], std::sin(x[i])) || !same_bits(c[i], std::cos(x[i]))) {
        ++w.not_libm;
      }
    }
  }
  return w;
}

TEST(TrigDD, WrappersWithinHalfAnUlpOfLongDouble) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  const auto xs = arguments();
  const WrapperResult w = measure_wrappers(xs);
  std::printf("sincos4_x / sincos_x (long double): worst %.4Lf ulp\n", w.worst);
  EXPECT_LE(w.worst, kLdBar);
  EXPECT_EQ(w.not_libm, 0u);
  // Negative control: one sine in 1000 one ulp off.
  int n = 0;
  const WrapperResult bad =
      measure_wrappers(xs, [&n](LD& v) { v = ++n % 1000 || !std::isfinite(v) ? v : std::nextafter(v, LD(2)); });
  EXPECT_GT(bad.worst, kLdBar);
  EXPECT_GT(bad.not_libm, 0u);
}

TEST(TrigDD, SwitchedOffIsLibmBitForBit) {
  qc::detail::fma_kernels_switch() = false;
  const WrapperResult w = measure_wrappers(arguments());
  qc::detail::fma_kernels_switch() = true;
  EXPECT_EQ(w.not_libm, 0u);
}

// The table: hi the double nearest sin(k pi/64), lo within one of its ulps
// of the rest (sinq's own error is 2^-112, below half an ulp of lo but not
// always on the same side of a rounding boundary).
std::size_t table_errors(const double (&t)[33][2]) {
  std::size_t bad = 0;
  for (int k = 0; k < 33; ++k) {
    const Q truth = k == 32 ? Q(1) : k == 0 ? Q(0) : sinq(Q(k) * (kPi / 64));
    const double hi = double(truth);
    const Q rest = truth - Q(hi);
    const double ulp_lo = rest == 0 ? 0 : std::ldexp(1.0, std::ilogb(double(rest)) - 52);
    if (t[k][0] != hi || std::fabs(double(Q(t[k][1]) - rest)) > ulp_lo) ++bad;
  }
  return bad;
}
TEST(TrigDD, TableIsSinOfMultiplesOfPiOver64) {
  EXPECT_EQ(table_errors(dd::quadrant), 0u);
  // The 128 entries the kernel gathers: sin(k pi/64), exactly the quadrant's.
  for (int k = 0; k < 128; ++k) {
    const double truth = double(sinq(Q(k) * (kPi / 64)));
    if (k % 64 != 0) EXPECT_EQ(dd::table.hi[k], truth) << k;
    else EXPECT_EQ(dd::table.hi[k], 0.0) << k;
  }
  // Negative control: lo off by two of its ulps in one entry.
  double t[33][2];
  std::memcpy(t, dd::quadrant, sizeof t);
  t[7][1] = std::nextafter(std::nextafter(t[7][1], 1.0), 1.0);
  EXPECT_EQ(table_errors(t), 1u);
}

}  // namespace
