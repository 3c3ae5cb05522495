#include "test_common.hpp"

using namespace qct;

template <class T>
class AxisAngleT : public ::testing::Test {};
TYPED_TEST_SUITE(AxisAngleT, Types);

TYPED_TEST(AxisAngleT, FromAxisAngleKnown) {
  using T = TypeParam;
  const T ang = T(pi_l());
  const auto q = qc::from_axis_angle(qc::Vec3<T>{1, 0, 0}, ang);
  EXPECT_EQ(q.x, T(1));
  EXPECT_EQ(q.y, T(0));
  // cos(T(pi)/2) is a tiny nonzero number; normwise it is within half an ulp.
  EXPECT_LE(qerr(q, QL{1, 0, 0, std::cos(LD(ang) / 2)}), 0.5L);
  EXPECT_NE(q.w, T(0));
  EXPECT_EQ(qc::from_axis_angle(qc::Vec3<T>{0, 1, 0}, T(0)), qc::Quat<T>::identity());
  // Axis as given: a non-unit axis gives a non-unit quaternion.
  const auto s = qc::from_axis_angle(qc::Vec3<T>{0, 0, 2}, T(pi_l()));
  EXPECT_EQ(s.z, T(2));
  Rng rng;
  for (int n = 0; n < 1000; ++n) {
    const auto a = rng.vec<T>();
    const T t = T(rng.uni(-7, 7));
    const LD sh = std::sin(LD(t) / 2);
    EXPECT_LE(qerr(qc::from_axis_angle(a, t), QL{LD(a.x) * sh, LD(a.y) * sh, LD(a.z) * sh, std::cos(LD(t) / 2)}), 1.0L);
  }
}

TYPED_TEST(AxisAngleT, ToAxisAngle) {
  using T = TypeParam;
  auto aa = qc::to_axis_angle(qc::Quat<T>::identity());
  EXPECT_EQ(aa.axis, (qc::Vec3<T>{1, 0, 0}));
  EXPECT_EQ(aa.angle, T(0));
  aa = qc::to_axis_angle(qc::Quat<T>{0, 0, 0, -1});
  EXPECT_EQ(aa.axis, (qc::Vec3<T>{1, 0, 0}));
  EXPECT_EQ(aa.angle, T(0));
  aa = qc::to_axis_angle(qc::Quat<T>{});
  EXPECT_EQ(aa.axis, (qc::Vec3<T>{1, 0, 0}));
  EXPECT_EQ(aa.angle, T(0));
  // Half turn about y, and its negative: same axis, angle pi.
  aa = qc::to_axis_angle(qc::Quat<T>{0, -1, 0, 0});
  EXPECT_EQ(aa.axis, (qc::Vec3<T>{0, -1, 0}));
  EXPECT_EQ(aa.angle, T(pi_l()));
  // w < 0 -> -q: angle in [0, pi].
  aa = qc::to_axis_angle(qc::Quat<T>{0, 0, T(0.6), T(-0.8)});
  EXPECT_EQ(aa.axis, (qc::Vec3<T>{0, 0, -1}));
  EXPECT_LE(std::abs(LD(aa.angle) - 2 * std::atan2(0.6L, 0.8L)), LD(std::numeric_limits<T>::epsilon()));
  // Tiny angle: accurate (2 acos(w) would give 0).
  const T tiny = T(1e-20L);
  aa = qc::to_axis_angle(qc::Quat<T>{0, tiny, 0, 1});
  EXPECT_LE(std::abs(LD(aa.angle) - 2 * LD(tiny)) / (2 * LD(tiny)), LD(std::numeric_limits<T>::epsilon()));
  // Non-unit: scale invariant.
  const auto a1 = qc::to_axis_angle(qc::Quat<T>{1, 2, 3, 4});
  const auto a2 = qc::to_axis_angle(qc::Quat<T>{2, 4, 6, 8});
  EXPECT_EQ(a1.angle, a2.angle);
  EXPECT_EQ(a1.axis, a2.axis);
}

TYPED_TEST(AxisAngleT, RoundTripIncludingNearPi) {
  using T = TypeParam;
  Rng rng;
  for (LD d : {1.0L, 1e-3L, 1e-7L}) {
    for (int n = 0; n < 500; ++n) {
      const VL a = rng.unit_l();
      const LD ang = pi_l() - d * rng.uni(0, 1);
      const LD s = std::sin(ang / 2);
      const qc::Quat<T> q{T(a.x * s), T(a.y * s), T(a.z * s), T(std::cos(ang / 2))};
      const auto aa = qc::to_axis_angle(q);
      // Exact answer for the rounded q.
      const QL e = ld(q);
      const LD nv = std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
      EXPECT_LE(verr(aa.axis, VL{e.x / nv, e.y / nv, e.z / nv}), 1.0L);
      const LD ea = 2 * std::atan2(nv, e.w);
      EXPECT_LE(std::abs(LD(aa.angle) - ea) / ulp_of<T>(ea), 1.0L);
      EXPECT_LE(qerr_sf(qc::from_axis_angle(aa.axis, aa.angle), qnormalize(e)), 3.0L);
    }
  }
}
