// Input generators for every (op, input class): inputs are built in high
// precision where it matters and rounded to the target type, so a float
// subject always receives exact floats. Deterministic: sample k of a cell
// depends only on (seed, op, class, order, k), never on threads or shards.
#pragma once

#include <cstdint>
#include <vector>

#include "harness/classes.hpp"
#include "harness/values.hpp"

namespace qc::harness {

// splitmix64-seeded xoshiro256**: small, fast, reproducible everywhere.
struct Rng {
  std::uint64_t s[4];
  explicit Rng(std::uint64_t seed);
  std::uint64_t next();
  double uniform();                    // [0, 1)
  double uniform(double lo, double hi);
  double log_uniform(double lo, double hi);  // lo, hi > 0
  double normal();
};

// The Rng for sample k of a cell.
Rng rng_for(std::uint64_t seed, Op op, InputClass c, int order_index, std::uint64_t k);

// Whether class c makes sense for op (e.g. gimbal only for Euler ops,
// antiparallel only for from_two_vectors/look_rotation).
bool applies(Op op, InputClass c);
std::vector<InputClass> classes_for(Op op);

// One input of class c for op, exact in precision p. order_index selects the
// Euler order (0..23) for ops that take one; ignored otherwise.
Call generate(Op op, InputClass c, Precision p, Rng& rng, int order_index = 0);

// The quantity the report plots error against, for this input: the rotation
// angle (from_matrix, to_axis_angle, ...), the distance of the middle Euler
// angle to its singular value, the angle between interpolated quaternions or
// the distance from antiparallel of a vector pair. NaN where none applies.
double feature(const Call& call);

}  // namespace qc::harness
