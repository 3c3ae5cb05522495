// The four-lane kernels of qc/trig.hpp against long double libm (about 2^-11
// double ulps from the truth, so it decides a 2-ulp bar): random arguments in
// the ranges the ops use and far outside them, arguments next to multiples of
// pi/2 and next to the atan2 interval boundaries, tiny, huge and special
// values; the fast path and the libm fallback each. A perturbed result shows
// the measurement can fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cfenv>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "qc/trig.hpp"

namespace {

using LD = long double;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kBar = 2.0;  // double ulps, the bar trig.hpp states

// |got - truth| in double ulps of the truth's binade (taken from the long
// double truth itself: the spacing above double(truth) would be twice too
// large for a truth just below a power of two, cos x ~ 1); exact agreement on
// NaN, infinities and zeros (sign included) is required separately.
LD ulps(double got, LD truth) {
  const LD ulp = std::max(std::ldexp(LD(1), std::ilogb(truth) - 52), LD(std::numeric_limits<double>::denorm_min()));
  return std::abs(LD(got) - truth) / ulp;
}
bool same_special(double got, double want) {
  if (std::isnan(want)) return std::isnan(got);
  return std::bit_cast<std::uint64_t>(got) == std::bit_cast<std::uint64_t>(want);
}
bool special(double v) { return !std::isfinite(v) || v == 0; }

// The worst error of sincos4_x over xs (four at a time), both outputs; a
// special libm result must be reproduced bit for bit (returned as infinity
// when it is not). `perturb` edits a result before it is measured (the
// negative control).
// `one`: the one-value form sincos_x instead.
LD worst_sincos(const std::vector<double>& xs, const std::function<void(double&)>& perturb = {}, bool one = false) {
  LD worst = 0;
  for (std::size_t k = 0; k + 4 <= xs.size(); k += 4) {
    const double x[4] = {xs[k], xs[k + 1], xs[k + 2], xs[k + 3]};
    double s[4], c[4];
    if (one)
      for (int i = 0; i < 4; ++i) qc::detail::sincos_x(x[i], s[i], c[i]);
    else
      qc::detail::sincos4_x(x, s, c);
    for (int i = 0; i < 4; ++i) {
      if (perturb) perturb(s[i]);
      const LD ts = std::sin(LD(x[i])), tc = std::cos(LD(x[i]));
      for (const auto& [got, truth] : {std::pair{s[i], ts}, std::pair{c[i], tc}}) {
        if (special(double(truth)) || std::isnan(got)) {
          if (!same_special(got, double(truth))) return kInf;
        } else {
          worst = std::max(worst, ulps(got, truth));
        }
      }
    }
  }
  return worst;
}
LD worst_atan2(const std::vector<double>& ys, const std::vector<double>& xs,
               const std::function<void(double&)>& perturb = {}, bool one = false) {
  LD worst = 0;
  for (std::size_t k = 0; k + 4 <= xs.size(); k += 4) {
    const double y[4] = {ys[k], ys[k + 1], ys[k + 2], ys[k + 3]}, x[4] = {xs[k], xs[k + 1], xs[k + 2], xs[k + 3]};
    double r[4];
    if (one)
      for (int i = 0; i < 4; ++i) r[i] = qc::detail::atan2_x(y[i], x[i]);
    else
      qc::detail::atan2_4_x(y, x, r);
    for (int i = 0; i < 4; ++i) {
      if (perturb) perturb(r[i]);
      const LD t = std::atan2(LD(y[i]), LD(x[i]));
      if (special(double(t)) || std::isnan(r[i])) {
        if (!same_special(r[i], double(t))) return kInf;
      } else {
        worst = std::max(worst, ulps(r[i], t));
      }
    }
  }
  return worst;
}

// The floats nearest to k pi/2 (every k to 2000, then every 7th to 2^19 /
// (pi/2)) and their neighbours, both signs: what from_euler's and
// from_axis_angle's half angles of half turns are (x = f / 2 is exact), where
// the first reduction step leaves |r| < 2^-10 and the second one runs.
std::vector<double> near_multiples_of_pio2_floats() {
  const LD pio2 = 1.57079632679489661923132169163975144L;
  std::vector<double> xs;
  for (long k = 1; k <= 333772; k += k < 2000 ? 1 : 7) {
    float f = float(LD(k) * pio2);
    for (int d = 0; d < 3; ++d) f = std::nextafter(f, 0.0f);
    for (int d = -3; d <= 3; ++d, f = std::nextafter(f, 1e9f))
      if (std::fabs(f) <= 0x1p19f) xs.push_back(f), xs.push_back(-f);
  }
  return xs;
}

// The doubles within 2^-44 of k pi/2, k = 1 .. 16: below the second
// step's reach (declined by the kernel, libm's).
std::vector<double> within_2m44_of_multiples_of_pio2() {
  const LD pio2 = 1.57079632679489661923132169163975144L;
  std::vector<double> xs;
  for (int k = 1; k <= 16; ++k) {
    const double x0 = double(LD(k) * pio2);
    double lo = x0, hi = x0;
    for (; std::abs(LD(lo) - LD(k) * pio2) < 0x1p-44L; lo = std::nextafter(lo, 0.0)) xs.push_back(lo);
    for (hi = std::nextafter(hi, kInf); std::abs(LD(hi) - LD(k) * pio2) < 0x1p-44L; hi = std::nextafter(hi, kInf))
      xs.push_back(hi);
  }
  return xs;
}

std::vector<double> sincos_args() {
  std::mt19937_64 g(20261218);
  std::vector<double> v;
  auto uni = [&](double lo, double hi, int n) {
    std::uniform_real_distribution<double> u(lo, hi);
    for (int i = 0; i < n; ++i) v.push_back(u(g));
  };
  uni(-1.6, 1.6, 100000);        // the half angles of from_euler (|angle| <= pi)
  uni(0, 3.2, 100000);           // slerp's angles and t times them
  uni(-1e5, 1e5, 100000);        // reduction with |n| up to 6e4
  uni(-0x1p19, 0x1p19, 50000);   // the edge of the covered range
  uni(-0x1p30, 0x1p30, 4000);    // beyond it: libm's lanes
  // Next to k pi/2: the first reduction step leaves |r| < 2^-10 to the second, so both sides of that.
  const LD pio2 = 1.57079632679489661923132169163975144L;
  std::uniform_int_distribution<int> kk(-2000, 2000);
  std::uniform_real_distribution<double> e(-40, -1);
  for (int i = 0; i < 100000; ++i) {
    const double off = std::ldexp(1.0, int(e(g))) * (g() & 1 ? 1 : -1);
    v.push_back(double(LD(kk(g)) * pio2 + off));
  }
  for (const double x : near_multiples_of_pio2_floats()) v.push_back(x);
  for (const double x : within_2m44_of_multiples_of_pio2()) v.push_back(x);
  for (int p = -1074; p < 0; ++p) v.push_back(std::ldexp(1.0, p)), v.push_back(-std::ldexp(1.0, p) * 1.5);
  for (double s : {0.0, -0.0, kInf, -kInf, std::nan(""), 0x1p19, -0x1p19, 0x1.0000000000001p19}) v.push_back(s);
  while (v.size() % 4) v.push_back(0.5);
  return v;
}

TEST(Trig, KernelPathIsTakenWhereTheCpuHasIt) {
#if defined(__GNUC__) && defined(__x86_64__)
  if (!qc::detail::cpu_has_fma()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  double s[4], c[4], r[4];
  EXPECT_EQ(qc::detail::trig::sincos4(0.1, -1.2, 2.5, 1e4, s, c), 0xF);
  EXPECT_EQ(qc::detail::trig::atan2_4(0.1, -1.2, 2.5, 1e4, 3.0, 0.5, -7.0, -1e-3, r), 0xF);
  // What the kernels decline: |x| > 2^19, next to k pi/2, NaN; atan2 zeros.
  EXPECT_EQ(qc::detail::trig::sincos4(0x1p20, 3.14159265358979, std::nan(""), 0.0, s, c), 0x8);
  EXPECT_EQ(qc::detail::trig::atan2_4(0.0, 1e-310, 0x1p1001, 1.0, 0.0, 0.0, 1.0, 1.0, r), 0x8);
#else
  GTEST_SKIP() << "no vector kernels on this compiler/architecture";
#endif
}

TEST(Trig, SinCosWithinTwoUlps) {
  const auto xs = sincos_args();
  const LD w = worst_sincos(xs);
  EXPECT_LE(w, kBar);
  std::printf("sincos4_x worst %.3Lf ulp over %zu arguments\n", w, xs.size());
  const LD w1 = worst_sincos(xs, {}, true);
  EXPECT_LE(w1, kBar);
  std::printf("sincos_x worst %.3Lf ulp\n", w1);
}

TEST(Trig, SinCosNegativeControl) {
  // Three ulps off on every sine: the measurement must see it.
  const auto xs = sincos_args();
  const LD w = worst_sincos(xs, [](double& v) {
    if (std::isfinite(v) && v != 0) v = std::nextafter(std::nextafter(std::nextafter(v, kInf), kInf), kInf);
  });
  EXPECT_GT(w, kBar);
}

// sincos4_v's absolute error on every lane with |x| <= 2^19, including the
// lanes its mask declines next to nonzero multiples of pi/2 (where the
// reduced argument's relative error grows): |r - r_true| <= 2^-53 |r| +
// 2^-66 still holds there, so sin and cos stay within ~2u absolute (u =
// 2^-53). euler_to_matrix's kernel (qc/simd_euler.hpp) relies on this: it
// ignores the mask for |angle| <= 2^19 and skips the second reduction step
// (sincos4_v<false>, measured too). Arguments: sincos_args() within the
// range -- among them the floats next to k pi/2, which the second step now
// covers, and the doubles within 2^-44 of k pi/2, still declined. Returns
// the worst absolute errors in u; counts the lanes the mask declines and the
// covered lanes within 2^-10 of a nonzero k pi/2 (the second step's);
// `perturb` edits the results of declined lanes (negative control).
struct AbsWorst {
  LD worst = 0, worst_first_step = 0;
  long declined = 0, second_step = 0, lanes = 0;
};
#if defined(__GNUC__) && defined(__x86_64__)
// sincos4_v<false>, euler_to_matrix's form (no second reduction step).
__attribute__((target("avx2,fma"))) void sincos4_first_step(const double* x, double (&s)[4], double (&c)[4]) {
  qc::detail::trig::f64x4 sv, cv;
  qc::detail::trig::sincos4_v<false>(qc::detail::trig::f64x4{x[0], x[1], x[2], x[3]}, sv, cv);
  qc::detail::trig::store(sv, s), qc::detail::trig::store(cv, c);
}
#endif
AbsWorst sincos_abs_worst(const std::function<void(double&)>& perturb = {}) {
  AbsWorst w;
#if defined(__GNUC__) && defined(__x86_64__)
  const LD pio2 = 1.57079632679489661923132169163975144L;
  std::vector<double> xs;
  for (const double x : sincos_args())
    if (std::fabs(x) <= 0x1p19) xs.push_back(x);
  while (xs.size() % 4) xs.push_back(0.5);
  for (std::size_t k = 0; k < xs.size(); k += 4) {
    double s[4], c[4], s1[4], c1[4];
    const int ok = qc::detail::trig::sincos4(xs[k], xs[k + 1], xs[k + 2], xs[k + 3], s, c);
    sincos4_first_step(&xs[k], s1, c1);
    for (int i = 0; i < 4; ++i) {
      const bool declined = !(ok >> i & 1);
      const LD x = xs[k + std::size_t(i)];
      const LD n = std::nearbyint(x / pio2);
      w.declined += declined, ++w.lanes;
      w.second_step += !declined && n != 0 && std::abs(x - n * pio2) < 0x1p-10L;
      if (declined && perturb) perturb(s[i]);
      w.worst = std::max({w.worst, std::abs(LD(s[i]) - std::sin(x)) / 0x1p-53L, std::abs(LD(c[i]) - std::cos(x)) / 0x1p-53L});
      w.worst_first_step = std::max({w.worst_first_step, std::abs(LD(s1[i]) - std::sin(x)) / 0x1p-53L,
                                     std::abs(LD(c1[i]) - std::cos(x)) / 0x1p-53L});
    }
  }
#else
  (void)perturb;
#endif
  return w;
}

TEST(Trig, SinCosAbsoluteErrorOnEveryLaneInReach) {
  if (!qc::detail::cpu_has_fma()) GTEST_SKIP() << "no AVX2+FMA: the kernel does not run here";
  const AbsWorst w = sincos_abs_worst();
  std::printf("sincos4_v worst absolute error %.3Lf u over %ld lanes (%ld declined by its mask, %ld covered by the "
              "second reduction step); without that step (euler_to_matrix's) %.3Lf u\n",
              w.worst, w.lanes, w.declined, w.second_step, w.worst_first_step);
  EXPECT_LE(w.worst, 3.0L);
  EXPECT_LE(w.worst_first_step, 3.0L);
  EXPECT_GT(w.declined, 1000);        // the declined lanes are measured too
  EXPECT_GT(w.second_step, 100000);  // and the floats next to k pi/2 are the kernel's now
}

TEST(Trig, SinCosAbsoluteErrorNegativeControl) {
  if (!qc::detail::cpu_has_fma()) GTEST_SKIP() << "no AVX2+FMA: the kernel does not run here";
  // 4u added to the sine of each declined lane only: the measurement must see it.
  EXPECT_GT(sincos_abs_worst([](double& v) { v += 0x1p-51; }).worst, 3.0L);
}

std::pair<std::vector<double>, std::vector<double>> atan2_args() {
  std::mt19937_64 g(7);
  std::vector<double> ys, xs;
  std::uniform_real_distribution<double> u(-1, 1), e(-60, 60);
  auto sgn = [&] { return g() & 1 ? 1.0 : -1.0; };
  for (int i = 0; i < 200000; ++i) ys.push_back(u(g)), xs.push_back(u(g));  // the ops' unit-scale pairs
  for (int i = 0; i < 200000; ++i)
    ys.push_back(sgn() * std::exp2(e(g))), xs.push_back(sgn() * std::exp2(e(g)));
  // Ratios next to the interval boundaries 7/16, 11/16, 1 and their reciprocals.
  for (double b : {0.4375, 0.6875, 1.0}) {
    for (int i = -2000; i <= 2000; ++i) {
      const double r = b + i * 0x1p-52, m = std::exp2(e(g));
      ys.push_back(sgn() * r * m), xs.push_back(sgn() * m);
      ys.push_back(sgn() * m), xs.push_back(sgn() * r * m);
    }
  }
  // Far scales (the declined range included) and specials.
  const double sp[] = {0.0, -0.0, kInf, -kInf, std::nan(""), 1.0, -1.0, 0x1p-1022, 0x1p-1074, 0x1p1000, 0x1p1023, 1e-300};
  for (double y : sp)
    for (double x : sp) ys.push_back(y), xs.push_back(x);
  while (xs.size() % 4) ys.push_back(1.0), xs.push_back(2.0);
  return {ys, xs};
}

TEST(Trig, Atan2WithinTwoUlps) {
  const auto [ys, xs] = atan2_args();
  const LD w = worst_atan2(ys, xs);
  EXPECT_LE(w, kBar);
  std::printf("atan2_4_x worst %.3Lf ulp over %zu pairs\n", w, xs.size());
  const LD w1 = worst_atan2(ys, xs, {}, true);
  EXPECT_LE(w1, kBar);
  std::printf("atan2_x worst %.3Lf ulp\n", w1);
}

TEST(Trig, Atan2NegativeControl) {
  // A sign flipped on one result in 4096 (the sign of a zero included).
  const auto [ys, xs] = atan2_args();
  int n = 0;
  EXPECT_GT(worst_atan2(ys, xs, [&n](double& v) { v = ++n % 4096 ? v : -v; }), kBar);
}

// Declined lanes must not raise FE_INVALID where libm raises nothing
// (to_euler asks for atan2(0, 0) when the middle angle locks). A 0/0 in the
// same check shows it can fail.
bool raises_invalid(const std::function<void()>& f) {
  std::feclearexcept(FE_ALL_EXCEPT);
  f();
  return std::fetestexcept(FE_INVALID) != 0;
}
TEST(Trig, Atan2DeclinedLanesRaiseNothing) {
  volatile double zero = 0.0, inf = kInf;
  double r[4];
  EXPECT_FALSE(raises_invalid([&] { r[0] = std::atan2(double(zero), double(zero)) + std::atan2(1.0, double(inf)); }));
  EXPECT_FALSE(raises_invalid([&] { qc::detail::atan2_4_x({zero, 1.0, inf, zero}, {zero, inf, inf, -zero}, r); }));
  EXPECT_FALSE(raises_invalid([&] { r[0] = qc::detail::atan2_x(zero, zero) + qc::detail::atan2_x(1.0, inf); }));
  EXPECT_EQ(r[0], 0.0);
  EXPECT_TRUE(raises_invalid([&] { r[0] = zero / zero; }));  // negative control
}

// A quiet NaN lane gives NaN and raises nothing, as libm (the kernels'
// compares are the quiet predicates): in y with x in range -- the lane
// atan2_4 keeps -- in x, and in sincos's argument; the other lanes as
// without it. The 0/0 control above shows the check can fail.
TEST(Trig, QuietNaNLanesRaiseNothing) {
  volatile double nan = std::numeric_limits<double>::quiet_NaN();
  double r[4], s[4], c[4];
  EXPECT_FALSE(raises_invalid([&] { qc::detail::atan2_4_x({nan, 1.0, 0.5, nan}, {0.5, nan, 2.0, nan}, r); }));
  EXPECT_TRUE(std::isnan(r[0]) && std::isnan(r[1]) && std::isnan(r[3]));
  EXPECT_EQ(r[2], std::atan2(0.5, 2.0));
  EXPECT_FALSE(raises_invalid([&] { r[0] = qc::detail::atan2_x(nan, 0.5) + qc::detail::atan2_x(0.5, nan); }));
  EXPECT_TRUE(std::isnan(r[0]));
  EXPECT_FALSE(raises_invalid([&] { qc::detail::sincos4_x({nan, 0.5, -nan, 2.0}, s, c); }));
  EXPECT_TRUE(std::isnan(s[0]) && std::isnan(c[0]) && std::isnan(s[2]) && std::isnan(c[2]));
  EXPECT_EQ(s[1], std::sin(0.5));
}

TEST(Trig, FallbackIsLibmBitForBit) {
  qc::detail::fma_kernels_switch() = false;
  const auto xs = sincos_args();
  bool same = true;
  for (std::size_t k = 0; k + 4 <= xs.size() && same; k += 4) {
    const double x[4] = {xs[k], xs[k + 1], xs[k + 2], xs[k + 3]};
    double s[4], c[4], r[4];
    qc::detail::sincos4_x(x, s, c);
    qc::detail::atan2_4_x(x, {1.0, -1.0, 0.5, 3.0}, r);
    const double xr[4] = {1.0, -1.0, 0.5, 3.0};
    auto eq = [](double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); };
    for (int i = 0; i < 4; ++i) {
      double s1, c1;
      qc::detail::sincos_x(x[i], s1, c1);
      same = same && eq(s[i], std::sin(x[i])) && eq(c[i], std::cos(x[i])) && eq(s1, s[i]) && eq(c1, c[i]) &&
             eq(r[i], std::atan2(x[i], xr[i])) && eq(qc::detail::atan2_x(x[i], xr[i]), r[i]);
    }
  }
  qc::detail::fma_kernels_switch() = true;
  EXPECT_TRUE(same);
}

}  // namespace
