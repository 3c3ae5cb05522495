#include "test_common.hpp"

using namespace qct;

template <class T>
class Vectors : public ::testing::Test {};
TYPED_TEST_SUITE(Vectors, Types);

namespace {
VL unit(VL v) {
  const LD l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  return {v.x / l, v.y / l, v.z / l};
}
// rotate(q, a/|a|) in long double with the exact rotation of q/|q|.
template <class T>
VL rot_l(const qc::Quat<T>& q, VL v) {
  return mv(quat_matrix(ld(q)), v);
}
template <class T>
void expect_maps(const qc::Quat<T>& q, const qc::Vec3<T>& a, const qc::Vec3<T>& b, LD tol_ulps) {
  const VL r = rot_l(q, unit(ld(a))), e = unit(ld(b));
  const LD eps = LD(std::numeric_limits<T>::epsilon());
  EXPECT_NEAR(double(r.x), double(e.x), double(tol_ulps * eps));
  EXPECT_NEAR(double(r.y), double(e.y), double(tol_ulps * eps));
  EXPECT_NEAR(double(r.z), double(e.z), double(tol_ulps * eps));
  EXPECT_NEAR(double(LD(qc::norm(q))), 1.0, double(2 * eps));
}
}  // namespace

TYPED_TEST(Vectors, ParallelAntiparallelZero) {
  using T = TypeParam;
  EXPECT_EQ(qc::from_two_vectors(qc::Vec3<T>{1, 2, 3}, qc::Vec3<T>{2, 4, 6}), qc::Quat<T>::identity());
  EXPECT_EQ(qc::from_two_vectors(qc::Vec3<T>{0, 0, 0}, qc::Vec3<T>{2, 4, 6}), qc::Quat<T>::identity());
  EXPECT_EQ(qc::from_two_vectors(qc::Vec3<T>{1, 0, 0}, qc::Vec3<T>{0, 0, 0}), qc::Quat<T>::identity());
  // Antiparallel: 180 about normalize(a x e), e = axis of smallest |a_i| (lowest index on ties).
  auto q = qc::from_two_vectors(qc::Vec3<T>{1, 0, 0}, qc::Vec3<T>{-1, 0, 0});  // e = y: a x e_y = (0,0,1)
  EXPECT_EQ(q, (qc::Quat<T>{0, 0, 1, 0}));
  q = qc::from_two_vectors(qc::Vec3<T>{0, 0, 2}, qc::Vec3<T>{0, 0, -5});  // e = x: a x e_x = (0, 2, 0)
  EXPECT_EQ(q, (qc::Quat<T>{0, 1, 0, 0}));
  q = qc::from_two_vectors(qc::Vec3<T>{3, 1, 2}, qc::Vec3<T>{-3, -1, -2});
  EXPECT_EQ(q.w, T(0));
  expect_maps(q, qc::Vec3<T>{3, 1, 2}, qc::Vec3<T>{-3, -1, -2}, 4);
  // 90 degrees x -> y: exact half-way quaternion.
  q = qc::from_two_vectors(qc::Vec3<T>{1, 0, 0}, qc::Vec3<T>{0, 1, 0});
  EXPECT_LE(qerr(q, QL{0, 0, std::sqrt(0.5L), std::sqrt(0.5L)}), 1.0L);
}

TYPED_TEST(Vectors, RandomAndNearAntiparallel) {
  using T = TypeParam;
  Rng rng;
  for (LD d : {1.0L, 1e-3L, 1e-6L, 1e-9L}) {
    for (int n = 0; n < 400; ++n) {
      const auto a = rng.vec<T>(LD(rng.uni(0.5, 4)));
      // b = -a perturbed by ~d in a random direction (and rescaled).
      const VL p = rng.unit_l();
      const auto b = qc::Vec3<T>{T((-LD(a.x) + d * p.x) * 3), T((-LD(a.y) + d * p.y) * 3), T((-LD(a.z) + d * p.z) * 3)};
      const auto q = qc::from_two_vectors(a, b);
      expect_maps(q, a, b, 4);
      // Shortest arc: the axis is orthogonal to both a and b (w >= 0).
      const VL v{LD(q.x), LD(q.y), LD(q.z)}, ua = unit(ld(a)), ub = unit(ld(b));
      EXPECT_NEAR(double(v.x * ua.x + v.y * ua.y + v.z * ua.z), 0.0, double(4 * LD(std::numeric_limits<T>::epsilon())));
      EXPECT_NEAR(double(v.x * ub.x + v.y * ub.y + v.z * ub.z), 0.0, double(4 * LD(std::numeric_limits<T>::epsilon())));
      EXPECT_GE(q.w, T(0));
      // Near-parallel too.
      const auto c = qc::Vec3<T>{T(LD(a.x) + d * p.x), T(LD(a.y) + d * p.y), T(LD(a.z) + d * p.z)};
      expect_maps(qc::from_two_vectors(a, c), a, c, 4);
    }
  }
}

TYPED_TEST(Vectors, FloatAgainstWideReference) {
  using T = TypeParam;
  if constexpr (std::is_same_v<T, float>) {
    Rng rng;
    for (LD d : {1.0L, 1e-6L}) {
      for (int n = 0; n < 500; ++n) {
        const auto a = rng.vec<T>();
        const VL p = rng.unit_l();
        const qc::Vec3<T> b{T(-LD(a.x) + d * p.x), T(-LD(a.y) + d * p.y), T(-LD(a.z) + d * p.z)};
        // Float inputs: long double has room for the exact cross product and a
        // cancellation-free w = |a x b|^2 / (|a||b| - a.b).
        const VL A = ld(a), B = ld(b);
        const VL c{A.y * B.z - A.z * B.y, A.z * B.x - A.x * B.z, A.x * B.y - A.y * B.x};
        const LD ab = A.x * B.x + A.y * B.y + A.z * B.z;
        const LD nab = std::sqrt((A.x * A.x + A.y * A.y + A.z * A.z) * (B.x * B.x + B.y * B.y + B.z * B.z));
        const LD w = ab >= 0 ? nab + ab : (c.x * c.x + c.y * c.y + c.z * c.z) / (nab - ab);
        EXPECT_LE(qerr(qc::from_two_vectors(a, b), qnormalize({c.x, c.y, c.z, w})), 1.0L);
      }
    }
  }
}

TYPED_TEST(Vectors, LookRotation) {
  using T = TypeParam;
  Rng rng;
  const LD eps = LD(std::numeric_limits<T>::epsilon());
  for (LD d : {1.0L, 1e-4L, 1e-7L}) {
    for (int n = 0; n < 400; ++n) {
      const auto f = rng.vec<T>(2);
      const VL p = rng.unit_l();
      const qc::Vec3<T> u{T(LD(f.x) + d * p.x), T(LD(f.y) + d * p.y), T(LD(f.z) + d * p.z)};  // nearly parallel for small d
      const auto q = qc::look_rotation(f, u);
      const VL fz = rot_l(q, VL{0, 0, 1}), uy = rot_l(q, VL{0, 1, 0});
      const VL F = unit(ld(f)), U0 = ld(u);
      const LD k = U0.x * F.x + U0.y * F.y + U0.z * F.z;
      const VL U = unit(VL{U0.x - k * F.x, U0.y - k * F.y, U0.z - k * F.z});
      EXPECT_NEAR(double(fz.x), double(F.x), double(4 * eps));
      EXPECT_NEAR(double(fz.y), double(F.y), double(4 * eps));
      EXPECT_NEAR(double(fz.z), double(F.z), double(4 * eps));
      // For float inputs the orthogonal part of u is exact to long double; for
      // double inputs the long double reference itself cancels (error ~2^-64/d).
      // (Here only a loose check for double; float is checked to 4 eps.)
      const LD tol = 4 * eps + (std::is_same_v<T, float> ? 0.0L : 64 * std::ldexp(1.0L, -64) / d);
      EXPECT_NEAR(double(uy.x), double(U.x), double(tol)) << double(d);
      EXPECT_NEAR(double(uy.y), double(U.y), double(tol));
      EXPECT_NEAR(double(uy.z), double(U.z), double(tol));
      EXPECT_GE(q.w, T(0));
    }
  }
  // Identity and a known orientation.
  EXPECT_EQ(qc::look_rotation(qc::Vec3<T>{0, 0, 1}, qc::Vec3<T>{0, 1, 0}), qc::Quat<T>::identity());
  const auto q = qc::look_rotation(qc::Vec3<T>{1, 0, 0}, qc::Vec3<T>{0, 1, 0});  // yaw +90 about y
  EXPECT_LE(qerr_sf(q, QL{0, std::sqrt(0.5L), 0, std::sqrt(0.5L)}), 1.0L);
  // Degenerate cases.
  EXPECT_EQ(qc::look_rotation(qc::Vec3<T>{0, 0, 0}, qc::Vec3<T>{0, 1, 0}), qc::Quat<T>::identity());
  EXPECT_EQ(qc::look_rotation(qc::Vec3<T>{1, 2, 3}, qc::Vec3<T>{0, 0, 0}),
            qc::from_two_vectors(qc::Vec3<T>{0, 0, 1}, qc::Vec3<T>{1, 2, 3}));
  EXPECT_EQ(qc::look_rotation(qc::Vec3<T>{1, 2, 3}, qc::Vec3<T>{-2, -4, -6}),
            qc::from_two_vectors(qc::Vec3<T>{0, 0, 1}, qc::Vec3<T>{1, 2, 3}));
}

TYPED_TEST(Vectors, HugeAndTinyInputs) {
  using T = TypeParam;
  const T big = std::numeric_limits<T>::max() / 4, tiny = std::numeric_limits<T>::denorm_min() * 64;
  const auto q = qc::from_two_vectors(qc::Vec3<T>{big, 0, 0}, qc::Vec3<T>{0, tiny, 0});
  EXPECT_LE(qerr(q, QL{0, 0, std::sqrt(0.5L), std::sqrt(0.5L)}), 1.0L);
  const auto r = qc::from_two_vectors(qc::Vec3<T>{big, big, 0}, qc::Vec3<T>{-big, -big, big / 1024});
  EXPECT_FALSE(std::isnan(r.x));
  expect_maps(r, qc::Vec3<T>{big / 8, big / 8, 0}, qc::Vec3<T>{-big / 8, -big / 8, big / 8192}, 4);
}

// Nearly antiparallel with subnormal components (fuzz finding vectors/crash-c56f2d06):
// the cross product a x b = (0, a.z b.x, -a.y b.x) has subnormal components that
// must not be rounded to T's subnormal grid (was 1.07e9 ulp for double).
TYPED_TEST(Vectors, SubnormalCrossProduct) {
  using T = TypeParam;
  const T dmin = std::numeric_limits<T>::denorm_min();
  const qc::Vec3<T> a{T(1), dmin, dmin * T(0x3ff0)};
  const T bx = -T(1.00390625) - T(1024) * std::numeric_limits<T>::epsilon();
  const qc::Vec3<T> b{bx, T(0), T(0)};
  const LD cy = LD(a.z) * LD(bx), cz = -LD(a.y) * LD(bx);  // exact in long double
  const LD n = std::sqrt(cy * cy + cz * cz);
  EXPECT_LE(qerr(qc::from_two_vectors(a, b), QL{0, cy / n, cz / n, 0}), 1.0L);
  // Same with a tiny a against b near -z with subnormal x, y (vectors/crash-bd8d4726).
  const qc::Vec3<T> a2{T(0), T(0), std::ldexp(T(1.5), std::numeric_limits<T>::min_exponent + 10)};
  const qc::Vec3<T> b2{dmin * T(0x100), -dmin * T(0x5ff), T(-1)};
  // a2 x b2 = (-a2.z b2.y, a2.z b2.x, 0); w ~ |c|^2 / (2|a2||b2|) is negligible.
  const LD c2x = -LD(a2.z) * LD(b2.y), c2y = LD(a2.z) * LD(b2.x);
  const LD n2 = std::sqrt(c2x * c2x + c2y * c2y);
  EXPECT_LE(qerr(qc::from_two_vectors(a2, b2), QL{c2x / n2, c2y / n2, 0, 0}), 1.0L);
}
