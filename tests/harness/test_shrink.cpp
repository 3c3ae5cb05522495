// harness/shrink: candidates stay exact and are strictly simpler, shrinking
// terminates within its budget, planted predicates shrink to the expected
// minimal inputs, the gate's negative controls (naive<float> from_matrix on
// half_turn, nlerp on near_antipodal) shrink to simpler inputs that still
// fail, and RapidCheck's shrinking of props::draw() reaches the same minimum.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <numbers>

#include "harness/check.hpp"
#include "harness/format.hpp"
#include "harness/generators.hpp"
#include "harness/metrics.hpp"
#include "harness/shrink.hpp"
#include "harness/subject.hpp"
#include "properties/common.hpp"

namespace qc::harness {
namespace {

constexpr std::uint64_t gate_seed = 0x5eed2024c0ffee01ULL;  // tools/gate.cpp's default

bool exact_in(double v, Precision p) { return std::isnan(v) || round_to_target(v, p) == v || std::isinf(v); }

int differing(const Call& a, const Call& b) {
  int n = 0;
  for (int i = 0; i < a.in.n; ++i)
    if (std::bit_cast<std::uint64_t>(a.in[i]) != std::bit_cast<std::uint64_t>(b.in[i])) ++n;
  return n;
}

Call quat_pair(std::initializer_list<double> xs) {
  Call c{Op::mul, {}, {}};
  for (double x : xs) c.in.push(x);
  return c;
}

TEST(Shrink, simplicity_order) {
  const auto s = [](double x, InputRole r = InputRole::value) { return simplicity(x, r, Precision::f32); };
  EXPECT_LT(s(0.0), s(1.0));
  EXPECT_LT(s(0.0), s(-0.0));
  EXPECT_LT(s(1.0), s(0.5));
  EXPECT_LT(s(1.0), s(-1.0));
  EXPECT_LT(s(0.5), s(0.75));
  EXPECT_LT(s(3.0), s(0x1.555556p-2));
  EXPECT_LT(s(0x1.8p+0), s(std::nan("")));
  EXPECT_LT(s(0x1p-3), s(std::numeric_limits<double>::infinity()));
  // pi/2 rounded to float is as simple as 1 for an angle, not for a coordinate.
  const double half_pi = static_cast<float>(std::numbers::pi / 2);
  EXPECT_EQ(s(half_pi, InputRole::angle), s(1.0, InputRole::angle));
  EXPECT_LT(s(half_pi, InputRole::angle), s(half_pi, InputRole::value));
  EXPECT_LT(s(half_pi, InputRole::angle), s(0.5, InputRole::angle));
  EXPECT_EQ(input_role(Op::from_axis_angle, 3), InputRole::angle);
  EXPECT_EQ(input_role(Op::from_axis_angle, 0), InputRole::value);
  EXPECT_EQ(input_role(Op::slerp, 8), InputRole::t);
  EXPECT_EQ(input_role(Op::from_euler, 1), InputRole::angle);
}

// Every candidate of every generated input: same op, order and width, one
// component changed (or a quaternion argument zeroed in one component and
// rescaled, or a rotation matrix input replaced by a simpler rotation), exact
// in the precision, strictly simpler.
TEST(Shrink, candidates_exact_and_simpler) {
  long total = 0;
  for (Precision p : {Precision::f32, Precision::f64})
    for (const auto& spec : op_table)
      for (InputClass c : classes_for(spec.op))
        for (std::uint64_t k = 0; k < 3; ++k) {
          const int order = spec.takes_order ? static_cast<int>(k * 7 % euler_order_count) : 0;
          Rng rng = rng_for(gate_seed, spec.op, c, order, k);
          const Call call = generate(spec.op, c, p, rng, order);
          const Simplicity here = simplicity(call, p);
          const auto cands = shrink_candidates(call, p);
          for (const Call& x : cands) {
            ++total;
            ASSERT_EQ(x.op, call.op);
            ASSERT_EQ(x.order, call.order);
            ASSERT_EQ(x.in.n, call.in.n);
            // One component, or one quaternion argument zeroed in one component
            // and rescaled, or a rotation matrix replaced by another.
            const int d = differing(x, call);
            ASSERT_TRUE(d == 1 || (d <= 4 && simplicity(x, p).nonzero < here.nonzero) ||
                        (spec.op == Op::from_matrix && rotation_inputs(x, p)))
                << describe_inputs(call) << " -> " << describe_inputs(x);
            for (int i = 0; i < x.in.n; ++i)
              ASSERT_TRUE(exact_in(x.in[i], p)) << hex(x.in[i]) << " not exact in " << type_name(p);
            ASSERT_LT(simplicity(x, p), here) << describe_inputs(call) << " -> " << describe_inputs(x);
          }
          // A generated input that is not already all zeros has something to try.
          bool all_zero = true;
          for (int i = 0; i < call.in.n; ++i) all_zero = all_zero && call.in[i] == 0 && !std::signbit(call.in[i]);
          if (!all_zero) {
            EXPECT_FALSE(cands.empty()) << describe_inputs(call);
          }
        }
  EXPECT_GT(total, 10000);
}

RC_GTEST_PROP(Shrink, candidates_of_arbitrary_floats, ()) {
  const auto bits = *rc::gen::container<std::vector<std::uint32_t>>(4, rc::gen::arbitrary<std::uint32_t>());
  Call c{Op::normalize, {}, {}};
  for (auto b : bits) c.in.push(static_cast<double>(std::bit_cast<float>(b)));
  const Simplicity here = simplicity(c, Precision::f32);
  for (const Call& x : shrink_candidates(c, Precision::f32)) {
    for (int i = 0; i < 4; ++i) RC_ASSERT(exact_in(x.in[i], Precision::f32));
    RC_ASSERT(simplicity(x, Precision::f32) < here);
  }
}

TEST(Shrink, terminates) {
  Rng rng = rng_for(gate_seed, Op::from_matrix, InputClass::uniform, 0, 0);
  const Call m = generate(Op::from_matrix, InputClass::uniform, Precision::f32, rng);
  // Everything fails: shrinks to all zeros.
  ShrinkStats st;
  const Call z = shrink(m, Precision::f32, [](const Call&) { return true; }, 2000, &st);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(std::bit_cast<std::uint64_t>(z.in[i]), 0u) << i;
  EXPECT_GE(st.steps, 1);
  EXPECT_LE(st.steps, 9);
  EXPECT_FALSE(st.exhausted);
  // Nothing but the original fails: one pass over the candidates, original back.
  const Call same = shrink(m, Precision::f32, [](const Call&) { return false; }, 2000, &st);
  EXPECT_EQ(differing(same, m), 0);
  EXPECT_EQ(st.steps, 0);
  EXPECT_EQ(st.evaluations, static_cast<int>(shrink_candidates(m, Precision::f32).size()));
  // A predicate that accepts every other candidate still terminates, within budget.
  int calls = 0;
  shrink(m, Precision::f64, [&](const Call&) { return ++calls % 2 == 0; }, 2000, &st);
  EXPECT_LE(st.evaluations, 2000);
  EXPECT_EQ(calls, st.evaluations);
  // The budget is a hard bound.
  shrink(m, Precision::f64, [](const Call& c) { return c.in[4] != 0; }, 5, &st);
  EXPECT_LE(st.evaluations, 5);
  EXPECT_TRUE(st.exhausted);
}

TEST(Shrink, planted_threshold_shrinks_to_one) {
  // Fails when |x| of the first quaternion exceeds 0.3: the simplest such input is x = 1, all else 0.
  const Call c = quat_pair({-0x1.9e3b3cp-1, 0x1.1f9a2ep-2, -0x1.0d1dc4p-3, 0x1.2b5f7p-1, 0x1.6a09e6p-1, 0, 0x1.6a09e6p-1, -0x1p-3});
  const Call s = shrink(c, Precision::f32, [](const Call& x) { return std::fabs(x.in[0]) > 0.3; });
  EXPECT_EQ(s.in[0], 1.0);
  for (int i = 1; i < 8; ++i) EXPECT_EQ(std::bit_cast<std::uint64_t>(s.in[i]), 0u) << i;
}

TEST(Shrink, planted_window_shrinks_to_a_power_of_two) {
  // Fails when 0.3 < |x| < 0.9: 1 no longer fails, 0.5 is the simplest that does.
  const Call c = quat_pair({-0x1.9e3b3cp-1, 0x1.1f9a2ep-2, -0x1.0d1dc4p-3, 0x1.2b5f7p-1, 1, 2, 3, 4});
  const Call s = shrink(c, Precision::f32, [](const Call& x) { return std::fabs(x.in[0]) > 0.3 && std::fabs(x.in[0]) < 0.9; });
  EXPECT_EQ(s.in[0], 0.5);
  for (int i = 1; i < 8; ++i) EXPECT_EQ(s.in[i], 0.0) << i;
}

TEST(Shrink, planted_angle_shrinks_to_half_pi) {
  // from_axis_angle failing for angles above 1 radian: the simplest is pi/2 (in float).
  Call c{Op::from_axis_angle, {}, {}};
  for (double x : {0x1.279a74p-1, -0x1.279a74p-1, 0x1.279a74p-1, 0x1.3c2e1p+1}) c.in.push(x);
  const Call s = shrink(c, Precision::f32, [](const Call& x) { return x.in[3] > 1.0; });
  EXPECT_EQ(s.in[3], static_cast<double>(static_cast<float>(std::numbers::pi / 2)));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.in[i], 0.0);
  // ... and t of a slerp failing for t > 0.4 to 1/2, never to a multiple of pi.
  Call t{Op::slerp, {}, {}};
  for (int i = 0; i < 8; ++i) t.in.push(i % 4 == 3 ? 1.0 : 0.0);
  t.in.push(0x1.b4e81cp-1);
  const Call st = shrink(t, Precision::f32, [](const Call& x) { return x.in[8] > 0.4 && x.in[8] < 0.9; });
  EXPECT_EQ(st.in[8], 0.5);
}

TEST(Shrink, deliberately_wrong_toy_subject) {
  // A toy "mul" that forgets the x*x' term of w: fails (error > 1 ulp) exactly
  // when p.x and q.x are both nonzero. Shrinks to p = (1, 0, 0, 0), q = (1, 0, 0, 0).
  auto toy = [](const Call& c) {
    const auto& v = c.in;
    Values r;
    const float px = float(v[0]), py = float(v[1]), pz = float(v[2]), pw = float(v[3]);
    const float qx = float(v[4]), qy = float(v[5]), qz = float(v[6]), qw = float(v[7]);
    r.push(pw * qx + px * qw + py * qz - pz * qy);
    r.push(pw * qy - px * qz + py * qw + pz * qx);
    r.push(pw * qz + px * qy - py * qx + pz * qw);
    r.push(pw * qw - py * qy - pz * qz);  // - px * qx forgotten
    return r;
  };
  auto fails = [&](const Call& c) {
    const Measurement m = measure(c, toy(c), Precision::f32);
    return m.status == Status::ok && m.ulps > 1;
  };
  Rng rng = rng_for(gate_seed, Op::mul, InputClass::uniform, 0, 3);
  const Call c = generate(Op::mul, InputClass::uniform, Precision::f32, rng);
  ASSERT_TRUE(fails(c)) << describe_inputs(c);
  const Call s = shrink(c, Precision::f32, fails);
  ASSERT_TRUE(fails(s));
  EXPECT_EQ(s.in[0], 1.0) << describe_inputs(s);
  EXPECT_EQ(s.in[4], 1.0) << describe_inputs(s);
  for (int i : {1, 2, 3, 5, 6, 7}) EXPECT_EQ(s.in[i], 0.0) << i << " " << describe_inputs(s);
}

// The real negative controls of the gate: naive<float> is the seed's formulas.
struct Failing {
  Call original, shrunk;
  ShrinkStats stats;
};

Failing shrink_naive(Op op, InputClass cls, const std::function<bool(const Measurement&)>& failing) {
  const Subject* naive = find_subject("naive<float>");
  EXPECT_NE(naive, nullptr);
  if (!naive) return {};
  const Entry* e = nullptr;
  for (const auto& x : naive->entries)
    if (x.op == op && x.variant.empty()) e = &x;
  EXPECT_NE(e, nullptr);
  if (!e) return {};
  // As the gate: a sample on rotations in a class that promises them shrinks through rotations.
  auto fails = [&](const Call& c) {
    return rotation_inputs(c, Precision::f32) && failing(measure(c, e->fn(c), naive->precision, true));
  };
  for (std::uint64_t k = 0; k < 64; ++k) {
    Rng rng = rng_for(gate_seed, op, cls, 0, k);
    const Call c = generate(op, cls, Precision::f32, rng);
    if (!fails(c)) continue;
    Failing f{c, {}, {}};
    f.shrunk = shrink(c, Precision::f32, fails, 2000, &f.stats);
    EXPECT_TRUE(fails(f.shrunk));
    std::printf("naive<float> %s %s sample %llu:\n  original %s\n  shrunk   %s (%d steps, %d evaluations)\n  eval     %s\n",
                std::string(spec(op).name).c_str(), std::string(class_name(cls)).c_str(),
                static_cast<unsigned long long>(k), describe_inputs(c).c_str(), describe_inputs(f.shrunk).c_str(),
                f.stats.steps, f.stats.evaluations, eval_command(*naive, *e, f.shrunk).c_str());
    return f;
  }
  ADD_FAILURE() << "no failing sample";
  return {};
}

TEST(Shrink, naive_from_matrix_half_turn) {
  const Failing f = shrink_naive(Op::from_matrix, InputClass::half_turn,
                                 [](const Measurement& m) { return m.finding == Finding::nan_from_finite; });
  const Simplicity a = simplicity(f.original, Precision::f32), b = simplicity(f.shrunk, Precision::f32);
  EXPECT_LT(b.nonzero, a.nonzero);
  EXPECT_LT(b.bits, a.bits);
  EXPECT_FALSE(f.stats.exhausted);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(exact_in(f.shrunk.in[i], Precision::f32));
  // A half turn about a coordinate axis: diagonal, entries +-1, one of them +1.
  EXPECT_EQ(b.nonzero, 3) << describe_inputs(f.shrunk);
  double trace = 0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(std::fabs(f.shrunk.in[4 * i]), 1.0) << describe_inputs(f.shrunk);
    trace += f.shrunk.in[4 * i];
  }
  EXPECT_EQ(trace, -1.0) << describe_inputs(f.shrunk);
}

TEST(Shrink, naive_nlerp_shorter_arc) {
  const Failing f = shrink_naive(Op::nlerp, InputClass::near_antipodal,
                                 [](const Measurement& m) { return m.finding == Finding::wrong_rotation; });
  const Simplicity a = simplicity(f.original, Precision::f32), b = simplicity(f.shrunk, Precision::f32);
  EXPECT_LT(b.nonzero, a.nonzero);
  EXPECT_LT(b.bits, a.bits);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(exact_in(f.shrunk.in[i], Precision::f32));
}

}  // namespace
}  // namespace qc::harness

// RapidCheck's own shrinking of props::draw(): the values shrink (the seed and
// index stay those of the original sample).
namespace qc::props {
namespace {

TEST(ShrinkDraw, rapidcheck_shrinks_values_of_draw) {
  Drawn last{};
  int failures = 0;
  const bool ok = rc::check("planted |x| > 0.3 in the float input", [&] {
    const Drawn d = draw(Op::mul, {InputClass::uniform, InputClass::near_identity}, Precision::f64);
    const Call c = regenerate(d, Op::mul, Precision::f32);
    if (std::fabs(c.in[0]) > 0.3) {
      last = d;
      ++failures;
      RC_FAIL("planted");
    }
  });
  ASSERT_FALSE(ok);
  ASSERT_TRUE(last.shrunk);
  // The float and double inputs are one exact-float input, and rotations
  // still (uniform promises unit quaternions): p = (1, 0, 0, 0), q a unit
  // coordinate quaternion.
  for (const Call* c : {&last.shrunk_f32, &last.shrunk_f64, &last.call}) {
    EXPECT_EQ(c->in[0], 1.0) << describe_inputs(*c);
    for (int i = 1; i < 4; ++i) EXPECT_EQ(std::bit_cast<std::uint64_t>(c->in[i]), 0u) << describe_inputs(*c);
    int ones = 0, zeros = 0;
    for (int i = 4; i < 8; ++i) {
      ones += c->in[i] == 1.0;
      zeros += std::bit_cast<std::uint64_t>(c->in[i]) == 0u;
    }
    EXPECT_EQ(ones, 1) << describe_inputs(*c);
    EXPECT_EQ(zeros, 3) << describe_inputs(*c);
    EXPECT_TRUE(rotation_inputs(*c, Precision::f64));
  }
  // The original sample is still what the seed and index generate, and it failed.
  EXPECT_GT(std::fabs(original(last, Op::mul, Precision::f32).in[0]), 0.3);
  EXPECT_LE(failures, shrink_budget + 1);
}

TEST(ShrinkDraw, double_only_failure_shrinks_the_double_input) {
  Drawn last{};
  const bool ok = rc::check("planted: the double input's x is not a float", [&] {
    const Drawn d = draw(Op::normalize, {InputClass::uniform}, Precision::f32);
    const Call c = regenerate(d, Op::normalize, Precision::f64);
    if (round_to_target(c.in[0], Precision::f32) != c.in[0]) {
      last = d;
      RC_FAIL("planted");
    }
  });
  ASSERT_FALSE(ok);
  ASSERT_TRUE(last.shrunk);
  const Call& c = last.shrunk_f64;
  EXPECT_NE(round_to_target(c.in[0], Precision::f32), c.in[0]);
  for (int i = 1; i < 4; ++i) EXPECT_EQ(c.in[i], 0.0) << describe_inputs(c);
  // Still a unit quaternion for a double subject (uniform promises rotations),
  // so x stays 1 + a few ulps of double; the float input shrinks on its own.
  EXPECT_TRUE(rotation_inputs(c, Precision::f64)) << describe_inputs(c);
  EXPECT_LT(simplicity(c, Precision::f64), simplicity(original(last, Op::normalize, Precision::f64), Precision::f64));
  EXPECT_LT(simplicity(last.shrunk_f32, Precision::f32),
            simplicity(original(last, Op::normalize, Precision::f32), Precision::f32));
  EXPECT_TRUE(rotation_inputs(last.shrunk_f32, Precision::f32));
  EXPECT_EQ(last.call.in[0], last.shrunk_f32.in[0]);  // draw()'s precision was f32
}

// Real failures through a property: naive<float> treated as gating (as the
// gate's negative controls do). The class promises rotation inputs, so the
// shrunk inputs stay rotations.
struct PropertyFailure {
  Drawn last{};
  Call orig;
  std::string message;
};

PropertyFailure naive_through_rapidcheck(Op op, InputClass cls) {
  PropertyFailure r;
  const Subject* naive = find_subject("naive<float>");
  const Entry* e = naive ? main_entry(*naive, op) : nullptr;
  EXPECT_NE(e, nullptr);
  if (!e) return r;
  const bool ok = rc::check("naive<float> " + std::string(spec(op).name) + " on " + std::string(class_name(cls)), [&] {
    const Drawn d = draw(op, {cls}, Precision::f64);
    const Call call = regenerate(d, op, naive->precision);
    const Values got = e->fn(call);
    const Measurement m = measure(call, got, naive->precision, true);
    if (m.finding != Finding::none) {
      r.last = d;
      r.message = explain(*naive, *e, call, got, m, "finding on a gating subject", &d);
      RC_FAIL(r.message);
    }
  });
  EXPECT_FALSE(ok);
  EXPECT_TRUE(r.last.shrunk);
  r.orig = original(r.last, op, Precision::f32);
  EXPECT_EQ(r.last.cls, cls);  // the class (and its budget) stays the drawn one
  EXPECT_TRUE(rotation_inputs(r.last.shrunk_f32, Precision::f32)) << r.message;
  // The message names the original sample (gate --seed/--sample) and both inputs with their eval lines.
  EXPECT_NE(r.message.find("--sample " + std::to_string(r.last.k)), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("original   " + describe_inputs(r.orig)), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(eval_command(*naive, *e, r.last.shrunk_f32)), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(eval_command(*naive, *e, r.orig)), std::string::npos) << r.message;
  return r;
}

TEST(ShrinkDraw, naive_nlerp_near_antipodal_through_rapidcheck) {
  const PropertyFailure r = naive_through_rapidcheck(Op::nlerp, InputClass::near_antipodal);
  const Simplicity a = simplicity(r.orig, Precision::f32), b = simplicity(r.last.shrunk_f32, Precision::f32);
  EXPECT_LT(b.nonzero, a.nonzero) << r.message;
  EXPECT_LT(b.bits, a.bits) << r.message;
}

TEST(ShrinkDraw, naive_from_matrix_half_turn_through_rapidcheck) {
  // Through rotation matrices of simpler quaternions, to a coordinate half turn.
  const PropertyFailure r = naive_through_rapidcheck(Op::from_matrix, InputClass::half_turn);
  const Simplicity a = simplicity(r.orig, Precision::f32), b = simplicity(r.last.shrunk_f32, Precision::f32);
  EXPECT_EQ(b.nonzero, 3) << r.message;
  EXPECT_LT(b.bits, a.bits) << r.message;
}

TEST(ShrinkDraw, passing_property_never_shrinks) {
  int runs = 0;
  EXPECT_TRUE(rc::check("passes", [&] {
    const Drawn d = draw(Op::from_euler, {InputClass::uniform, InputClass::gimbal}, Precision::f64);
    RC_ASSERT(!d.shrunk);
    RC_ASSERT(regenerate(d, Op::from_euler, Precision::f32).in.n == 3);
    ++runs;
  }));
  EXPECT_GE(runs, 1);
}

}  // namespace
}  // namespace qc::props
