// The generic fuzz target: one source (target.cpp) compiled once per op family
// (QC_FUZZ_FAMILY, set by fuzz/CMakeLists.txt), driven by the op table.
//
// Input layout (see fuzz/README.md):
//   byte 0   op selector: index into the target's ops (op_table order), mod count
//   byte 1   flags: bit 0 = double (else float) precision
//                   bit 1 = project (cheap mode): quaternion and vec3 arguments
//                           are normalised in long double and rounded, a mat3
//                           argument is the rotation matrix of its first 4
//                           numbers taken as a quaternion
//   byte 2   Euler order index, mod 24 (ignored by ops without an order)
//   then     input_width(op) numbers, raw IEEE bit patterns, host byte order:
//            4 bytes each (float) or 8 bytes each (double). Shorter inputs are
//            ignored; trailing bytes are ignored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "harness/subject.hpp"

namespace qc::fuzz {

inline constexpr std::size_t header_bytes = 3;

// A subject as the fuzzers see it: its budgets may be those of another
// subject (the planted negative-control subject uses qc<float>'s).
struct FuzzSubject {
  const harness::Subject* subject;
  std::string budget_name;
};

// The subjects under test, defined by exactly one of fuzz/subjects_all.cpp
// (every registered subject) or fuzz/planted_subject.cpp (plus the planted one).
std::vector<FuzzSubject> subjects_under_test();

// Builds the const tables for one target: the ops of `family` narrowed by
// `selection` (fuzz/select.hpp). Call once, from LLVMFuzzerInitialize.
void initialize(std::string_view family, std::string_view selection);

// One fuzz input: decodes, runs every subject entry of the op, checks.
// Traps (__builtin_trap) on a finding of a failing subject.
int test_one(const std::uint8_t* data, std::size_t size);

}  // namespace qc::fuzz
