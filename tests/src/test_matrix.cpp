#include "test_common.hpp"

#include <cfenv>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>

using namespace qct;

template <class T>
class Matrix : public ::testing::Test {};
TYPED_TEST_SUITE(Matrix, Types);

namespace {
const VL kAxes[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.70710678118654752440084436210484903L, 0.70710678118654752440084436210484903L, 0},
                    {0.70710678118654752440084436210484903L, 0, 0.70710678118654752440084436210484903L},
                    {0, 0.70710678118654752440084436210484903L, 0.70710678118654752440084436210484903L},
                    {0.57735026918962576450914878050195746L, 0.57735026918962576450914878050195746L,
                     0.57735026918962576450914878050195746L}};

QL axis_quat_l(VL a, LD ang) {
  const LD s = std::sin(ang / 2);
  return {a.x * s, a.y * s, a.z * s, std::cos(ang / 2)};
}
}  // namespace

TYPED_TEST(Matrix, Identity) {
  using T = TypeParam;
  EXPECT_EQ(qc::to_matrix(qc::Quat<T>::identity()), qc::Mat3<T>::identity());
  EXPECT_EQ(qc::from_matrix(qc::Mat3<T>::identity()), qc::Quat<T>::identity());
}

TYPED_TEST(Matrix, QuarterAndHalfTurnsAgainstRodrigues) {
  using T = TypeParam;
  for (const VL& a : kAxes) {
    for (LD ang : {pi_l() / 2, pi_l(), -pi_l() / 2, pi_l() / 3}) {
      const QL e = axis_quat_l(a, ang);
      const qc::Quat<T> q{T(e.x), T(e.y), T(e.z), T(e.w)};
      // to_matrix of the rounded q against the exact matrix of the rounded q,
      // and against Rodrigues (independent formula) within the input rounding.
      EXPECT_LE(merr(qc::to_matrix(q), quat_matrix(ld(q))), 1.0L);
      EXPECT_LE(merr(qc::to_matrix(q), rodrigues(a, ang)), 4.0L);
      // Matrix -> quaternion from the exact matrix rounded to T.
      const auto m = round_m<T>(rodrigues(a, ang));
      EXPECT_LE(qerr_sf(qc::from_matrix(m), e), 2.0L) << a.x << a.y << a.z << " " << double(ang);
    }
  }
}

TYPED_TEST(Matrix, ExactHalfTurns) {
  using T = TypeParam;
  // Coordinate axes: exact.
  EXPECT_EQ(qc::from_matrix(qc::Mat3<T>{{{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}}), (qc::Quat<T>{1, 0, 0, 0}));
  EXPECT_EQ(qc::from_matrix(qc::Mat3<T>{{{{-1, 0, 0}, {0, 1, 0}, {0, 0, -1}}}}), (qc::Quat<T>{0, 1, 0, 0}));
  EXPECT_EQ(qc::from_matrix(qc::Mat3<T>{{{{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}}}}), (qc::Quat<T>{0, 0, 1, 0}));
  EXPECT_EQ(qc::to_matrix(qc::Quat<T>{1, 0, 0, 0}), (qc::Mat3<T>{{{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}}));
  EXPECT_EQ(qc::to_matrix(qc::Quat<T>{0, 0, 1, 0}), (qc::Mat3<T>{{{{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}}}}));
  // Face diagonal (1,1,0)/sqrt2: the matrix 2aa^T - I is exact.
  const T r = T(0.70710678118654752440084436210484903L);
  EXPECT_LE(qerr(qc::from_matrix(qc::Mat3<T>{{{{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}}}), QL{LD(r), LD(r), 0, 0}), 1.0L);
  EXPECT_LE(qerr(qc::from_matrix(qc::Mat3<T>{{{{0, 0, 1}, {0, -1, 0}, {1, 0, 0}}}}), QL{LD(r), 0, LD(r), 0}), 1.0L);
  EXPECT_LE(qerr(qc::from_matrix(qc::Mat3<T>{{{{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}}}}), QL{0, LD(r), LD(r), 0}), 1.0L);
  const T s = T(0.57735026918962576450914878050195746L);
  const T t1 = T(-1.0L / 3), t2 = T(2.0L / 3);
  const auto q = qc::from_matrix(qc::Mat3<T>{{{{t1, t2, t2}, {t2, t1, t2}, {t2, t2, t1}}}});
  EXPECT_LE(qerr(q, QL{LD(s), LD(s), LD(s), 0}), 2.0L);
  EXPECT_GE(q.w, T(0));
}

TYPED_TEST(Matrix, SignConvention) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 500; ++n) {
    const auto q = qc::from_matrix(qc::to_matrix(rng.quat<T>()));
    EXPECT_GE(q.w, T(0));
  }
  // w == 0: first nonzero of x, y, z positive.
  const auto h = qc::from_matrix(qc::to_matrix(qc::Quat<T>{0, -1, 0, 0}));
  EXPECT_EQ(h, (qc::Quat<T>{0, 1, 0, 0}));
}

TYPED_TEST(Matrix, RoundTrip) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 3000; ++n) {
    const auto q = rng.quat<T>();
    EXPECT_LE(qerr_sf(qc::from_matrix(qc::to_matrix(q)), ld(q)), 2.0L);
  }
}

TYPED_TEST(Matrix, ToMatrixAccurate) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 2000; ++n) {
    const auto q = rng.quat<T>();
    EXPECT_LE(merr(qc::to_matrix(q), quat_matrix(ld(q))), 1.0L);
  }
}

TYPED_TEST(Matrix, Near180) {
  using T = TypeParam;
  Rng rng;
  for (LD d : {1e-6L, 1e-4L, 1e-9L, 0.0L}) {
    for (int n = 0; n < 300; ++n) {
      const VL a = rng.unit_l();
      const LD ang = pi_l() - d;
      const QL e = axis_quat_l(a, ang);
      const auto q = qc::from_matrix(round_m<T>(rodrigues(a, ang)));
      EXPECT_LE(qerr_sf(q, e), 3.0L) << double(d);
      EXPECT_FALSE(std::isnan(q.x));
    }
  }
}

TYPED_TEST(Matrix, NonOrthonormalInput) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 200; ++n) {
    const QL e = rng.quat_l();
    ML m = quat_matrix(e);
    // Scale and add a small symmetric stretch: the nearest rotation is unchanged.
    const LD d = 1e-4L;
    ML s{{{1 + d, d / 2, 0}, {d / 2, 1 - d, d / 3}, {0, d / 3, 1 + d / 4}}};
    m = mmul(m, s);
    const auto q = qc::from_matrix(round_m<T>(m));
    EXPECT_NEAR(LD(qc::norm(q)), 1.0L, 2 * std::numeric_limits<T>::epsilon());
    const LD tol = std::is_same_v<T, float> ? 4.0L : 1e-8L / LD(std::numeric_limits<T>::epsilon());  // O(d^2)
    EXPECT_LE(qerr_sf(q, e), tol);
  }
}

// from_orthonormal_w (look_rotation's Shepperd column without power steps)
// on rotation matrices rounded to W, within d ~ eps_W / 2 of orthonormal: the
// unit result is within 8 eps_W of the quaternion, as from_matrix_w's is.
// Negative control: the same check on matrices 2^-30 off orthonormal (a
// symmetric stretch, which keeps the nearest rotation) fails for
// from_orthonormal_w, which has no power step to remove it, and passes for
// from_matrix_w.
TYPED_TEST(Matrix, FromOrthonormalWithinItsPrecondition) {
  using W = qc::detail::wide_t<TypeParam>;
  Rng rng;
  const LD tol = 8 * LD(std::numeric_limits<W>::epsilon());
  auto err = [](const qc::detail::QuatW<W>& c, const QL& e) {
    const LD s = LD(c.x) * e.x + LD(c.y) * e.y + LD(c.z) * e.z + LD(c.w) * e.w < 0 ? -1 : 1;
    return std::max(std::max(std::abs(LD(c.x) - s * e.x), std::abs(LD(c.y) - s * e.y)),
                    std::max(std::abs(LD(c.z) - s * e.z), std::abs(LD(c.w) - s * e.w)));
  };
  auto to_w = [](const ML& m) {
    std::array<std::array<W, 3>, 3> r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r[i][j] = W(m[i][j]);
    return r;
  };
  const LD d = std::ldexp(1.0L, -30);
  const ML stretch{{{1 + d, d / 2, 0}, {d / 2, 1 - d, d / 3}, {0, d / 3, 1 + d / 4}}};
  LD worst = 0, worst_stretched = 0, worst_power = 0;
  for (int n = 0; n < 20000; ++n) {
    const QL e = rng.quat_l();
    worst = std::max(worst, err(qc::detail::from_orthonormal_w(to_w(quat_matrix(e))), e));
    const auto ms = to_w(mmul(quat_matrix(e), stretch));
    worst_stretched = std::max(worst_stretched, err(qc::detail::from_orthonormal_w(ms), e));
    worst_power = std::max(worst_power, err(qc::detail::from_matrix_w(ms), e));
  }
  EXPECT_LE(worst, tol);
  EXPECT_GT(worst_stretched, tol);  // the check fails off its precondition
  EXPECT_LE(worst_power, tol);
  std::printf("from_orthonormal_w: worst %.3Lg eps_W; 2^-30 off orthonormal %.3Lg eps_W (from_matrix_w %.3Lg)\n",
              worst / LD(std::numeric_limits<W>::epsilon()), worst_stretched / LD(std::numeric_limits<W>::epsilon()),
              worst_power / LD(std::numeric_limits<W>::epsilon()));
}

TYPED_TEST(Matrix, Matrix4Layout) {
  using T = TypeParam;
  Rng rng;
  const auto q = rng.quat<T>();
  const auto m3 = qc::to_matrix(q);
  const auto m4 = qc::to_matrix4(q);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(m4(i, j), m3(i, j));
    EXPECT_EQ(m4(i, 3), T(0));
    EXPECT_EQ(m4(3, i), T(0));
  }
  EXPECT_EQ(m4(3, 3), T(1));
}

TYPED_TEST(Matrix, RotateAndBasisDirections) {
  using T = TypeParam;
  Rng rng;
  for (int n = 0; n < 2000; ++n) {
    const auto q = rng.quat<T>();
    const auto v = rng.vec<T>(3);
    const ML m = quat_matrix(ld(q));  // exact rotation of q/|q|
    EXPECT_LE(verr(qc::rotate(q, v), mv(m, ld(v))), 1.0L);
    const auto M = qc::to_matrix(q);
    const auto f = qc::forward(q), u = qc::up(q), r = qc::right(q);
    EXPECT_EQ(f, (qc::Vec3<T>{M(0, 2), M(1, 2), M(2, 2)}));
    EXPECT_EQ(u, (qc::Vec3<T>{M(0, 1), M(1, 1), M(2, 1)}));
    EXPECT_EQ(r, (qc::Vec3<T>{M(0, 0), M(1, 0), M(2, 0)}));
    EXPECT_LE(verr(f, mv(m, VL{0, 0, 1})), 1.0L);
  }
  // 90 degrees about z takes +x to +y.
  const T h = T(0.70710678118654752440084436210484903L);
  const auto r = qc::rotate(qc::Quat<T>{0, 0, h, h}, qc::Vec3<T>{1, 0, 0});
  EXPECT_NEAR(r.x, T(0), 2 * std::numeric_limits<T>::epsilon());
  EXPECT_NEAR(r.y, T(1), 2 * std::numeric_limits<T>::epsilon());
  // Non-unit q rotates without scaling.
  const auto s = qc::rotate(qc::Quat<T>{0, 0, 2, 2}, qc::Vec3<T>{1, 0, 0});
  EXPECT_NEAR(s.y, T(1), 2 * std::numeric_limits<T>::epsilon());
  EXPECT_EQ(qc::rotate(qc::Quat<T>{}, qc::Vec3<T>{1, 2, 3}), (qc::Vec3<T>{1, 2, 3}));
}

// The AVX2 kernels of the float matrix ops (qc/simd_rotation.hpp: to_matrix,
// rotate, from_matrix; forward/up/right take the SSE2 column_ps either way,
// tested against the scalar column below) do the scalar path's arithmetic lane for lane and
// hand what their Ziv test leaves open to it, so with the kernels on and off
// the results agree bit for bit (NaN contract: all NaN both ways) -- on
// inputs that make them hard: zeros of both signs, small integers, wide
// exponents (small entries the kernel's uniform bound leaves open), NaN, Inf;
// for from_matrix, the rotation matrices of those quaternions, some perturbed
// (within the fast path's orthonormality gap and beyond it), half turns,
// integer and zero matrices.
// Counts the disagreements; `edit` may alter one kernel-path result first
// (negative control). `declined` counts inputs the kernels left open.
namespace {
struct KernelCount {
  long bad = 0, decided = 0, declined = 0;  // to_matrix and rotate
  long fm_decided = 0, fm_declined = 0;     // from_matrix
};
KernelCount matrix_kernel_disagreements(
    const std::function<void(qc::Mat3<float>&, qc::Vec3<float>&, qc::Quat<float>&)>& edit = {}) {
  qct::HardValues<float> val(5);

  auto same = [](const float* a, const float* b, int n) {
    bool all_nan = true;  // the NaN contract: every component NaN, both ways
    for (int k = 0; k < n; ++k) all_nan &= std::isnan(a[k]) && std::isnan(b[k]);
    return all_nan || std::memcmp(a, b, sizeof(float) * std::size_t(n)) == 0;
  };
  KernelCount c;
  for (int i = 0; i < 200000; ++i) {
    qc::Quat<float> q{val(), val(), val(), val()};
    qc::Vec3<float> v{val(), val(), val()};
    if (i % 1000 == 0) q.z = std::numeric_limits<float>::infinity();
    if (i % 1777 == 0) v.y = std::numeric_limits<float>::quiet_NaN();
    qc::Mat3<float> m_on = qc::to_matrix(q);
    qc::Vec3<float> r_on = qc::rotate(q, v);
    const qc::Vec3<float> c_on[3] = {qc::right(q), qc::up(q), qc::forward(q)};
    qc::Mat3<float> a = m_on;  // from_matrix's input
    switch (i % 8) {
      case 1: for (auto& row : a.m) for (float& x : row) x *= 1 + 0x1p-23f * val(); break;  // within the gap
      case 2: a(0, 1) += 0x1p-12f; break;                                               // beyond it
      case 3:  // half turns: about x, and about q's own axis (w == 0: the sign rule on x, y, z)
        a = i % 16 == 3 ? qc::Mat3<float>{{{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}} : qc::to_matrix(qc::Quat<float>{q.x, q.y, q.z, 0});
        break;
      case 4: for (auto& row : a.m) for (float& x : row) x = float(int(val())); break;  // integers, zeros
      default: break;
    }
    qc::Quat<float> f_on = qc::from_matrix(a);
    if (qc::detail::finite(q) && qc::detail::finite(v)) {
      qc::Mat3<float> m;
      qc::Vec3<float> o;
      const bool d = qc::detail::to_matrix_avx2(q, m) && qc::detail::rotate_avx2(q, v, qc::detail::RotationW<float>::err_per_l1, o);
      ++(d ? c.decided : c.declined);
      qc::Quat<float> f;
      ++(qc::detail::from_matrix_avx2(a, qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f) ? c.fm_decided
                                                                                                : c.fm_declined);
    }
    qc::detail::fma_kernels_switch() = false;
    const qc::Mat3<float> m_off = qc::to_matrix(q);
    const qc::Vec3<float> r_off = qc::rotate(q, v);
    const qc::Vec3<float> c_off[3] = {qc::right(q), qc::up(q), qc::forward(q)};
    const qc::Quat<float> f_off = qc::from_matrix(a);
    qc::detail::fma_kernels_switch() = true;
    if (edit) edit(m_on, r_on, f_on);
    c.bad += !same(&m_on(0, 0), &m_off(0, 0), 9) + !same(&r_on.x, &r_off.x, 3) + !same(&f_on.x, &f_off.x, 4);
    for (int j = 0; j < 3; ++j) c.bad += !same(&c_on[j].x, &c_off[j].x, 3);
  }
  return c;
}
}  // namespace

TEST(MatrixKernels, EqualThePathsWithoutThemBitwise) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 on this CPU: only one path";
  const auto c = matrix_kernel_disagreements();
  // Without the kernels' own normwise decisions (qc/simd.hpp
  // decide_normwise_pd) the groups Ziv's test leaves open all go to the scalar path.
  qc::detail::kernel_normwise_switch() = false;
  const auto z = matrix_kernel_disagreements();
  qc::detail::kernel_normwise_switch() = true;
  EXPECT_EQ(c.bad, 0);
  EXPECT_EQ(z.bad, 0);
  // The constants from_matrix passes its kernel (the test passes them too).
  EXPECT_EQ(qc::detail::from_matrix_err_eps * std::numeric_limits<double>::epsilon(), 6 * 0x1p-52);
  // Every way through the kernels is exercised: Ziv's test, the normwise
  // decisions (the groups it leaves open that the kernels now decide), the
  // scalar path.
  // (from_matrix's Ziv test declines exact zeros in the result -- uniform
  // err -- and half turns, which its normwise decision then takes (below),
  // and matrices beyond the gap, which go to the scalar path.)
  EXPECT_GT(c.decided, 100000);
  EXPECT_GT(z.declined, 1000);
  EXPECT_GT(z.declined - c.declined, 1000);
  EXPECT_GT(c.declined, 10);
  EXPECT_GT(c.fm_decided, 20000);
  EXPECT_GT(c.fm_declined, 20000);
  // from_matrix's normwise decisions (from_matrix_open_avx2): exact zeros
  // and half turns, which Ziv's test alone leaves to the scalar path.
  EXPECT_GT(c.fm_decided - z.fm_decided, 100000);
  std::printf("kernels decided %ld (%ld of them normwise), left %ld open to the scalar path; from_matrix decided %ld "
              "(%ld of them normwise), declined %ld\n",
              c.decided, z.declined - c.declined, c.declined, c.fm_decided, c.fm_decided - z.fm_decided, c.fm_declined);
}

TEST(MatrixKernels, ComparisonNegativeControl) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 on this CPU: only one path";
  int n = 0;  // one matrix and one rotated vector in 1000 one ulp off
  const auto c = matrix_kernel_disagreements([&n](qc::Mat3<float>& m, qc::Vec3<float>& r, qc::Quat<float>& f) {
    if (++n % 1000 != 0) return;
    m(1, 2) = std::nextafter(m(1, 2), std::numeric_limits<float>::infinity());
    r.z = std::nextafter(r.z, -std::numeric_limits<float>::infinity());
    f.w = std::nextafter(f.w, -std::numeric_limits<float>::infinity());
  });
  EXPECT_GE(c.bad, 3 * 150);
}

// forward/up/right's SSE2 kernel (qc/simd_rotation.hpp column_ps, used with
// or without the AVX2 switch) against column()'s scalar arithmetic on the
// same q, bit for bit wherever the kernel decides; it must decline every q
// with a NaN or Inf (it has no finiteness check of its own) and exact zeros.
// Hard values (signed zeros, integers, wide exponents) and random unit q.
// Counts disagreements; `edit` may alter a kernel result (negative control).
namespace {
struct ColumnCount {
  long bad = 0, decided = 0, declined = 0, nonfinite_decided = 0;
};
template <int J>
void count_column(const qc::Quat<float>& q, ColumnCount& c, const std::function<void(qc::Vec3<float>&)>& edit) {
  qc::Vec3<float> k;
  if (!qc::detail::column_ps<J>(q, k)) {
    ++c.declined;
    return;
  }
  if (!qc::detail::finite(q)) {
    ++c.nonfinite_decided;
    return;
  }
  ++c.decided;
  if (edit) edit(k);
  const auto a = qc::detail::widen<double>(q);
  const qc::Vec3<float> e = qc::detail::column<J>(q, a, qc::detail::two_over_norm2(a));
  c.bad += std::memcmp(&k, &e, sizeof k) != 0;
}
ColumnCount column_kernel_disagreements(const std::function<void(qc::Vec3<float>&)>& edit = {}) {
  qct::HardValues<float> val(11);
  std::mt19937 g(12);
  std::normal_distribution<float> nd;
  ColumnCount c;
  for (int i = 0; i < 300000; ++i) {
    qc::Quat<float> q = i % 2 ? qc::Quat<float>{val(), val(), val(), val()} : qc::Quat<float>{nd(g), nd(g), nd(g), nd(g)};
    if (i % 4 == 0) q = qc::normalize(q);
    if (i % 997 == 0) (i % 3 == 0 ? q.x : i % 3 == 1 ? q.w : q.z) = std::numeric_limits<float>::infinity();
    if (i % 1009 == 0) (i % 2 ? q.y : q.w) = -std::numeric_limits<float>::quiet_NaN();
    count_column<0>(q, c, edit);
    count_column<1>(q, c, edit);
    count_column<2>(q, c, edit);
  }
  return c;
}
}  // namespace

TEST(MatrixKernels, ColumnKernelEqualsTheScalarColumn) {
  if (!qc::detail::have_rotation_kernel) GTEST_SKIP() << "no SSE2 kernel here";
  const auto c = column_kernel_disagreements();
  std::printf("column_ps decided %ld, declined %ld\n", c.decided, c.declined);
  EXPECT_EQ(c.bad, 0);
  EXPECT_EQ(c.nonfinite_decided, 0);
  EXPECT_GT(c.decided, 500000);   // random q: nearly all
  EXPECT_GT(c.declined, 100000);  // hard values: zeros, tiny entries
  const qc::Quat<float> zero{}, inf_w{0, 0, 0, std::numeric_limits<float>::infinity()};
  qc::Vec3<float> o;
  EXPECT_FALSE(qc::detail::column_ps<2>(zero, o));
  EXPECT_FALSE(qc::detail::column_ps<0>(inf_w, o));
  EXPECT_EQ(qc::forward(zero), (qc::Vec3<float>{0, 0, 1}));
  EXPECT_TRUE(std::isnan(qc::right(inf_w).x) && std::isnan(qc::right(inf_w).y) && std::isnan(qc::right(inf_w).z));
}

// forward, up and right are to_matrix's columns bit for bit, with and without
// the kernels' normwise decisions -- on hard values, random q, the
// independent review's quaternions (a small diagonal entry made by
// cancellation, where column_ps's |q|^2 order is an ulp off column()'s: a
// normwise decision on its values was 1-2 float ulps off to_matrix's) and
// unit q with one small entry. Counts columns that differ.
long column_to_matrix_disagreements() {
  qct::HardValues<float> val(13);
  std::mt19937 g(14);
  std::normal_distribution<float> nd;
  long bad = 0;
  auto check = [&](const qc::Quat<float>& q) {
    const qc::Mat3<float> m = qc::to_matrix(q);
    const qc::Vec3<float> c[3] = {qc::right(q), qc::up(q), qc::forward(q)};
    for (int j = 0; j < 3; ++j) {
      const qc::Vec3<float> e{m(0, j), m(1, j), m(2, j)};
      const bool nan = std::isnan(e.x) && std::isnan(c[j].x);
      bad += !nan && std::memcmp(&c[j], &e, sizeof e) != 0;
    }
  };
  check({-0x1.ba670ep-3f, 0x1.787abep-8f, -0x1.6a06d8p-1f, 0x1.58bb26p-1f});
  check({-0x1.5709e4p-1f, -0x1.b80fep-1f, 0x1.141764p-1f, 0x1.f74d1ap-6f});
  for (int i = 0; i < 200000; ++i) {
    qc::Quat<float> q = i % 2 ? qc::Quat<float>{val(), val(), val(), val()} : qc::Quat<float>{nd(g), nd(g), nd(g), nd(g)};
    if (i % 4 == 0) q = qc::normalize(q);
    if (i % 8 == 2) q.x = q.x * 0x1p-12f;  // one entry of a column small
    check(q);
  }
  return bad;
}

TEST(MatrixKernels, BasisDirectionsAreToMatrixColumnsBitwise) {
  EXPECT_EQ(column_to_matrix_disagreements(), 0);
  qc::detail::kernel_normwise_switch() = false;
  EXPECT_EQ(column_to_matrix_disagreements(), 0);
  qc::detail::kernel_normwise_switch() = true;
}

TEST(MatrixKernels, ColumnKernelComparisonNegativeControl) {
  if (!qc::detail::have_rotation_kernel) GTEST_SKIP() << "no SSE2 kernel here";
  int n = 0;  // one accepted column in 1000 one ulp off in one component
  const auto c = column_kernel_disagreements([&n](qc::Vec3<float>& v) {
    if (++n % 1000 == 0) v.y = std::nextafter(v.y, std::numeric_limits<float>::infinity());
  });
  EXPECT_GE(c.bad, c.decided / 1000);
}

// forward/up/right raise no floating-point exception for a quiet NaN in q
// (NaN out) or for q = 0: column_ps meets a NaN with quiet operations only
// (a max would raise FE_INVALID and, next to 3e38, 2^1001 x 9e76 would
// overflow). (An Inf without a NaN raises FE_INVALID in column_ps, whose
// products meet Inf times 0; not tested here.)
TEST(MatrixKernels, ColumnOpsRaiseNoFlagsOnNaNOrZeroInput) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const qc::Quat<float>& q : {qc::Quat<float>{3e38f, 0, 0, nan}, qc::Quat<float>{nan, 1, 1, 0},
                                   qc::Quat<float>{-3e38f, 3e38f, nan, 2}, qc::Quat<float>{}}) {
    std::feclearexcept(FE_ALL_EXCEPT);
    const qc::Vec3<float> c[3] = {qc::forward(q), qc::up(q), qc::right(q)};
    EXPECT_EQ(std::fetestexcept(FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO), 0) << q.x << " " << q.y << " " << q.z << " " << q.w;
    for (const auto& v : c) EXPECT_EQ(std::isnan(v.x), !qc::detail::finite(q));
  }
}

// A tie the kernel must leave open: q = (1, 0, 0, 2) turns (0, 5, 5 * 2^-25)
// into (0, 3 - 2^-23, 4 + 3 * 2^-25) exactly, and 3 - 2^-23 is the midpoint
// between 3 - 2^-22 and 3 (ties to the even 3, decided exactly); too large
// a component to round normwise. And an entry of 2^-29 (below the kernel's
// uniform bound's reach): left open by Ziv's test, then rounded normwise by
// the kernel (a quarter ulp of the column's 1 is 2^-27), to what column()'s
// own tighter bound decides.
TEST(MatrixKernels, OpenCasesGoToTheScalarPath) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 on this CPU: only one path";
  const qc::Quat<float> q{1, 0, 0, 2};
  const qc::Vec3<float> v{0, 5, 0x5p-25f};
  qc::Vec3<float> o;
  EXPECT_FALSE(qc::detail::rotate_avx2(q, v, qc::detail::RotationW<float>::err_per_l1, o));
  EXPECT_EQ(qc::rotate(q, v), (qc::Vec3<float>{0, 3, 4}));
  const qc::Quat<float> p{0x1p-30f, 0, 0, 1};
  qc::Mat3<float> m;
  ASSERT_TRUE(qc::detail::to_matrix_avx2(p, m));
  EXPECT_EQ(m(2, 1), 0x1p-29f);
  qc::detail::kernel_normwise_switch() = false;
  EXPECT_FALSE(qc::detail::to_matrix_avx2(p, m));
  EXPECT_EQ(qc::to_matrix(p)(2, 1), 0x1p-29f);  // 2 x w / (1 + 2^-60), correctly rounded
  EXPECT_EQ(qc::up(p).z, 0x1p-29f);
  qc::detail::kernel_normwise_switch() = true;
  // from_matrix: half turns (w == 0 and exact zeros, which Ziv's test leaves
  // open) decided normwise by the kernel, the sign rule on x, y, z included
  // ((0.6, -0.8, 0, 0): Shepperd's y column has x < 0, so the kernel flips
  // it), and without that decision left to the scalar path; NaN and Inf (the
  // gap test fails on them), a matrix off orthonormal by 2^-12: all the
  // scalar path's.
  qc::Quat<float> f;
  const qc::Mat3<float> half{{{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}};
  const qc::Mat3<float> half_xy = qc::to_matrix(qc::Quat<float>{0.6f, -0.8f, 0, 0});
  ASSERT_TRUE(qc::detail::from_matrix_avx2(half, qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f));
  EXPECT_EQ(f, (qc::Quat<float>{1, 0, 0, 0}));
  ASSERT_TRUE(qc::detail::from_matrix_avx2(half_xy, qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f));
  EXPECT_TRUE(f.x > 0 && f.y < 0 && f.z == 0 && f.w == 0 && !std::signbit(f.z) && !std::signbit(f.w));
  const qc::Quat<float> kernel_xy = f;
  qc::detail::kernel_normwise_switch() = false;
  EXPECT_FALSE(qc::detail::from_matrix_avx2(half, qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f));
  EXPECT_FALSE(qc::detail::from_matrix_avx2(half_xy, qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f));
  EXPECT_EQ(qc::from_matrix(half), (qc::Quat<float>{1, 0, 0, 0}));
  const qc::Quat<float> scalar_xy = qc::from_matrix(half_xy);
  qc::detail::kernel_normwise_switch() = true;
  EXPECT_EQ(qc::from_matrix(half_xy), scalar_xy);
  EXPECT_EQ(std::memcmp(&kernel_xy, &scalar_xy, sizeof f), 0);
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    qc::Mat3<float> m = qc::Mat3<float>::identity();
    m(2, 1) = bad;
    EXPECT_FALSE(qc::detail::from_matrix_avx2(m, qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f));
    EXPECT_TRUE(std::isnan(qc::from_matrix(m).x) && std::isnan(qc::from_matrix(m).w));
  }
  qc::Mat3<float> off = qc::Mat3<float>::identity();
  off(0, 1) = 0x1p-12f;
  EXPECT_FALSE(qc::detail::from_matrix_avx2(off, qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f));
  EXPECT_TRUE(qc::detail::from_matrix_avx2(qc::to_matrix(qc::Quat<float>{0.5f, -0.5f, 0.5f, 0.5f}),
                                           qc::detail::fast_orthonormal_gap<double>, 6 * 0x1p-52, f));
  EXPECT_EQ(f, (qc::Quat<float>{0.5f, -0.5f, 0.5f, 0.5f}));
}

// from_matrix<double>'s double-double kernel (qc/simd_rotation.hpp
// from_matrix_dd) against K(m)'s dominant eigenvector by a __float128 power
// iteration run to convergence (error ~2^-110, K exact for these entries):
// its unrounded value within half its error allowance (from_matrix_dd_err),
// every component it decides correctly rounded (where the truth is farther
// than 2^-109 from a midpoint, else not judged), and qc::from_matrix equal
// to canonical_sign of those roundings. Inputs: rotation matrices of random
// quaternions, rounded (g ~ 2^-52); near 180 degrees and the identity (w or
// |v| down to 2^-60) and with one tiny component (down to 2^-60: decided where
// the absolute bound allows, so a lane Ziv's test skipped would show);
// perturbed to near the kernel's gap (2^-40), between it and 2^-30, beyond
// it, and one column alone; reflections (det -1), half turns (exact zero
// components, which Ziv's test leaves open), NaN and Inf. It must decline
// every matrix whose gap (max |m^T m - I|, in long double) exceeds 2^-40 +
// 2^-48, every reflection and non-finite one and decide no half turn; where
// it declines, qc::from_matrix must be the x87 path's bit for bit. `other`
// measures against the truth of m with one entry one ulp off (negative
// control: the comparison must see a 2^-53 change).
namespace {
struct DdCount {
  long decided = 0, rounded_declined = 0, must_decline = 0, wrongly_decided = 0, too_far = 0, misrounded = 0,
       not_judged = 0, op_differs = 0, declined_differs = 0, small_decided = 0;
  double worst_u2 = 0;
};
using X = qc::detail::float128_t;
// K(m)'s dominant eigenvector, w >= 0 (w == 0 never reached here).
std::array<X, 4> dominant_x(const qc::Mat3<double>& mt) {
  auto m = [&](int i, int j) { return X(mt(i, j)); };
  X K[4][4];
  K[0][0] = X(1) + m(0, 0) - m(1, 1) - m(2, 2), K[1][1] = X(1) - m(0, 0) + m(1, 1) - m(2, 2);
  K[2][2] = X(1) - m(0, 0) - m(1, 1) + m(2, 2), K[3][3] = X(1) + m(0, 0) + m(1, 1) + m(2, 2);
  K[0][1] = K[1][0] = m(0, 1) + m(1, 0), K[0][2] = K[2][0] = m(0, 2) + m(2, 0), K[1][2] = K[2][1] = m(1, 2) + m(2, 1);
  K[0][3] = K[3][0] = m(2, 1) - m(1, 2), K[1][3] = K[3][1] = m(0, 2) - m(2, 0), K[2][3] = K[3][2] = m(1, 0) - m(0, 1);
  int b = 0;
  for (int i = 1; i < 4; ++i)
    if (K[i][i] > K[b][b]) b = i;
  std::array<X, 4> c{K[0][b], K[1][b], K[2][b], K[3][b]};
  for (int it = 0; it < 8; ++it) {
    std::array<X, 4> p{};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) p[i] += K[i][j] * c[j];
    X n = qc::detail::sqrt_x(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    if (p[3] < 0) n = -n;
    for (int i = 0; i < 4; ++i) c[i] = p[i] / n;
  }
  return c;
}
// max |m^T m - I| in long double.
long double gap_l(const qc::Mat3<double>& m) {
  long double g = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      long double e = i == j ? -1.0L : 0.0L;
      for (int k = 0; k < 3; ++k) e += (long double)m(k, i) * m(k, j);
      g = std::max(g, std::fabs(e));
    }
  return g;
}
DdCount from_matrix_dd_check(bool other) {
  std::mt19937_64 g(47);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(-1, 1);
  std::uniform_int_distribution<int> small(5, 60), tiny(10, 60), col(30, 45);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const double rels[16] = {0, 0x1p-44, 0x1p-42, 0x1p-41, 0x1p-30, 0, 0, 0, 0, 0, 0, 0x1p-38, 0x1p-36, 0x1p-34, 0x1p-32, 0};
  DdCount c;
  for (int k = 0; k < 64000; ++k) {
    const int cls = k % 16;
    qc::Quat<double> q{nd(g), nd(g), nd(g), nd(g)};
    if (cls == 7 || cls == 9) {  // near 180 degrees (w = sin d) or the identity (|v| = sin d)
      const double d = std::ldexp(1 + ud(g) / 2, -small(g)), n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
      const double a = cls == 7 ? std::cos(d) : std::sin(d);
      q = {q.x / n * a, q.y / n * a, q.z / n * a, cls == 7 ? std::sin(d) : std::cos(d)};
    }
    if (cls == 10) (k / 16 % 3 == 0 ? q.x : k / 16 % 3 == 1 ? q.y : q.z) = std::ldexp(ud(g), -tiny(g));
    q = qc::normalize(q);
    qc::Mat3<double> m = qc::to_matrix(q);
    if (rels[cls] != 0)
      for (auto& row : m.m)
        for (double& x : row) x *= 1 + rels[cls] * ud(g);
    if (cls == 15)  // one column off
      for (int r = 0; r < 3; ++r) m(r, k / 16 % 3) *= 1 + std::ldexp(1.0, -col(g));
    if (cls == 5)
      for (auto& row : m.m)
        for (double& x : row) x = -x;  // a reflection
    if (cls == 6) {  // a half turn about an axis, or NaN / Inf
      const int a = int(k / 16 % 5);
      m = qc::Mat3<double>::identity();
      if (a < 3) m(a, a) = 1, m((a + 1) % 3, (a + 1) % 3) = -1, m((a + 2) % 3, (a + 2) % 3) = -1;
      else m(1, 2) = a == 3 ? nan : inf;
    }
    const bool half_turn = cls == 6 && k / 16 % 5 < 3;  // accepted, but its exact zeros left open
    const bool must_decline = cls == 5 || (cls == 6 && !half_turn) || gap_l(m) > 0x1p-40L + 0x1p-48L;
    double hi[4], lo[4];
    const bool ok = qc::detail::from_matrix_dd_value(m, hi, lo);
    qc::Quat<double> kq;
    const bool decided = qc::detail::from_matrix_dd(m, kq);
    EXPECT_TRUE(ok || !decided);
    const qc::Quat<double> on = qc::from_matrix(m);
    c.must_decline += must_decline;
    c.wrongly_decided += must_decline ? ok : half_turn ? decided : 0;
    if (!decided) {
      c.rounded_declined += cls == 0 || cls == 8;
      qc::detail::fma_kernels_switch() = false;
      const qc::Quat<double> off = qc::from_matrix(m);
      qc::detail::fma_kernels_switch() = true;
      const bool nan_both = std::isnan(on.x) && std::isnan(off.x);
      c.declined_differs += !nan_both && std::memcmp(&on, &off, sizeof on) != 0;
      if (!ok) continue;
    }
    qc::Mat3<double> t = m;
    if (other) t(k % 3, (k + 1) % 3) = std::nextafter(t(k % 3, (k + 1) % 3), 2.0);
    const auto x = dominant_x(t);
    const X s = X(hi[3]) * x[3] + X(hi[0]) * x[0] + X(hi[1]) * x[1] + X(hi[2]) * x[2] < 0 ? -1 : 1;
    double worst = 0;
    for (int i = 0; i < 4; ++i) {
      X d = X(hi[i]) + X(lo[i]) - s * x[i];
      worst = std::max(worst, double(d < 0 ? -d : d) / 0x1p-106);
    }
    c.worst_u2 = std::max(c.worst_u2, worst);
    c.too_far += worst * 0x1p-106 > qc::detail::from_matrix_dd_err / 2;
    if (!decided) continue;
    ++c.decided;
    c.small_decided += cls == 7 || cls == 9 || cls == 10;
    const double got[4] = {kq.x, kq.y, kq.z, kq.w};
    double want[4];
    bool judged = true;
    for (int i = 0; i < 4; ++i) {
      want[i] = double(x[i]);  // x[i] with w >= 0: canonical_sign's convention
      const double a = std::nextafter(want[i], 0.0), b = std::nextafter(want[i], 2 * want[i]);
      const X gap = std::min(qc::detail::abs_x(x[i] - (X(a) + X(want[i])) / 2), qc::detail::abs_x(x[i] - (X(b) + X(want[i])) / 2));
      judged = judged && gap > X(0x1p-109);
    }
    if (!judged) {
      ++c.not_judged;
      continue;
    }
    c.misrounded += std::memcmp(got, want, sizeof got) != 0;
    c.op_differs += std::memcmp(&on, want, sizeof want) != 0;
  }
  return c;
}
}  // namespace

TEST(MatrixKernels, DoubleFromMatrixKernelCorrectlyRounded) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  if (std::is_same_v<X, long double>) GTEST_SKIP() << "no type wider than long double here";
  const DdCount c = from_matrix_dd_check(false);
  std::printf("from_matrix_dd: decided %ld (%ld near 180 degrees, the identity or with a tiny component; rounded "
              "rotations declined %ld), worst %.2f u^2 from the truth; must-decline %ld (accepted %ld); %ld not judged "
              "(truth within 2^-109 of a midpoint)\n",
              c.decided, c.small_decided, c.rounded_declined, c.worst_u2, c.must_decline, c.wrongly_decided, c.not_judged);
  EXPECT_EQ(c.too_far, 0);
  EXPECT_EQ(c.misrounded, 0);
  EXPECT_EQ(c.op_differs, 0);
  EXPECT_EQ(c.declined_differs, 0);
  EXPECT_EQ(c.wrongly_decided, 0);
  EXPECT_GE(c.must_decline, 64000 / 16 * 6 + 64000 / 16 / 5 * 2);  // at least: 2^-38 .. 2^-30, reflections, NaN / Inf
  EXPECT_GT(c.decided, 64000 / 16 * 6 * 99 / 100);
  EXPECT_GT(c.small_decided, 64000 / 16);
  EXPECT_LE(c.rounded_declined, 64000 / 16 / 1000);
  EXPECT_LE(c.not_judged, 10);
}

TEST(MatrixKernels, DoubleFromMatrixComparisonNegativeControl) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA on this CPU: only one path";
  if (std::is_same_v<X, long double>) GTEST_SKIP() << "no type wider than long double here";
  const DdCount c = from_matrix_dd_check(true);  // the truth of m one ulp off
  EXPECT_GT(c.too_far, c.decided * 9 / 10);
  EXPECT_GT(c.misrounded, c.decided / 10);
}

// to_matrix<double> and forward/up/right decide the columns their
// double-double kernel leaves open -- exact zeros, as structured inputs give
// -- normwise themselves (qc/simd_rotation.hpp decide_column_dd) instead of
// taking the x87 column: on structured and sparse quaternions none is left
// open, and every column agrees with the x87 path's (kernels off): bit for
// bit in each entry of at least half the column's largest, within half an
// ulp of the largest below that (the normwise contract of both). Counts
// columns still open and disagreements; `edit` may alter a to_matrix result
// first (negative control).
namespace {
// a == b bit for bit in each component of at least half b's largest, within
// half an ulp of the largest below that (two results within the normwise
// contract of each other).
bool normwise_close(const qc::Vec3<double>& a, const qc::Vec3<double>& b) {
  const double av[3] = {a.x, a.y, a.z}, bv[3] = {b.x, b.y, b.z};
  double big = 0;
  for (double v : bv) big = std::max(big, std::abs(v));
  const double half_ulp = (std::nextafter(big, 2 * big + 1) - big) / 2;
  for (int i = 0; i < 3; ++i)
    if (std::memcmp(&av[i], &bv[i], sizeof(double)) != 0 && !(std::abs(bv[i]) < big / 2 && std::abs(av[i] - bv[i]) <= half_ulp))
      return false;
  return true;
}
struct DoubleColumnCount {
  long open = 0, decided_normwise = 0, bad = 0;
};
DoubleColumnCount double_column_disagreements(const std::function<void(qc::Mat3<double>&)>& edit = {}) {
  std::mt19937_64 g(41);
  const auto qs = qct::structured_quats<double>(g, 400);
  DoubleColumnCount c;
  for (const auto& q : qs) {
    qc::detail::RotationDD m;
    if (!qc::detail::rotation_dd(q, m)) continue;
    for (int j = 0; j < 3; ++j) {
      qc::Vec3<double> o;
      if (qc::detail::round_column_dd(m, j, o)) continue;
      if (qc::detail::decide_column_dd(m.hi[j], m.lo[j], o))
        ++c.decided_normwise;
      else
        ++c.open;
    }
    qc::Mat3<double> on = qc::to_matrix(q);
    const qc::Vec3<double> col_on[3] = {qc::right(q), qc::up(q), qc::forward(q)};
    qc::detail::fma_kernels_switch() = false;
    const qc::Mat3<double> off = qc::to_matrix(q);
    const qc::Vec3<double> col_off[3] = {qc::right(q), qc::up(q), qc::forward(q)};
    qc::detail::fma_kernels_switch() = true;
    if (edit) edit(on);
    for (int j = 0; j < 3; ++j) {
      const qc::Vec3<double> a{on(0, j), on(1, j), on(2, j)}, b{off(0, j), off(1, j), off(2, j)};
      c.bad += !normwise_close(a, b) + !normwise_close(col_on[j], col_off[j]) + (std::memcmp(&a, &col_on[j], sizeof a) != 0);
    }
  }
  return c;
}
}  // namespace

TEST(MatrixKernels, DoubleColumnsDecideStructuredInputs) {
  if (!(qc::detail::have_fma_kernel && qc::detail::use_fma_kernels())) GTEST_SKIP() << "no AVX2+FMA on this CPU";
  const auto c = double_column_disagreements();
  std::printf("double columns: %ld decided normwise, %ld left open; %ld disagreements\n", c.decided_normwise, c.open,
              c.bad);
  EXPECT_GT(c.decided_normwise, 500);
  EXPECT_EQ(c.open, 0);
  EXPECT_EQ(c.bad, 0);
  qc::detail::kernel_normwise_switch() = false;  // the x87 columns: all still agree
  const auto z = double_column_disagreements();
  qc::detail::kernel_normwise_switch() = true;
  EXPECT_EQ(z.decided_normwise, 0);
  EXPECT_EQ(z.open, c.open + c.decided_normwise);
  EXPECT_EQ(z.bad, 0);
}

TEST(MatrixKernels, DoubleColumnComparisonNegativeControl) {
  if (!(qc::detail::have_fma_kernel && qc::detail::use_fma_kernels())) GTEST_SKIP() << "no AVX2+FMA on this CPU";
  int n = 0;  // one matrix in 100 with its largest entry of column 0 one ulp off
  const auto c = double_column_disagreements([&n](qc::Mat3<double>& m) {
    if (++n % 100 != 0) return;
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(m(i, 0)) > std::abs(m(k, 0))) k = i;
    m(k, 0) = std::nextafter(m(k, 0), 2.0);
  });
  EXPECT_GT(c.bad, 2);
}

// rotate<double> decides what both of its double-double forms leave open
// (exact zeros of structured inputs) normwise on rotate_fma's value
// (rotate_fma_normwise, qc/simd_rotation.hpp), in qc::rotate and in the
// batch kernels' open lanes alike: on structured and sparse quaternions and
// structured vectors nothing is left to the x87 path, every result is within
// the normwise tolerance of the x87 path's (kernels off), and rotate_batch
// (1 x N and N x N) is qc::rotate bit for bit. Counts as above; `edit` may
// alter a qc::rotate result first (negative control).
namespace {
DoubleColumnCount double_rotate_disagreements(const std::function<void(qc::Vec3<double>&)>& edit = {}) {
  std::mt19937_64 g(43);
  const auto qs = qct::structured_quats<double>(g, 60);
  const std::vector<qc::Vec3<double>> vs = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, 0, -1},
                                            {1, 1, 0}, {0, 3, 4}, {1, 2, 3}, {0.5, 0, 0.5}, {0, -2, 0}};
  DoubleColumnCount c;
  for (const auto& q : qs) {
    std::vector<qc::Vec3<double>> on(vs.size()), batch(vs.size()), nxn(vs.size());
    const std::vector<qc::Quat<double>> qv(vs.size(), q);
    for (std::size_t k = 0; k < vs.size(); ++k) {
      const auto& v = vs[k];
      qc::Vec3<double> o;
      qc::detail::RotationDD m;
      if (!qc::detail::rotate_fma(q, v, o) && !(qc::detail::rotation_dd(q, m) && qc::detail::apply_dd(m, v.x, v.y, v.z, o)))
        ++(qc::detail::rotate_fma_normwise(q, v, o) ? c.decided_normwise : c.open);
      on[k] = qc::rotate(q, v);
      if (edit) edit(on[k]);
    }
    qc::rotate_batch(q, std::span<const qc::Vec3<double>>(vs), std::span<qc::Vec3<double>>(batch));
    qc::rotate_batch(std::span<const qc::Quat<double>>(qv), std::span<const qc::Vec3<double>>(vs),
                     std::span<qc::Vec3<double>>(nxn));
    qc::detail::fma_kernels_switch() = false;
    for (std::size_t k = 0; k < vs.size(); ++k) {
      const qc::Vec3<double> off = qc::rotate(q, vs[k]);
      c.bad += !normwise_close(on[k], off) + (std::memcmp(&on[k], &batch[k], sizeof off) != 0) +
               (std::memcmp(&on[k], &nxn[k], sizeof off) != 0);
    }
    qc::detail::fma_kernels_switch() = true;
  }
  return c;
}
}  // namespace

TEST(MatrixKernels, DoubleRotateDecidesStructuredInputs) {
  if (!(qc::detail::have_fma_kernel && qc::detail::use_fma_kernels())) GTEST_SKIP() << "no AVX2+FMA on this CPU";
  const auto c = double_rotate_disagreements();
  std::printf("rotate<double>: %ld decided normwise, %ld left open; %ld disagreements\n", c.decided_normwise, c.open,
              c.bad);
  EXPECT_GT(c.decided_normwise, 100);
  EXPECT_EQ(c.open, 0);
  EXPECT_EQ(c.bad, 0);
  qc::detail::kernel_normwise_switch() = false;  // the x87 path for them: still all agree
  const auto z = double_rotate_disagreements();
  qc::detail::kernel_normwise_switch() = true;
  EXPECT_EQ(z.decided_normwise, 0);
  EXPECT_EQ(z.bad, 0);
}

TEST(MatrixKernels, DoubleRotateComparisonNegativeControl) {
  if (!(qc::detail::have_fma_kernel && qc::detail::use_fma_kernels())) GTEST_SKIP() << "no AVX2+FMA on this CPU";
  int n = 0;  // one result in 50 with x one ulp off
  const auto c = double_rotate_disagreements([&n](qc::Vec3<double>& r) {
    if (++n % 50 == 0) r.x = std::nextafter(r.x, 2.0);
  });
  EXPECT_GT(c.bad, 5);
}
