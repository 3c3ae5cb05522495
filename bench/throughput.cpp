// Suite throughput: reference-checked samples per second, per op, for
// qc<float> -- one sample = harness::generate (uniform class) + the subject's
// entry + harness::measure (MPFR reference + metric + contract checks) -- on
// 1 and 2 threads. Run with `quatcheck_bench --qc_throughput`.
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
  for (const char* sname : {"qc<float>", "qc<double>"}) {
    const harness::Subject* s = harness::find_subject(sname);
    if (!s) continue;
    for (const auto& e : s->entries) {
      if (!e.variant.empty()) continue;
      const harness::Entry* ep = &e;
      const std::string name = "throughput/" + e.id() + "/" + s->name();
      benchmark::RegisterBenchmark(name.c_str(), [s, ep](benchmark::State& st) {
        const auto cls = harness::applies(ep->op, harness::InputClass::uniform) ? harness::InputClass::uniform
                                                                                 : harness::classes_for(ep->op).front();
        harness::Rng rng(0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(st.thread_index()));
        double worst = 0;
        for (auto _ : st) {
          const harness::Call c = harness::generate(ep->op, cls, s->precision, rng, 0);
          const auto m = harness::measure(c, ep->fn(c), s->precision, s->gating);
          worst = m.ulps > worst ? m.ulps : worst;
          benchmark::DoNotOptimize(worst);
        }
        st.counters["samples/s/thread"] =
            benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kAvgThreads);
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
