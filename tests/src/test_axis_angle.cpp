#include "test_common.hpp"

#include <cfenv>
#include <cstdio>
#include <cstring>
#include <functional>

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

// The AVX2+FMA kernel of qc<float> from_axis_angle (qc/simd_axis_angle.hpp)
// against the scalar path's formula -- sincos_x of angle/2 (which takes the
// same four-lane sincos where it applies, libm elsewhere), the axis times the
// sine in double, each rounded to float -- bit for bit, over unit, scaled
// (to 1e30, and near FLT_MAX), tiny axes, angles in +-7, +-0, next to
// multiples of 2 pi (half angles next to multiples of pi/2, which sincos4_v
// reduces a second time), beyond its reach up to FLT_MAX, and NaN/Inf in each input (all
// NaN). And input by input, the kernel must take exactly the inputs that
// are finite and whose half angle sincos4 covers (where sincos_x would not
// call libm). `edit` may alter the op's result first (negative control).
namespace {
struct AxisAngleKernelCount {
  long taken = 0, declined = 0, differ = 0, wrong_decision = 0;
};
AxisAngleKernelCount axis_angle_kernel_count(const std::function<void(qc::Quat<float>&)>& edit = {}) {
  std::mt19937 g(41);
  std::uniform_real_distribution<float> u(-1, 1), turn(-7, 7), tiny(-1e-30f, 1e-30f), big(-3e6f, 3e6f),
      huge(-3e38f, 3e38f);
  std::uniform_int_distribution<int> k(-200, 200);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const bool kernel = qc::detail::use_fma_kernels();
  AxisAngleKernelCount c;
  for (int i = 0; i < 60000; ++i) {
    qc::Vec3<float> a{u(g), u(g), u(g)};
    if (i % 5 == 1) a = {a.x * 1e30f, a.y * 1e-30f, a.z};
    if (i % 5 == 2) a = {tiny(g), tiny(g), tiny(g)};
    if (i % 5 == 3 && i % 3 == 0) a = {huge(g), huge(g), huge(g)};
    float t = turn(g);
    switch (i % 7) {
      case 1: t = float(k(g) * 6.283185307179586476925286766559L) * (1 + u(g) * 1e-6f); break;
      case 2: t = i % 2 ? big(g) : huge(g); break;
      case 3: t = i % 2 ? 0.0f : -0.0f; break;
      default: break;
    }
    if (i % 101 == 0) (i % 3 == 0 ? a.y : i % 3 == 1 ? t : a.z) = i % 2 ? nan : -inf;
    const bool finite = std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z) && std::isfinite(t);
    if (kernel) {
      qc::Quat<float> q;
      const bool took = qc::detail::from_axis_angle_avx2(a, t, q);
      ++(took ? c.taken : c.declined);
#if defined(__GNUC__) && defined(__x86_64__)
      double s4[4], c4[4];
      const double h = double(t) / 2;
      c.wrong_decision += took != (finite && (qc::detail::trig::sincos4(h, h, h, h, s4, c4) & 1));
#endif
    }
    qc::Quat<float> on = qc::from_axis_angle(a, t);
    if (edit) edit(on);
    if (!finite) {
      c.differ += !(std::isnan(on.x) && std::isnan(on.y) && std::isnan(on.z) && std::isnan(on.w));
      continue;
    }
    double s, co;
    qc::detail::sincos_x(double(t) / 2, s, co);
    const qc::Quat<float> want{float(double(a.x) * s), float(double(a.y) * s), float(double(a.z) * s), float(co)};
    c.differ += std::memcmp(&on, &want, sizeof on) != 0;
  }
  return c;
}
}  // namespace

TEST(AxisAngleKernel, EqualsTheScalarPathBitwise) {
  const auto c = axis_angle_kernel_count();
  std::printf("from_axis_angle kernel took %ld, declined %ld of 60000 (%ld wrongly); %ld differ\n", c.taken,
              c.declined, c.wrong_decision, c.differ);
  EXPECT_EQ(c.differ, 0);
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only the scalar path ran";
  EXPECT_EQ(c.wrong_decision, 0);
  EXPECT_GT(c.taken, 35000);
  EXPECT_GT(c.declined, 8000);  // beyond 2^20, NaN/Inf
}

TEST(AxisAngleKernel, NegativeControl) {
  // One result in 1000 one ulp off in w; separately, a zero's sign flipped
  // in one in 1000: each is caught.
  int n = 0;
  EXPECT_GT(axis_angle_kernel_count([&n](qc::Quat<float>& q) {
              if (++n % 1000 == 0) q.w = std::nextafter(q.w, 2.0f);
            }).differ,
            0);
  n = 0;
  EXPECT_GT(axis_angle_kernel_count([&n](qc::Quat<float>& q) {
              if (++n % 1000 == 0 && q.x == 0) q.x = -q.x;
            }).differ,
            0);
}

// A quiet NaN in any input raises no flag, with the kernel and without (as
// the scalar path's finiteness test: x - x is quiet on a quiet NaN).
TEST(AxisAngleKernel, QuietNaNRaisesNoFlag) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const bool kernels : {true, false})
    for (int slot = 0; slot < 4; ++slot) {
      qc::Vec3<float> a{0.6f, 0.0f, 0.8f};
      float t = 1.0f;
      (slot == 0 ? a.x : slot == 1 ? a.y : slot == 2 ? a.z : t) = nan;
      qc::detail::fma_kernels_switch() = kernels;
      std::feclearexcept(FE_ALL_EXCEPT);
      const qc::Quat<float> q = qc::from_axis_angle(a, t);
      const int flags = std::fetestexcept(FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO);
      qc::detail::fma_kernels_switch() = true;
      EXPECT_EQ(flags, 0) << "slot " << slot << " kernels " << kernels;
      EXPECT_TRUE(std::isnan(q.x) && std::isnan(q.y) && std::isnan(q.z) && std::isnan(q.w));
    }
}
