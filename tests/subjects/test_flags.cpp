// Floating-point exception flags, data-driven: every entry of every gating
// subject (qc<float>, qc<double>: the ops and their batch forms), a quiet
// NaN in each input slot in turn, must give all NaN and raise no
// FE_INVALID, FE_OVERFLOW or FE_DIVBYZERO -- with the SIMD kernels as the
// CPU allows, with AVX-512 switched off and with every kernel switched off.
// IEEE 754 arithmetic on a quiet NaN is quiet; what raises FE_INVALID is an
// ordered comparison (C++'s <, <=, >, >= and the _CMP_*_OS predicates),
// which a kernel's range test must not apply to an unfiltered input (an
// application that traps FE_INVALID would stop there, and the scalar path
// raises nothing). Found by this test: nlerp's, inverse's and normalize's
// kernels, dot<double> and rotate_batch<double>; with the other inputs at
// +-max, ten qc<double> kernels that formed products before declining.
// And, differentially, the kernels raise no flag that the scalar path (all
// kernels off) does not raise on the same input, over every input class
// scaled across the precision's range: found 18 entries' kernels raising
// FE_OVERFLOW/FE_INVALID on finite inputs they then declined (q at 2^600),
// rotate<float>'s spare lane overflowing float, and the AVX2 N x N float
// kernel dividing by a zero |q|^2 (FE_DIVBYZERO).
#include <gtest/gtest.h>

#include <cfenv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "harness/generators.hpp"
#include "harness/subject.hpp"
#include "qc/batch.hpp"
#include "qc/qc.hpp"

namespace subjects_test {
namespace {

using qc::harness::Call;
using qc::harness::Entry;
using qc::harness::Precision;
using qc::harness::Subject;
using qc::harness::Values;

constexpr int kFlags = FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO;

// Entry calls that raised a flag or did not give all NaN, over `draws`
// inputs with a quiet NaN in each slot; `fn` replaces the entry's function
// when given (negative control).
struct FlagCount {
  long calls = 0, raised = 0, not_nan = 0;
  std::string first;
};
FlagCount quiet_nan_flags(const Subject& s, const Entry& e, int draws,
                          const std::function<Values(const Call&)>& fn = {}) {
  // Ordinary inputs (the generators' uniform class, exact in the subject's
  // precision), so the kernels take them when no NaN is there.
  qc::harness::Rng g(17);
  FlagCount c;
  for (int d = 0; d < draws; ++d) {
    const int order = (7 * d) % qc::euler_order_count;
    const Call call = qc::harness::generate(e.op, qc::harness::InputClass::uniform, s.precision, g,
                                            e.supports(qc::euler_order(order)) ? order : 0);
    // Odd draws put every other slot at +-max of the precision: a kernel
    // that multiplies before it declines the NaN overflows there (the
    // scalar path declines first and raises nothing).
    const double max = s.precision == Precision::f32 ? double(std::numeric_limits<float>::max())
                                                     : std::numeric_limits<double>::max();
    for (int slot = 0; slot < call.in.n; ++slot) {
      Call bad = call;
      if (d % 2 == 1)
        for (int k = 0; k < bad.in.n; ++k) bad.in[k] = (k % 2 ? -1 : 1) * max;
      bad.in[slot] = std::numeric_limits<double>::quiet_NaN();
      std::feclearexcept(FE_ALL_EXCEPT);
      const Values out = fn ? fn(bad) : e.fn(bad);
      const int flags = std::fetestexcept(kFlags);
      bool nan = out.n > 0;
      for (int i = 0; i < out.n; ++i) nan &= std::isnan(out[i]);
      ++c.calls;
      c.raised += flags != 0;
      c.not_nan += !nan;
      if ((flags != 0 || !nan) && c.first.empty())
        c.first = s.name() + " " + e.id() + " slot " + std::to_string(slot) +
                  (flags & FE_INVALID ? " FE_INVALID" : "") + (flags & FE_OVERFLOW ? " FE_OVERFLOW" : "") +
                  (flags & FE_DIVBYZERO ? " FE_DIVBYZERO" : "") + (nan ? "" : " (not all NaN)");
    }
  }
  return c;
}

// The kernel switches set for one configuration, restored afterwards.
struct Kernels {
  bool fma, avx512;
  const char* name;
};
constexpr Kernels kConfigs[] = {{true, true, "kernels as the CPU allows"},
                                {true, false, "AVX-512 off"},
                                {false, false, "all kernels off"}};

TEST(Flags, QuietNaNRaisesNoFlagInAnyQcEntry) {
  int subjects = 0;
  for (const auto& config : kConfigs) {
    bool& fma = qc::detail::fma_kernels_switch();
    bool& avx512 = qc::detail::avx512_kernels_switch();
    const bool fma_was = fma, avx512_was = avx512;
    fma = config.fma, avx512 = config.avx512;
    for (const Subject& s : qc::harness::all_subjects()) {
      if (s.library != "qc") continue;
      ++subjects;
      for (const Entry& e : s.entries) {
        const FlagCount c = quiet_nan_flags(s, e, 12);
        EXPECT_EQ(c.raised, 0) << config.name << ": " << c.first;
        EXPECT_EQ(c.not_nan, 0) << config.name << ": " << c.first;
        EXPECT_GT(c.calls, 0);
      }
    }
    fma = fma_was, avx512 = avx512_was;
  }
  EXPECT_EQ(subjects, 6);  // qc<float> and qc<double>, three configurations
}

// The flags (kFlags) an entry's call raises, and whether it gave `out`.
int flags_of(const Entry& e, const Call& c, Values& out) {
  std::feclearexcept(FE_ALL_EXCEPT);
  out = e.fn(c);
  return std::fetestexcept(kFlags);
}
std::string hex_list(const Values& v) {
  std::string s;
  char b[40];
  for (int i = 0; i < v.n; ++i) std::snprintf(b, sizeof b, " %a", v[i]), s += b;
  return s;
}

// Calls of every entry where the kernels as configured raise a flag that
// the scalar path (every kernel off) does not, over every input class of
// the op and each draw scaled by powers of two up to the precision's range
// and set flat (at the kernels' gate magnitudes and +-max): a kernel must
// decline an input whose products or sums would overflow before it forms
// them (q = (2^600, 0, 0, 0) has a finite inverse and normalize; the
// scalar path scales and raises nothing). `on` replaces the kernels' call
// when given (negative control).
struct KernelFlagCount {
  long calls = 0, extra = 0;
  std::string first;
};
KernelFlagCount kernel_flags(const Subject& s, const Entry& e, const Kernels& config, int draws,
                             const std::function<int(const Call&, Values&)>& on = {},
                             const std::vector<qc::harness::InputClass>& only = {}) {
  const bool f32 = s.precision == Precision::f32;
  const double max = f32 ? double(std::numeric_limits<float>::max()) : std::numeric_limits<double>::max();
  // Across the range, at the kernels' input gates (2^201, 2^401, 2^451,
  // 2^500, 2^509), and dense from 2^508 to 2^513, where squares and
  // products of four begin to overflow: a gate loosened to there (2^512,
  // 2^513) lets them. (One loosened by a few binades from 2^201 or 2^401
  // overflows nothing: the range tests after it decline.)
  const std::vector<int> scales =
      f32 ? std::vector<int>{-140, -120, -60, 60, 100, 120, 125, 126, 127}
          : std::vector<int>{-1070, -1020, -900, -600, -300, 201, 300, 401, 451, 500,
                             505, 508, 509, 510, 511, 512, 513, 600, 900, 1020};
  const std::vector<double> flats =
      f32 ? std::vector<double>{max, 0x1.8p126, 0x1.8p100, 0x1.8p63}
          : std::vector<double>{max, 0x1.8p511, 0x1.8p510, 0x1.8p508, 0x1.8p500, 0x1.8p450, 0x1.8p400, 0x1.8p200};
  // Which slots a scale or a flat value applies to: all, the first half
  // (q0, p, m's first rows), the second half (q1 and t), the last slot
  // alone (t, v.z, an angle), the first four (a quaternion q alone, before
  // v) and the rest (v alone).
  constexpr int masks = 6;
  constexpr const char* mask_names[masks] = {"all slots", "first half", "second half",
                                             "last slot", "first four", "after four"};
  const auto scaled_slot = [](int mask, int k, int n) {
    return mask == 0 || (mask == 1 && k < n / 2) || (mask == 2 && k >= n / 2) || (mask == 3 && k == n - 1) ||
           (mask == 4 && k < 4) || (mask == 5 && k >= 4);
  };
  bool& fma = qc::detail::fma_kernels_switch();
  bool& avx512 = qc::detail::avx512_kernels_switch();
  const bool fma_was = fma, avx512_was = avx512;
  KernelFlagCount c;
  for (const auto cls : only.empty() ? qc::harness::classes_for(e.op) : only) {
    qc::harness::Rng g(29 + int(cls));
    for (int d = 0; d < draws; ++d) {
      const int order = (5 * d) % qc::euler_order_count;
      const Call call = qc::harness::generate(e.op, cls, s.precision, g, e.supports(qc::euler_order(order)) ? order : 0);
      // Variants: as drawn (v = -1); scaled (v < scaled); set flat (each
      // chosen slot at one magnitude, signs all + or alternating: the
      // pattern whose products add up, (a, a, a, a) (a, -a, a, -a)).
      const int scaled = int(scales.size()) * masks, variants = scaled + int(flats.size()) * masks * 2;
      for (int v = -1; v < variants; ++v) {
        Call x = call;
        const int mask = (v < scaled ? v : v - scaled) % masks;
        for (int k = 0; k < x.in.n; ++k)
          if (v >= 0 && scaled_slot(mask, k, x.in.n))
            x.in[k] = v < scaled ? std::ldexp(x.in[k], scales[v / masks])
                                 : ((v - scaled) / masks % 2 && k % 2 ? -1 : 1) * flats[(v - scaled) / masks / 2];
        if (f32)  // (exact floats, as the generators give: no rounding of ours in the call)
          for (int k = 0; k < x.in.n; ++k) x.in[k] = double(float(x.in[k]));
        Values off, kern;
        fma = false, avx512 = false;
        const int flags_off = flags_of(e, x, off);
        fma = config.fma, avx512 = config.avx512;
        const int flags_on = on ? on(x, kern) : flags_of(e, x, kern);
        fma = fma_was, avx512 = avx512_was;
        ++c.calls;
        // (An +-Inf input may raise FE_INVALID, on either path: README's
        // contract, Inf times 0 in some kernels and x - x in the float
        // scalar paths' finiteness tests.)
        bool inf = false;
        for (int k = 0; k < x.in.n; ++k) inf |= std::isinf(x.in[k]);
        const int extra = flags_on & ~flags_off & (inf ? ~FE_INVALID : ~0);
        c.extra += extra != 0;
        if (extra != 0 && c.first.empty())
          c.first = s.name() + " " + e.id() + " " + std::string(qc::harness::class_names[int(cls)]) +
                    (v < 0 ? "" : v < scaled ? " scaled 2^" + std::to_string(scales[v / masks]) : " set flat") +
                    (v < 0 ? "" : std::string(" (") + mask_names[mask] + ")") +
                    (extra & FE_INVALID ? " FE_INVALID" : "") + (extra & FE_OVERFLOW ? " FE_OVERFLOW" : "") +
                    (extra & FE_DIVBYZERO ? " FE_DIVBYZERO" : "") + ", inputs" + hex_list(x.in);
      }
    }
  }
  return c;
}

TEST(Flags, KernelsRaiseNoFlagTheScalarPathDoesNot) {
  long calls = 0;
  for (const auto& config : kConfigs) {
    if (!config.fma) continue;  // (the scalar path itself)
    for (const Subject& s : qc::harness::all_subjects()) {
      if (s.library != "qc") continue;
      for (const Entry& e : s.entries) {
        const KernelFlagCount c = kernel_flags(s, e, config, 20);
        EXPECT_EQ(c.extra, 0) << config.name << ": " << c.extra << " of " << c.calls << " calls, first " << c.first;
        calls += c.calls;
      }
    }
  }
  std::printf("kernel flags: %ld calls compared with the scalar path\n", calls);
}

// Negative control: the same loop sees a flag raised during the call when
// the first input is NaN (0/0 there: what an ordered comparison on the NaN,
// as the kernels' range tests did under GCC, raises), and a result that is
// not all NaN.
TEST(Flags, NegativeControl) {
  const Subject* s = qc::harness::find_subject("qc<double>");
  ASSERT_NE(s, nullptr);
  const Entry* e = s->find("dot");
  ASSERT_NE(e, nullptr);
  const auto raising = [&](const Call& c) {
    Values v = e->fn(c);
    volatile double zero = 0.0;
    if (std::isnan(c.in[0])) v[0] = zero / zero;  // FE_INVALID
    return v;
  };
  const FlagCount c = quiet_nan_flags(*s, *e, 4, raising);
  EXPECT_GT(c.raised, 0);
  const auto finite_out = [&](const Call& c) {
    Values v = e->fn(c);
    v[0] = 0.0;
    return v;
  };
  EXPECT_GT(quiet_nan_flags(*s, *e, 4, finite_out).not_nan, 0);
  // kernel_flags sees a flag that only the kernels' call raises: here an
  // overflow (injected when `when` holds for the call) wherever an input is
  // 2^600 or more, as the kernels' products did before their input gates;
  // and none where that call is the scalar path's own.
  const auto injecting = [&](const Entry* entry, auto&& when) {
    return [&, entry, when](const Call& c, Values& out) {
      std::feclearexcept(FE_ALL_EXCEPT);
      out = entry->fn(c);
      volatile double big = std::numeric_limits<double>::max();
      if (when(c)) big = big * 2;  // FE_OVERFLOW
      return std::fetestexcept(kFlags);
    };
  };
  const auto largest = [](const Call& c, int from, int to) {
    double m = 0;
    for (int k = from; k < to; ++k) m = std::fmax(m, std::fabs(c.in[k]));
    return m;
  };
  const auto any_huge = [&](const Call& c) { return largest(c, 0, c.in.n) >= 0x1p600; };
  const auto scalar = [&](const Call& c, Values& out) { return flags_of(*e, c, out); };
  EXPECT_GT(kernel_flags(*s, *e, kConfigs[0], 2, injecting(e, any_huge)).extra, 0);
  EXPECT_EQ(kernel_flags(*s, *e, kConfigs[2], 2, scalar).extra, 0);
  // And its variants run: an overflow injected only where the largest input
  // lies in [2^512, 2^514) (dot's unit quaternions scaled by 2^512, 2^513),
  // only where the last slot alone is huge, and only where rotate's first
  // four alone (all of q, not v) are, on uniform draws (inputs below 2^10 as
  // drawn), is counted.
  const std::vector<qc::harness::InputClass> uniform = {qc::harness::InputClass::uniform};
  const auto at_gate = [&](const Call& c) {
    const double m = largest(c, 0, c.in.n);
    return m >= 0x1p512 && m < 0x1p514;
  };
  const auto last_alone = [&](const Call& c) {
    return largest(c, c.in.n - 1, c.in.n) >= 0x1p600 && largest(c, 0, c.in.n - 1) < 0x1p10;
  };
  const auto first_four_alone = [&](const Call& c) {
    bool huge = true;
    for (int k = 0; k < 4; ++k) huge &= std::fabs(c.in[k]) >= 0x1p600;
    return huge && largest(c, 4, c.in.n) < 0x1p10;
  };
  EXPECT_GT(kernel_flags(*s, *e, kConfigs[0], 2, injecting(e, at_gate), uniform).extra, 0);
  EXPECT_GT(kernel_flags(*s, *e, kConfigs[0], 2, injecting(e, last_alone), uniform).extra, 0);
  const Entry* r = s->find("rotate");
  ASSERT_NE(r, nullptr);
  EXPECT_GT(kernel_flags(*s, *r, kConfigs[0], 2, injecting(r, first_four_alone), uniform).extra, 0);
}

}  // namespace
}  // namespace subjects_test
