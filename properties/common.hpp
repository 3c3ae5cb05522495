// Shared helpers of the RapidCheck property suites.
//
// Inputs come from the harness generators, not from rc::gen::arbitrary<float>
// (which never yields NaN/Inf/subnormals and shrinks poorly): a property draws
// a class, a 64-bit seed and a sample index with RapidCheck's integer
// generators and calls harness::generate. Those picks do not shrink (a smaller
// seed is no simpler an input); RapidCheck shrinks the generated *values*
// instead, with harness/shrink.hpp's candidates (components to 0, round
// values, fewer significand bits, positive signs), so the reported
// counterexample is the simplest input that still fails, judged against the
// budget of the class that was drawn. The message also names the original
// (class, seed, sample index), which `quatcheck gate ... --seed S --sample K`
// replays, as well as RC_PARAMS.
// Properties never abort: they RC_ASSERT/RC_FAIL with a message that carries
// the inputs in hexfloat, the subject's and the reference's values, the error
// and the `quatcheck eval` command.
#pragma once

#include <rapidcheck.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "harness/budgets.hpp"
#include "harness/check.hpp"
#include "harness/classes.hpp"
#include "harness/format.hpp"
#include "harness/generators.hpp"
#include "harness/metrics.hpp"
#include "harness/reference.hpp"
#include "harness/shrink.hpp"
#include "harness/subject.hpp"

namespace qc::props {

using namespace qc::harness;

// The committed budgets file, loaded once (a malformed file fails every property).
const Budgets& budgets();

// Every (subject, entry) pair for an op (variants included).
struct Target {
  const Subject* subject;
  const Entry* entry;
};
std::vector<Target> targets(Op op);

// First entry of a subject for an op (main entry preferred), or nullptr.
const Entry* main_entry(const Subject& s, Op op);

// Draws a class from `classes`, a seed, a sample index and an Euler order
// (supported by `orders`, a bit mask), and generates the input. When the
// property fails, RapidCheck shrinks the input values (not the seed or
// index): a shrunk Drawn keeps cls/seed/k/order (the original sample, for
// reproduction and for the budget) and carries the simpler inputs, one per
// precision, that regenerate() then returns.
struct Drawn {
  InputClass cls;
  std::uint64_t seed;
  std::uint64_t k;
  int order;
  Call call;  // in the precision given to draw()
  Op op{};
  Precision precision = Precision::f64;
  bool shrunk = false;
  Call shrunk_f32, shrunk_f64;  // the inputs after shrinking (float ones exact floats)
  int shrink_steps = 0;
  std::size_t shrink_cursor = 0;  // where the next candidate scan starts
};
Drawn draw(Op op, const std::vector<InputClass>& classes, Precision p, std::uint32_t orders = Entry::all_orders);
// The same draw for both precisions (the rng is re-seeded per precision); the
// shrunk inputs when d is shrunk and op is the drawn op.
Call regenerate(const Drawn& d, Op op, Precision p);
// The input the seed and sample index generate (before any shrinking).
Call original(const Drawn& d, Op op, Precision p);
// Predicate evaluations RapidCheck may spend shrinking one failing draw.
inline constexpr int shrink_budget = 2000;
// For RapidCheck's counterexample listing.
void showValue(const Drawn& d, std::ostream& os);

std::string hex_seed(std::uint64_t x);  // hex, hex_u64, values_hex: harness/format.hpp
std::string ref_hex(const RefResult& r);

// One failure message: inputs, subject, reference, error, reproduce info.
std::string explain(const Subject& s, const Entry& e, const Call& call, const Values& got, const Measurement& m,
                    const std::string& what, const Drawn* d = nullptr);

// Distance between two results in ulps of the subject's precision, normwise
// against ||b|| (b the expected); sign_free takes the nearer of b and -b.
double distance_ulps(const Values& a, const Values& b, int first, int count, Precision p, bool sign_free = false);

// Exact reference values as a Values (hi parts), for composing calls.
Values hi_of(const RefResult& r);

// Runs one entry on a call built from values.
Values run(const Entry& e, Op op, std::initializer_list<const Values*> args, EulerOrder order = {});
Call make_call(Op op, std::initializer_list<const Values*> args, EulerOrder order = {});

// The budget for a cell, or nullopt.
std::optional<double> budget_of(const Subject& s, const Entry& e, InputClass c);

// Tolerance of composed identities (in ulps): tight for gating subjects
// (a few roundings of <= 1 ulp ops), loose for peers (a gross-error check).
double compose_tolerance(const Subject& s, double gating_ulps);

}  // namespace qc::props
