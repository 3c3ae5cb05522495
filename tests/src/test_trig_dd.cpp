// The double-double sin, cos and atan2 of qc/trig_dd.hpp (the long double
// working type of the double ops) against __float128 sinq/cosq/atan2q (about
// 2^-112 from the truth, 2^34 times finer than the 2^-74 and 2^-78 the
// kernels are held to): the arguments the ops pass, random long doubles with
// all 64 bits set, arguments next to multiples of pi/64 (the table's points),
// of pi/2 (where sin or cos vanishes) and of pi +- pi/128 (the worst case),
// ratios next to k/128 and the k = 1 family where atan2's delta is least
// renormalised, tiny, huge and special values. Then the wrappers of
// qc/trig.hpp (the kernels, libm for their declined lanes), the tables, the
// floating-point flags and the kernels' own range checks. Perturbed results,
// perturbed table entries and the libm fallback's bits show each
// measurement can fail.
#include <gtest/gtest.h>

#if defined(__GNUC__) && defined(__x86_64__) && __has_include(<quadmath.h>)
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
  for (int i = 0; i < 4; ++i) dd::split(x[i], h[i], l[i], dd::sincos_min, dd::sincos_max);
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
// What the kernels decline whatever r: x neither 0 nor within [2^-250, 2^20].
bool out_of_range(LD x) {
  const LD a = std::fabs(x);
  return !(x == 0 || (a >= 0x1p-250L && a <= 0x1p20L));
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
  std::uniform_int_distribution<int> e(-300, 22);
  for (int i = 0; i < 100000; ++i) {
    const LD m = LD(g() | (1ULL << 63)) * 0x1p-64L;  // in [1/2, 1)
    const bool negative = g() & 1;
    const int exponent = e(g);
    v.push_back(std::ldexp(negative ? -m : m, exponent));
  }
  // Next to k pi/64 (the table's points: r near 0 and near +-pi/128 at each
  // k), as long doubles and as doubles.
  std::uniform_int_distribution<int> kk(-40000, 40000), off(1, 70);
  for (int i = 0; i < 100000; ++i) {
    const int k = kk(g), side = g() & 1 ? 1 : -1, o = off(g);
    const Q p = Q(k) * (kPi / 64) + side * ldexpq(1, -o);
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
  for (LD s : {0.0L, -0.0L, inf, -inf, LD(NAN), 0x1p20L, -0x1p20L, std::nextafter(0x1p20L, inf), 0x1p-250L,
               std::nextafter(0x1p-250L, LD(0)), 0x1p-900L, 1e-4000L, -1e-4940L, LD(M_PI), LD(M_PI / 2), M_PIl / 2,
               1e308L * 16})
    v.push_back(s);
  // Where |sin x| or |cos x| is smallest against the table entry it rotates
  // by: x next to j pi/64 + pi/128 with j pi/64 next to a multiple of pi/2
  // (|sin x| ~ |S|/2 there; found by an independent review, where a cos
  // series without its last term passed the rest).
  std::uniform_int_distribution<int> quarter(-40, 40), side(-1, 0);
  std::uniform_real_distribution<double> near(-0x1p-20, 0x1p-20);
  for (int i = 0; i < 200000; ++i) {
    const int q = quarter(g), s = side(g);
    const double d = near(g);
    v.push_back(LD(Q(32 * q + s) * (kPi / 64) + kPi / 128 + Q(d)));
  }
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
// (`truth` gives entry k; the atan table below is checked the same way.)
template <std::size_t N>
std::size_t table_errors(const double (&t)[N][2], Q (*truth_of)(int)) {
  std::size_t bad = 0;
  for (int k = 0; k < int(N); ++k) {
    const Q truth = truth_of(k);
    const double hi = double(truth);
    const Q rest = truth - Q(hi);
    const double ulp_lo = rest == 0 ? 0 : std::ldexp(1.0, std::ilogb(double(rest)) - 52);
    if (t[k][0] != hi || std::fabs(double(Q(t[k][1]) - rest)) > ulp_lo) ++bad;
  }
  return bad;
}
Q sin_entry(int k) { return k == 32 ? Q(1) : k == 0 ? Q(0) : sinq(Q(k) * (kPi / 64)); }
TEST(TrigDD, TableIsSinOfMultiplesOfPiOver64) {
  EXPECT_EQ(table_errors(dd::quadrant, sin_entry), 0u);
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
  EXPECT_EQ(table_errors(t, sin_entry), 1u);
}

// The kernels' own range checks, without the split in front (which already
// declines what lies outside): 2^21 and 2^-300 for sin and cos, 2^126 and
// 2^-130 (against 1) for atan2.
__attribute__((target("avx2,fma"))) int raw_sincos(double x) {
  __m256d sh, sl, ch, cl;
  return dd::sincos_dd4(_mm256_setr_pd(x, -x, 0.5, 1.0), _mm256_setzero_pd(), sh, sl, ch, cl);
}
__attribute__((target("avx2,fma"))) int raw_atan2(double y, double x) {
  __m256d h, l;
  return dd::atan2_dd4(_mm256_setr_pd(y, x, 0.5, 1.0), _mm256_setzero_pd(), _mm256_setr_pd(x, y, 2.0, 0.0),
                       _mm256_setzero_pd(), h, l);
}
TEST(TrigDD, KernelsCheckTheirRange) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  EXPECT_EQ(raw_sincos(0x1p21), 0xC);
  EXPECT_EQ(raw_sincos(0x1p-300), 0xC);
  EXPECT_EQ(raw_sincos(0x1p20), 0xF);
  EXPECT_EQ(raw_atan2(0x1p126, 1.0), 0xC);
  EXPECT_EQ(raw_atan2(0x1p-130, 1.0), 0xC);
  EXPECT_EQ(raw_atan2(0x1p125, 1.0), 0xF);
}

// ---- atan2 ----

constexpr double kAtanBound = 0x1p-78;      // relative, the bound trig_dd.hpp proves
constexpr LD kAtanLdBar = 0.5L + 0x1p-14L;  // long double ulps after the conversion

struct AtanOut {
  double h[4], l[4];
  int ok;
};
__attribute__((target("avx2,fma"))) AtanOut run_atan2(const LD (&y)[4], const LD (&x)[4]) {
  double yh[4], yl[4], xh[4], xl[4];
  for (int i = 0; i < 4; ++i)
    dd::split(y[i], yh[i], yl[i], dd::atan2_min, dd::atan2_max), dd::split(x[i], xh[i], xl[i], dd::atan2_min, dd::atan2_max);
  __m256d h, l;
  AtanOut o;
  o.ok = dd::atan2_dd4(_mm256_loadu_pd(yh), _mm256_loadu_pd(yl), _mm256_loadu_pd(xh), _mm256_loadu_pd(xl), h, l);
  _mm256_storeu_pd(o.h, h), _mm256_storeu_pd(o.l, l);
  return o;
}

// (y, x) pairs: what to_euler, to_axis_angle and slerp pass (unit-scale
// combinations and norms), random long doubles of all magnitudes in and out of
// the covered range, ratios next to k/64 (the table's points and the midpoints
// between them) and next to 1 (the octant boundary), signed zeros, specials.
std::pair<std::vector<LD>, std::vector<LD>> atan2_arguments() {
  std::mt19937_64 g(20261221);
  std::vector<LD> ys, xs;
  auto full = [&] {  // a long double in [1/2, 1) with all 64 bits random, random sign
    const LD m = LD(g() | (1ULL << 63)) * 0x1p-64L;
    return g() & 1 ? m : -m;
  };
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 200000; ++i) {
    const double y = u(g), x = u(g);
    ys.push_back(y), xs.push_back(x);
  }
  for (int i = 0; i < 100000; ++i) ys.push_back(std::fabs(full())), xs.push_back(std::fabs(full()));
  std::uniform_int_distribution<int> e(-140, 140);
  for (int i = 0; i < 200000; ++i) {
    const LD my = full(), mx = full();
    const int ey = e(g), ex = e(g);
    ys.push_back(std::ldexp(my, ey)), xs.push_back(std::ldexp(mx, ex));
  }
  std::uniform_int_distribution<int> small(-8, 8);
  for (int i = 0; i < 100000; ++i) {
    const LD m = full();
    const int ex = small(g);
    const LD x = std::ldexp(m, ex), d = LD(u(g)) * 1e-3L;
    ys.push_back(x * (1 + d)), xs.push_back(x);  // |y| ~ |x|
  }
  for (int k = 0; k <= 128; ++k) {  // ratios k/128: the table's points (k even) and midpoints
    for (int d = -30; d <= 30; ++d) {
      const LD x = full(), r = LD(k) / 128 + LD(d) * 0x1p-62L;
      ys.push_back(x * r), xs.push_back(x);
      ys.push_back(x), xs.push_back(-x * r);
    }
  }
  // k = 1 with delta near -1/128 and the low halves near +-u of the high ones
  // (b just above a power of two): there th + tl is furthest from
  // renormalised (|tl| up to 3.5u |th|), the case an independent review
  // built against a tail that squared th alone (2^-79.1).
  std::uniform_int_distribution<int> ee(-8, 8), jj(0, 1 << 20), mm(1, 1 << 10);
  for (int i = 0; i < 100000; ++i) {
    const int ex = ee(g), j = jj(g), m = mm(g);
    const bool sx = g() & 1, sy = g() & 1, nx = g() & 1, ny = g() & 1, swap = g() & 1;
    const double bh = std::ldexp(1 + j * 0x1p-52, ex), ah = bh / 128 * (1 + m * 0x1p-45);
    const LD half_u = 0x1p-53L - 0x1p-63L;
    LD x = LD(bh) + LD(bh) * half_u * (sx ? 1 : -1), y = LD(ah) + LD(ah) * half_u * (sy ? 1 : -1);
    if (nx) x = -x;
    if (ny) y = -y;
    if (swap) std::swap(x, y);
    ys.push_back(y), xs.push_back(x);
  }
  const LD inf = std::numeric_limits<LD>::infinity();
  const LD sp[] = {0.0L, -0.0L, 1.0L, -1.0L, 1e-300L, 1e300L, inf, -inf, LD(NAN), 0x1p-125L, -0x1p125L,
                   std::nextafter(0x1p-125L, LD(0)), std::nextafter(0x1p125L, inf), 1e-4000L, 3.0L, 1e-30L};
  for (LD a : sp)
    for (LD b : sp) ys.push_back(a), xs.push_back(b);
  while (ys.size() % 4) ys.push_back(1), xs.push_back(2);
  return {ys, xs};
}

// What the kernel declines: either argument neither 0 nor within
// [2^-125, 2^125] (NaN and Inf included), and both 0.
bool atan2_must_decline(LD y, LD x) {
  const auto outside = [](LD v) { return !(v == 0 || (std::fabs(v) >= 0x1p-125L && std::fabs(v) <= 0x1p125L)); };
  return outside(y) || outside(x) || (y == 0 && x == 0);
}

struct AtanMeasure {
  double worst = 0;
  std::size_t decided = 0, declined = 0, wrong_decline = 0, wrong_zero_sign = 0;
};
AtanMeasure measure_atan2(const std::vector<LD>& ys, const std::vector<LD>& xs,
                          const std::function<void(double&, double&)>& perturb = {}) {
  AtanMeasure m;
  for (std::size_t k = 0; k + 4 <= xs.size(); k += 4) {
    const LD y[4] = {ys[k], ys[k + 1], ys[k + 2], ys[k + 3]}, x[4] = {xs[k], xs[k + 1], xs[k + 2], xs[k + 3]};
    AtanOut o = run_atan2(y, x);
    for (int i = 0; i < 4; ++i) {
      const bool must = atan2_must_decline(y[i], x[i]), decided = o.ok >> i & 1;
      if (decided == must) ++m.wrong_decline;
      if (!decided) {
        ++m.declined;
        continue;
      }
      ++m.decided;
      if (perturb) perturb(o.h[i], o.l[i]);
      const Q truth = atan2q(Q(y[i]), Q(x[i]));
      const double err = rel(Q(o.h[i]) + Q(o.l[i]), truth);
      if (truth == 0 && std::signbit(o.h[i]) != std::signbit(double(truth))) ++m.wrong_zero_sign;
      m.worst = std::isnan(err) ? 1.0 : std::max(m.worst, err);
    }
  }
  return m;
}

TEST(TrigDD, Atan2KernelWithinItsBound) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  const auto [ys, xs] = atan2_arguments();
  const AtanMeasure m = measure_atan2(ys, xs);
  std::printf("atan2_dd4: worst 2^%.2f relative, %zu decided, %zu declined\n", std::log2(m.worst), m.decided,
              m.declined);
  EXPECT_LE(m.worst, kAtanBound);
  EXPECT_EQ(m.wrong_decline, 0u);  // declined exactly what trig_dd.hpp says
  EXPECT_EQ(m.wrong_zero_sign, 0u);
  EXPECT_GT(m.declined, 100u);
  // Negative control: one result in 1000 moved by 2^-76 of itself.
  int n = 0;
  const AtanMeasure bad = measure_atan2(ys, xs, [&n](double& hi, double& lo) {
    if (++n % 1000 == 0) lo += hi * 0x1p-76;
  });
  EXPECT_GT(bad.worst, kAtanBound);
}

TEST(TrigDD, Atan2DeclinedLanesRaiseNothing) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  const LD inf = std::numeric_limits<LD>::infinity();
  std::feclearexcept(FE_ALL_EXCEPT);
  const AtanOut o = run_atan2({inf, LD(NAN), 0.0L, 1.0L}, {inf, 1.0L, 0.0L, LD(NAN)});
  EXPECT_EQ(o.ok, 0);
  EXPECT_EQ(std::fetestexcept(FE_INVALID), 0);
}

// The wrappers (atan2_4_x, atan2_x for long double): within kAtanLdBar where
// the kernel decides, libm's bits where it declines and with the kernels off.
WrapperResult measure_atan2_wrappers(const std::vector<LD>& ys, const std::vector<LD>& xs,
                                     const std::function<void(LD&)>& perturb = {}) {
  WrapperResult w;
  for (std::size_t k = 0; k + 4 <= xs.size(); k += 4) {
    const LD y[4] = {ys[k], ys[k + 1], ys[k + 2], ys[k + 3]}, x[4] = {xs[k], xs[k + 1], xs[k + 2], xs[k + 3]};
    LD r[4];
    qc::detail::atan2_4_x(y, x, r);
    const int ok = qc::detail::use_fma_kernels() ? run_atan2(y, x).ok : 0;
    for (int i = 0; i < 4; ++i) {
      if (perturb) perturb(r[i]);
      if (!same_bits(qc::detail::atan2_x(y[i], x[i]), r[i])) ++w.not_libm;
      if (ok >> i & 1) {
        const Q truth = atan2q(Q(y[i]), Q(x[i]));
        w.worst = std::max(w.worst, ld_ulps(r[i], truth));
        if (truth == 0 && std::signbit(r[i]) != std::signbit(double(truth))) ++w.not_libm;
      } else if (!same_bits(r[i], std::atan2(y[i], x[i]))) {
        ++w.not_libm;
      }
    }
  }
  return w;
}

TEST(TrigDD, Atan2WrappersWithinHalfAnUlpOfLongDouble) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  const auto [ys, xs] = atan2_arguments();
  const WrapperResult w = measure_atan2_wrappers(ys, xs);
  std::printf("atan2_4_x / atan2_x (long double): worst %.5Lf ulp\n", w.worst);
  EXPECT_LE(w.worst, kAtanLdBar);
  EXPECT_EQ(w.not_libm, 0u);
  int n = 0;
  const WrapperResult bad = measure_atan2_wrappers(
      ys, xs, [&n](LD& v) { v = ++n % 1000 || !std::isfinite(v) || v == 0 ? v : std::nextafter(v, LD(4)); });
  EXPECT_GT(bad.worst, kAtanLdBar);
  EXPECT_GT(bad.not_libm, 0u);
}

TEST(TrigDD, Atan2SwitchedOffIsLibmBitForBit) {
  const auto [ys, xs] = atan2_arguments();
  qc::detail::fma_kernels_switch() = false;
  const WrapperResult w = measure_atan2_wrappers(ys, xs);
  qc::detail::fma_kernels_switch() = true;
  EXPECT_EQ(w.not_libm, 0u);
}

// atan(k/64): hi the nearest double, lo within one of its ulps of the rest.
Q atan_entry(int k) { return atanq(Q(k) / 64); }
TEST(TrigDD, AtanTableIsAtanOfMultiplesOf1Over64) {
  EXPECT_EQ(table_errors(dd::atan_table, atan_entry), 0u);
  double t[65][2];
  std::memcpy(t, dd::atan_table, sizeof t);
  t[40][1] = std::nextafter(std::nextafter(t[40][1], 1.0), 1.0);  // negative control
  EXPECT_EQ(table_errors(t, atan_entry), 1u);
}

// No lane raises FE_INVALID, FE_OVERFLOW, FE_UNDERFLOW or FE_DIVBYZERO, on
// any argument (the split included: what it declines it does not convert;
// what the kernels decide keeps every intermediate normal). 1e-300 squared
// shows the check can fail.
TEST(TrigDD, KernelsRaiseNoFlags) {
  if (!have_kernel()) GTEST_SKIP() << "no AVX2+FMA: only the libm path runs here";
  constexpr int kFlags = FE_INVALID | FE_OVERFLOW | FE_UNDERFLOW | FE_DIVBYZERO;
  std::size_t raised = 0;
  const auto xs = arguments();
  for (std::size_t k = 0; k + 4 <= xs.size(); k += 4) {
    std::feclearexcept(FE_ALL_EXCEPT);
    (void)run({xs[k], xs[k + 1], xs[k + 2], xs[k + 3]});
    raised += std::fetestexcept(kFlags) != 0;
  }
  const auto [ys, xa] = atan2_arguments();
  for (std::size_t k = 0; k + 4 <= xa.size(); k += 4) {
    std::feclearexcept(FE_ALL_EXCEPT);
    (void)run_atan2({ys[k], ys[k + 1], ys[k + 2], ys[k + 3]}, {xa[k], xa[k + 1], xa[k + 2], xa[k + 3]});
    raised += std::fetestexcept(kFlags) != 0;
  }
  EXPECT_EQ(raised, 0u);
  volatile double tiny = 1e-300;
  std::feclearexcept(FE_ALL_EXCEPT);
  EXPECT_EQ(tiny * tiny, 0.0);
  EXPECT_NE(std::fetestexcept(kFlags), 0);
}

}  // namespace

#else
TEST(TrigDD, NeedsQuadmath) { GTEST_SKIP() << "no __float128 / quadmath.h here: the truth this test measures against"; }
#endif
