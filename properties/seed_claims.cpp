// Every checkable claim of /work/shared/seed/rotation-representations.txt as
// a test. A TRUE claim is a property that must hold; a FALSE claim is a test
// asserting that it fails, printing RapidCheck's shrunk counterexample.
// Verdict table: properties/seed_claims.md.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "properties/common.hpp"

namespace qc::props {
namespace {

using L = long double;

Values q4(const Values& in, int at) {
  Values v;
  for (int i = at; i < at + 4; ++i) v.push(in[i]);
  return v;
}
Values ref(Op op, std::initializer_list<const Values*> a) { return reference(make_call(op, a)).hi; }
Values conj(const Values& q) {
  Values r = q;
  for (int i = 0; i < 3; ++i) r[i] = -r[i];
  return r;
}
Call gen(Op op, InputClass c, std::uint64_t seed, std::uint64_t k) {
  Rng r = rng_for(seed, op, c, 0, k);
  return generate(op, c, Precision::f64, r);
}
// Runs a property that is expected to be FALSE: rc::check prints the
// (shrunk) counterexample; the test passes when a counterexample is found.
template <class F>
void expect_false(const char* claim, F&& prop) {
  std::printf("---- claim expected FALSE: %s (RapidCheck's counterexample follows) ----\n", claim);
  const bool held = rc::check(claim, std::forward<F>(prop));
  EXPECT_FALSE(held) << "the seed's claim '" << claim << "' held on every sample; expected a counterexample";
}

// "Reciprocity: q^-1 q = q q^-1 = 1" -- TRUE (exactly, for the reference).
RC_GTEST_PROP(SeedClaims, reciprocity_true, ()) {
  const Call c = gen(Op::mul, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
  const Values q = q4(c.in, 0);
  const Values qi = ref(Op::inverse, {&q});
  const Values a = ref(Op::mul, {&qi, &q}), b = ref(Op::mul, {&q, &qi});
  RC_ASSERT(std::fabs(a[3] - 1) < 1e-15 && std::fabs(b[3] - 1) < 1e-15 && std::fabs(a[0]) < 1e-15);
}

// "Conjugate of product: (pq)* = qp" -- FALSE as written.
TEST(SeedClaims, conjugate_of_product_as_written_false) {
  expect_false("(pq)* = qp", [] {
    const Call c = gen(Op::mul, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
    const Values p = q4(c.in, 0), q = q4(c.in, 4);
    const Values pq = ref(Op::mul, {&p, &q});
    const Values qp = ref(Op::mul, {&q, &p});
    RC_LOG() << "p = " << values_hex(p) << "\nq = " << values_hex(q) << "\n(pq)* = " << values_hex(conj(pq))
             << "\nqp = " << values_hex(qp) << "\n";
    RC_ASSERT(distance_ulps(conj(pq), qp, 0, 4, Precision::f64) <= 4);
  });
}
// ... the truth: (pq)* = q* p*.
RC_GTEST_PROP(SeedClaims, conjugate_of_product_corrected_true, ()) {
  const Call c = gen(Op::mul, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
  const Values p = q4(c.in, 0), q = q4(c.in, 4);
  const Values pq = ref(Op::mul, {&p, &q});
  const Values qc_ = conj(q), pc = conj(p);
  const Values rhs = ref(Op::mul, {&qc_, &pc});
  RC_ASSERT(distance_ulps(conj(pq), rhs, 0, 4, Precision::f64) <= 1);
}

// "Inverse of product: (pq)^-1 = q^-1 p^-1" -- TRUE (any nonzero p, q).
RC_GTEST_PROP(SeedClaims, inverse_of_product_true, ()) {
  const Call c = gen(Op::mul, InputClass::drifted, *rc::gen::arbitrary<std::uint64_t>(), 0);
  const Values p = q4(c.in, 0), q = q4(c.in, 4);
  const Values pq = ref(Op::mul, {&p, &q});
  const Values lhs = ref(Op::inverse, {&pq});
  const Values qi = ref(Op::inverse, {&q}), pi = ref(Op::inverse, {&p});
  RC_ASSERT(distance_ulps(lhs, ref(Op::mul, {&qi, &pi}), 0, 4, Precision::f64) <= 1);
}

L m3(const Values& m, int r, int c) { return m[3 * r + c]; }

// "Transpose of product: (pq)^T = q^T p^T" -- TRUE read as rotation matrices:
// M(pq)^T = M(q)^T M(p)^T (because M(pq) = M(p) M(q)).
RC_GTEST_PROP(SeedClaims, transpose_of_product_true_for_matrices, ()) {
  const Call c = gen(Op::mul, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
  const Values p = q4(c.in, 0), q = q4(c.in, 4);
  const Values pq = ref(Op::mul, {&p, &q});
  const Values mpq = ref(Op::to_matrix, {&pq}), mp = ref(Op::to_matrix, {&p}), mq = ref(Op::to_matrix, {&q});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      L s = 0;  // (M(q)^T M(p)^T)[i][j] = sum_k M(q)[k][i] M(p)[j][k]
      for (int k = 0; k < 3; ++k) s += m3(mq, k, i) * m3(mp, j, k);
      RC_ASSERT(std::fabs(double(s - m3(mpq, j, i))) < 1e-14);
    }
}

// The seed's printed matrix, entry by entry, for q = [x y z w].
Values seed_matrix(const Values& q) {
  const L x = q[0], y = q[1], z = q[2], w = q[3];
  const L m[9] = {1 - 2 * y * y - 2 * z * z, 2 * x * y + 2 * z * w, 2 * x * z - 2 * y * w,
                  2 * x * y - 2 * z * w, 1 - 2 * x * x - 2 * z * z, 2 * y * z + 2 * x * w,
                  2 * x * z + 2 * y * w, 2 * y * z - 2 * x * w, 1 - 2 * x * x - 2 * y * y};
  Values v;
  for (L e : m) v.push(double(e));
  return v;
}

// "Quaternion to rotation matrix" as printed -- the TRANSPOSE of our M
// (v' = M v): TRUE under the row-vector reading v' = v R.
RC_GTEST_PROP(SeedClaims, matrix_formula_is_transpose_row_vector_reading, ()) {
  const Call c = gen(Op::to_matrix, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
  const Values q = ref(Op::normalize, {&c.in});
  const Values m = ref(Op::to_matrix, {&q});
  const Values s = seed_matrix(q);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) RC_ASSERT(std::fabs(m3(s, i, j) - m3(m, j, i)) < 1e-14);
}
TEST(SeedClaims, matrix_formula_as_column_vector_matrix_false) {
  expect_false("seed's printed R = M with v' = M v", [] {
    const Call c = gen(Op::to_matrix, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
    const Values q = ref(Op::normalize, {&c.in});
    const Values m = ref(Op::to_matrix, {&q}), s = seed_matrix(q);
    RC_LOG() << "q = " << values_hex(q) << "\nseed R = " << values_hex(s) << "\nM = " << values_hex(m) << "\n";
    for (int i = 0; i < 9; ++i) RC_ASSERT(std::fabs(s[i] - m[i]) < 1e-6);
  });
}

// The seed's matrix -> quaternion trace formula in float (its own matrix is
// the transpose of M, so x = (R23 - R32) / 4w is (M[2][1] - M[1][2]) / 4w).
std::array<float, 4> seed_from_matrix(const Values& m) {
  const float w = std::sqrt(1.0f + float(m[0]) + float(m[4]) + float(m[8])) / 2.0f;
  return {(float(m[7]) - float(m[5])) / (4 * w), (float(m[2]) - float(m[6])) / (4 * w),
          (float(m[3]) - float(m[1])) / (4 * w), w};
}

// "Rotation matrix to quaternion: w = sqrt(1 + tr R) / 2, ..." -- accurate
// away from 180 degrees, FAILS near and at 180 degrees (tr -> -1, w -> 0).
TEST(SeedClaims, trace_formula_fails_near_half_turn) {
  expect_false("trace formula within 4 ulp near 180 deg (float)", [] {
    const auto seed = *rc::gen::arbitrary<std::uint64_t>();
    Rng r = rng_for(seed, Op::from_matrix, InputClass::near_half_turn, 0, 0);
    const Call c = generate(Op::from_matrix, InputClass::near_half_turn, Precision::f32, r);
    const auto q = seed_from_matrix(c.in);
    Values got;
    for (float x : q) got.push(double(x));
    const Measurement m = measure(c, got, Precision::f32);
    RC_LOG() << "matrix " << describe_inputs(c) << "\nseed formula " << values_hex(got) << "\nreference "
             << values_hex(m.exact.hi) << "\nerror " << m.ulps << " ulp\n";
    RC_ASSERT(m.ulps <= 4);
  });
}
RC_GTEST_PROP(SeedClaims, trace_formula_fine_away_from_half_turn, ()) {
  // Rotations of angle <= 90 degrees (tr >= 1): the formula is well conditioned.
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  Rng r = rng_for(seed, Op::from_matrix, InputClass::near_identity, 0, 0);
  const Call c = generate(Op::from_matrix, InputClass::near_identity, Precision::f32, r);
  const auto q = seed_from_matrix(c.in);
  Values got;
  for (float x : q) got.push(double(x));
  RC_ASSERT(measure(c, got, Precision::f32).ulps <= 8);
}

// "q^-1 = q* / ||q||^2 = q* for unit quaternions" -- TRUE for unit q (to the
// rounding of |q|), FALSE for non-unit q, which the seed leaves implicit.
RC_GTEST_PROP(SeedClaims, inverse_is_conjugate_for_unit_true, ()) {
  const Call c = gen(Op::inverse, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
  const Values q = ref(Op::normalize, {&c.in});  // ~unit to 2^-106
  RC_ASSERT(distance_ulps(ref(Op::inverse, {&q}), conj(q), 0, 4, Precision::f64) <= 1);
}
TEST(SeedClaims, inverse_is_conjugate_for_nonunit_false) {
  expect_false("q^-1 = q* for a drifted (non-unit) q, float", [] {
    const Call c = gen(Op::inverse, InputClass::drifted, *rc::gen::arbitrary<std::uint64_t>(), 0);
    const Values inv = ref(Op::inverse, {&c.in});
    RC_LOG() << "q = " << values_hex(c.in) << "\nq^-1 = " << values_hex(inv) << "\nq* = " << values_hex(conj(c.in)) << "\n";
    RC_ASSERT(distance_ulps(conj(c.in), inv, 0, 4, Precision::f32) <= 4);
  });
}

// LERP "q(t) = normalize((1 - t) q1 + t q2)" without shorter-arc selection goes
// the long way for q1 . q2 < 0 -- FALSE as a rotation interpolation there.
TEST(SeedClaims, lerp_without_shorter_arc_goes_long_way) {
  expect_false("seed LERP = shorter-arc nlerp (float)", [] {
    const auto seed = *rc::gen::arbitrary<std::uint64_t>();
    Rng r = rng_for(seed, Op::nlerp, InputClass::near_antipodal, 0, 0);
    Call c = generate(Op::nlerp, InputClass::near_antipodal, Precision::f32, r);
    c.in[8] = 0.5;
    Values got;
    L n = 0;
    std::array<L, 4> v{};
    for (int i = 0; i < 4; ++i) {
      v[static_cast<std::size_t>(i)] = 0.5L * c.in[i] + 0.5L * c.in[4 + i];
      n += v[static_cast<std::size_t>(i)] * v[static_cast<std::size_t>(i)];
    }
    for (L x : v) got.push(double(float(x / std::sqrt(n))));
    const Measurement m = measure(c, got, Precision::f32);
    RC_LOG() << "input " << describe_inputs(c) << "\nseed LERP " << values_hex(got) << "\nreference nlerp "
             << values_hex(m.exact.hi) << "\nerror " << m.ulps << " ulp, " << m.angle << " rad\n";
    RC_ASSERT(m.ulps <= 16);
  });
}

// "pq represents rotation Q followed by rotation P" -- TRUE:
// rotate(pq, v) = rotate(p, rotate(q, v)).
RC_GTEST_PROP(SeedClaims, composition_order_true, ()) {
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  const Call c = gen(Op::mul, InputClass::uniform, seed, 0);
  const Call rv = gen(Op::rotate, InputClass::uniform, seed, 1);
  const Values p = q4(c.in, 0), q = q4(c.in, 4);
  Values v;
  for (int i = 4; i < 7; ++i) v.push(rv.in[i]);
  const Values pq = ref(Op::mul, {&p, &q});
  const Values lhs = ref(Op::rotate, {&pq, &v});
  const Values qv = ref(Op::rotate, {&q, &v});
  const Values rhs = ref(Op::rotate, {&p, &qv});
  RC_ASSERT(distance_ulps(lhs, rhs, 0, 3, Precision::f64) <= 4);  // three rounded reference steps
}

// "v' = q v q^-1 ... v' = q v q*" -- TRUE for unit q; for non-unit q the
// substitution scales v' by |q|^2 (FALSE), which the seed leaves implicit.
Values sandwich_conj(const Values& q, const Values& v) {
  Values pv;
  for (int i = 0; i < 3; ++i) pv.push(v[i]);
  pv.push(0);
  const Values qc_ = conj(q);
  const Values t = ref(Op::mul, {&q, &pv});
  Values r = ref(Op::mul, {&t, &qc_});
  r.n = 3;
  return r;
}
RC_GTEST_PROP(SeedClaims, rotate_with_conjugate_unit_true, ()) {
  const Call c = gen(Op::rotate, InputClass::uniform, *rc::gen::arbitrary<std::uint64_t>(), 0);
  const Values q0 = q4(c.in, 0);
  const Values q = ref(Op::normalize, {&q0});
  Values v;
  for (int i = 4; i < 7; ++i) v.push(c.in[i]);
  RC_ASSERT(distance_ulps(sandwich_conj(q, v), ref(Op::rotate, {&q, &v}), 0, 3, Precision::f64) <= 1);
}
TEST(SeedClaims, rotate_with_conjugate_nonunit_false) {
  expect_false("q v q* = rotate(q, v) for drifted q (float)", [] {
    const Call c = gen(Op::rotate, InputClass::drifted, *rc::gen::arbitrary<std::uint64_t>(), 0);
    const Values q = q4(c.in, 0);
    Values v;
    for (int i = 4; i < 7; ++i) v.push(c.in[i]);
    const Values a = sandwich_conj(q, v), b = ref(Op::rotate, {&q, &v});
    RC_LOG() << "q = " << values_hex(q) << "\nq v q* = " << values_hex(a) << "\nrotate = " << values_hex(b) << "\n";
    RC_ASSERT(distance_ulps(a, b, 0, 3, Precision::f32) <= 4);
  });
}

// Gimbal lock: "rotating 90 deg around X causes the Y-axis to align with the
// Z-axis ... rotating around Y and Z become equivalent" -- TRUE for an order
// with X in the middle (intrinsic YXZ): R = Ry(a) Rx(90) Rz(c) depends on
// a - c only... checked as: (a + d, 90, c + d) gives the same rotation.
RC_GTEST_PROP(SeedClaims, gimbal_lock_axes_align_true, ()) {
  const int yxz = index_of(EulerOrder{Axis::Y, Axis::X, Axis::Z, Frame::intrinsic});
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  Rng r(seed);
  const double a = r.uniform(-1, 1), c = r.uniform(-1, 1), d = r.uniform(-1, 1);
  const double half_pi = std::numbers::pi / 2;  // rounded: the alignment holds to ~1e-16
  Call x{Op::from_euler, euler_order(yxz), {}}, y = x;
  for (double t : {a, half_pi, c}) x.in.push(t);
  for (double t : {a + d, half_pi, c + d}) y.in.push(t);
  const Values qx = reference(x).hi, qy = reference(y).hi;
  RC_ASSERT(distance_ulps(qx, qy, 0, 4, Precision::f32, true) <= 4);
}

// The seed's Forward/Up/Right example (Euler matrix chain vs quaternion):
// Rotate.forward_up_right_seed_example in structure.cpp.

}  // namespace
}  // namespace qc::props
