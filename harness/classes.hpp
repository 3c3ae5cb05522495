// Named input classes: each is generated, measured and budgeted separately
// (harness/generators.hpp builds their inputs; budgets/*.txt budgets them).
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace qc::harness {

enum class InputClass : unsigned char {
  uniform,               // Haar-random rotations, random vectors of random scale
  near_identity,         // rotation angle in [2^-30, 2^-5]
  near_half_turn,        // angle pi - d, d in [2^-30, 2^-5] (trace -> -1)
  half_turn,             // exactly 180 deg about axes, diagonals, random axes
  branch_tie,            // two of tr, R00, R11, R22 equal or within a few ulp
  gimbal,                // Euler middle angle within 2^-24..2^-5 of singular, or at it
  near_parallel,         // interpolation pairs / vector pairs at angle 2^-30..2^-5
  near_antipodal,        // interpolation pairs near q1 = -q0
  antipodal,             // exactly antipodal pairs (q, -q), and (p, -p small)
  t_edges,               // t at 0, 1, next to them
  parallel,              // vector pairs exactly parallel
  antiparallel,          // vector pairs exactly antiparallel
  near_antiparallel,     // vector pairs antiparallel within 2^-30..2^-5
  zero_vector,           // one vector of the pair zero
  drifted,               // | |q| - 1 | up to 1e-3
  scaled,                // any finite nonzero magnitude (norm/normalize/inverse)
  non_orthonormal,       // matrices off orthonormal by 1e-7..1e-3
  adversarial,           // NaN, +-Inf, +-0, subnormals, huge: contract properties
};

inline constexpr std::array<std::string_view, 18> class_names{
    "uniform", "near_identity", "near_half_turn", "half_turn", "branch_tie", "gimbal",
    "near_parallel", "near_antipodal", "antipodal", "t_edges", "parallel", "antiparallel",
    "near_antiparallel", "zero_vector", "drifted", "scaled", "non_orthonormal", "adversarial",
};

constexpr std::string_view class_name(InputClass c) { return class_names[static_cast<std::size_t>(c)]; }

constexpr std::optional<InputClass> find_class(std::string_view name) {
  for (std::size_t i = 0; i < class_names.size(); ++i)
    if (class_names[i] == name) return static_cast<InputClass>(i);
  return std::nullopt;
}

// Classes whose inputs are not exact rotations: qc's <= 1 ulp target does not
// apply there (budgets say what is achievable and why).
constexpr bool exempt_from_target(InputClass c) {
  return c == InputClass::drifted || c == InputClass::scaled || c == InputClass::non_orthonormal ||
         c == InputClass::adversarial;
}

}  // namespace qc::harness
