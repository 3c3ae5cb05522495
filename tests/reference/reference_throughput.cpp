// Throughput of the reference dispatcher: reference() evaluations per second,
// single thread, for every op of the table over the campaign generators'
// inputs (every applicable input class, double precision, Euler orders
// cycled). Informational only: registered as a ctest test that prints and
// always passes (no timing assertions). Usage:
//   qc_reference_throughput [seconds_per_op=0.25] [bits=working_bits] [op]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "harness/generators.hpp"
#include "harness/ops.hpp"
#include "harness/reference.hpp"

int main(int argc, char** argv) {
  using namespace qc::harness;
  const double seconds = argc > 1 ? std::atof(argv[1]) : 0.25;
  const int bits = argc > 2 ? std::atoi(argv[2]) : working_bits;
  const std::string only = argc > 3 ? argv[3] : "";
  std::printf("reference() throughput, 1 thread, %d bits, %.2f s per op\n", bits, seconds);
  std::printf("  %-17s %12s %10s %8s\n", "op", "evals/s", "us/eval", "ok %");
  double sink = 0;
  for (const auto& sp : op_table) {
    if (!only.empty() && sp.name != only) continue;
    std::vector<Call> calls;
    const auto classes = classes_for(sp.op);
    for (int k = 0; k < 4096; ++k) {
      const InputClass c = classes[static_cast<std::size_t>(k) % classes.size()];
      const int order = k % qc::euler_order_count;
      Rng rng = rng_for(12345, sp.op, c, order, static_cast<std::uint64_t>(k));
      calls.push_back(generate(sp.op, c, Precision::f64, rng, order));
    }
    using clock = std::chrono::steady_clock;
    long n = 0, ok = 0;
    const auto t0 = clock::now();
    double dt = 0;
    do {
      for (int k = 0; k < 64; ++k, ++n) {
        const RefResult r = reference(calls[static_cast<std::size_t>(n) % calls.size()], bits);
        ok += r.status == Status::ok;
        sink += r.hi[0];
      }
      dt = std::chrono::duration<double>(clock::now() - t0).count();
    } while (dt < seconds);
    std::printf("  %-17s %12.0f %10.2f %8.1f\n", std::string(sp.name).c_str(), static_cast<double>(n) / dt,
                1e6 * dt / static_cast<double>(n), 100.0 * static_cast<double>(ok) / static_cast<double>(n));
  }
  std::printf("(checksum %g)\n", sink);
  return 0;
}
