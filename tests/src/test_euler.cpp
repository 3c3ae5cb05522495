#include <glm/ext/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include <cfenv>
#include <cstdio>
#include <cstring>
#include <functional>

#include "test_common.hpp"

using namespace qct;

template <class T>
class Euler : public ::testing::Test {};
TYPED_TEST_SUITE(Euler, Types);

namespace {
// Axis matrices written independently of the library.
ML Rx(LD a) { return {{{1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)}}}; }
ML Ry(LD a) { return {{{std::cos(a), 0, std::sin(a)}, {0, 1, 0}, {-std::sin(a), 0, std::cos(a)}}}; }
ML Rz(LD a) { return {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}}; }
ML Raxis(qc::Axis ax, LD a) { return ax == qc::Axis::X ? Rx(a) : ax == qc::Axis::Y ? Ry(a) : Rz(a); }

template <class T>
ML expected_matrix(const qc::Vec3<T>& ang, qc::EulerOrder o) {
  const ML m0 = Raxis(o.a0, LD(ang.x)), m1 = Raxis(o.a1, LD(ang.y)), m2 = Raxis(o.a2, LD(ang.z));
  return o.frame == qc::Frame::intrinsic ? mmul(mmul(m0, m1), m2) : mmul(mmul(m2, m1), m0);
}

// Quaternion of angles, in long double, via the exact matrices (independent of
// the library's from_euler): used to measure how well angles reproduce q.
QL quat_of_matrix_l(const ML& m) {
  // Shepperd, in long double (the test's own copy).
  const LD tr = m[0][0] + m[1][1] + m[2][2];
  QL q;
  if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
    const LD s = 2 * std::sqrt(1 + tr);
    q = {(m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, s / 4};
  } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
    const LD s = 2 * std::sqrt(1 + 2 * m[0][0] - tr);
    q = {s / 4, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s};
  } else if (m[1][1] >= m[2][2]) {
    const LD s = 2 * std::sqrt(1 + 2 * m[1][1] - tr);
    q = {(m[0][1] + m[1][0]) / s, s / 4, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s};
  } else {
    const LD s = 2 * std::sqrt(1 + 2 * m[2][2] - tr);
    q = {(m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, s / 4, (m[1][0] - m[0][1]) / s};
  }
  return qnormalize(q);
}

// How far the rotation of the angles is from q/|q| (sign-free, max-norm, in
// long double), in ulps of T at 1.
template <class T>
LD reproduction_error(const qc::Vec3<T>& a, qc::EulerOrder o, const qc::Quat<T>& q) {
  const QL r = quat_of_matrix_l(expected_matrix(a, o)), n = qnormalize(ld(q));
  LD plus = 0, minus = 0;
  for (auto [ri, ni] : {std::pair{r.x, n.x}, {r.y, n.y}, {r.z, n.z}, {r.w, n.w}}) {
    plus = std::max(plus, std::abs(ri - ni));
    minus = std::max(minus, std::abs(ri + ni));
  }
  return std::min(plus, minus) / ulp_of<T>(1);
}

template <class T>
void check_angles(const qc::Vec3<T>& a, qc::EulerOrder o, const qc::Quat<T>& q, LD tol) {
  const LD p = LD(T(pi_l()));
  EXPECT_LE(std::abs(LD(a.x)), p);
  EXPECT_LE(std::abs(LD(a.z)), p);
  if (o.proper()) {
    EXPECT_GE(LD(a.y), 0.0L);
    EXPECT_LE(LD(a.y), p);
  } else {
    EXPECT_LE(std::abs(LD(a.y)), LD(T(pi_l() / 2)));
  }
  // The angles reproduce the rotation.
  EXPECT_LE(reproduction_error(a, o, q), tol) << qc::name_chars(o).data() << " " << a.x << " " << a.y << " " << a.z;
}
}  // namespace

TYPED_TEST(Euler, AllOrdersAgainstAxisMatrixProducts) {
  using T = TypeParam;
  const qc::Vec3<T> angs[] = {{T(0.3), T(-0.7), T(1.1)}, {T(-2.5), T(0.2), T(3.0)}, {T(1.5707963), T(1.0), T(-0.4)}};
  for (int i = 0; i < qc::euler_order_count; ++i) {
    const auto o = qc::euler_order(i);
    for (const auto& a : angs) {
      const ML e = expected_matrix(a, o);
      EXPECT_LE(merr(qc::euler_to_matrix(a, o), e), 2.0L) << qc::name_chars(o).data();
      EXPECT_LE(qerr_sf(qc::from_euler(a, o), quat_of_matrix_l(e)), 2.0L) << qc::name_chars(o).data();
    }
  }
}

TYPED_TEST(Euler, KnownSingleAxis) {
  using T = TypeParam;
  // Intrinsic XYZ (0.5, 0, 0) is Rx(0.5); extrinsic zyx (0, 0, 0.5) is Rx(0.5) too.
  const auto q1 = qc::from_euler(qc::Vec3<T>{T(0.5), 0, 0}, qc::euler_order(0));
  const auto q2 = qc::from_euler(qc::Vec3<T>{0, 0, T(0.5)}, qc::EulerOrder{qc::Axis::Z, qc::Axis::Y, qc::Axis::X, qc::Frame::extrinsic});
  EXPECT_LE(qerr(q1, QL{std::sin(LD(T(0.5)) / 2), 0, 0, std::cos(LD(T(0.5)) / 2)}), 1.0L);
  EXPECT_LE(qerr(q2, QL{std::sin(LD(T(0.5)) / 2), 0, 0, std::cos(LD(T(0.5)) / 2)}), 1.0L);
}

TYPED_TEST(Euler, SeedForwardUpRightExample) {
  using T = TypeParam;
  // The seed: rotMat = I * Rz(ez) * Ry(ey) * Rx(ex), i.e. extrinsic "xyz"(ex, ey, ez)
  // == intrinsic "ZYX"(ez, ey, ex); fwd = rotMat * (0,0,1,0) etc.
  const T ex = T(0.4), ey = T(-1.1), ez = T(2.3);
  glm::mat<4, 4, T> rot(T(1));
  rot = glm::rotate(rot, ez, glm::vec<3, T>(0, 0, 1));
  rot = glm::rotate(rot, ey, glm::vec<3, T>(0, 1, 0));
  rot = glm::rotate(rot, ex, glm::vec<3, T>(1, 0, 0));
  const glm::vec<3, T> gf(rot * glm::vec<4, T>(0, 0, 1, 0)), gu(rot * glm::vec<4, T>(0, 1, 0, 0)),
      gr(rot * glm::vec<4, T>(1, 0, 0, 0));
  const qc::EulerOrder xyz{qc::Axis::X, qc::Axis::Y, qc::Axis::Z, qc::Frame::extrinsic};
  const qc::EulerOrder ZYX{qc::Axis::Z, qc::Axis::Y, qc::Axis::X, qc::Frame::intrinsic};
  const auto q = qc::from_euler(qc::Vec3<T>{ex, ey, ez}, xyz);
  const auto q2 = qc::from_euler(qc::Vec3<T>{ez, ey, ex}, ZYX);
  EXPECT_LE(qerr_sf(q, ld(q2)), 1.0L);
  const T tol = 16 * std::numeric_limits<T>::epsilon();
  const auto f = qc::forward(q), u = qc::up(q), r = qc::right(q);
  EXPECT_NEAR(f.x, gf.x, tol);
  EXPECT_NEAR(f.y, gf.y, tol);
  EXPECT_NEAR(f.z, gf.z, tol);
  EXPECT_NEAR(u.x, gu.x, tol);
  EXPECT_NEAR(u.y, gu.y, tol);
  EXPECT_NEAR(u.z, gu.z, tol);
  EXPECT_NEAR(r.x, gr.x, tol);
  EXPECT_NEAR(r.y, gr.y, tol);
  EXPECT_NEAR(r.z, gr.z, tol);
  // The matrix chain equals euler_to_matrix, whose columns are right, up, forward.
  const auto M = qc::euler_to_matrix(qc::Vec3<T>{ex, ey, ez}, xyz);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(M(i, j), rot[j][i], tol);
  // GLM's quat(vec3 euler) is the same extrinsic xyz convention.
  const glm::qua<T> gq(glm::vec<3, T>(ex, ey, ez));
  const glm::vec<3, T> gf2 = gq * glm::vec<3, T>(0, 0, 1);  // = glm::rotate(q, v) of gtx
  EXPECT_NEAR(f.x, gf2.x, tol);
  EXPECT_NEAR(f.y, gf2.y, tol);
  EXPECT_NEAR(f.z, gf2.z, tol);
}

// The angles are rounded to reproduce the rotation, not each on its own:
// correctly rounded angles can miss q/|q| by up to 3/4 of the unit
// max(ulp(1), ulp(largest angle)) (each angle's error moves q by up to half
// of it, in the same component); qc's choice among the neighbours keeps it
// below 0.4 (the gate's deep runs: <= 0.35).
template <class T>
LD euler_unit_error(const qc::Vec3<T>& a, qc::EulerOrder o, const qc::Quat<T>& q) {
  const LD largest = std::max({std::abs(LD(a.x)), std::abs(LD(a.y)), std::abs(LD(a.z))});
  return reproduction_error(a, o, q) * ulp_of<T>(1) / std::max(ulp_of<T>(1), ulp_of<T>(largest));
}

TYPED_TEST(Euler, AnglesRoundedToReproduceTheRotation) {
  using T = TypeParam;
  Rng rng;
  LD worst = 0;
  for (int n = 0; n < 40000; ++n) {
    const auto o = qc::euler_order(n % qc::euler_order_count);
    const auto q = rng.quat<T>();
    worst = std::max(worst, euler_unit_error(qc::to_euler(q, o), o, q));
  }
  EXPECT_LE(worst, 0.4L);
  // The gate's input whose correctly rounded angles (the double op's angles
  // rounded to float) miss by 0.5074 units; qc's rounding does not.
  const qc::Quat<float> g{0x1.66b0d6p-1f, 0x1.aca49cp-5f, -0x1.63bf74p-7f, -0x1.6c2dacp-1f};
  const qc::EulerOrder ZXY{qc::Axis::Z, qc::Axis::X, qc::Axis::Y, qc::Frame::intrinsic};
  const auto d = qc::to_euler(qc::Quat<double>{g.x, g.y, g.z, g.w}, ZXY);
  const qc::Vec3<float> cr{float(d.x), float(d.y), float(d.z)};
  EXPECT_GT(euler_unit_error(cr, ZXY, g), 0.5L) << "negative control";
  EXPECT_LE(euler_unit_error(qc::to_euler(g, ZXY), ZXY, g), 0.4L);
}

// The joint rounding stays in range: double(pi) is below pi, and the
// neighbour above it must not be offered (review found -0x1.921fb54442d19p+1
// for this input before the fix).
TEST(EulerRange, JointRoundingNeverLeavesPi) {
  const qc::EulerOrder XYZ{qc::Axis::X, qc::Axis::Y, qc::Axis::Z, qc::Frame::intrinsic};
  const qc::Quat<double> q{-0x1.b5c0b16e4e548p-3, -0x1.785e499fd5e33p-1, -0x1.133ee8d415a5ep-2, -0x1.2b4a1400445d6p-1};
  const auto a = qc::to_euler(q, XYZ);
  EXPECT_LE(std::abs(a.x), M_PI);
  EXPECT_LE(std::abs(a.z), M_PI);
  // Angles next to +-pi in every order.
  Rng rng;
  int out = 0;
  for (int n = 0; n < 48000; ++n) {
    const auto o = qc::euler_order(n % qc::euler_order_count);
    const double e = rng.uni(-1e-15L, 1e-15L);
    const qc::Vec3<double> in{n % 2 ? M_PI - std::abs(e) : -M_PI + std::abs(e), double(rng.uni(-1, 1)), M_PI - std::abs(e)};
    const auto r = qc::to_euler(qc::from_euler(in, o), o);
    out += !(std::abs(r.x) <= M_PI && std::abs(r.z) <= M_PI &&
             (o.proper() ? r.y >= 0 && r.y <= M_PI : std::abs(r.y) <= M_PI / 2));
  }
  EXPECT_EQ(out, 0);
}

TYPED_TEST(Euler, RoundTripAllOrders) {
  using T = TypeParam;
  Rng rng;
  for (int i = 0; i < qc::euler_order_count; ++i) {
    const auto o = qc::euler_order(i);
    for (int n = 0; n < 400; ++n) {
      const auto q = rng.quat<T>();
      const auto a = qc::to_euler(q, o);
      check_angles(a, o, q, 3.0L);
      EXPECT_LE(qerr_sf(qc::from_euler(a, o), ld(q)), 3.0L) << qc::name_chars(o).data();
    }
  }
}

// Exactly at gimbal lock: q = q0(theta) q1(mid) (intrinsic; q1 q0 extrinsic)
// with mid at its singular value. The factor q1(mid), scaled by 1/cos(mid/2)
// or 1/sin(mid/2), has components in {0, +-1} (1 +- e_a1 for -+pi/2, e_a1 for
// pi, 1 for 0), so qc::mul, whose rounding is correct, forms q exactly from
// the T values of q0: the quaternion is locked in exact arithmetic, and
// to_euler must answer the locked form (third angle 0, middle angle exact).
TYPED_TEST(Euler, GimbalLockExact) {
  using T = TypeParam;
  for (int i = 0; i < qc::euler_order_count; ++i) {
    const auto o = qc::euler_order(i);
    const LD mids[2] = {o.proper() ? 0.0L : -pi_l() / 2, o.proper() ? pi_l() : pi_l() / 2};
    for (int m = 0; m < 2; ++m) {
      for (LD theta : {0.3L, -2.0L, 3.0L, 1e-30L}) {
        qc::Quat<T> q0{0, 0, 0, T(std::cos(theta / 2))}, q1{0, 0, 0, 0};
        (o.a0 == qc::Axis::X ? q0.x : o.a0 == qc::Axis::Y ? q0.y : q0.z) = T(std::sin(theta / 2));
        T& q1_axis = o.a1 == qc::Axis::X ? q1.x : o.a1 == qc::Axis::Y ? q1.y : q1.z;
        if (o.proper()) {
          (m == 0 ? q1.w : q1_axis) = 1;
        } else {
          q1.w = 1;
          q1_axis = m == 0 ? -1 : 1;
        }
        const auto q = o.frame == qc::Frame::intrinsic ? qc::mul(q0, q1) : qc::mul(q1, q0);
        const auto a = qc::to_euler(q, o);
        EXPECT_EQ(a.z, T(0)) << qc::name_chars(o).data() << " mid " << double(mids[m]);
        EXPECT_EQ(a.y, T(mids[m])) << qc::name_chars(o).data();
        check_angles(a, o, q, 1.0L);
      }
    }
  }
}

// The middle angle rounded to T (what a user types for "90 degrees") is not
// exactly at the lock: the split form answers, and reproduces the rotation.
TYPED_TEST(Euler, RoundedGimbalAngles) {
  using T = TypeParam;
  for (int i = 0; i < qc::euler_order_count; ++i) {
    const auto o = qc::euler_order(i);
    const LD mids[2] = {o.proper() ? 0.0L : -pi_l() / 2, o.proper() ? pi_l() : pi_l() / 2};
    for (LD mid : mids) {
      for (LD a0 : {0.3L, -2.0L, 3.0L}) {
        for (LD a2 : {0.0L, 0.5L, -1.25L}) {
          const qc::Vec3<T> in{T(a0), T(mid), T(a2)};
          const auto q = qc::from_euler(in, o);
          check_angles(qc::to_euler(q, o), o, q, 1.0L);
        }
      }
    }
  }
}

TYPED_TEST(Euler, NearGimbalLock) {
  using T = TypeParam;
  for (int i = 0; i < qc::euler_order_count; ++i) {
    const auto o = qc::euler_order(i);
    for (LD d : {1e-2L, 1e-4L, 1e-6L, 1e-9L, 1e-12L}) {
      const LD mids[2] = {o.proper() ? d : -pi_l() / 2 + d, o.proper() ? pi_l() - d : pi_l() / 2 - d};
      for (LD mid : mids) {
        const qc::Vec3<T> in{T(0.7L), T(mid), T(-1.9L)};
        const auto q = qc::from_euler(in, o);
        const auto a = qc::to_euler(q, o);
        check_angles(a, o, q, 3.0L);
      }
    }
  }
}

TYPED_TEST(Euler, ZeroAndBadInput) {
  using T = TypeParam;
  for (int i = 0; i < qc::euler_order_count; ++i) {
    const auto o = qc::euler_order(i);
    EXPECT_EQ(qc::to_euler(qc::Quat<T>{}, o), (qc::Vec3<T>{0, 0, 0}));
    EXPECT_EQ(qc::to_euler(qc::Quat<T>::identity(), o), (qc::Vec3<T>{0, 0, 0}));
    const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
    EXPECT_TRUE(all_nan(qc::to_euler(qc::Quat<T>{0, nan, 0, 1}, o)));
    EXPECT_TRUE(all_nan(qc::to_euler(qc::Quat<T>{0, 0, inf, 1}, o)));
    EXPECT_TRUE(all_nan(qc::from_euler(qc::Vec3<T>{inf, 0, 0}, o)));
    EXPECT_TRUE(all_nan(qc::euler_to_matrix(qc::Vec3<T>{0, 0, nan}, o)));
  }
}

// Orders outside their enums (any byte is a legal Axis or Frame value) are
// bad input for all three ops: all NaN, where the scalar paths would index
// their tables out of bounds (Axis(200)). A degenerate sequence (a repeated
// adjacent axis) composes as written in from_euler and euler_to_matrix,
// and has no angles for to_euler: all NaN.
TYPED_TEST(Euler, OrdersOutsideTheirEnumsAndDegenerateSequences) {
  using T = TypeParam;
  using qc::Axis, qc::Frame;
  const qc::Vec3<T> a{T(0.3), T(-1.1), T(2.0)};
  const auto q = qc::from_euler(a, qc::euler_order(0));
  for (const qc::EulerOrder o : {qc::EulerOrder{Axis::X, Axis::Y, Axis(3), Frame::intrinsic},
                                 qc::EulerOrder{Axis(200), Axis::Y, Axis::Z, Frame::extrinsic},
                                 qc::EulerOrder{Axis::Z, Axis(255), Axis::X, Frame::intrinsic},
                                 qc::EulerOrder{Axis::X, Axis::Y, Axis::Z, Frame(2)},
                                 qc::EulerOrder{Axis::Z, Axis::X, Axis::Z, Frame(255)}}) {
    EXPECT_TRUE(all_nan(qc::from_euler(a, o)));
    const auto m = qc::euler_to_matrix(a, o);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(all_nan(qc::Vec3<T>{m(i, 0), m(i, 1), m(i, 2)})) << i;
    EXPECT_TRUE(all_nan(qc::to_euler(q, o)));
  }
  for (const qc::EulerOrder o : {qc::EulerOrder{Axis::X, Axis::X, Axis::Y, Frame::intrinsic},
                                 qc::EulerOrder{Axis::Y, Axis::Z, Axis::Z, Frame::extrinsic},
                                 qc::EulerOrder{Axis::Z, Axis::Z, Axis::Z, Frame::intrinsic}}) {
    EXPECT_TRUE(all_nan(qc::to_euler(q, o)));
    // XXY: Rx(a) Rx(b) Ry(c) = Rx(a + b) Ry(c), and so on.
    const qc::EulerOrder merged = o.a0 == o.a1 && o.a1 == o.a2
                                      ? qc::EulerOrder{o.a0, Axis((int(o.a0) + 1) % 3), o.a0, o.frame}
                                      : o.a0 == o.a1 ? qc::EulerOrder{o.a0, o.a2, Axis(3 - int(o.a0) - int(o.a2)), o.frame}
                                                     : qc::EulerOrder{o.a0, o.a1, Axis(3 - int(o.a0) - int(o.a1)), o.frame};
    const qc::Vec3<T> b = o.a0 == o.a1 && o.a1 == o.a2 ? qc::Vec3<T>{a.x + a.y + a.z, 0, 0}
                          : o.a0 == o.a1                ? qc::Vec3<T>{a.x + a.y, a.z, 0}
                                                        : qc::Vec3<T>{a.x, a.y + a.z, 0};
    const auto p = qc::from_euler(a, o), r = qc::from_euler(b, merged);
    EXPECT_LT(std::fabs(std::fabs(qc::dot(p, r)) - T(1)), T(64) * std::numeric_limits<T>::epsilon());
  }
}

// The AVX2+FMA kernels of qc<float> from_euler and euler_to_matrix
// (qc/simd_euler.hpp) round a double value within ~2^-48 of the exact one
// once, so each result is within 0.25 + 2^-25 ulp (normwise: half an ulp of
// a component below 1 is a quarter of the unit norm's) of the long double
// reference -- with the kernels and without them -- over all 54 axis
// sequences and frames (the 24 orders, and the degenerate ones such as XXY,
// which the kernels expand too, and XXX, which they decline) and angles in
// +-pi, near 0 and +-pi/2 and pi, large (up to 2^19, euler_to_matrix's
// reach; from_euler's is 2^20) and beyond (left to the scalar path), and the
// floats nearest to k pi/2 for k up to 2^19 / (pi/2). Returns the worst error of the kernel path
// over from_euler and euler_to_matrix; `edit` may alter the quaternion
// first (negative control). declined: angles from_euler's kernel left to the
// scalar path; matrix_declined: angles within euler_to_matrix's reach
// (finite, |angle| <= 2^19, an order with not all axes equal) its kernel
// declined, which must be none (it ignores sincos4_v's mask, and skips its
// second reduction step next to multiples of pi/2); matrix_first_step_only:
// taken by the matrix kernel with an angle within 2^-10 of a nonzero
// multiple of pi/2, where it relies on the first step's absolute bound.
namespace {
// The 54 axis sequences and frames, in the kernels' table order (a0, a1, a2,
// frame; qc/simd_euler.hpp's code_of).
qc::EulerOrder order_of_code(int code) {
  return {qc::Axis(code / 18), qc::Axis(code / 6 % 3), qc::Axis(code / 2 % 3),
          code % 2 == 0 ? qc::Frame::intrinsic : qc::Frame::extrinsic};
}
struct EulerKernelWorst {
  LD worst = 0, worst_off = 0;
  long declined = 0, declined_in_reach = 0, differ = 0, matrix_declined = 0, matrix_first_step_only = 0;
};
EulerKernelWorst euler_kernel_worst(const std::function<void(qc::Quat<float>&, qc::Mat3<float>&)>& edit = {}) {
  std::mt19937 g(37);
  std::uniform_real_distribution<float> turn(-3.1415926f, 3.1415926f), small(-1e-3f, 1e-3f), big(-3e6f, 3e6f);
  std::uniform_int_distribution<int> quarter(-333772, 333772);
  EulerKernelWorst w;
  for (int i = 0; i < 48000; ++i) {
    const qc::EulerOrder o = order_of_code(i % 54);
    auto pick = [&](int k) -> float {
      switch ((i / 54 + k) % 7) {
        case 0: return small(g);
        case 1: return 1.5707964f + small(g);
        case 2: return k == 1 ? 0.0f : 3.1415927f;
        case 3: return big(g);
        case 4: return float(quarter(g) * 1.57079632679489661923132169163975144L);
        default: return turn(g);
      }
    };
    const qc::Vec3<float> a{pick(0), pick(1), pick(2)};
    qc::Quat<float> q;
    qc::Mat3<float> m;
    const bool fe = qc::detail::from_euler_avx2(a, o, q), em = qc::detail::euler_to_matrix_avx2(a, o, m);
    const bool in_reach = !(o.a0 == o.a1 && o.a1 == o.a2) && std::fabs(a.x) <= 0x1p19f &&
                          std::fabs(a.y) <= 0x1p19f && std::fabs(a.z) <= 0x1p19f;
    auto next_to_quarter_turn = [](float t) {
      const LD pio2 = 1.57079632679489661923132169163975144L, n = std::nearbyint(LD(t) / pio2);
      return n != 0 && std::abs(LD(t) - n * pio2) < 0x1p-10L;
    };
    const bool fe_reach = !(o.a0 == o.a1 && o.a1 == o.a2) && std::fabs(a.x) <= 0x1p20f && std::fabs(a.y) <= 0x1p20f &&
                          std::fabs(a.z) <= 0x1p20f;
    w.declined += !fe, w.declined_in_reach += fe_reach && !fe, w.matrix_declined += in_reach && !em;
    w.matrix_first_step_only += em && (next_to_quarter_turn(a.x) || next_to_quarter_turn(a.y) || next_to_quarter_turn(a.z));
    qc::Quat<float> on = qc::from_euler(a, o);
    qc::Mat3<float> m_on = qc::euler_to_matrix(a, o);
    qc::detail::fma_kernels_switch() = false;
    const qc::Quat<float> off = qc::from_euler(a, o);
    const qc::Mat3<float> m_off = qc::euler_to_matrix(a, o);
    qc::detail::fma_kernels_switch() = true;
    if (edit) edit(on, m_on);
    const ML e = expected_matrix(a, o);
    const QL eq = quat_of_matrix_l(e);
    w.worst = std::max({w.worst, qerr_sf(on, eq), merr(m_on, e)});
    w.worst_off = std::max({w.worst_off, qerr_sf(off, eq), merr(m_off, e)});
    w.differ += std::memcmp(&on, &off, sizeof on) != 0 || !(m_on == m_off);
  }
  return w;
}
}  // namespace

TEST(EulerKernels, RoundOnceFromAValueWithin2ToThe48) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  const auto w = euler_kernel_worst();
  std::printf("kernels worst %.6Lf ulp, without them %.6Lf; %ld of 48000 differ in some bit; from_euler's kernel "
              "declined %ld, euler_to_matrix's %ld within its reach (%ld taken with an angle next to a quarter turn)\n",
              w.worst, w.worst_off, w.differ, w.declined, w.matrix_declined, w.matrix_first_step_only);
  EXPECT_LE(w.worst, 0.25L + 0x1p-25L);
  EXPECT_LE(w.worst_off, 0.25L + 0x1p-25L);
  // from_euler's kernel declines angles beyond 2^20 and the XXX orders,
  // nothing else (half angles next to nonzero multiples of pi/2 it reduces
  // again); euler_to_matrix's nothing within its reach.
  EXPECT_GT(w.declined, 1000);
  EXPECT_EQ(w.declined_in_reach, 0);
  EXPECT_EQ(w.matrix_declined, 0);
  EXPECT_GT(w.matrix_first_step_only, 1000);
}

// Zero angles (either sign) give the identity bit for bit, kernel or not:
// the kernel's exactly zero entries are +0 (two negated products of +0 sum
// to -0 in the proper-Euler orders, which its rows' + 0.0 turns into +0).
TEST(EulerKernels, ZeroAnglesGiveTheIdentityBitwise) {
  const qc::Mat3<float> id = qc::Mat3<float>::identity();
  for (int code = 0; code < 54; ++code) {
    const qc::EulerOrder o = order_of_code(code);
    for (const float z : {0.0f, -0.0f})
      for (const bool kernels : {true, false}) {
        qc::detail::fma_kernels_switch() = kernels;
        const qc::Mat3<float> m = qc::euler_to_matrix(qc::Vec3<float>{z, z, z}, o);
        qc::detail::fma_kernels_switch() = true;
        EXPECT_EQ(std::memcmp(&m, &id, sizeof m), 0) << code << " " << z << " kernels " << kernels;
      }
  }
}

// A quiet NaN angle raises no flag, with the kernels and without (the
// scalar paths' finiteness test x - x is quiet on a quiet NaN; the kernels
// test before sincos4_v, whose range compare would signal).
TEST(EulerKernels, QuietNaNRaisesNoFlag) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const bool kernels : {true, false})
    for (int slot = 0; slot < 3; ++slot) {
      qc::Vec3<float> a{0.3f, -1.1f, 2.0f};
      (slot == 0 ? a.x : slot == 1 ? a.y : a.z) = nan;
      qc::detail::fma_kernels_switch() = kernels;
      std::feclearexcept(FE_ALL_EXCEPT);
      const qc::Quat<float> q = qc::from_euler(a, qc::euler_order(0));
      const qc::Mat3<float> m = qc::euler_to_matrix(a, qc::euler_order(5));
      const int flags = std::fetestexcept(FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO);
      qc::detail::fma_kernels_switch() = true;
      EXPECT_EQ(flags, 0) << "slot " << slot << " kernels " << kernels;
      EXPECT_TRUE(std::isnan(q.x) && std::isnan(q.w) && std::isnan(m(0, 0)) && std::isnan(m(2, 2)));
    }
}

// The kernels decline orders holding values outside their enums (legal for
// the uint8_t enums): their table index would run past the table or alias
// another order. (The public ops return all NaN for those first:
// OrdersOutsideTheirEnumsAndDegenerateSequences.)
TEST(EulerKernels, OutOfRangeOrdersTakeTheScalarPath) {
  const qc::Vec3<float> a{0.3f, -1.1f, 2.0f};
  for (const qc::EulerOrder o : {qc::EulerOrder{qc::Axis::X, qc::Axis::Y, qc::Axis(3), qc::Frame::intrinsic},
                                 qc::EulerOrder{qc::Axis::Z, qc::Axis::Z, qc::Axis(4), qc::Frame::extrinsic},
                                 qc::EulerOrder{qc::Axis::X, qc::Axis::Y, qc::Axis::Z, qc::Frame(2)}}) {
    qc::Quat<float> q;
    qc::Mat3<float> m;
    EXPECT_FALSE(qc::detail::from_euler_avx2(a, o, q));
    EXPECT_FALSE(qc::detail::euler_to_matrix_avx2(a, o, m));
  }
}

TEST(EulerKernels, NegativeControl) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  // One result in 1000: the largest component of the quaternion, or of the
  // matrix's first column, 2 ulps off (each alone must be caught).
  for (const bool matrix : {false, true}) {
    int n = 0;
    const auto w = euler_kernel_worst([&n, matrix](qc::Quat<float>& q, qc::Mat3<float>& m) {
      if (++n % 1000 != 0) return;
      float* c[4] = {&q.x, &q.y, &q.z, &q.w};
      if (matrix) c[0] = &m(0, 0), c[1] = &m(1, 0), c[2] = &m(2, 0), c[3] = &m(0, 0);
      int k = 0;
      for (int i = 1; i < 4; ++i)
        if (std::fabs(*c[i]) > std::fabs(*c[k])) k = i;
      *c[k] = std::nextafter(std::nextafter(*c[k], 2.0f), 2.0f);
    });
    EXPECT_GT(w.worst, 0.25L + 0x1p-25L) << (matrix ? "matrix" : "quaternion");
  }
}
