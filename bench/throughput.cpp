// Suite throughput: reference-checked samples per second, per op, for
// qc<float> and qc<double> -- one sample = harness::generate (uniform class) +
// the subject's entry + harness::measure (reference: the fast double-double
// path with MPFR fall-back, or MPFR forced in throughput_mpfr/...; metric;
// contract checks) -- on 1 and 2 threads. Counters: samples/s/thread and
// fast_fraction (share of samples whose reference came from the fast path).
// Run with `quatcheck_bench --qc_throughput`.
// Built only when the harness (generators, reference, subjects) is available
// (QC_BENCH_THROUGHPUT, set by bench/CMakeLists.txt).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#ifdef QC_BENCH_THROUGHPUT
#include "harness/check.hpp"
#include "harness/generators.hpp"
#endif

namespace qc::bench {

#ifdef QC_BENCH_THROUGHPUT
void register_throughput() {
  // throughput/...: the default reference (fast double-double path, MPFR
  // fall-back); throughput_mpfr/...: MPFR forced (RefMode::mpfr), for comparison.
  for (const bool mpfr : {false, true})
    for (const char* sname : {"qc<float>", "qc<double>"}) {
      const harness::Subject* s = harness::find_subject(sname);
      if (!s) continue;
      for (const auto& e : s->entries) {
        if (!e.variant.empty()) continue;
        const harness::Entry* ep = &e;
        const std::string name = std::string(mpfr ? "throughput_mpfr/" : "throughput/") + e.id() + "/" + s->name();
        benchmark::RegisterBenchmark(name.c_str(), [s, ep, mpfr](benchmark::State& st) {
          const auto cls = harness::applies(ep->op, harness::InputClass::uniform) ? harness::InputClass::uniform
                                                                                   : harness::classes_for(ep->op).front();
          harness::set_reference_mode(mpfr ? harness::RefMode::mpfr : harness::RefMode::automatic);
          harness::Rng rng(0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(st.thread_index()));
          const harness::PathCounts before = harness::path_counts();
          double worst = 0;
          for (auto _ : st) {
            const harness::Call c = harness::generate(ep->op, cls, s->precision, rng, 0);
            const auto m = harness::measure(c, ep->fn(c), s->precision, s->gating);
            worst = m.ulps > worst ? m.ulps : worst;
            benchmark::DoNotOptimize(worst);
          }
          const harness::PathCounts after = harness::path_counts();
          harness::set_reference_mode(harness::RefMode::automatic);
          const double fast = static_cast<double>(after.fast - before.fast), all = fast + static_cast<double>(after.mpfr - before.mpfr);
          st.counters["samples/s/thread"] =
              benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kAvgThreads);
          st.counters["fast_fraction"] = benchmark::Counter(all > 0 ? fast / all : 0.0, benchmark::Counter::kAvgThreads);
        })->Threads(1)->Threads(2)->UseRealTime()->Unit(benchmark::kMicrosecond);
      }
    }
}
#else
void register_throughput() {
  std::fprintf(stderr, "quatcheck_bench: --qc_throughput is not available in this build (the harness generators, "
                       "reference or subjects were not built)\n");
}
#endif

}  // namespace qc::bench
