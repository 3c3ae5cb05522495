// Convention test, data-driven: every registered subject, every entry, a list
// of exact cases per op. Catches wrong multiplication order, transposed
// matrices, (w x y z) versus (x y z w), wrong Euler frame -- not accuracy
// (tolerance 1e-4 in float, 1e-10 in double).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "compare.hpp"
#include "harness/reference.hpp"
#include "oracle.hpp"

namespace subjects_test {
namespace {

using oracle::pi;
using oracle::s;

struct Case {
  std::string label;
  Op op;
  qc::EulerOrder order;
  std::vector<double> in;
  std::vector<double> expected;  // to_euler: the quaternion the angles must reproduce
};

std::vector<double> cat(std::initializer_list<std::vector<double>> parts) {
  std::vector<double> r;
  for (const auto& p : parts) r.insert(r.end(), p.begin(), p.end());
  return r;
}
template <class A>
std::vector<double> vec(const A& a) {
  return {a.begin(), a.end()};
}
std::vector<double> flat(const oracle::M& m) {
  std::vector<double> r;
  for (const auto& row : m) r.insert(r.end(), row.begin(), row.end());
  return r;
}
std::vector<double> flat4(const oracle::M& m) {
  std::vector<double> r;
  for (std::size_t i = 0; i < 3; ++i) r.insert(r.end(), {m[i][0], m[i][1], m[i][2], 0.0});
  r.insert(r.end(), {0.0, 0.0, 0.0, 1.0});
  return r;
}

std::vector<Case> cases() {
  const qc::EulerOrder none{};
  const std::vector<double> id{0, 0, 0, 1}, z90{0, 0, s, s}, x90{s, 0, 0, s}, y90{0, s, 0, s}, y180{0, 1, 0, 0};
  const std::vector<double> X{1, 0, 0}, Y{0, 1, 0}, Z{0, 0, 1};
  const oracle::Q g = oracle::normalized({1, 2, 3, 4});  // a generic unit quaternion
  const std::vector<double> qg = vec(g), v{0.3, -0.5, 0.7};
  const oracle::V axis = {1 / std::sqrt(14.0), 2 / std::sqrt(14.0), 3 / std::sqrt(14.0)};
  const double gv = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  const std::vector<double> z45{0, 0, std::sin(pi / 8), std::cos(pi / 8)};

  std::vector<Case> c{
      {"x90 * z90 (z90 first)", Op::mul, none, cat({x90, z90}), {0.5, -0.5, 0.5, 0.5}},
      {"z90 * x90 (x90 first)", Op::mul, none, cat({z90, x90}), {0.5, 0.5, 0.5, 0.5}},
      {"generic * z90", Op::mul, none, cat({qg, z90}), vec(oracle::mul(g, {0, 0, s, s}))},
      {"conjugate", Op::conjugate, none, {0.5, -0.5, 0.5, 0.5}, {-0.5, 0.5, -0.5, 0.5}},
      {"inverse of unit", Op::inverse, none, {0.5, -0.5, 0.5, 0.5}, {-0.5, 0.5, -0.5, 0.5}},
      {"norm [1 2 3 4]", Op::norm, none, {1, 2, 3, 4}, {std::sqrt(30.0)}},
      {"normalize [1 2 3 4]", Op::normalize, none, {1, 2, 3, 4}, qg},
      {"dot", Op::dot, none, {1, 2, 3, 4, 5, 6, 7, 8}, {70}},
      {"z90 maps x to y", Op::rotate, none, cat({z90, X}), Y},
      {"x90 maps y to z", Op::rotate, none, cat({x90, Y}), Z},
      {"y180 of (1 2 3)", Op::rotate, none, cat({y180, {1, 2, 3}}), {-1, 2, -3}},
      {"generic rotate", Op::rotate, none, cat({qg, v}), vec(oracle::apply(oracle::matrix(g), {v[0], v[1], v[2]}))},
      {"to_matrix z90", Op::to_matrix, none, z90, {0, -1, 0, 1, 0, 0, 0, 0, 1}},
      {"to_matrix x90", Op::to_matrix, none, x90, {1, 0, 0, 0, 0, -1, 0, 1, 0}},
      {"to_matrix generic", Op::to_matrix, none, qg, flat(oracle::matrix(g))},
      {"to_matrix4 z90", Op::to_matrix4, none, z90, flat4(oracle::matrix({0, 0, s, s}))},
      {"to_matrix4 generic", Op::to_matrix4, none, qg, flat4(oracle::matrix(g))},
      {"from_matrix z90", Op::from_matrix, none, {0, -1, 0, 1, 0, 0, 0, 0, 1}, z90},
      {"from_matrix x90", Op::from_matrix, none, {1, 0, 0, 0, 0, -1, 0, 1, 0}, x90},
      {"from_matrix generic", Op::from_matrix, none, flat(oracle::matrix(g)), qg},
      {"from_axis_angle z 90", Op::from_axis_angle, none, cat({Z, {pi / 2}}), z90},
      {"from_axis_angle x 90", Op::from_axis_angle, none, cat({X, {pi / 2}}), x90},
      {"from_axis_angle generic", Op::from_axis_angle, none, cat({vec(axis), {0.7}}),
       vec(oracle::axis_angle(axis, 0.7))},
      {"to_axis_angle z90", Op::to_axis_angle, none, z90, {0, 0, 1, pi / 2}},
      {"to_axis_angle -z90 (w < 0)", Op::to_axis_angle, none, {0, 0, -s, -s}, {0, 0, 1, pi / 2}},
      {"to_axis_angle generic", Op::to_axis_angle, none, qg,
       {g[0] / gv, g[1] / gv, g[2] / gv, 2 * std::acos(g[3])}},
      {"slerp identity..z90 at 0.5", Op::slerp, none, cat({id, z90, {0.5}}), z45},
      {"nlerp identity..z90 at 0.5", Op::nlerp, none, cat({id, z90, {0.5}}), z45},
      {"from_two_vectors x -> y", Op::from_two_vectors, none, cat({X, Y}), z90},
      {"from_two_vectors y -> z", Op::from_two_vectors, none, cat({Y, Z}), x90},
      {"look_rotation forward x, up z", Op::look_rotation, none, cat({X, Z}), {0.5, 0.5, 0.5, 0.5}},
      {"forward of y90", Op::forward, none, y90, X},
      {"up of y90", Op::up, none, y90, Y},
      {"right of y90", Op::right, none, y90, {0, 0, -1}},
  };
  const oracle::V t{0.3, 0.2, 0.1};
  for (int i = 0; i < qc::euler_order_count; ++i) {
    const qc::EulerOrder o = qc::euler_order(i);
    const std::string name = qc::name_chars(o).data();
    const oracle::Q q = oracle::euler(t, o);
    c.push_back({"from_euler " + name + " (0.3 0.2 0.1)", Op::from_euler, o, vec(t), vec(q)});
    c.push_back({"euler_to_matrix " + name + " (0.3 0.2 0.1)", Op::euler_to_matrix, o, vec(t), flat(oracle::matrix(q))});
    c.push_back({"to_euler " + name + " of (0.3 0.2 0.1)", Op::to_euler, o, vec(q), vec(q)});
  }
  return c;
}

// The reference's exact result in the form error() expects (for to_euler: the
// quaternion its angles reproduce), or empty when the reference has no
// unique answer.
std::vector<double> reference_expected(const Call& call) {
  const RefResult ref = reference(call);
  if (ref.status != Status::ok) return {};
  std::vector<double> e;
  for (int i = 0; i < ref.hi.n; ++i) e.push_back(ref.hi[i] + ref.lo[i]);
  if (spec(call.op).result == Kind::angles) e = vec(oracle::euler({e[0], e[1], e[2]}, call.order));
  return e;
}

// The hand-computed expectations themselves agree with the reference.
TEST(ConventionCases, HandValuesAgreeWithTheReference) {
  for (const Case& k : cases()) {
    const Call call = make_call(k.op, k.order, k.in, Precision::f64);
    const RefResult ref = reference(call);
    ASSERT_EQ(ref.status, Status::ok) << k.label;
    Values exact;
    for (int i = 0; i < ref.hi.n; ++i) exact.push(ref.hi[i] + ref.lo[i]);
    EXPECT_LE(error(call, exact, k.expected), 1e-12) << k.label << ": reference " << text(exact) << ", hand "
                                                     << text(k.expected);
  }
}

class Conventions : public ::testing::TestWithParam<std::string> {
 protected:
  const Subject& subject_() const { return *find_subject(GetParam()); }
};

TEST_P(Conventions, EveryEntryMatchesTheExactCases) {
  const Subject& subject = subject_();
  const double tol = tolerance(subject.precision);
  int checked = 0;
  for (const Case& k : cases()) {
    for (const Entry& e : subject.entries) {
      if (e.op != k.op) continue;
      const Call call = make_call(k.op, k.order, k.in, subject.precision);
      if (!e.supports(call.order)) continue;
      const Values r = e.fn(call);
      ++checked;
      EXPECT_LE(error(call, r, k.expected), tol)
          << subject.name() << " " << e.id() << " (" << e.calls << "): " << k.label << "\n  got      " << text(r)
          << "\n  expected " << text(k.expected);
      // And against the exact reference for the (rounded) inputs.
      const std::vector<double> ref = reference_expected(call);
      if (!ref.empty()) {
        EXPECT_LE(error(call, r, ref), tol) << subject.name() << " " << e.id() << ": " << k.label << " vs reference "
                                            << text(ref) << ", got " << text(r);
      }
    }
  }
  EXPECT_GT(checked, 0);
}

// The two conventions that everything else hangs on, checked inside one
// subject: to_matrix(q) * v == rotate(q, v), and mul(p, q) applies q first.
TEST_P(Conventions, MatrixAndProductAgreeWithRotate) {
  const Subject& subject = subject_();
  const Entry* rot = subject.find("rotate");
  if (rot == nullptr) GTEST_SKIP() << "no rotate";
  const double tol = tolerance(subject.precision);
  const std::vector<double> q = vec(oracle::normalized({0.2, -0.4, 0.6, 0.5})), p = vec(oracle::normalized({-0.3, 0.1, 0.8, 0.4}));
  const std::vector<double> v{0.25, 0.5, -0.75};
  const Values qv = rot->fn(make_call(Op::rotate, {}, cat({q, v}), subject.precision));
  if (const Entry* m = subject.find("to_matrix")) {
    const Values mq = m->fn(make_call(Op::to_matrix, {}, q, subject.precision));
    std::vector<double> mv(3);
    for (int i = 0; i < 3; ++i) mv[std::size_t(i)] = mq[3 * i] * v[0] + mq[3 * i + 1] * v[1] + mq[3 * i + 2] * v[2];
    EXPECT_LE(max_abs_diff(qv, mv), tol) << subject.name() << ": to_matrix(q) * v != rotate(q, v)";
  }
  if (const Entry* mul = subject.find("mul")) {
    const Values pq = mul->fn(make_call(Op::mul, {}, cat({p, q}), subject.precision));
    const Values lhs = rot->fn(make_call(Op::rotate, {}, cat({{pq.v.begin(), pq.v.begin() + 4}, v}), subject.precision));
    const Values rhs = rot->fn(make_call(Op::rotate, {}, cat({p, {qv.v.begin(), qv.v.begin() + 3}}), subject.precision));
    EXPECT_LE(max_abs_diff(lhs, {rhs.v.begin(), rhs.v.begin() + 3}), tol)
        << subject.name() << ": rotate(mul(p, q), v) != rotate(p, rotate(q, v))";
  }
}

std::vector<std::string> subjects() {
  std::vector<std::string> r;
  for (const auto& s : all_subjects()) r.push_back(s.name());
  return r;
}

INSTANTIATE_TEST_SUITE_P(All, Conventions, ::testing::ValuesIn(subjects()),
                         [](const auto& info) { return test_name(*find_subject(info.param)); });

}  // namespace
}  // namespace subjects_test
