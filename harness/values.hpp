// Flat, allocation-free carriers for one call of one op: every subject,
// the reference dispatcher, the fuzzers and the CLI exchange these.
// Inputs of a float subject are float values held exactly in doubles.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "harness/ops.hpp"
#include "qc/types.hpp"

namespace qc::harness {

enum class Precision : std::uint8_t { f32, f64 };

constexpr std::string_view type_name(Precision p) { return p == Precision::f32 ? "float" : "double"; }

// Up to 16 doubles: the arguments of an op laid end to end (ops.hpp Kind
// widths), or its result.
struct Values {
  std::array<double, 16> v{};
  int n = 0;
  constexpr double& operator[](int i) { return v[static_cast<std::size_t>(i)]; }
  constexpr const double& operator[](int i) const { return v[static_cast<std::size_t>(i)]; }
  constexpr void push(double x) { v[static_cast<std::size_t>(n++)] = x; }
};

struct Call {
  Op op{};
  EulerOrder order{};  // used by ops whose spec says takes_order
  Values in;
};

}  // namespace qc::harness
