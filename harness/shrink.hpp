// Shrinking a failing call toward simpler inputs, as Hypothesis and
// RapidCheck do for their own values: the properties (through
// properties/common's draw()) and the gate use it to report the simplest input
// that still fails, next to the original (seed, sample index) that found it.
//
// Inputs stay exact in the subject's precision (a float subject's inputs are
// exact floats) and every candidate is strictly simpler than the call it comes
// from, in the lexicographic order of Simplicity:
//   1. fewer nonzero components,
//   2. fewer significand bits in total (a NaN or Inf counts 64; an angle
//      k*pi/2 rounded to the precision counts the bits of k),
//   3. smaller binary exponents in total (|ilogb|: 1 is simpler than 0.5 or 2),
//   4. fewer negative components (-0 included).
// The order is well founded, so shrinking terminates whatever the predicate.
// The op, the Euler order and the number of inputs never change.
#pragma once

#include <compare>
#include <functional>
#include <vector>

#include "harness/values.hpp"

namespace qc::harness {

// What an input component means, for the round values it may shrink to.
enum class InputRole : unsigned char {
  value,  // a coordinate: 0, +-1, small integers, powers of two, fewer bits
  angle,  // radians (from_axis_angle angle, Euler angles): also k*pi/2 and multiples of 2^-j
  t,      // the interpolation parameter of slerp/nlerp: also 1/2 and multiples of 2^-j
};
InputRole input_role(Op op, int component);

struct Simplicity {
  int nonzero = 0;
  int bits = 0;
  int exponent = 0;
  int negative = 0;
  auto operator<=>(const Simplicity&) const = default;
  Simplicity operator+(const Simplicity& o) const {
    return {nonzero + o.nonzero, bits + o.bits, exponent + o.exponent, negative + o.negative};
  }
};

// The simplicity of one component and of a whole call's inputs.
Simplicity simplicity(double x, InputRole role, Precision p);
Simplicity simplicity(const Call& call, Precision p);

// Simpler calls, most preferred first: each differs from `call` in one
// component, set (in this order of groups, each over every component) to
//   0 (in a quaternion argument also: 0 with the other three rescaled to
//   keep the norm); a round value (+-1, a small integer, a power of two; for
//   angles k*pi/2 and multiples of 2^-j; for t 1/2 and multiples of 2^-j),
//   simplest first; its rounding to fewer significand bits (1, 2, 4, 8, 12,
//   ...); its absolute value.
// A from_matrix input that is a rotation comes first as the rotation matrices
// of the shrink candidates of its quaternion (a rotation stays a rotation).
// Every candidate is exact in p and strictly simpler than `call`.
std::vector<Call> shrink_candidates(const Call& call, Precision p);

// Whether a call's inputs are rotations: every quaternion argument unit within
// 64 eps of p, and a from_matrix matrix orthonormal (|M^T M - I| entries)
// within 64 eps. Shrinking a failure found on
// rotation inputs in a class that promises them (not drifted, scaled,
// non_orthonormal, adversarial) keeps them rotations, so the simpler input is
// still judged fairly against that class's budget: the zero-and-rescale
// candidates of quaternion arguments are what lets it move.
bool rotation_inputs(const Call& call, Precision p);

struct ShrinkStats {
  int steps = 0;        // accepted candidates
  int evaluations = 0;  // predicate calls
  bool exhausted = false;  // stopped by the budget rather than at a local minimum
};

// Greedy shrinking: repeatedly accepts the first candidate (scanning the new
// candidate list cyclically from the position of the last accepted one) for
// which still_fails holds, until a whole pass finds none or `budget`
// predicate evaluations have been spent. Deterministic. `call` itself is
// assumed to fail; the result fails too (or is `call`).
using StillFails = std::function<bool(const Call&)>;
Call shrink(const Call& call, Precision p, const StillFails& still_fails, int budget = 2000,
            ShrinkStats* stats = nullptr);

}  // namespace qc::harness
