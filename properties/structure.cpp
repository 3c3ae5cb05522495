// Structural properties: (b) from_matrix trace-branch robustness, (c) unit
// norm, (d) algebraic identities, (e) mat<->quat round trips, (f) rotate vs
// matrix and the seed's forward/up/right example, (g) Euler round trips,
// (h) slerp/nlerp, (i) from_two_vectors/look_rotation.
//
// Tolerances are in ulps of the subject's precision (normwise against the
// expected value's norm). For gating subjects they are the sum of the <= 1
// ulp budgets of the ops composed (plus one rounding); for peers a loose
// gross-error bound (2^14 ulp) so a wrong convention fails but ordinary
// inaccuracy does not (the gate records peers' accuracy).
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <array>
#include <numbers>

#include "properties/common.hpp"

namespace qc::props {
namespace {

using L = long double;
const std::vector<InputClass> rotation_classes{InputClass::uniform, InputClass::near_identity,
                                               InputClass::near_half_turn, InputClass::half_turn};

double eps_of(Precision p) { return p == Precision::f32 ? 0x1p-24 : 0x1p-53; }

L norm4(const Values& q, int at = 0) {
  L s = 0;
  for (int i = at; i < at + 4; ++i) s += L(q[i]) * L(q[i]);
  return std::sqrt(s);
}
Values quat_values(double x, double y, double z, double w) {
  Values v;
  for (double c : {x, y, z, w}) v.push(c);
  return v;
}
Values slice(const Values& in, int first, int count) {
  Values v;
  for (int i = first; i < first + count; ++i) v.push(in[i]);
  return v;
}
Values exact(const Call& c) { return reference(c).hi; }
bool finite(const Values& v) {
  for (int i = 0; i < v.n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
// 3x3 (row-major) times vector, long double.
Values mat_vec(const Values& m, const Values& v) {
  Values r;
  for (int i = 0; i < 3; ++i) r.push(double(L(m[3 * i]) * v[0] + L(m[3 * i + 1]) * v[1] + L(m[3 * i + 2]) * v[2]));
  return r;
}
std::string msg(const Subject& s, const std::string& what, const Call& c, const Values& a, const Values& b) {
  return s.name() + ": " + what + "\n  input " + describe_inputs(c) + "\n  lhs   " + values_hex(a) + "\n  rhs   " +
         values_hex(b) + "\n";
}
double matrix_distance(const Values& a, const Values& b, Precision p) {
  double worst = 0;
  for (int c = 0; c < 3; ++c) {
    Values x, y;
    for (int r = 0; r < 3; ++r) {
      x.push(a[3 * r + c]);
      y.push(b[3 * r + c]);
    }
    worst = std::max(worst, distance_ulps(x, y, 0, 3, p));
  }
  return worst;
}

// ---- (b) from_matrix ---------------------------------------------------------

RC_GTEST_PROP(FromMatrix, trace_branch_accuracy, ()) {
  const Drawn d = draw(Op::from_matrix, {InputClass::near_half_turn, InputClass::half_turn, InputClass::branch_tie},
                       Precision::f64);
  RC_TAG(std::string(class_name(d.cls)));
  for (const auto& [s, e] : targets(Op::from_matrix)) {
    const Call call = regenerate(d, Op::from_matrix, s->precision);
    const Values got = e->fn(call);
    const Measurement m = measure(call, got, s->precision, s->gating);
    if (!s->gating) continue;
    const double limit = std::min(budget_of(*s, *e, d.cls).value_or(1.0), 1.0);
    if (m.finding != Finding::none || !(m.ulps <= limit))
      RC_FAIL(explain(*s, *e, call, got, m, "from_matrix off budget near a trace branch", &d));
  }
}

// Matrices on both sides of a Shepperd branch boundary: a tie matrix with two
// diagonal entries nudged by +-k ulp in opposite directions. The answers must
// agree (up to q == -q) as closely as the exact answers do, plus the budgets.
RC_GTEST_PROP(FromMatrix, branch_continuity, ()) {
  const Drawn d = draw(Op::from_matrix, {InputClass::branch_tie}, Precision::f64);
  const int i = *rc::gen::inRange(0, 3), j = (i + 1 + *rc::gen::inRange(0, 2)) % 3;
  const int k = *rc::gen::inRange(1, 4);
  for (const auto& [s, e] : targets(Op::from_matrix)) {
    const Call base = regenerate(d, Op::from_matrix, s->precision);
    Call a = base, b = base;
    const double ui = ulp(base.in[4 * i], s->precision) * k, uj = ulp(base.in[4 * j], s->precision) * k;
    a.in[4 * i] += ui;
    a.in[4 * j] -= uj;
    b.in[4 * i] -= ui;
    b.in[4 * j] += uj;
    const Values ga = e->fn(a), gb = e->fn(b);
    const Values ea = exact(a), eb = exact(b);
    const double exact_gap = distance_ulps(ea, eb, 0, 4, s->precision, true);
    const double got_gap = distance_ulps(ga, gb, 0, 4, s->precision, true);
    const double tol = exact_gap + 2.0;
    if (!s->gating) {
      if (!(got_gap <= tol)) RC_TAG(s->name() + " " + e->id() + " discontinuous");
      continue;
    }
    if (!(got_gap <= tol))
      RC_FAIL(msg(*s, "from_matrix discontinuous across a branch: gap " + std::to_string(got_gap) + " ulp > " +
                          std::to_string(tol) + "\n  other input " + describe_inputs(b) + "\n  eval " +
                          eval_command(*s, *e, a) + "\n  eval " + eval_command(*s, *e, b),
                      a, ga, gb));
  }
}

TEST(FromMatrix, exact_coordinate_half_turns) {
  for (const auto& [s, e] : targets(Op::from_matrix)) {
    for (int axis = 0; axis < 3; ++axis) {
      Call c{Op::from_matrix, {}, {}};
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) c.in.push(r != col ? 0.0 : (r == axis ? 1.0 : -1.0));
      const Values got = e->fn(c);
      Values want = quat_values(0, 0, 0, 0);
      want[axis] = 1;
      const bool ok = distance_ulps(got, want, 0, 4, s->precision, true) == 0;
      if (s->gating) {
        EXPECT_TRUE(ok) << s->name() << " from_matrix of the half turn about axis " << axis << " gave "
                        << values_hex(got) << "\n  eval " << eval_command(*s, *e, c);
      } else if (!ok) {
        std::printf("note: %s %s half turn about axis %d -> %s (not exact)\n", s->name().c_str(), e->id().c_str(), axis,
                    values_hex(got).c_str());
      }
    }
  }
}

// ---- (c) unit norm -------------------------------------------------------------

RC_GTEST_PROP(UnitNorm, normalize_is_unit, ()) {
  const Drawn d = draw(Op::normalize, {InputClass::uniform, InputClass::drifted, InputClass::scaled,
                                       InputClass::near_identity},
                       Precision::f64);
  for (const auto& [s, e] : targets(Op::normalize)) {
    if (!s->gating) continue;
    const Call c = regenerate(d, Op::normalize, s->precision);
    const Values got = e->fn(c);
    const L dev = std::fabs(norm4(got) - 1);
    if (!(dev <= 2 * eps_of(s->precision)))
      RC_FAIL(msg(*s, "| |normalize(q)| - 1 | = " + std::to_string(double(dev / eps_of(s->precision))) + " eps", c, got, got));
  }
}

RC_GTEST_PROP(UnitNorm, product_of_units, ()) {
  const Drawn d = draw(Op::mul, rotation_classes, Precision::f64);
  for (const auto& [s, e] : targets(Op::mul)) {
    if (!s->gating) continue;
    const Call c = regenerate(d, Op::mul, s->precision);
    const Values got = e->fn(c);
    const L want = norm4(c.in, 0) * norm4(c.in, 4);
    const L dev = std::fabs(norm4(got) - want);
    if (!(dev <= 2 * eps_of(s->precision)))
      RC_FAIL(msg(*s, "| |pq| - |p||q| | = " + std::to_string(double(dev / eps_of(s->precision))) + " eps", c, got, got));
  }
}

// Drift over a chain of N = 10..10^4 products q <- q * r_i (r_i rounded unit
// quaternions). Documented bound for qc: without renormalisation the drift is
// at most N * 3 eps (each rounded factor is off unit by <= ~1 eps and each
// product adds <= ~1 eps; the measured drift grows like sqrt(N)); with
// normalize() after every product it stays <= 2 eps. Peers: the drift is
// tagged (RC prints the distribution), not asserted.
RC_GTEST_PROP(UnitNorm, chain_drift, ()) {
  const int log_n = *rc::gen::inRange(1, 5);
  const int n = *rc::gen::inRange(std::max(10, static_cast<int>(std::pow(10, log_n - 1))), static_cast<int>(std::pow(10, log_n)) + 1);
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  for (const auto& s : all_subjects()) {
    const Entry* mul = main_entry(s, Op::mul);
    const Entry* nrm = main_entry(s, Op::normalize);
    if (!mul || !nrm) continue;
    const double eps = eps_of(s.precision);
    for (bool renorm : {false, true}) {
      Values q = quat_values(0, 0, 0, 1);
      L worst = 0;
      for (int i = 0; i < n; ++i) {
        Rng rng = rng_for(seed, Op::mul, InputClass::uniform, 0, static_cast<std::uint64_t>(i));
        const Call g = generate(Op::mul, InputClass::uniform, s.precision, rng);
        const Values r = slice(g.in, 0, 4);
        q = run(*mul, Op::mul, {&q, &r});
        if (renorm) q = run(*nrm, Op::normalize, {&q});
        if (!finite(q)) break;
        worst = std::max(worst, std::fabs(norm4(q) - 1));
      }
      const double ratio = double(worst / eps);
      if (!s.gating) {
        RC_TAG(s.name() + (renorm ? " renormalized" : " raw") + " drift/eps < 2^" +
               std::to_string(static_cast<int>(std::ceil(std::log2(ratio + 1)))));
        continue;
      }
      const double bound = renorm ? 2.0 : 3.0 * n;
      if (!(ratio <= bound))
        RC_FAIL(s.name() + (renorm ? " renormalized" : " raw") + " chain of " + std::to_string(n) +
                " products drifted " + std::to_string(ratio) + " eps > bound " + std::to_string(bound) + " (seed " +
                hex_seed(seed) + ")");
    }
  }
}

// ---- (d) algebraic identities ----------------------------------------------------

// (pq)^-1 = q^-1 p^-1: both sides against the reference and against each other.
RC_GTEST_PROP(Algebra, inverse_of_product, ()) {
  const Drawn d = draw(Op::mul, rotation_classes, Precision::f64);
  for (const auto& s : all_subjects()) {
    const Entry* mul = main_entry(s, Op::mul);
    const Entry* inv = main_entry(s, Op::inverse);
    if (!mul || !inv) continue;
    const Call c = regenerate(d, Op::mul, s.precision);
    const Values p = slice(c.in, 0, 4), q = slice(c.in, 4, 4);
    const Values pq = run(*mul, Op::mul, {&p, &q});
    const Values lhs = run(*inv, Op::inverse, {&pq});
    const Values qi = run(*inv, Op::inverse, {&q}), pi = run(*inv, Op::inverse, {&p});
    const Values rhs = run(*mul, Op::mul, {&qi, &pi});
    const Values epq = exact(c);
    const Values want = exact(make_call(Op::inverse, {&epq}));
    const double tol = compose_tolerance(s, 2.5);
    const double dl = distance_ulps(lhs, want, 0, 4, s.precision), dr = distance_ulps(rhs, want, 0, 4, s.precision);
    if (!(dl <= tol) || !(dr <= tol) || !(distance_ulps(lhs, rhs, 0, 4, s.precision) <= 2 * tol))
      RC_FAIL(msg(s, "(pq)^-1 != q^-1 p^-1: lhs " + std::to_string(dl) + " ulp, rhs " + std::to_string(dr) +
                         " ulp from the reference " + values_hex(want),
                  c, lhs, rhs));
  }
}

// (pq)* = q* p* (the true identity; the seed's "(pq)* = qp" is in seed_claims.cpp),
// q** = q exactly, conjugate is exact.
RC_GTEST_PROP(Algebra, conjugate_identities, ()) {
  const Drawn d = draw(Op::mul, {InputClass::uniform, InputClass::near_identity, InputClass::drifted}, Precision::f64);
  for (const auto& s : all_subjects()) {
    const Entry* mul = main_entry(s, Op::mul);
    const Entry* cj = main_entry(s, Op::conjugate);
    if (!mul || !cj) continue;
    const Call c = regenerate(d, Op::mul, s.precision);
    const Values p = slice(c.in, 0, 4), q = slice(c.in, 4, 4);
    const Values pq = run(*mul, Op::mul, {&p, &q});
    const Values lhs = run(*cj, Op::conjugate, {&pq});
    const Values qc_ = run(*cj, Op::conjugate, {&q}), pc = run(*cj, Op::conjugate, {&p});
    const Values rhs = run(*mul, Op::mul, {&qc_, &pc});
    const Values pcc = run(*cj, Op::conjugate, {&pc});
    if (!(distance_ulps(lhs, rhs, 0, 4, s.precision) <= compose_tolerance(s, 2.0)))
      RC_FAIL(msg(s, "(pq)* != q* p*", c, lhs, rhs));
    if (s.gating && distance_ulps(pcc, p, 0, 4, s.precision) != 0) RC_FAIL(msg(s, "q** != q", c, pcc, p));
    if (s.gating && (pc[0] != -p[0] || pc[1] != -p[1] || pc[2] != -p[2] || pc[3] != p[3]))
      RC_FAIL(msg(s, "conjugate is not exact", c, pc, p));
  }
}

// q^-1 q = q q^-1 = 1 (any nonzero q: unit, drifted).
RC_GTEST_PROP(Algebra, reciprocity, ()) {
  const Drawn d = draw(Op::inverse, {InputClass::uniform, InputClass::near_identity, InputClass::near_half_turn,
                                     InputClass::drifted},
                       Precision::f64);
  for (const auto& s : all_subjects()) {
    const Entry* mul = main_entry(s, Op::mul);
    const Entry* inv = main_entry(s, Op::inverse);
    if (!mul || !inv) continue;
    const Call c = regenerate(d, Op::inverse, s.precision);
    const Values q = slice(c.in, 0, 4);
    const Values qi = run(*inv, Op::inverse, {&q});
    const Values one = quat_values(0, 0, 0, 1);
    for (const Values& r : {run(*mul, Op::mul, {&qi, &q}), run(*mul, Op::mul, {&q, &qi})}) {
      // Peers whose inverse is the conjugate fail this on drifted input: that
      // is the seed's implicit unit assumption (seed_claims.cpp); skip them there.
      if (!s.gating && d.cls == InputClass::drifted) continue;
      if (!(distance_ulps(r, one, 0, 4, s.precision) <= compose_tolerance(s, 3.0)))
        RC_FAIL(msg(s, "q^-1 q != 1", c, r, one));
    }
  }
}

// ---- (e) round trips ------------------------------------------------------------

RC_GTEST_PROP(RoundTrip, quat_matrix_quat, ()) {
  const Drawn d = draw(Op::to_matrix, rotation_classes, Precision::f64);
  for (const auto& s : all_subjects()) {
    const Entry* tm = main_entry(s, Op::to_matrix);
    const Entry* fm = main_entry(s, Op::from_matrix);
    if (!tm || !fm) continue;
    if (s.library == "naive") continue;  // the seed's trace formula: asserted to fail in seed_claims.cpp
    const Call c = regenerate(d, Op::to_matrix, s.precision);
    const Values q = slice(c.in, 0, 4);
    const Values m = run(*tm, Op::to_matrix, {&q});
    const Values q2 = run(*fm, Op::from_matrix, {&m});
    const Values want = exact(make_call(Op::normalize, {&q}));
    const double dist = distance_ulps(q2, want, 0, 4, s.precision, true);
    if (!(dist <= compose_tolerance(s, 3.0)))
      RC_FAIL(msg(s, "q -> R -> q' != +-q: " + std::to_string(dist) + " ulp (class " + std::string(class_name(d.cls)) + ")",
                  c, q2, want));
  }
}

RC_GTEST_PROP(RoundTrip, matrix_quat_matrix, ()) {
  const Drawn d = draw(Op::from_matrix, rotation_classes, Precision::f64);
  for (const auto& s : all_subjects()) {
    const Entry* tm = main_entry(s, Op::to_matrix);
    const Entry* fm = main_entry(s, Op::from_matrix);
    if (!tm || !fm) continue;
    if (s.library == "naive") continue;
    const Call c = regenerate(d, Op::from_matrix, s.precision);
    const Values q = run(*fm, Op::from_matrix, {&c.in});
    const Values m2 = run(*tm, Op::to_matrix, {&q});
    const double dist = matrix_distance(m2, c.in, s.precision);
    if (!(dist <= compose_tolerance(s, 4.0)))
      RC_FAIL(msg(s, "R -> q -> R' != R: " + std::to_string(dist) + " ulp (class " + std::string(class_name(d.cls)) + ")",
                  c, m2, c.in));
  }
}

// ---- (f) rotate vs matrix, forward/up/right ----------------------------------------

RC_GTEST_PROP(Rotate, agrees_with_matrix, ()) {
  const Drawn d = draw(Op::rotate, rotation_classes, Precision::f64);
  for (const auto& s : all_subjects()) {
    const Entry* rot = main_entry(s, Op::rotate);
    const Entry* tm = main_entry(s, Op::to_matrix);
    if (!rot || !tm) continue;
    const Call c = regenerate(d, Op::rotate, s.precision);
    const Values q = slice(c.in, 0, 4), v = slice(c.in, 4, 3);
    const Values a = rot->fn(c);
    const Values b = mat_vec(run(*tm, Op::to_matrix, {&q}), v);
    const Values want = exact(c);
    // matrix route: <= 1 ulp per matrix column times |v| plus the products.
    if (!(distance_ulps(a, want, 0, 3, s.precision) <= compose_tolerance(s, 1.0)) ||
        !(distance_ulps(b, want, 0, 3, s.precision) <= compose_tolerance(s, 4.0)))
      RC_FAIL(msg(s, "rotate(q, v) vs to_matrix(q) v disagree (reference " + values_hex(want) + ")", c, a, b));
  }
}

// The seed's example: Forward/Up/Right by the Euler matrix chain
// (glm::rotate about z, then y, then x: M = Rz Ry Rx, i.e. extrinsic "xyz")
// and by the quaternion of the same angles agree, for every subject.
RC_GTEST_PROP(Rotate, forward_up_right_seed_example, ()) {
  const int xyz = index_of(EulerOrder{Axis::X, Axis::Y, Axis::Z, Frame::extrinsic});
  const Drawn d = draw(Op::from_euler, {InputClass::uniform, InputClass::gimbal}, Precision::f64, 1u << xyz);
  for (const auto& s : all_subjects()) {
    const Entry* fe = main_entry(s, Op::from_euler);
    const Entry* em = main_entry(s, Op::euler_to_matrix);
    if (!fe || !em || !fe->supports(euler_order(xyz)) || !em->supports(euler_order(xyz))) continue;
    const Call c = regenerate(d, Op::from_euler, s.precision);
    const Values q = fe->fn(c);
    const Values m = em->fn(Call{Op::euler_to_matrix, c.order, c.in});
    const std::array<Op, 3> dirs{Op::right, Op::up, Op::forward};  // columns 0, 1, 2
    for (int col = 0; col < 3; ++col) {
      const Entry* de = main_entry(s, dirs[static_cast<std::size_t>(col)]);
      if (!de) continue;
      const Values byq = run(*de, dirs[static_cast<std::size_t>(col)], {&q});
      Values bym;
      for (int r = 0; r < 3; ++r) bym.push(m[3 * r + col]);
      if (!(distance_ulps(byq, bym, 0, 3, s.precision) <= compose_tolerance(s, 4.0)))
        RC_FAIL(msg(s, std::string(spec(dirs[static_cast<std::size_t>(col)]).name) +
                           " by quaternion != by Euler matrix chain",
                    c, byq, bym));
    }
  }
}

// ---- (g) Euler round trips ------------------------------------------------------------

// angles -> q -> angles' -> compared as rotations (exact from_euler of both
// angle sets), for all 24 orders, including gimbal lock.
RC_GTEST_PROP(Euler, round_trip_all_orders, ()) {
  const Drawn d = draw(Op::from_euler, {InputClass::uniform, InputClass::near_identity, InputClass::gimbal},
                       Precision::f64);
  RC_TAG(std::string(class_name(d.cls)));
  for (const auto& s : all_subjects()) {
    const Entry* fe = main_entry(s, Op::from_euler);
    const Entry* te = main_entry(s, Op::to_euler);
    if (!fe || !te || !fe->supports(euler_order(d.order)) || !te->supports(euler_order(d.order))) continue;
    const Call c = regenerate(d, Op::from_euler, s.precision);
    const Values q = fe->fn(c);
    const Values back = te->fn(Call{Op::to_euler, c.order, q});
    const Values want = exact(c);
    const Values got = exact(Call{Op::from_euler, c.order, back});
    const double dist = distance_ulps(got, want, 0, 4, s.precision, true);
    if (!(dist <= compose_tolerance(s, 3.0)))
      RC_FAIL(msg(s, std::string("Euler round trip (order ") + name_chars(c.order).data() + ", class " +
                         std::string(class_name(d.cls)) + ") changed the rotation by " + std::to_string(dist) +
                         " ulp; angles' = " + values_hex(back) + "\n  eval " +
                         eval_command(s, *te, Call{Op::to_euler, c.order, q}),
                  c, got, want));
  }
}

// ---- (h) slerp / nlerp --------------------------------------------------------------------

L dot4(const Values& a, int ia, const Values& b, int ib) {
  L s = 0;
  for (int i = 0; i < 4; ++i) s += L(a[ia + i]) * L(b[ib + i]);
  return s;
}
// Angle on S^3 between two (not necessarily unit) quaternions.
L arc(const Values& a, int ia, const Values& b, int ib) {
  const L na = norm4(a, ia), nb = norm4(b, ib);
  L dm = 0, dp = 0;
  for (int i = 0; i < 4; ++i) {
    const L x = a[ia + i] / na, y = b[ib + i] / nb;
    dm += (x - y) * (x - y);
    dp += (x + y) * (x + y);
  }
  return 2 * std::atan2(std::sqrt(dm), std::sqrt(dp));
}

void interp_props(Op op, bool slerp) {
  const Drawn d = draw(op, {InputClass::uniform, InputClass::near_parallel, InputClass::near_antipodal,
                            InputClass::antipodal, InputClass::t_edges, InputClass::near_half_turn},
                       Precision::f64);
  RC_TAG(std::string(class_name(d.cls)));
  for (const auto& [s, e] : targets(op)) {
    const Call c = regenerate(d, op, s->precision);
    const Values r = e->fn(c);
    const double eps = eps_of(s->precision);
    const double t = c.in[8];
    // unit norm
    if (s->gating && !(std::fabs(norm4(r) - 1) <= 2 * eps))
      RC_FAIL(msg(*s, "interpolated quaternion not unit", c, r, r));
    // shorter arc: the result lies on the arc from q0 to +-q1 with dot >= 0,
    // so it is in q0's hemisphere and in (sign-adjusted) q1's.
    const L sgn = dot4(c.in, 0, c.in, 4) < 0 ? -1 : 1;
    const bool shorter = dot4(r, 0, c.in, 0) >= -eps && sgn * dot4(r, 0, c.in, 4) >= -eps;
    if (s->gating && !shorter) RC_FAIL(msg(*s, "not on the shorter arc", c, r, r));
    if (!s->gating) {
      if (!shorter) RC_TAG(s->name() + " " + e->id() + " long way");
      continue;
    }
    if (!slerp) continue;
    // exact endpoints: slerp is defined on q/|q|, so its endpoints are the
    // subject's own normalize(q0) and normalize(+-q1), bit for bit.
    const Entry* norm_entry = s->find("normalize");
    auto normalized = [&](const Values& q) {
      Call nc{Op::normalize, {}, {}};
      for (int i = 0; i < 4; ++i) nc.in.push(q[i]);
      return norm_entry->fn(nc);
    };
    if (t == 0.0 && norm_entry && distance_ulps(r, normalized(slice(c.in, 0, 4)), 0, 4, s->precision) != 0)
      RC_FAIL(msg(*s, "slerp(q0, q1, 0) != normalize(q0) exactly", c, r, normalized(slice(c.in, 0, 4))));
    if (t == 1.0 && norm_entry) {
      Values q1 = slice(c.in, 4, 4);
      for (int i = 0; i < 4; ++i) q1[i] *= double(sgn);
      if (distance_ulps(r, normalized(q1), 0, 4, s->precision) != 0)
        RC_FAIL(msg(*s, "slerp(q0, q1, 1) != normalize(+-q1) exactly", c, r, normalized(q1)));
    }
    // constant angular speed: arc(q0, r) = t * arc(q0, +-q1), absolutely to a few eps.
    Values q1s = slice(c.in, 4, 4);
    for (int i = 0; i < 4; ++i) q1s[i] *= double(sgn);
    const L theta = arc(c.in, 0, q1s, 0);
    const L got = arc(c.in, 0, r, 0);
    if (!(std::fabs(got - L(t) * theta) <= 8 * eps))
      RC_FAIL(msg(*s, "slerp angular speed not constant: arc " + std::to_string(double(got)) + " vs t*theta " +
                          std::to_string(double(L(t) * theta)),
                  c, r, r));
  }
}

RC_GTEST_PROP(Slerp, unit_endpoints_speed_shorter_arc, ()) { interp_props(Op::slerp, true); }
RC_GTEST_PROP(Nlerp, unit_shorter_arc, ()) { interp_props(Op::nlerp, false); }

// ---- (i) from_two_vectors / look_rotation ------------------------------------------------

// v rotated by a (possibly non-unit) quaternion, in long double.
std::array<L, 3> rot_l(const Values& q, std::array<L, 3> v) {
  const L x = q[0], y = q[1], z = q[2], w = q[3];
  const L n2 = x * x + y * y + z * z + w * w;
  // v' = v + 2w (u x v) + 2 u x (u x v), scaled for non-unit q.
  const std::array<L, 3> u{x, y, z};
  auto cross = [](const std::array<L, 3>& a, const std::array<L, 3>& b) {
    return std::array<L, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const auto t = cross(u, v);
  const auto t2 = cross(u, t);
  std::array<L, 3> r{};
  for (int i = 0; i < 3; ++i) r[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(i)] + (2 * w * t[static_cast<std::size_t>(i)] + 2 * t2[static_cast<std::size_t>(i)]) / n2;
  return r;
}
L angle_between(const std::array<L, 3>& a, const std::array<L, 3>& b) {
  const std::array<L, 3> c{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  const L s = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  return std::atan2(s, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

RC_GTEST_PROP(Vectors, from_two_vectors_maps_a_to_b, ()) {
  const Drawn d = draw(Op::from_two_vectors, {InputClass::uniform, InputClass::near_parallel, InputClass::parallel,
                                              InputClass::antiparallel, InputClass::near_antiparallel},
                       Precision::f64);
  RC_TAG(std::string(class_name(d.cls)));
  for (const auto& [s, e] : targets(Op::from_two_vectors)) {
    const Call c = regenerate(d, Op::from_two_vectors, s->precision);
    const Values q = e->fn(c);
    const double eps = eps_of(s->precision);
    const auto a2 = rot_l(q, {c.in[0], c.in[1], c.in[2]});
    const L err = angle_between(a2, {c.in[3], c.in[4], c.in[5]});
    const bool unit = std::fabs(norm4(q) - 1) <= 4 * eps;
    if (s->gating && (!(err <= 8 * eps) || !unit))
      RC_FAIL(msg(*s, "from_two_vectors(a, b) does not take a to b (angle " + std::to_string(double(err)) +
                          " rad) or is not unit\n  eval " + eval_command(*s, *e, c),
                  c, q, q));
    if (!s->gating && !(err <= 1e-3)) RC_TAG(s->name() + " wrong rotation in " + std::string(class_name(d.cls)));
  }
}

RC_GTEST_PROP(Vectors, look_rotation_forward_and_up, ()) {
  const Drawn d = draw(Op::look_rotation, {InputClass::uniform, InputClass::near_parallel, InputClass::near_antiparallel},
                       Precision::f64);
  RC_TAG(std::string(class_name(d.cls)));
  for (const auto& [s, e] : targets(Op::look_rotation)) {
    const Call c = regenerate(d, Op::look_rotation, s->precision);
    const Values q = e->fn(c);
    const double eps = eps_of(s->precision);
    const std::array<L, 3> f{c.in[0], c.in[1], c.in[2]}, u{c.in[3], c.in[4], c.in[5]};
    const L fwd_err = angle_between(rot_l(q, {0, 0, 1}), f);
    // up must lie in the f-u plane, on u's side: its component along f x u is 0.
    const auto up = rot_l(q, {0, 1, 0});
    const std::array<L, 3> n{f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
    const L nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const L off_plane = std::fabs(up[0] * n[0] + up[1] * n[1] + up[2] * n[2]) / nn;
    const L along_u = up[0] * u[0] + up[1] * u[1] + up[2] * u[2];
    // Conditioning: the plane is defined to about eps / sin(angle(f, u)).
    const L sin_fu = nn / (std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) * std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
    const bool ok = fwd_err <= 8 * eps && off_plane <= 8 * eps / sin_fu && along_u >= 0 &&
                    std::fabs(norm4(q) - 1) <= 4 * eps;
    if (s->gating && !ok)
      RC_FAIL(msg(*s, "look_rotation: forward off by " + std::to_string(double(fwd_err)) + " rad, up off plane by " +
                          std::to_string(double(off_plane)) + "\n  eval " + eval_command(*s, *e, c),
                  c, q, q));
    if (!s->gating && !ok) RC_TAG(s->name() + " look_rotation off in " + std::string(class_name(d.cls)));
  }
}

// Budget policy: no qc budget may exceed 1 ulp in a non-exempt class.
TEST(BudgetPolicy, qc_within_one_ulp_outside_exempt_classes) {
  const Budgets& b = budgets();
  ASSERT_GT(b.cap, 0) << "budgets file did not load: " << default_budgets_path();
  for (const auto& [k, v] : b.max_ulps) {
    const Subject* s = find_subject(k.subject);
    ASSERT_NE(s, nullptr);
    if (s->gating && !exempt_from_target(k.cls)) {
      EXPECT_LE(v, 1.0) << k.subject << " " << k.entry << " " << class_name(k.cls);
    }
  }
}

}  // namespace
}  // namespace qc::props
