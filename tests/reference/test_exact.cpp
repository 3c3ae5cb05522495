// Exact-value tests of the reference: hand-derived results for every op family.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "harness/ops.hpp"
#include "test_util.hpp"

namespace qc::reftest {
namespace {

using harness::reference;
using harness::RefResult;
using harness::Status;
namespace R = qc::ref;

const double h = std::sqrt(0.5);

void expect_exact(const RefResult& r, std::initializer_list<double> want) {
  ASSERT_EQ(r.status, Status::ok);
  ASSERT_EQ(r.hi.n, static_cast<int>(want.size()));
  int i = 0;
  for (double w : want) {
    EXPECT_EQ(r.hi[i], w) << "component " << i;
    EXPECT_EQ(r.lo[i], 0.0) << "component " << i;
    ++i;
  }
}
// hi is the correctly rounded double (lo carries the rest)
void expect_hi(const RefResult& r, std::initializer_list<double> want) {
  ASSERT_EQ(r.status, Status::ok);
  int i = 0;
  for (double w : want) {
    EXPECT_EQ(r.hi[i], w) << "component " << i;
    ++i;
  }
}
void expect_near(const RefResult& r, std::initializer_list<double> want, double tol = 1e-15) {
  ASSERT_EQ(r.status, Status::ok);
  int i = 0;
  for (double w : want) {
    EXPECT_NEAR(r.hi[i], w, tol) << "component " << i;
    ++i;
  }
}

TEST(RefExact, RotateQuarterTurnAboutZ) {
  expect_exact(reference(make_call(Op::rotate, {0, 0, 1, 1, 1, 0, 0})), {0, 1, 0});  // non-unit q
  expect_exact(reference(make_call(Op::rotate, {0, 0, 1, 1, 0, 1, 0})), {-1, 0, 0});
  expect_exact(reference(make_call(Op::forward, {1, 0, 0, 1})), {0, -1, 0});
  expect_exact(reference(make_call(Op::up, {1, 0, 0, 1})), {0, 0, 1});
  expect_exact(reference(make_call(Op::right, {0, 1, 0, 1})), {0, 0, -1});
}

TEST(RefExact, HalfTurns) {
  expect_exact(reference(make_call(Op::rotate, {1, 0, 0, 0, 0, 1, 0})), {0, -1, 0});
  expect_exact(reference(make_call(Op::to_matrix, {0, 2, 0, 0})), {-1, 0, 0, 0, 1, 0, 0, 0, -1});
  expect_exact(reference(make_call(Op::to_matrix4, {0, 0, 3, 0})),
               {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  const auto aa = reference(make_call(Op::to_axis_angle, {0, -2, 0, 0}));
  ASSERT_EQ(aa.status, Status::ok);
  EXPECT_EQ(aa.hi[1], -1.0);
  EXPECT_EQ(aa.hi[3], M_PI);
}

TEST(RefExact, FromMatrixHalfTurnsAboutAxesAndDiagonals) {
  expect_exact(reference(make_call(Op::from_matrix, {1, 0, 0, 0, -1, 0, 0, 0, -1})), {1, 0, 0, 0});
  expect_exact(reference(make_call(Op::from_matrix, {-1, 0, 0, 0, 1, 0, 0, 0, -1})), {0, 1, 0, 0});
  expect_exact(reference(make_call(Op::from_matrix, {-1, 0, 0, 0, -1, 0, 0, 0, 1})), {0, 0, 1, 0});
  expect_exact(reference(make_call(Op::from_matrix, {1, 0, 0, 0, 1, 0, 0, 0, 1})), {0, 0, 0, 1});
  // half turn about (1, 1, 0)/sqrt2: 2 n n^T - I; and about (1, -1, 0) (sign: first nonzero positive)
  auto r = reference(make_call(Op::from_matrix, {0, 1, 0, 1, 0, 0, 0, 0, -1}));
  expect_near(r, {h, h, 0, 0}, 0);
  r = reference(make_call(Op::from_matrix, {0, -1, 0, -1, 0, 0, 0, 0, -1}));
  expect_near(r, {h, -h, 0, 0}, 0);
  r = reference(make_call(Op::from_matrix, {0, 0, 1, 0, -1, 0, 1, 0, 0}));
  expect_near(r, {h, 0, h, 0}, 0);
  // half turn about (1, 1, 1)/sqrt3 (entries -1/3, 2/3 rounded): nearest rotation
  const double a = -1.0 / 3, b = 2.0 / 3, s = 1 / std::sqrt(3.0);
  r = reference(make_call(Op::from_matrix, {a, b, b, b, a, b, b, b, a}));
  expect_near(r, {s, s, s, 0}, 1e-15);
  // quarter turn about z
  r = reference(make_call(Op::from_matrix, {0, -1, 0, 1, 0, 0, 0, 0, 1}));
  expect_near(r, {0, 0, h, h}, 0);
  // scaled rotation: nearest rotation is the rotation itself
  r = reference(make_call(Op::from_matrix, {0, -5, 0, 5, 0, 0, 0, 0, 5}));
  expect_near(r, {0, 0, h, h}, 0);
  EXPECT_EQ(reference(make_call(Op::from_matrix, {0, 0, 0, 0, 0, 0, 0, 0, 0})).status, Status::ambiguous);
}

TEST(RefExact, FromMatrixDigitsOfSqrtHalf) {
  MpOut out;
  ASSERT_EQ(harness::reference_mpfr(make_call(Op::from_matrix, {0, 1, 0, 1, 0, 0, 0, 0, -1}), 256, out.ptr.data()),
            Status::ok);
  mpfr_t w;
  mpfr_init2(w, 256);
  mpfr_set_d(w, 0.5, MPFR_RNDN);
  mpfr_sqrt(w, w, MPFR_RNDN);
  EXPECT_LT(log2_absdiff(out.v[0], w), -245);
  EXPECT_LT(log2_absdiff(out.v[1], w), -245);
  EXPECT_TRUE(mpfr_zero_p(out.v[3]));
  mpfr_clear(w);
}

// Hand-multiplied axis matrices.
using M = std::array<std::array<double, 3>, 3>;
M rx(double t) { return {{{1, 0, 0}, {0, std::cos(t), -std::sin(t)}, {0, std::sin(t), std::cos(t)}}}; }
M ry(double t) { return {{{std::cos(t), 0, std::sin(t)}, {0, 1, 0}, {-std::sin(t), 0, std::cos(t)}}}; }
M rz(double t) { return {{{std::cos(t), -std::sin(t), 0}, {std::sin(t), std::cos(t), 0}, {0, 0, 1}}}; }
M mm(const M& a, const M& b) {
  M r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}
M axis_m(Axis a, double t) { return a == Axis::X ? rx(t) : a == Axis::Y ? ry(t) : rz(t); }

void expect_matrix(const RefResult& r, const M& want, double tol) {
  ASSERT_EQ(r.status, Status::ok);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(r.hi[i], want[i / 3][i % 3], tol) << i;
}

TEST(RefExact, EulerOrdersAgainstHandMultipliedMatrices) {
  const double a = 0.3, b = -0.7, c = 1.1;
  // spelled out: intrinsic XYZ, extrinsic xyz, intrinsic ZXZ, extrinsic zyx
  expect_matrix(reference(make_call(Op::euler_to_matrix, {a, b, c}, 0)), mm(mm(rx(a), ry(b)), rz(c)), 1e-15);
  expect_matrix(reference(make_call(Op::euler_to_matrix, {a, b, c}, 1)), mm(mm(rz(c), ry(b)), rx(a)), 1e-15);
  expect_matrix(reference(make_call(Op::euler_to_matrix, {a, b, c}, 20)), mm(mm(rz(a), rx(b)), rz(c)), 1e-15);
  expect_matrix(reference(make_call(Op::euler_to_matrix, {a, b, c}, 11)), mm(mm(rx(c), ry(b)), rz(a)), 1e-15);
  for (int o = 0; o < euler_order_count; ++o) {
    const EulerOrder ord = euler_order(o);
    const M want = ord.frame == Frame::intrinsic ? mm(mm(axis_m(ord.a0, a), axis_m(ord.a1, b)), axis_m(ord.a2, c))
                                                 : mm(mm(axis_m(ord.a2, c), axis_m(ord.a1, b)), axis_m(ord.a0, a));
    expect_matrix(reference(make_call(Op::euler_to_matrix, {a, b, c}, o)), want, 1e-15);
    // from_euler's quaternion has the same matrix
    const RefResult q = reference(make_call(Op::from_euler, {a, b, c}, o));
    ASSERT_EQ(q.status, Status::ok);
    expect_matrix(reference(make_call(Op::to_matrix, {q.hi[0], q.hi[1], q.hi[2], q.hi[3]})), want, 1e-15);
  }
}

// to_euler(from_euler(angles)) == angles for angles inside the principal ranges,
// at the working precision (qc::ref API, 256 bits).
TEST(RefExact, ToEulerInvertsFromEuler) {
  const R::Precision g(256);
  for (int o = 0; o < euler_order_count; ++o) {
    const EulerOrder ord = euler_order(o);
    const double mid = ord.proper() ? 1.2 : -0.9;
    R::RVec3 ang = R::make_vec3(0.4, mid, -2.5), back;
    R::RQuat q;
    ASSERT_EQ(R::from_euler(q, ang, ord), R::Status::ok);
    ASSERT_EQ(R::to_euler(back, q, ord), R::Status::ok);
    for (int i = 0; i < 3; ++i) EXPECT_LT(log2_absdiff(R::m(R::at(back, i)), R::m(R::at(ang, i))), -240) << o << " " << i;
  }
}

// Exact gimbal lock: q built exactly from rational axis quaternions; the third
// angle is 0 and the angles reproduce the rotation.
TEST(RefExact, ToEulerAtExactGimbalLock) {
  const R::Precision g(256);
  for (int o = 0; o < euler_order_count; ++o) {
    const EulerOrder ord = euler_order(o);
    const int f0 = static_cast<int>(ord.frame == Frame::intrinsic ? ord.a0 : ord.a2);
    const int f1 = static_cast<int>(ord.a1);
    const int f2 = static_cast<int>(ord.frame == Frame::intrinsic ? ord.a2 : ord.a0);
    auto axis_q = [](int axis, double s, double c) {
      R::RQuat q = R::make_quat(0, 0, 0, c);
      R::set(R::at(q, axis), s);
      return q;
    };
    for (int variant = 0; variant < 2; ++variant) {
      R::RQuat p, q, b;
      // Tait-Bryan: middle a quarter turn (+ or -); proper: middle 0 or a half turn
      if (!ord.proper()) b = axis_q(f1, variant == 0 ? 1 : -1, 1);
      else b = variant == 0 ? axis_q(f1, 0, 1) : axis_q(f1, 1, 0);
      R::mul(p, axis_q(f0, 3, 4), b);
      R::mul(q, p, axis_q(f2, 5, 12));
      R::RVec3 ang;
      ASSERT_EQ(R::to_euler(ang, q, ord), R::Status::ok);
      EXPECT_TRUE(R::is_zero(ang.z)) << o << " " << variant;
      R::RQuat back, qn;
      R::from_euler(back, ang, ord);
      R::normalize(qn, q);
      R::real d;
      R::dot(d, back, qn);
      R::abs(d, d);
      R::RQuat one = R::make_quat(0, 0, 0, 1);
      EXPECT_LT(log2_absdiff(R::m(d), R::m(one.w)), -240) << o << " " << variant;
      const double mid = mpfr_get_d(R::m(ang.y), MPFR_RNDN);
      if (!ord.proper()) EXPECT_NEAR(std::fabs(mid), M_PI / 2, 1e-15) << o;
      else EXPECT_NEAR(mid, variant == 0 ? 0.0 : M_PI, 1e-15) << o;
    }
  }
}

TEST(RefExact, SlerpMidpointOfQuarterTurnIsEighthTurn) {
  const RefResult r = reference(make_call(Op::slerp, {0, 0, 0, 1, 0, 0, 1, 1, 0.5}));
  expect_near(r, {0, 0, std::sin(M_PI / 8), std::cos(M_PI / 8)}, 1e-16);
  MpOut out;
  ASSERT_EQ(harness::reference_mpfr(make_call(Op::slerp, {0, 0, 0, 1, 0, 0, 1, 1, 0.5}), 256, out.ptr.data()),
            Status::ok);
  mpfr_t s;
  mpfr_init2(s, 256);
  mpfr_const_pi(s, MPFR_RNDN);
  mpfr_div_ui(s, s, 8, MPFR_RNDN);
  mpfr_sin(s, s, MPFR_RNDN);
  EXPECT_LT(log2_absdiff(out.v[2], s), -250);
  mpfr_clear(s);
  // shorter arc: -q1 gives the same; nlerp midpoint of the quarter turn is also the eighth turn
  expect_near(reference(make_call(Op::slerp, {0, 0, 0, 1, 0, 0, -1, -1, 0.5})), {0, 0, std::sin(M_PI / 8), std::cos(M_PI / 8)}, 1e-16);
  expect_near(reference(make_call(Op::nlerp, {0, 0, 0, 1, 0, 0, h, h, 0.5})), {0, 0, std::sin(M_PI / 8), std::cos(M_PI / 8)}, 1e-16);
  // extrapolation t = 2: half turn about z
  expect_near(reference(make_call(Op::slerp, {0, 0, 0, 1, 0, 0, 1, 1, 2.0})), {0, 0, 1, 0}, 1e-16);
}

TEST(RefExact, ToAxisAngleOfTinyAngles) {
  const RefResult r = reference(make_call(Op::to_axis_angle, {1e-30, 0, 0, 1}));
  expect_hi(r, {1, 0, 0, 2e-30});
  // 2 atan(x) = 2x - 2x^3/3 + ...: the cubic term is carried by lo while it is
  // within the working precision (x = 1e-10: 2^-68 relative)
  const RefResult s = reference(make_call(Op::to_axis_angle, {1e-10, 0, 0, 1}));
  expect_hi(s, {1, 0, 0, 2e-10});
  EXPECT_NEAR(s.lo[3], -2e-30 / 3, 1e-45);
  const RefResult n = reference(make_call(Op::to_axis_angle, {0, -1e-30, 0, -1}));  // -q: axis +y
  ASSERT_EQ(n.status, Status::ok);
  EXPECT_EQ(n.hi[1], 1.0);
  EXPECT_EQ(n.hi[3], 2e-30);
  expect_exact(reference(make_call(Op::to_axis_angle, {0, 0, 0, -3})), {1, 0, 0, 0});
  expect_exact(reference(make_call(Op::from_axis_angle, {0, 0, 1, 0})), {0, 0, 0, 1});
}

TEST(RefExact, AlgebraExact) {
  // i * j = k; k * j = -i
  expect_exact(reference(make_call(Op::mul, {1, 0, 0, 0, 0, 1, 0, 0})), {0, 0, 1, 0});
  expect_exact(reference(make_call(Op::mul, {0, 0, 1, 0, 0, 1, 0, 0})), {-1, 0, 0, 0});
  expect_exact(reference(make_call(Op::conjugate, {1, -2, 3, 4})), {-1, 2, -3, 4});
  expect_exact(reference(make_call(Op::inverse, {0, 0, 0, 2})), {0, 0, 0, 0.5});
  expect_exact(reference(make_call(Op::norm, {1, 2, 2, 4})), {5});
  expect_hi(reference(make_call(Op::normalize, {0, 3, 0, 4})), {0, 0.6, 0, 0.8});
  // dot with exact cancellation: correctly rounded
  expect_exact(reference(make_call(Op::dot, {1e300, 1, 0, 0, 1e300, 1, 0, 0})), {std::numeric_limits<double>::infinity()});
  const RefResult d = reference(make_call(Op::dot, {1, 1e-20, 1, 0, 1, 1e-20, -1, 0}));
  ASSERT_EQ(d.status, Status::ok);
  EXPECT_EQ(d.hi[0], 1e-20 * 1e-20);  // 1 + 1e-40 - 1 exactly: the hardware product is correctly rounded
  // norm of huge and subnormal components, without overflow or underflow
  const double q = std::numeric_limits<double>::denorm_min();
  expect_exact(reference(make_call(Op::norm, {3 * q, 4 * q, 0, 0})), {5 * q});
  expect_exact(reference(make_call(Op::norm, {0x1p1020, 0x1p1020, 0x1p1020, 0x1p1020})), {0x1p1021});
  expect_hi(reference(make_call(Op::normalize, {3 * q, 0, 0, 4 * q})), {0.6, 0, 0, 0.8});
  const RefResult big = reference(make_call(Op::norm, {1e308, 1e308, 1e308, 1e308}));
  EXPECT_EQ(big.hi[0], std::numeric_limits<double>::infinity());
}

TEST(RefExact, TwoVectorsAndLookRotation) {
  expect_near(reference(make_call(Op::from_two_vectors, {1, 0, 0, 0, 2, 0})), {0, 0, h, h}, 0);
  expect_exact(reference(make_call(Op::from_two_vectors, {1, 2, 3, 2, 4, 6})), {0, 0, 0, 1});
  EXPECT_EQ(reference(make_call(Op::from_two_vectors, {1, 2, 3, -2, -4, -6})).status, Status::ambiguous);
  EXPECT_EQ(reference(make_call(Op::from_two_vectors, {0, 0, 0, 1, 0, 0})).status, Status::undefined);
  expect_exact(reference(make_call(Op::look_rotation, {0, 0, 1, 0, 1, 0})), {0, 0, 0, 1});
  expect_near(reference(make_call(Op::look_rotation, {1, 0, 0, 0, 3, 0})), {0, h, 0, h}, 0);  // +z -> +x: quarter turn about y
  expect_near(reference(make_call(Op::look_rotation, {0, 0, 2, 0, 1, 1})), {0, 0, 0, 1}, 0);  // up projected
  EXPECT_EQ(reference(make_call(Op::look_rotation, {0, 0, 1, 0, 0, 2})).status, Status::ambiguous);
  EXPECT_EQ(reference(make_call(Op::look_rotation, {0, 0, 0, 0, 1, 0})).status, Status::ambiguous);
  EXPECT_EQ(reference(make_call(Op::look_rotation, {0, 0, 1, 0, 0, 0})).status, Status::ambiguous);
}

TEST(RefExact, DomainStatuses) {
  EXPECT_EQ(reference(make_call(Op::inverse, {0, 0, 0, 0})).status, Status::undefined);
  EXPECT_EQ(reference(make_call(Op::normalize, {0, 0, 0, 0})).status, Status::undefined);
  EXPECT_EQ(reference(make_call(Op::to_axis_angle, {0, 0, 0, 0})).status, Status::undefined);
  EXPECT_EQ(reference(make_call(Op::rotate, {0, 0, 0, 0, 1, 0, 0})).status, Status::undefined);
  EXPECT_EQ(reference(make_call(Op::nlerp, {0, 0, 0, 1, 0, 0, 0, 1, 0.5})).status, Status::ok);
  EXPECT_EQ(reference(make_call(Op::nlerp, {0, 0, 0, 1, 0, 0, 0, 0, 1.0})).status, Status::undefined);
  EXPECT_EQ(reference(make_call(Op::slerp, {0, 0, 0, 1, 0, 0, 0, 0, 0.5})).status, Status::undefined);
  EXPECT_EQ(reference(make_call(Op::norm, {0, 0, 0, 0})).status, Status::ok);
}

// Every op: a NaN or an Inf in any input component -> status nan, NaN result.
TEST(RefExact, NanOrInfInputGivesNanForEveryOp) {
  for (const auto& sp : harness::op_table) {
    const int n = harness::input_width(sp);
    for (int bad = 0; bad < n; ++bad) {
      for (double v : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()}) {
        Call c;
        c.op = sp.op;
        for (int i = 0; i < n; ++i) c.in.push(i == bad ? v : 0.5);
        const RefResult r = reference(c);
        EXPECT_EQ(r.status, Status::nan) << sp.name << " input " << bad;
        EXPECT_EQ(r.hi.n, harness::width(sp.result)) << sp.name;
        EXPECT_TRUE(std::isnan(r.hi[0])) << sp.name;
      }
    }
  }
}

TEST(RefExact, ReferenceText) {
  const auto t = harness::reference_text(make_call(Op::norm, {1, 1, 0, 0}), 30);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0], "1.41421356237309504880168872421e+00");
  EXPECT_EQ(harness::reference_text(make_call(Op::inverse, {0, 0, 0, 0}))[0], "undefined");
}

}  // namespace
}  // namespace qc::reftest
