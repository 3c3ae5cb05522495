// The reference dispatcher: evaluates any op of the table with qc::ref (MPFR,
// reference/) on exact inputs and returns the exact result as double-double
// pairs (hi + lo carries ~106 bits, far below half an ulp of double), which
// is all the metrics need. Thread-safe: MPFR state is per thread.
#pragma once

#include <mpfr.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "harness/values.hpp"

namespace qc::harness {

enum class Status : std::uint8_t {
  ok,         // hi/lo hold the exact result
  nan,        // an input is NaN/Inf: the contract expects NaN in every component
  ambiguous,  // the op has no unique answer here (e.g. from_two_vectors of exactly
              // antiparallel vectors); only contract properties apply
  undefined,  // outside the domain (e.g. inverse of the zero quaternion)
};

constexpr std::string_view status_name(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::nan: return "nan";
    case Status::ambiguous: return "ambiguous";
    case Status::undefined: return "undefined";
  }
  return "?";
}

// Which evaluation produced a RefResult: the MPFR reference (qc::ref), or the
// certified double-double fast path (harness/fastref.hpp), which returns only
// results equal to MPFR's (hi bit for bit, hi + lo within 2^-100 relative).
enum class RefPath : std::uint8_t { mpfr, fast };

constexpr std::string_view path_name(RefPath p) { return p == RefPath::fast ? "fast" : "mpfr"; }

struct RefResult {
  Values hi, lo;
  // Exact::tail per component (empty = all 0): set by the MPFR path for
  // components below tiny_exact (harness/metrics.hpp).
  Values tail;
  Status status = Status::ok;
  RefPath path = RefPath::mpfr;
};

// How reference() evaluates: `automatic` tries the fast path first (only at
// the working precision) and falls back to MPFR; `mpfr` always uses MPFR.
// The process default is automatic, or mpfr when the environment variable
// QC_REFERENCE=mpfr is set; set_reference_mode() overrides it for the calling
// thread (tests, benchmarks).
enum class RefMode : std::uint8_t { automatic, mpfr };
RefMode reference_mode();
void set_reference_mode(RefMode m);

// Working precision in bits (proved sufficient by tests/reference/test_precision:
// 128 vs 256 bits agree to 2^-120 relative, see reference/README.md).
inline constexpr int working_bits = 128;

RefResult reference(const Call& call, int bits = working_bits);
// Always MPFR (what reference() returns under RefMode::mpfr).
RefResult reference_mpfr_only(const Call& call, int bits = working_bits);

// The exact result printed to `digits` significant decimal digits, one string
// per component (for `quatcheck eval`).
std::vector<std::string> reference_text(const Call& call, int digits = 40);

// The result before rounding to double-double: component i (i < width of the
// op's result kind) is written into out[i], rounded to out[i]'s own precision
// (give it >= bits to keep every bit). Same status as reference(); out[i] is
// NaN unless ok. Used by the two-precision self-check.
Status reference_mpfr(const Call& call, int bits, mpfr_ptr const* out);

// x rounded to nearest in the target format, subnormals included.
double round_to(double hi, double lo, Precision p);

}  // namespace qc::harness
