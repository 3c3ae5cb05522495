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
// kernels, dot<double> and rotate_batch<double>.
#include <gtest/gtest.h>

#include <cfenv>
#include <cmath>
#include <functional>
#include <string>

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
    for (int slot = 0; slot < call.in.n; ++slot) {
      Call bad = call;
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
}

}  // namespace
}  // namespace subjects_test
