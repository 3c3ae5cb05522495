// Negative controls and library findings: the suite must see the naive
// subject fail where the seed's formulas are wrong, while qc is right; and
// the GLM/Eigen behaviours the adapters document are pinned here.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "compare.hpp"
#include "oracle.hpp"

namespace subjects_test {
namespace {

using oracle::pi;
using oracle::s;

Values run(const char* subject, const char* entry, Op op, const std::vector<double>& in, qc::EulerOrder o = {}) {
  const Subject* sub = find_subject(subject);
  EXPECT_NE(sub, nullptr) << subject;
  if (sub == nullptr) return {};
  const Entry* e = sub->find(entry);
  EXPECT_NE(e, nullptr) << subject << " " << entry;
  if (e == nullptr) return {};
  return e->fn(make_call(op, o, in, sub->precision));
}

double sign_free(const Values& r, const std::vector<double>& e) {
  return std::min(max_abs_diff(r, e), max_abs_diff(r, e, -1));
}

// The seed's trace-only formula divides by 4w = 0 for an exact 180-degree rotation.
TEST(NegativeControl, NaiveFromMatrixFailsAt180Degrees) {
  const std::vector<std::vector<double>> matrices{
      {1, 0, 0, 0, -1, 0, 0, 0, -1},   // 180 about x -> [1 0 0 0]
      {-1, 0, 0, 0, 1, 0, 0, 0, -1},   // 180 about y -> [0 1 0 0]
      {-1, 0, 0, 0, -1, 0, 0, 0, 1}};  // 180 about z -> [0 0 1 0]
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> expected(4, 0.0);
    expected[std::size_t(axis)] = 1;
    const auto& m = matrices[std::size_t(axis)];
    const Values naive = run("naive<float>", "from_matrix", Op::from_matrix, m);
    const double err = sign_free(naive, expected);
    EXPECT_TRUE(std::isnan(naive[0]) || err > 0.1) << "axis " << axis << ": naive " << text(naive);
    for (const char* qc : {"qc<float>", "qc<double>"})
      EXPECT_LE(sign_free(run(qc, "from_matrix", Op::from_matrix, m), expected), 1e-6) << qc << " axis " << axis;
  }
}

TEST(NegativeControl, NaiveInverseIsTheConjugateForAnyQ) {
  const std::vector<double> q{1, 2, 3, 4}, inverse{-1 / 30.0, -2 / 30.0, -3 / 30.0, 4 / 30.0};
  EXPECT_GT(max_abs_diff(run("naive<float>", "inverse", Op::inverse, q), inverse), 0.5);
  EXPECT_LE(max_abs_diff(run("qc<float>", "inverse", Op::inverse, q), inverse), 1e-6);
}

TEST(NegativeControl, NaiveNormOverflows) {
  const std::vector<double> q{1e30, 1e30, 0, 0};
  EXPECT_TRUE(std::isinf(run("naive<float>", "norm", Op::norm, q)[0]));
  EXPECT_NEAR(run("qc<float>", "norm", Op::norm, q)[0] / 1.4142135e30, 1.0, 1e-6);
}

// LERP from identity to -z90 (the same rotation as z90, w < 0): without
// shorter-arc selection the midpoint is 135 degrees the long way round.
TEST(NegativeControl, LerpWithoutShorterArc) {
  const std::vector<double> in{0, 0, 0, 1, 0, 0, -s, -s, 0.5}, z45{0, 0, std::sin(pi / 8), std::cos(pi / 8)};
  EXPECT_GT(sign_free(run("naive<float>", "nlerp", Op::nlerp, in), z45), 0.1);
  EXPECT_GT(sign_free(run("glm<float>", "nlerp:lerp", Op::nlerp, in), z45), 0.1);
  EXPECT_GT(sign_free(run("glm<double>", "slerp:mix", Op::slerp, in), z45), 0.1);
  EXPECT_LE(sign_free(run("glm<double>", "slerp", Op::slerp, in), z45), 1e-10);
  EXPECT_LE(sign_free(run("eigen<double>", "slerp", Op::slerp, in), z45), 1e-10);
  EXPECT_LE(sign_free(run("qc<double>", "nlerp", Op::nlerp, in), z45), 1e-10);
}

// GLM 0.9.9.8 defect: glm::angle(q) uses 2 asin(|v|) whenever |w| > cos(1/2),
// ignoring the sign of w, while glm::axis keeps v's sign. For q = -q(x, 0.2)
// (the same rotation as q(x, 0.2)) it returns axis -x, angle 0.2: the inverse.
TEST(LibraryFinding, GlmAngleIgnoresTheSignOfW) {
  const std::vector<double> q{-std::sin(0.1), 0, 0, -std::cos(0.1)};  // rotation 0.2 about +x
  const Values r = run("glm<double>", "to_axis_angle", Op::to_axis_angle, q);
  EXPECT_NEAR(r[0], -1.0, 1e-12);  // axis -x ...
  EXPECT_NEAR(r[3], 0.2, 1e-12);   // ... with angle 0.2: the inverse rotation
  const Values e = run("eigen<double>", "to_axis_angle", Op::to_axis_angle, q);
  EXPECT_NEAR(e[0], 1.0, 1e-12);
  EXPECT_NEAR(e[3], 0.2, 1e-12);
}

// GLM's quat(vec3) and eulerAngles(q) mean extrinsic "xyz" and nothing else:
// the single-order masks of their entries are exact, not merely safe.
TEST(LibraryFinding, GlmSingleOrderEntriesMeanExtrinsicXyz) {
  const oracle::V t{0.3, 0.2, 0.1};
  const Subject& glm = *find_subject("glm<double>");
  for (const char* id : {"from_euler", "to_euler:eulerAngles"}) {
    const Entry& e = *glm.find(id);
    for (int i = 0; i < qc::euler_order_count; ++i) {
      const qc::EulerOrder o = qc::euler_order(i);
      const oracle::Q q = oracle::euler(t, o);
      const std::vector<double> expected(q.begin(), q.end());
      const Call call = e.op == Op::from_euler ? make_call(e.op, o, {t.begin(), t.end()}, Precision::f64)
                                               : make_call(e.op, o, expected, Precision::f64);
      const bool matches = error(call, e.fn(call), expected) <= 1e-10;
      EXPECT_EQ(matches, e.supports(o)) << id << " " << qc::name_chars(o).data();
    }
  }
}

}  // namespace
}  // namespace subjects_test
