// One checked sample: run a subject's entry on a call, evaluate the reference,
// and measure the result with the op's metric (ops.hpp) plus the contract
// checks that make a "finding" (NaN out of finite input, a finite answer out
// of NaN/Inf input, a non-unit rotation, a wrong rotation).
// Properties, fuzzers, the gate, the report and `quatcheck eval` all use it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "harness/reference.hpp"
#include "harness/subject.hpp"

namespace qc::harness {

enum class Finding : std::uint8_t {
  none,
  nan_from_finite,        // finite in-domain input, NaN or Inf out
  finite_from_nonfinite,  // NaN/Inf input, every output component finite
  not_all_nan,            // NaN/Inf input, some output not NaN (qc's own contract)
  non_unit,               // a rotation quaternion result with |  |q| - 1 | > 64 eps
  wrong_rotation,         // a rotation from rotation inputs off by > 1e-3 rad
  beyond_cap,             // error above ulp_cap: a wrong answer, not an inaccuracy
};

constexpr std::string_view finding_name(Finding f) {
  switch (f) {
    case Finding::none: return "none";
    case Finding::nan_from_finite: return "nan_from_finite";
    case Finding::finite_from_nonfinite: return "finite_from_nonfinite";
    case Finding::not_all_nan: return "not_all_nan";
    case Finding::non_unit: return "non_unit";
    case Finding::wrong_rotation: return "wrong_rotation";
    case Finding::beyond_cap: return "beyond_cap";
  }
  return "?";
}

// Errors above this many ulps are not accuracy but a wrong answer (glibc's
// libm-test-ulps has a hard cap too); no budget may exceed it.
inline constexpr double ulp_cap = 1 << 20;

struct Measurement {
  Status status = Status::ok;     // of the reference
  double ulps = 0;                // the op's metric; 0 when status != ok
  double angle = 0;               // angular error (radians) for rotation results, else NaN
  Finding finding = Finding::none;
  RefResult exact;  // exact.path: which reference produced it (fast or MPFR)
};

// Per-thread tally of which reference path (m.exact.path) served each
// measure() call on this thread; callers take differences around a batch
// (the report does, per cell).
struct PathCounts {
  std::uint64_t fast = 0, mpfr = 0;
};
PathCounts& path_counts();

// Measures `got` (the output of an entry of a subject of precision p) for `call`.
// `strict_nan_contract` applies qc's contract (NaN/Inf in -> all NaN out).
Measurement measure(const Call& call, const Values& got, Precision p, bool strict_nan_contract = false);

// Runs the entry and measures it.
inline Measurement check(const Subject& s, const Entry& e, const Call& call) {
  return measure(call, e.fn(call), s.precision, s.gating);
}

// Whether the op's result is a rotation quaternion (normalize, from_matrix, ...):
// the ops for which non_unit and angular error are meaningful.
bool is_rotation_result(Op op);

// The exact `quatcheck eval` command line that reproduces a call (hexfloat inputs).
std::string eval_command(const Subject& s, const Entry& e, const Call& call);

// Inputs of a call as "name=(hex, hex, ...)" groups, for failure messages.
std::string describe_inputs(const Call& call);

}  // namespace qc::harness
