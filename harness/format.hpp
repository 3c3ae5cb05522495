// Exact text forms of numbers for failure messages and reproduce lines:
// hexfloat round-trips through strtod, so a printed input is the input.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "harness/values.hpp"

namespace qc::harness {

inline std::string hex(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%a", x);
  return b;
}

inline std::string hex_u64(std::uint64_t x) {
  char b[32];
  std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(x));
  return b;
}

// "(hex, hex, ...)"
inline std::string values_hex(const Values& v) {
  std::string s = "(";
  for (int i = 0; i < v.n; ++i) (s += i ? ", " : "") += hex(v[i]);
  return s + ")";
}

}  // namespace qc::harness
