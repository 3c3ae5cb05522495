// Conventions agree with Eigen and GLM; converters are lossless.
#include "qc/interop/eigen.hpp"
#include "qc/interop/glm.hpp"
#include "test_common.hpp"

using namespace qct;

template <class T>
class Interop : public ::testing::Test {};
TYPED_TEST_SUITE(Interop, Types);

TYPED_TEST(Interop, LosslessRoundTrips) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 100; ++n) {
    const auto q = rng.quat<T>();
    const auto v = rng.vec<T>(5);
    const auto m = qc::to_matrix(q);
    EXPECT_EQ(qc::from_eigen(qc::to_eigen(q)), q);
    EXPECT_EQ(qc::from_eigen(qc::to_eigen(m)), m);
    EXPECT_EQ(qc::from_eigen(qc::to_eigen(v)), v);
    EXPECT_EQ(qc::from_glm(qc::to_glm(q)), q);
    EXPECT_EQ(qc::from_glm(qc::to_glm(m)), m);
    EXPECT_EQ(qc::from_glm(qc::to_glm(v)), v);
    // Field mapping.
    const auto eq = qc::to_eigen(q);
    EXPECT_EQ(eq.w(), q.w);
    EXPECT_EQ(eq.coeffs()(0), q.x);
    EXPECT_EQ(eq.coeffs()(3), q.w);
    const auto gq = qc::to_glm(q);
    EXPECT_EQ(gq.w, q.w);
    EXPECT_EQ(gq.x, q.x);
    const auto gm = qc::to_glm(m);
    EXPECT_EQ(gm[1][0], m(0, 1));  // glm m[col][row]
    EXPECT_EQ(qc::to_eigen(m)(0, 1), m(0, 1));
  }
}

TYPED_TEST(Interop, SameRotationEverywhere) {
  using T = TypeParam;
  Rng rng;
  const T tol = 8 * std::numeric_limits<T>::epsilon();
  for (int n = 0; n < 500; ++n) {
    const auto q = rng.quat<T>();
    const auto v = rng.vec<T>();
    const auto r = qc::rotate(q, v);
    const Eigen::Matrix<T, 3, 1> er = qc::to_eigen(q) * qc::to_eigen(v);
    const glm::vec<3, T> gr = qc::to_glm(q) * qc::to_glm(v);
    for (int i = 0; i < 3; ++i) {
      const T ri = i == 0 ? r.x : i == 1 ? r.y : r.z;
      EXPECT_NEAR(ri, er(i), tol);
      EXPECT_NEAR(ri, gr[i], tol);
    }
    const auto m = qc::to_matrix(q);
    const Eigen::Matrix<T, 3, 3> em = qc::to_eigen(q).toRotationMatrix();
    const glm::mat<3, 3, T> gm = glm::mat3_cast(qc::to_glm(q));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(m(i, j), em(i, j), tol);
        EXPECT_NEAR(m(i, j), gm[j][i], tol);  // column-major
      }
    // Composition order: qc::mul(p, q) == Eigen p * q == GLM p * q.
    const auto p = rng.quat<T>();
    const auto pq = qc::mul(p, q);
    const auto epq = qc::from_eigen(Eigen::Quaternion<T>(qc::to_eigen(p) * qc::to_eigen(q)));
    const auto gpq = qc::from_glm(qc::to_glm(p) * qc::to_glm(q));
    EXPECT_LE(qerr(epq, ld(pq)), 4.0L);
    EXPECT_LE(qerr(gpq, ld(pq)), 4.0L);
    // from_matrix agrees with Eigen's matrix -> quaternion (up to sign).
    const auto fm = qc::from_matrix(m);
    const auto ef = qc::from_eigen(Eigen::Quaternion<T>(qc::to_eigen(m)));
    EXPECT_LE(qerr_sf(ef, ld(fm)), 8.0L);
    // Axis-angle: same quaternion as Eigen::AngleAxis and glm::angleAxis.
    const auto ax = rng.vec<T>();
    const T ang = T(rng.uni(-3, 3));
    const auto qa = qc::from_axis_angle(ax, ang);
    const auto ea = qc::from_eigen(Eigen::Quaternion<T>(Eigen::AngleAxis<T>(ang, qc::to_eigen(ax))));
    const auto ga = qc::from_glm(glm::angleAxis(ang, qc::to_glm(ax)));
    EXPECT_LE(qerr(ea, ld(qa)), 4.0L);
    EXPECT_LE(qerr(ga, ld(qa)), 4.0L);
  }
}
