// qc/batch.hpp: the batch forms give exactly the per-element results they
// promise (bitwise, every SIMD kernel against the scalar loop), the same
// accuracy class as qc::rotate, and the per-element bad-input contract.
// (Accuracy against the MPFR reference: the gate's rotate:batch,
// rotate:batch_soa, rotate:batch_nxn, mul:batch and from_matrix:batch
// cells, subjects/qc.cpp.)
#include <gtest/gtest.h>

#include <array>
#include <cfenv>
#include <cmath>
#include <cstdio>
#include <bit>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "qc/batch.hpp"
#include "test_common.hpp"

namespace {

template <class T>
class Batch : public ::testing::Test {};
TYPED_TEST_SUITE(Batch, qct::Types);

template <class T>
bool same_bits(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}
template <class T>
bool same_bits(const qc::Vec3<T>& a, const qc::Vec3<T>& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}
// Bit for bit, NaNs included (their sign and payload too).
template <class T>
bool identical(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
template <class T>
bool all_nan(const qc::Vec3<T>& a) {
  return std::isnan(a.x) && std::isnan(a.y) && std::isnan(a.z);
}

template <class T>
qc::Quat<T> random_quat(std::mt19937_64& g, double scale = 1) {
  std::normal_distribution<double> nd;
  double c[4], n = 0;
  for (double& x : c) x = nd(g), n += x * x;
  n = std::sqrt(n) / scale;
  return {T(c[0] / n), T(c[1] / n), T(c[2] / n), T(c[3] / n)};
}
template <class T>
std::vector<qc::Vec3<T>> random_vecs(std::mt19937_64& g, std::size_t n) {
  std::uniform_real_distribution<double> u(-4, 4);
  std::vector<qc::Vec3<T>> v(n);
  for (auto& e : v) e = {T(u(g)), T(u(g)), T(u(g))};
  return v;
}

struct Soa {
  template <class T>
  static void run(const qc::Quat<T>& q, const std::vector<qc::Vec3<T>>& v, std::vector<qc::Vec3<T>>& out) {
    const std::size_t n = v.size();
    std::vector<T> x(n), y(n), z(n), ox(n), oy(n), oz(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = v[i].x, y[i] = v[i].y, z[i] = v[i].z;
    qc::rotate_batch(q, qc::Vec3SoaConst<T>{x.data(), y.data(), z.data(), n}, qc::Vec3Soa<T>{ox.data(), oy.data(), oz.data(), n});
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = {ox[i], oy[i], oz[i]};
  }
};

// Every length 0..37 (the SoA kernel takes blocks of 4, the rest is the scalar
// tail): AoS, SoA and one-element-at-a-time (always the scalar path) agree
// bitwise, and each result is within 1 ulp (normwise) of qc::rotate's.
TYPED_TEST(Batch, rotate_1xN_layouts_agree_bitwise_and_match_rotate) {
  using T = TypeParam;
  std::mt19937_64 g(7);
  long compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto q = random_quat<T>(g, trial % 3 == 0 ? 1.0009 : 1.0);
    for (std::size_t n = 0; n <= 37; n += (trial % 5) + 1) {
      const auto v = random_vecs<T>(g, n);
      std::vector<qc::Vec3<T>> aos(n), soa;
      qc::rotate_batch(q, std::span<const qc::Vec3<T>>(v), std::span<qc::Vec3<T>>(aos));
      Soa::run(q, v, soa);
      for (std::size_t i = 0; i < n; ++i) {
        qc::Vec3<T> one;
        qc::rotate_batch(q, std::span<const qc::Vec3<T>>(&v[i], 1), std::span<qc::Vec3<T>>(&one, 1));
        ASSERT_TRUE(same_bits(aos[i], soa[i])) << "n=" << n << " i=" << i;
        ASSERT_TRUE(same_bits(aos[i], one)) << "n=" << n << " i=" << i;
        const auto r = qc::rotate(q, v[i]);
        const qct::LD err = std::max({std::fabs(qct::LD(aos[i].x) - r.x), std::fabs(qct::LD(aos[i].y) - r.y),
                                      std::fabs(qct::LD(aos[i].z) - r.z)});
        const qct::LD mag = std::sqrt(qct::LD(r.x) * r.x + qct::LD(r.y) * r.y + qct::LD(r.z) * r.z);
        ASSERT_LE(err, qct::ulp_of<T>(mag)) << "n=" << n << " i=" << i;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 1000);
}

// Contract, per element: a non-finite v[i] makes out[i] all NaN and leaves the
// other elements as they would be; a non-finite q makes every out[i] all NaN;
// out may alias v.
TYPED_TEST(Batch, rotate_1xN_contract) {
  using T = TypeParam;
  const T inf = std::numeric_limits<T>::infinity(), nan = std::numeric_limits<T>::quiet_NaN();
  std::mt19937_64 g(11);
  const auto q = random_quat<T>(g);
  auto v = random_vecs<T>(g, 13);
  std::vector<qc::Vec3<T>> clean(v.size());
  qc::rotate_batch(q, std::span<const qc::Vec3<T>>(v), std::span<qc::Vec3<T>>(clean));
  v[1].x = inf, v[5].y = -inf, v[9].z = nan, v[12].x = inf;  // 12: in the scalar tail
  // -NaN with a payload (an input NaN's bits must not come through), in the
  // first block of 4 and of 8.
  const T neg_nan = sizeof(T) == 4 ? T(std::bit_cast<float>(0xffd00001u))
                                   : T(std::bit_cast<double>(0xfffa000000000001ULL));
  v[2].z = neg_nan, v[6].x = neg_nan;
  bool& fma = qc::detail::fma_kernels_switch();
  bool& avx512 = qc::detail::avx512_kernels_switch();
  const bool fma_was = fma, avx512_was = avx512;
  // The kernels as the CPU allows, without AVX-512, and without FMA (the AVX
  // kernel; the SSE2 one where the CPU has no AVX).
  for (const auto& [f, a] : {std::pair{true, true}, std::pair{true, false}, std::pair{false, false}})
  for (int layout = 0; layout < 2; ++layout) {
    fma = f, avx512 = a;
    std::vector<qc::Vec3<T>> out(v.size());
    if (layout == 0)
      qc::rotate_batch(q, std::span<const qc::Vec3<T>>(v), std::span<qc::Vec3<T>>(out));
    else
      Soa::run(q, v, out);
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i == 1 || i == 2 || i == 5 || i == 6 || i == 9 || i == 12) {
        EXPECT_TRUE(all_nan(out[i])) << "layout " << layout << " i=" << i;
        // The NaNs too are the per-element op's (the float kernels once
        // decided these lanes themselves: an input NaN's bits, or the CPU's
        // default -NaN from Inf - Inf).
        EXPECT_TRUE(identical(out[i], qc::rotate(q, v[i])))
            << "fma " << f << " avx512 " << a << " layout " << layout << " i=" << i;
      } else {
        EXPECT_TRUE(same_bits(out[i], clean[i])) << "layout " << layout << " i=" << i;
      }
    }
  }
  fma = fma_was, avx512 = avx512_was;
  std::vector<qc::Vec3<T>> out(v.size());
  qc::rotate_batch(qc::Quat<T>{T(0), nan, T(0), T(1)}, std::span<const qc::Vec3<T>>(clean), std::span<qc::Vec3<T>>(out));
  for (const auto& o : out) EXPECT_TRUE(all_nan(o));
  // In place.
  auto w = clean;
  std::vector<qc::Vec3<T>> expect(w.size());
  qc::rotate_batch(q, std::span<const qc::Vec3<T>>(w), std::span<qc::Vec3<T>>(expect));
  qc::rotate_batch(q, std::span<const qc::Vec3<T>>(w), std::span<qc::Vec3<T>>(w));
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_TRUE(same_bits(w[i], expect[i]));
}

// Results that round to -0 keep their sign in every position (the SSE2 block
// and the scalar tail; review finding: the kernel added the contract term
// after rounding and turned -0 into +0).
TYPED_TEST(Batch, rotate_1xN_negative_zero_in_every_lane) {
  using T = TypeParam;
  // cos(angle) = -0.3: x' = -0.3 * denorm_min rounds to -0.
  const qc::Quat<T> q = qc::from_axis_angle(qc::Vec3<T>{0, 0, 1}, std::acos(T(-0.3)));
  const std::vector<qc::Vec3<T>> v(7, qc::Vec3<T>{std::numeric_limits<T>::denorm_min(), 0, 0});
  std::vector<qc::Vec3<T>> aos(v.size()), soa;
  qc::rotate_batch(q, std::span<const qc::Vec3<T>>(v), std::span<qc::Vec3<T>>(aos));
  Soa::run(q, v, soa);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_TRUE(same_bits(aos[i], soa[i])) << i;
    EXPECT_TRUE(same_bits(aos[i], aos[0])) << i;
    EXPECT_TRUE(aos[i].x == T(0) && std::signbit(aos[i].x)) << i;
  }
}

// Every SoA kernel (AVX-512 and AVX where the CPU has them, and the SSE2 one,
// which the dispatch skips on such a CPU) and the AoS kernels (AVX-512 and
// AVX, lanes transposed in and out) are bitwise equal to the scalar loop,
// non-finite lanes and -0 results included. n = 68: the dispatch runs 64
// elements in AVX-512 blocks of 8 and the last 4 in AVX2+FMA (AVX without
// FMA). (The AVX2+FMA kernels on their own: fma_1xn_kernels_equal_scalar_bitwise.)
TEST(BatchKernels, avx_and_sse2_equal_scalar_bitwise) {
  if constexpr (qc::detail::have_soa_kernel) {
    std::mt19937_64 g(17);
    const std::size_t n = 68;
    std::vector<float> x(n), y(n), z(n);
    std::uniform_real_distribution<double> u(-8, 8);
    for (std::size_t i = 0; i < n; ++i) x[i] = float(u(g)), y[i] = float(u(g)), z[i] = float(u(g));
    x[5] = std::numeric_limits<float>::infinity(), y[17] = std::numeric_limits<float>::quiet_NaN();
    x[40] = std::numeric_limits<float>::denorm_min(), y[40] = 0, z[40] = 0;
    for (int trial = 0; trial < 50; ++trial) {
      const auto q = trial == 0 ? qc::from_axis_angle(qc::Vec3<float>{0, 0, 1}, std::acos(-0.3f))
                                : random_quat<float>(g, trial % 2 ? 1.0 : 1.0007);
      const qc::detail::RotationW<float> r(q);
      const qc::Vec3SoaConst<float> in{x.data(), y.data(), z.data(), n};
      std::vector<float> ax(n), ay(n), az(n), sx(n), sy(n), sz(n);
      std::vector<float> vx(n), vy(n), vz(n);
      qc::detail::rotate_soa_sse2(r, in, qc::Vec3Soa<float>{sx.data(), sy.data(), sz.data(), n}, n);
      qc::detail::rotate_soa_f4(r, in, qc::Vec3Soa<float>{ax.data(), ay.data(), az.data(), n}, n);
      std::vector<qc::Vec3<float>> aos(n), aos_out(n), aos_disp(n), aos512(n);
      for (std::size_t i = 0; i < n; ++i) aos[i] = {x[i], y[i], z[i]};
      EXPECT_EQ(qc::detail::rotate_aos_f4(r, aos.data(), aos_disp.data(), n), qc::detail::cpu_has_avx() ? n : 0);
      if (qc::detail::cpu_has_avx512()) qc::detail::rotate_aos_avx512(r, aos.data(), aos512.data(), 64);
      if (qc::detail::cpu_has_avx()) {
        qc::detail::rotate_soa_avx(r, in, qc::Vec3Soa<float>{vx.data(), vy.data(), vz.data(), n}, n);
        qc::detail::rotate_aos_avx(r, aos.data(), aos_out.data(), n);
      }
      for (std::size_t i = 0; i < n; ++i) {
        const auto e = r.apply(x[i], y[i], z[i]);
        ASSERT_TRUE(same_bits(qc::Vec3<float>{sx[i], sy[i], sz[i]}, e)) << "sse2 trial " << trial << " i " << i;
        ASSERT_TRUE(same_bits(qc::Vec3<float>{ax[i], ay[i], az[i]}, e)) << "dispatched trial " << trial << " i " << i;
        if (qc::detail::cpu_has_avx()) {
          ASSERT_TRUE(same_bits(qc::Vec3<float>{vx[i], vy[i], vz[i]}, e)) << "avx trial " << trial << " i " << i;
          ASSERT_TRUE(same_bits(aos_out[i], e)) << "avx aos trial " << trial << " i " << i;
          ASSERT_TRUE(same_bits(aos_disp[i], e)) << "dispatched aos trial " << trial << " i " << i;
        }
        if (qc::detail::cpu_has_avx512() && i < 64) {
          ASSERT_TRUE(same_bits(aos512[i], e)) << "avx-512 aos trial " << trial << " i " << i;
        }
      }
    }
    std::printf("SoA kernel dispatched: %s\n", qc::detail::cpu_has_avx512()   ? "AVX-512 + AVX2+FMA or AVX"
                                                 : qc::detail::use_fma_kernels() ? "AVX2+FMA"
                                                 : qc::detail::cpu_has_avx()     ? "AVX"
                                                                                 : "SSE2");
  }
}

// Lanes that Ziv's test leaves open, in either half of a block of 8: q =
// (1, 0, 0, 2) turns (0, 5, 5 * 2^-25) into (0, 3 - 2^-23, 4 + 3 * 2^-25)
// exactly, and 3 - 2^-23 is the midpoint between 3 - 2^-22 and 3; the tie
// goes to the even 3 (the settle path decides it exactly).
TEST(BatchKernels, open_lanes_settled_in_every_position) {
  if constexpr (qc::detail::have_soa_kernel) {
    const qc::Quat<float> q{1, 0, 0, 2};
    for (std::size_t pos = 0; pos < 16; ++pos) {
      std::vector<float> x(16, 0.25f), y(16, -1.5f), z(16, 2.0f);
      x[pos] = 0, y[pos] = 5, z[pos] = 0x5p-25f;
      std::vector<float> ox(16), oy(16), oz(16);
      qc::rotate_batch(q, qc::Vec3SoaConst<float>{x.data(), y.data(), z.data(), 16},
                       qc::Vec3Soa<float>{ox.data(), oy.data(), oz.data(), 16});
      EXPECT_EQ(oy[pos], 3.0f) << pos;
      EXPECT_EQ(oz[pos], 4.0f) << pos;
      std::vector<qc::Vec3<float>> aos(16), aos_out(16);
      for (std::size_t i = 0; i < 16; ++i) aos[i] = {x[i], y[i], z[i]};
      qc::rotate_batch(q, std::span<const qc::Vec3<float>>(aos), std::span<qc::Vec3<float>>(aos_out));
      EXPECT_EQ(aos_out[pos].y, 3.0f) << "aos " << pos;
      EXPECT_EQ(aos_out[pos].z, 4.0f) << "aos " << pos;
      for (std::size_t i = 0; i < 16; ++i)
        EXPECT_TRUE(same_bits(qc::Vec3<float>{ox[i], oy[i], oz[i]}, qc::rotate(q, qc::Vec3<float>{x[i], y[i], z[i]})))
            << pos << " " << i;
    }
  }
}

// A vector nearly perpendicular to row `row` of q's matrix: component `row`
// of the rotated vector is then tiny (2^-40 .. 2^-5 of |v|), which Ziv's
// test leaves open and the normwise rounding decides -- where a path that
// rounded its products and sums differently (an FMA) would show (review
// finding: the scalar fallback inlined into the AVX-512 kernel did).
qc::Vec3<float> near_perpendicular(const qc::Quat<float>& q, int row, std::mt19937& g) {
  std::normal_distribution<double> u;
  std::uniform_int_distribution<int> ex(-40, -5);
  const qc::detail::RotationW<float> r(q);
  const double R[3][3] = {{r.m00, r.m01, r.m02}, {r.m10, r.m11, r.m12}, {r.m20, r.m21, r.m22}};
  const double* w = R[row];
  const double a[3] = {u(g), u(g), u(g)}, t = std::ldexp(u(g), ex(g));
  return {float(w[1] * a[2] - w[2] * a[1] + t * w[0]), float(w[2] * a[0] - w[0] * a[2] + t * w[1]),
          float(w[0] * a[1] - w[1] * a[0] + t * w[2])};
}

// The AVX2+FMA 1 x N kernels (rotate_soa_fma, rotate_aos_fma), which round
// their products otherwise than the scalar loop (FMAs) and leave non-finite
// vectors (and zero ones whose t is -0) to it: bitwise RotationW::apply's
// results, NaNs' bits included, on hard values (zeros of both signs, +-Inf,
// NaNs of both signs, subnormals, wide exponents, components near FLT_MAX
// whose rotation overflows), random vectors and nearly perpendicular ones
// (a tiny component, which the scalar loop rounds normwise where its test
// fails), in place too (AoS and SoA); and they decide nearly every random lane themselves
// (so the comparison is of their arithmetic) and leave tiny components open.
// `scale` multiplies the kernels' results before the comparison (1: none).
long fma_1xn_disagreements(float scale, std::size_t& open_random, std::size_t& open_perpendicular) {
  qct::HardValues<float> val(29);
  std::mt19937 g(61);
  std::mt19937_64 gq(67);
  std::normal_distribution<float> nd;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  long bad = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const qc::Quat<float> q = trial % 3 ? random_quat<float>(gq, 1.0 + (trial % 5) * 0.25)
                                        : qc::Quat<float>{val(), val(), val(), val()};
    if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w))) continue;
    const qc::detail::RotationW<float> r(q);
    const std::size_t n = trial % 8 < 4 ? 64 : 68;  // 68: the kernels' last step is one block of 4
    std::vector<qc::Vec3<float>> v(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (trial % 4 == 0) v[i] = {val(), val(), val()};
      else if (trial % 4 == 1) v[i] = near_perpendicular(q, int(i % 3), g);
      else v[i] = {nd(g), nd(g), nd(g)};
    }
    if (trial % 4 == 0) {
      v[1] = {0.0f, -0.0f, 0.0f}, v[6] = {-0.0f, -0.0f, -0.0f}, v[11] = {-nan, 1.0f, 2.0f};
      v[12] = {1.0f, std::numeric_limits<float>::infinity(), 0.0f}, v[17] = {0.5f, 0.25f, nan};
      const float big = std::numeric_limits<float>::max();
      v[20] = {big, -big * 0.6f, 0.0f}, v[21] = {big * 0.9f, big * 0.9f, -big * 0.9f}, v[22] = {-big, 0.0f, big};
    }
    std::vector<float> x(n), y(n), z(n), ox(n), oy(n), oz(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = v[i].x, y[i] = v[i].y, z[i] = v[i].z;
    std::vector<qc::Vec3<float>> aos(n), in_place = v;
    std::size_t* open = trial % 4 == 1 ? &open_perpendicular : trial % 4 >= 2 ? &open_random : nullptr;
    qc::detail::rotate_soa_fma(r, qc::Vec3SoaConst<float>{x.data(), y.data(), z.data(), n},
                               qc::Vec3Soa<float>{ox.data(), oy.data(), oz.data(), n}, n, open);
    qc::detail::rotate_aos_fma(r, v.data(), aos.data(), n, open);
    qc::detail::rotate_aos_fma(r, in_place.data(), in_place.data(), n);
    std::vector<float> ix = x, iy = y, iz = z;  // SoA in place
    qc::detail::rotate_soa_fma(r, qc::Vec3SoaConst<float>{ix.data(), iy.data(), iz.data(), n},
                               qc::Vec3Soa<float>{ix.data(), iy.data(), iz.data(), n}, n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto e = r.apply(v[i].x, v[i].y, v[i].z);
      bad += !identical(qc::Vec3<float>{ix[i], iy[i], iz[i]}, e);
      const qc::Vec3<float> soa{ox[i] * scale, oy[i] * scale, oz[i] * scale};
      bad += !identical(soa, e) + !identical(qc::Vec3<float>{aos[i].x * scale, aos[i].y * scale, aos[i].z * scale}, e) +
             !identical(in_place[i], e);
    }
  }
  return bad;
}

TEST(BatchKernels, fma_1xn_kernels_equal_scalar_bitwise) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA";
  std::size_t open_random = 0, open_perpendicular = 0;
  EXPECT_EQ(fma_1xn_disagreements(1.0f, open_random, open_perpendicular), 0);
  // 150 trials of each kind, 64 or 68 vectors, counted twice (SoA and AoS).
  const std::size_t lanes = 2 * 75 * (64 + 68);
  std::printf("AVX2+FMA 1 x N kernels: %zu of %zu random lanes open, %zu of %zu nearly perpendicular\n",
              open_random, 2 * lanes, open_perpendicular, lanes);
  EXPECT_LE(open_random, 2 * lanes / 1000);
  EXPECT_GE(open_perpendicular, lanes / 2);
}

TEST(BatchKernels, fma_1xn_comparison_negative_control) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2+FMA";
  std::size_t open_random = 0, open_perpendicular = 0;
  // One ulp up in every component of the kernels' results (NaNs stay NaN).
  const long caught = fma_1xn_disagreements(1.0f + 0x1p-23f, open_random, open_perpendicular);
  std::printf("one ulp up: %ld of %d scaled SoA and AoS results differ\n", caught, 2 * 300 * (64 + 68));
  EXPECT_GT(caught, 10000);
}

// The N x N paths under test: rotate_batch (whatever kernel the CPU has),
// and each kernel on its own (the AVX2 one also runs on an AVX-512 CPU).
using NxN = std::function<void(const std::vector<qc::Quat<float>>&, const std::vector<qc::Vec3<float>>&,
                               std::vector<qc::Vec3<float>>&, std::size_t*)>;
void nxn_batch(const std::vector<qc::Quat<float>>& q, const std::vector<qc::Vec3<float>>& v,
               std::vector<qc::Vec3<float>>& out, std::size_t*) {
  qc::rotate_batch(std::span<const qc::Quat<float>>(q), std::span<const qc::Vec3<float>>(v),
                   std::span<qc::Vec3<float>>(out));
}
template <int Lanes>
void nxn_kernel(const std::vector<qc::Quat<float>>& q, const std::vector<qc::Vec3<float>>& v,
                std::vector<qc::Vec3<float>>& out, std::size_t* open) {
  const std::size_t n = std::min(q.size(), v.size()), head = n - n % Lanes;
  if constexpr (Lanes == 8)
    qc::detail::rotate_nxn_avx512(q.data(), v.data(), out.data(), head, open);
  else
    qc::detail::rotate_nxn_avx2(q.data(), v.data(), out.data(), head, open);
  for (std::size_t i = head; i < n; ++i) out[i] = qc::rotate(q[i], v[i]);
}
// The kernels this CPU can run, by name.
std::vector<std::pair<const char*, NxN>> nxn_kernels() {
  std::vector<std::pair<const char*, NxN>> k;
  if (qc::detail::cpu_has_avx512()) k.emplace_back("AVX-512", nxn_kernel<8>);
  if (qc::detail::use_fma_kernels()) k.emplace_back("AVX2+FMA", nxn_kernel<4>);
  return k;
}

// An N x N path against qc::rotate element by element, bitwise, on inputs
// that make it hard: zeros of both signs (a zero q is the identity), small
// integers, wide exponents, non-unit q, NaN and +-Inf in q and in v (those
// lanes must come out all NaN, as qc::rotate's), in place too. Returns the
// disagreements; `edit` may alter the batch results first (negative control).
long nxn_disagreements(const std::function<void(std::vector<qc::Vec3<float>>&)>& edit = {},
                       const NxN& run = nxn_batch) {
  qct::HardValues<float> val(23);
  std::mt19937 gp(41);
  std::normal_distribution<float> nd;

  long bad = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = 8 * std::size_t(1 + trial % 7) + std::size_t(trial % 5);
    std::vector<qc::Quat<float>> q(n);
    std::vector<qc::Vec3<float>> v(n), out(n);
    for (std::size_t i = 0; i < n; ++i) {
      q[i] = {val(), val(), val(), val()}, v[i] = {val(), val(), val()};
      if (trial % 2 == 1)  // random q, v nearly perpendicular to a row of its matrix
        q[i] = {nd(gp), nd(gp), nd(gp), nd(gp)}, v[i] = near_perpendicular(q[i], int(i % 3), gp);
    }
    if (trial % 3 == 0) q[std::size_t(trial) % n].y = std::numeric_limits<float>::infinity();
    if (trial % 4 == 0) v[std::size_t(trial * 7) % n].z = std::numeric_limits<float>::quiet_NaN();
    if (trial % 5 == 0) q[std::size_t(trial * 3) % n] = qc::Quat<float>{0, 0, 0, 0};
    // Every component of v and q non-finite somewhere (an Inf in z of v
    // once escaped a kernel whose bound left |z| out: the review's mutant).
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    if (trial % 6 == 1) v[std::size_t(trial * 5) % n] = {inf, 1.0f, 2.0f};
    if (trial % 6 == 2) v[std::size_t(trial * 5) % n] = {1.0f, -inf, 2.0f};
    if (trial % 6 == 3) v[std::size_t(trial * 5) % n] = {1.0f, 2.0f, -inf};
    if (trial % 6 == 4) v[std::size_t(trial * 5) % n].x = nan;
    if (trial % 7 == 1) q[std::size_t(trial * 11) % n].w = nan;
    if (trial % 7 == 2) q[std::size_t(trial * 11) % n].x = -inf;
    auto in_place = v;
    run(q, v, out, nullptr);
    run(q, in_place, in_place, nullptr);
    if (edit) edit(out);
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = qc::rotate(q[i], v[i]);
      bad += !identical(out[i], r) + !identical(in_place[i], r);
      const bool finite = std::isfinite(q[i].x) && std::isfinite(q[i].y) && std::isfinite(q[i].z) &&
                          std::isfinite(q[i].w) && std::isfinite(v[i].x) && std::isfinite(v[i].y) &&
                          std::isfinite(v[i].z);
      if (!finite) bad += !all_nan(out[i]) + !all_nan(in_place[i]);
    }
  }
  return bad;
}

TEST(BatchKernels, nxn_kernel_equals_rotate_bitwise) {
  EXPECT_EQ(nxn_disagreements(), 0);
  for (const auto& [name, run] : nxn_kernels()) EXPECT_EQ(nxn_disagreements({}, run), 0) << name;
  // The kernels are what ran (where the CPU has them).
  std::mt19937 g(43);
  std::normal_distribution<float> nd;
  std::vector<qc::Quat<float>> q(22);
  std::vector<qc::Vec3<float>> v(22), out(22);
  for (std::size_t i = 0; i < 22; ++i) q[i] = {nd(g), nd(g), nd(g), nd(g)}, v[i] = {nd(g), nd(g), nd(g)};
  const std::size_t done = qc::detail::rotate_nxn_f4(q.data(), v.data(), out.data(), 22);
  // Blocks of 8 with AVX-512, then of 4 with AVX2+FMA (kernels switched on).
  const bool avx512 = qc::detail::cpu_has_avx512(), fma = qc::detail::use_fma_kernels();
  EXPECT_EQ(done, fma ? 20u : avx512 ? 16u : 0u);
  if (!avx512 && !fma) std::printf("no AVX2+FMA: the N x N form is the per-element loop here\n");
}

// The N x N kernel decides nearly every lane of random rotations (its wider
// Ziv bound, 3 err_per_l1, leaves ~2^-21 of them open in theory), so the
// bitwise comparison above compares its own arithmetic, not qc::rotate's
// with itself; and it leaves open the tiny component of nearly perpendicular
// vectors (2^-40 .. 2^-5 of |v|, which its 96u |v|_1 bound covers mostly).
TEST(BatchKernels, nxn_kernel_decides_random_lanes) {
  const auto kernels = nxn_kernels();
  if (kernels.empty()) GTEST_SKIP() << "no N x N kernel on this CPU";
  std::mt19937 g(53);
  std::normal_distribution<float> nd;
  const std::size_t n = 80000;
  std::vector<qc::Quat<float>> q(n);
  std::vector<qc::Vec3<float>> v(n), w(n), out(n);
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = {nd(g), nd(g), nd(g), nd(g)}, v[i] = {nd(g), nd(g), nd(g)};
    w[i] = near_perpendicular(q[i], int(i % 3), g);
  }
  for (const auto& [name, run] : kernels) {
    std::size_t open_random = 0, open_perpendicular = 0;
    run(q, v, out, &open_random);
    run(q, w, out, &open_perpendicular);
    std::printf("N x N %s kernel: %zu of %zu random lanes open, %zu of %zu nearly perpendicular\n", name,
                open_random, n, open_perpendicular, n);
    EXPECT_LE(open_random, n / 1000) << name;
    EXPECT_GE(open_perpendicular, n / 2) << name;
  }
}

// The N x N kernel against a scalar path rounded otherwise: RotationW's
// matrix applied with FMAs (what -mfma makes of RotationW::apply), and that
// value's own Ziv test with RotationW's bound. Wherever that test decides,
// the kernel's floats must be the same (its wider bound covers any such
// path's value). With `sloppy`, the FMA path's plain roundings are compared
// where its test does not decide too, which these inputs (nearly
// perpendicular vectors, whose tiny components are open) must catch.
long fma_path_disagreements(bool sloppy, const NxN& run) {
  std::mt19937 g(59);
  std::normal_distribution<float> nd;
  const std::size_t n = 40000;
  std::vector<qc::Quat<float>> q(n);
  std::vector<qc::Vec3<float>> v(n), out(n);
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = {nd(g), nd(g), nd(g), nd(g)};
    v[i] = i % 2 ? near_perpendicular(q[i], int(i % 3), g) : qc::Vec3<float>{nd(g), nd(g), nd(g)};
  }
  run(q, v, out, nullptr);
  long bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const qc::detail::RotationW<float> r(q[i]);
    const double x = v[i].x, y = v[i].y, z = v[i].z;
    const double t[3] = {std::fma(r.m02, z, std::fma(r.m01, y, r.m00 * x)),
                         std::fma(r.m12, z, std::fma(r.m11, y, r.m10 * x)),
                         std::fma(r.m22, z, std::fma(r.m21, y, r.m20 * x))};
    const double e = r.err_per_l1 * ((std::abs(x) + std::abs(y)) + std::abs(z));
    const float o[3] = {out[i].x, out[i].y, out[i].z};
    for (int c = 0; c < 3; ++c) {
      const float lo = float(t[c] - e), hi = float(t[c] + e);
      if (same_bits(lo, hi) || sloppy) bad += !same_bits(sloppy ? float(t[c]) : lo, o[c]);
    }
  }
  return bad;
}

TEST(BatchKernels, nxn_kernel_agrees_with_an_fma_scalar_path_where_it_decides) {
  const auto kernels = nxn_kernels();
  if (kernels.empty()) GTEST_SKIP() << "no N x N kernel on this CPU";
  for (const auto& [name, run] : kernels) EXPECT_EQ(fma_path_disagreements(false, run), 0) << name;
}

TEST(BatchKernels, fma_path_comparison_negative_control) {
  const auto kernels = nxn_kernels();
  if (kernels.empty()) GTEST_SKIP() << "no N x N kernel on this CPU";
  for (const auto& [name, run] : kernels) {
    const long caught = fma_path_disagreements(true, run);
    std::printf("%s: the FMA path's undecided roundings differ in %ld of 120000 components\n", name, caught);
    EXPECT_GT(caught, 100) << name;
  }
}

// The 1 x N kernels (AoS and SoA) on the same nearly perpendicular vectors:
// bitwise the scalar loop. With `nudge` the scalar loop's matrix entries are
// moved by one double ulp each -- what rounding them differently (an FMA)
// amounts to -- and these inputs must show it (negative control).
long normwise_disagreements(bool nudge) {
  std::mt19937 g(47);
  std::normal_distribution<float> nd;
  long bad = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const qc::Quat<float> q{nd(g), nd(g), nd(g), nd(g)};
    std::vector<qc::Vec3<float>> v(24), aos(24);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = near_perpendicular(q, int(i % 3), g);
    qc::rotate_batch(q, std::span<const qc::Vec3<float>>(v), std::span<qc::Vec3<float>>(aos));
    std::vector<qc::Vec3<float>> soa;
    Soa::run(q, v, soa);
    qc::detail::RotationW<float> r(q);
    if (nudge)
      for (double* m : {&r.m00, &r.m01, &r.m02, &r.m10, &r.m11, &r.m12, &r.m20, &r.m21, &r.m22})
        *m = std::nextafter(*m, 2.0);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto e = r.apply(v[i].x, v[i].y, v[i].z);
      bad += !same_bits(aos[i], e) + !same_bits(soa[i], e);
    }
  }
  return bad;
}

TEST(BatchKernels, open_lanes_rounded_normwise_as_the_scalar_loop) { EXPECT_EQ(normwise_disagreements(false), 0); }

TEST(BatchKernels, normwise_comparison_negative_control) {
  const long caught = normwise_disagreements(true);
  std::printf("one-ulp matrix entries: %ld of 144000 comparisons differ\n", caught);
  EXPECT_GT(caught, 100);
}

TEST(BatchKernels, nxn_comparison_negative_control) {
  std::vector<std::pair<const char*, NxN>> paths = nxn_kernels();
  paths.emplace_back("rotate_batch", nxn_batch);
  for (const auto& [name, run] : paths) {
    int calls = 0;  // one batch in 10 has one element 1 ulp off in y
    EXPECT_GE(nxn_disagreements(
                  [&calls](std::vector<qc::Vec3<float>>& out) {
                    if (++calls % 10 == 0) out[1].y = std::nextafter(out[1].y, std::numeric_limits<float>::infinity());
                  },
                  run),
              30)
        << name;
  }
}

// mul_batch's kernels (AVX-512 blocks of 8, AVX2 blocks of 4: `kernel`)
// against qc::mul element by element, bitwise, on hard inputs: zeros of both signs, small integers
// (exact products, ties), exponents across the type's range (products that
// overflow to Inf or fall below the subnormals), NaN and Inf, out = p and
// out = q. Returns the disagreements; `edit` may alter the results first
// (negative control). `open` counts the lanes the kernel left to qc::mul.
template <class T>
using MulKernelT = void (*)(const qc::Quat<T>*, const qc::Quat<T>*, qc::Quat<T>*, std::size_t, std::size_t*);
using MulKernel = MulKernelT<float>;
template <class T>
long mul_n_disagreements(MulKernelT<T> kernel,
                         const std::function<void(std::vector<qc::Quat<std::type_identity_t<T>>>&)>& edit = {},
                         std::size_t* open = nullptr) {
  qct::HardValues<T> val(29);
  long bad = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = 8 * std::size_t(1 + trial % 7);
    std::vector<qc::Quat<T>> p(n), q(n), out(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = {val(), val(), val(), val()}, q[i] = {val(), val(), val(), val()};
    if (trial % 3 == 0) p[std::size_t(trial) % n].z = std::numeric_limits<T>::infinity();
    if (trial % 4 == 0)  // -NaN, payload
      q[std::size_t(trial * 7) % n].w = sizeof(T) == 4 ? T(std::bit_cast<float>(0xffc01234u))
                                                       : T(std::bit_cast<double>(0xfff8000000001234ULL));
    if (trial % 4 == 1) q = p;  // squares: every product of a component with itself
    auto in_p = p, in_q = q, both = p;
    kernel(p.data(), q.data(), out.data(), n, open);
    kernel(in_p.data(), q.data(), in_p.data(), n, nullptr);
    kernel(p.data(), in_q.data(), in_q.data(), n, nullptr);
    kernel(both.data(), both.data(), both.data(), n, nullptr);  // out = p = q
    if (edit) edit(out);
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = qc::mul(p[i], q[i]);
      bad += !identical(out[i], r) + !identical(in_p[i], r) + !identical(in_q[i], r) +
             !identical(both[i], qc::mul(p[i], p[i]));
    }
  }
  return bad;
}

// The kernels this CPU runs (AVX2 with FMA: 4 lanes; AVX-512 as well: 8).
std::vector<std::pair<int, MulKernel>> mul_kernels() {
  std::vector<std::pair<int, MulKernel>> k;
  if (!qc::detail::use_fma_kernels()) return k;
  k.emplace_back(4, [](const qc::Quat<float>* p, const qc::Quat<float>* q, qc::Quat<float>* o, std::size_t n,
                       std::size_t* open) { qc::detail::mul_n_avx2(p, q, o, n, open); });
  if (qc::detail::cpu_has_avx512())
    k.emplace_back(8, [](const qc::Quat<float>* p, const qc::Quat<float>* q, qc::Quat<float>* o, std::size_t n,
                         std::size_t* open) { qc::detail::mul_n_avx512(p, q, o, n, open); });
  return k;
}

TEST(BatchKernels, mul_n_kernel_equals_mul_bitwise) {
  if (mul_kernels().empty()) GTEST_SKIP() << "no AVX2 and FMA";
  for (const auto& [lanes, kernel] : mul_kernels()) {
  std::size_t open = 0;
  EXPECT_EQ(mul_n_disagreements(kernel, {}, &open), 0) << lanes << " lanes";
  std::printf("mul_n kernel, %d lanes: %zu hard lanes left to qc::mul\n", lanes, open);
  EXPECT_GT(open, 0u);  // the fallback ran too (NaN, Inf, exact ties)
  // Random (not normalised) quaternions: the kernel decides (nearly) every
  // lane.
  std::mt19937 g(61);
  std::normal_distribution<float> nd;
  const std::size_t n = 80000;
  std::vector<qc::Quat<float>> p(n), q(n), out(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = {nd(g), nd(g), nd(g), nd(g)}, q[i] = {nd(g), nd(g), nd(g), nd(g)};
  std::size_t open_random = 0;
  kernel(p.data(), q.data(), out.data(), n, &open_random);
  std::printf("mul_n kernel, %d lanes: %zu of %zu random lanes open\n", lanes, open_random, n);
  EXPECT_LE(open_random, n / 1000);
  long bad_random = 0;
  for (std::size_t i = 0; i < n; ++i) bad_random += !identical(out[i], qc::mul(p[i], q[i]));
  EXPECT_EQ(bad_random, 0);
  // Squares p p of quarter turns about ~z, pz = pw (w = pw^2 - |p_v|^2
  // cancels to ~-2e-10 while its bound S_w, a sum of squares, is ~1: Ziv's
  // test must leave w open; a bound missing pz^2 would decide it, wrongly
  // for most): bit for bit too.
  std::vector<qc::Quat<float>> sq(n);
  for (auto& e : p) {
    const float c = 0.70710678f * (1 + 1e-4f * nd(g));
    e = {1e-5f * nd(g), 1e-5f * nd(g), c, c};
  }
  kernel(p.data(), p.data(), sq.data(), n, nullptr);
  long bad_sq = 0;
  for (std::size_t i = 0; i < n; ++i) bad_sq += !identical(sq[i], qc::mul(p[i], p[i]));
  EXPECT_EQ(bad_sq, 0);
  std::vector<qc::Quat<float>> out21(21);
  // mul_batch's dispatch takes the widest kernel.
  EXPECT_EQ(qc::detail::mul_n_f(p.data(), q.data(), out21.data(), 21), qc::detail::cpu_has_avx512() ? 16u : 20u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_TRUE(identical(out21[i], qc::mul(p[i], q[i]))) << i;
  qc::detail::avx512_kernels_switch() = false;  // the AVX2 kernel, as without AVX-512
  EXPECT_EQ(qc::detail::mul_n_f(p.data(), q.data(), out21.data(), 21), 20u);
  qc::detail::avx512_kernels_switch() = true;
  for (std::size_t i = 0; i < 20; ++i) EXPECT_TRUE(identical(out21[i], qc::mul(p[i], q[i]))) << i;
  }
}

TEST(BatchKernels, mul_n_comparison_negative_control) {
  if (mul_kernels().empty()) GTEST_SKIP() << "no AVX2 and FMA";
  for (const auto& [lanes, kernel] : mul_kernels()) {
    int calls = 0;  // one batch in 10 has one component 1 ulp off
    EXPECT_GE(mul_n_disagreements(kernel,
                                  [&calls](std::vector<qc::Quat<float>>& out) {
                                    if (++calls % 10 == 0)
                                      out[3].z = std::nextafter(out[3].z, std::numeric_limits<float>::infinity());
                                  }),
              30)
        << lanes << " lanes";
  }
}

// qc<double> mul_batch's kernel (mul_n_dd8, AVX-512: mul_fma's lanes)
// against qc::mul bitwise: the hard inputs above in double, random pairs,
// and pairs scaled so the bound S of every component sits where mul_fma's
// err = 2^-101 S is subnormal (S in [2^-960, 2^-921], so its fused
// l -+ err must be the kernel's too), around its lower range bound 2^-960
// and its input gate |p_i|, |q_i| < 2^509 (a block holding an input beyond
// it goes to qc::mul whole): family 3 has both kinds of block.
void mul_dd8(const qc::Quat<double>* p, const qc::Quat<double>* q, qc::Quat<double>* o, std::size_t n,
             std::size_t* open) {
  qc::detail::mul_n_dd8(p, q, o, n, open);
}
TEST(BatchKernels, mul_n_dd_kernel_equals_mul_bitwise) {
  if (!(qc::detail::use_fma_kernels() && qc::detail::cpu_has_avx512())) GTEST_SKIP() << "no AVX-512";
  std::size_t open = 0;
  EXPECT_EQ(mul_n_disagreements<double>(mul_dd8, {}, &open), 0);
  std::printf("mul_n double kernel: %zu hard lanes left to qc::mul\n", open);
  EXPECT_GT(open, 0u);  // the fallback ran too
  std::mt19937 g(83);
  std::normal_distribution<double> nd;
  std::uniform_int_distribution<int> half(-477, -462), low(-482, -478), high(504, 508);
  const std::size_t n = 40000;
  for (int family = 0; family < 4; ++family) {
    std::vector<qc::Quat<double>> p(n), q(n), out(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int e = family == 0 ? 0 : family == 1 ? half(g) : family == 2 ? low(g) : high(g);
      p[i] = {std::ldexp(nd(g), e), std::ldexp(nd(g), e), std::ldexp(nd(g), e), std::ldexp(nd(g), e)};
      q[i] = {std::ldexp(nd(g), e), std::ldexp(nd(g), e), std::ldexp(nd(g), e), std::ldexp(nd(g), e)};
    }
    std::size_t open_f = 0;
    mul_dd8(p.data(), q.data(), out.data(), n, &open_f);
    long bad = 0;
    for (std::size_t i = 0; i < n; ++i) bad += !identical(out[i], qc::mul(p[i], q[i]));
    std::printf("mul_n double kernel, family %d: %zu of %zu lanes open, %ld differ from qc::mul\n", family, open_f,
                n, bad);
    EXPECT_EQ(bad, 0) << "family " << family;
    if (family < 2) {
      EXPECT_LE(open_f, n / 1000) << "family " << family;  // decided, subnormal err included
    } else {
      EXPECT_GT(open_f, 0u) << "family " << family;  // range bounds reached
      EXPECT_LT(open_f, n / 2) << "family " << family;  // and lanes decided beside them
    }
  }
  // Pairs with err subnormal (S ~ 2^-937) and w's Ziv bound on a rounding
  // boundary (found by the independent review of d7b405d): mul_fma's fused
  // l -+ 2^-101 S decides the first three and leaves the last three open,
  // and an unfused err would do the opposite. The kernel must decide exactly
  // what mul_fma decides (qc::mul's slow path may round w otherwise: half an
  // ulp normwise).
  const double crafted[6][8] = {
      {0x1.beffffffff459p-469, 0x1.beffffffff459p-469, 0, 0x1.7ffffffffffbcp-470, 0x1p-470, -0x1p-470, 0,
       0x1.0000000000001p-470},
      {0x1.aeffffffff458p-469, 0x1.aeffffffff458p-469, 0, 0x1.7ffffffffffbep-470, 0x1p-470, -0x1p-470, 0,
       0x1.0000000000001p-470},
      {0x1.9effffffff458p-469, 0x1.9effffffff458p-469, 0, 0x1.7ffffffffffc0p-470, 0x1p-470, -0x1p-470, 0,
       0x1.0000000000001p-470},
      {0x1.590000000000cp-466, 0x1.590000000000cp-466, 0, 0x1.7fffffffffe9bp-470, 0x1p-470, -0x1p-470, 0,
       0x1.0000000000001p-470},
      {0x1.290000000000bp-466, 0x1.290000000000bp-466, 0, 0x1.7fffffffffecbp-470, 0x1p-470, -0x1p-470, 0,
       0x1.0000000000001p-470},
      {0x1.090000000000ap-466, 0x1.090000000000ap-466, 0, 0x1.7fffffffffeebp-470, 0x1p-470, -0x1p-470, 0,
       0x1.0000000000001p-470}};
  for (int c = 0; c < 6; ++c) {
    const qc::Quat<double> cp{crafted[c][0], crafted[c][1], crafted[c][2], crafted[c][3]},
        cq{crafted[c][4], crafted[c][5], crafted[c][6], crafted[c][7]};
    qc::Quat<double> r;
    const bool decided = qc::detail::mul_fma(cp, cq, r);
    EXPECT_EQ(decided, c < 3) << "crafted pair " << c;
    const std::vector<qc::Quat<double>> cps(8, cp), cqs(8, cq);
    std::vector<qc::Quat<double>> co(8);
    std::size_t copen = 0;
    mul_dd8(cps.data(), cqs.data(), co.data(), 8, &copen);
    EXPECT_EQ(copen, decided ? 0u : 8u) << "crafted pair " << c;
    for (const auto& e : co) EXPECT_TRUE(identical(e, qc::mul(cp, cq))) << "crafted pair " << c;
  }
  std::vector<qc::Quat<double>> p(21), q(21), out21(21);
  for (std::size_t i = 0; i < 21; ++i) p[i] = {nd(g), nd(g), nd(g), nd(g)}, q[i] = {nd(g), nd(g), nd(g), nd(g)};
  EXPECT_EQ(qc::detail::mul_n_d(p.data(), q.data(), out21.data(), 21), 16u);  // mul_batch's dispatch
  for (std::size_t i = 0; i < 16; ++i) EXPECT_TRUE(identical(out21[i], qc::mul(p[i], q[i]))) << i;
  qc::detail::avx512_kernels_switch() = false;  // without AVX-512: the loop of qc::mul
  EXPECT_EQ(qc::detail::mul_n_d(p.data(), q.data(), out21.data(), 21), 0u);
  qc::detail::avx512_kernels_switch() = true;
}
TEST(BatchKernels, mul_n_dd_comparison_negative_control) {
  if (!(qc::detail::use_fma_kernels() && qc::detail::cpu_has_avx512())) GTEST_SKIP() << "no AVX-512";
  int calls = 0;  // one batch in 10 has one component 1 ulp off
  EXPECT_GE(mul_n_disagreements<double>(mul_dd8,
                                        [&calls](std::vector<qc::Quat<double>>& out) {
                                          if (++calls % 10 == 0)
                                            out[3].z = std::nextafter(out[3].z, HUGE_VAL);
                                        }),
            30);
}

// The double kernels at a width: 4 (AVX2 and FMA) or 8 (AVX-512).
auto aos_dd(std::size_t lanes) { return lanes == 4 ? &qc::detail::rotate_aos_dd4 : &qc::detail::rotate_aos_dd8; }
auto soa_dd(std::size_t lanes) { return lanes == 4 ? &qc::detail::rotate_soa_dd4 : &qc::detail::rotate_soa_dd8; }
auto nxn_dd(std::size_t lanes) { return lanes == 4 ? &qc::detail::rotate_nxn_dd4 : &qc::detail::rotate_nxn_dd8; }

// qc<double> rotate_batch(q, v): the double-double kernels (AoS and SoA;
// AVX2 four lanes, and AVX-512 eight where the CPU has it) against
// qc::rotate element by element, bit for bit, AoS and SoA both also in
// place, through rotate_batch and called directly. Hard q (wide exponents, zeros, integers, and q = (0, 0, 1, 1)
// whose matrix is exact, so integer v gives exact zeros and ties that Ziv's
// test must leave open) paired with hard v; v with |v|_1 just inside and
// outside apply_dd's range [2^-900, 2^1000) and near DBL_MAX; NaN of either
// sign with a payload and +-Inf in every component. `edit` may alter the AoS
// results first (negative control); `open` counts the AoS kernel's lanes
// left to Rotation::apply.
long dd_1xn_disagreements(const std::function<void(std::vector<qc::Vec3<double>>&)>& edit = {},
                          std::size_t* open = nullptr) {
  qct::HardValues<double> val(31);
  std::mt19937 g(67);
  std::normal_distribution<double> nd;
  const double inf = std::numeric_limits<double>::infinity();
  const double nans[2] = {std::bit_cast<double>(0x7ff8000000001234ULL), std::bit_cast<double>(0xfff80000000abcdeULL)};
  long bad = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const std::size_t n = 8 * std::size_t(1 + trial % 5) + std::size_t(trial % 3);
    qc::Quat<double> q{nd(g), nd(g), nd(g), nd(g)};
    if (trial % 4 < 2) q = {val(), val(), val(), val()};
    if (trial % 8 == 7) q = {0, 0, 1, 1};
    std::vector<qc::Vec3<double>> v(n), aos(n);
    for (std::size_t i = 0; i < n; ++i) {
      v[i] = trial % 2 ? qc::Vec3<double>{val(), val(), val()} : qc::Vec3<double>{nd(g), nd(g), nd(g)};
      if (trial % 8 == 7) v[i] = {double(int(nd(g) * 8)), double(int(nd(g) * 8)), double(int(nd(g) * 8))};
      switch ((trial + int(i)) % 16) {  // |v|_1 at the range bounds, and near overflow
        case 0: v[i] = {0x1p-901 * nd(g), 0x1p-903, 0.0}; break;
        case 1: v[i] = {0x1p-899, -0x1p-902 * nd(g), 0x1p-950}; break;
        case 2: v[i] = {0x1.fffp999, -0x1p990 * nd(g), 0.0}; break;
        case 3: v[i] = {0x1p1000, 1.0, -2.0}; break;
        case 4: v[i] = {0x1.fffffffffffffp1023 * 0.5, -0x1p1020 * nd(g), 0x1p1021}; break;
        default: break;
      }
    }
    if (trial % 6 == 5) {
      // Above 2^1000 (outside apply_dd's range) with a tiny rotated x
      // component: the x87 path rounds it normwise, the double-double one
      // correctly, so a kernel that took these lanes would differ.
      const qc::detail::RotationW<double> w(q);
      const long double m0[3] = {w.m00, w.m01, w.m02};
      for (std::size_t i = 0; i < n; i += 2) {
        const long double a[3] = {nd(g), nd(g), nd(g)}, t = 0x1p-30L * nd(g);
        const long double u[3] = {m0[1] * a[2] - m0[2] * a[1] + t * m0[0], m0[2] * a[0] - m0[0] * a[2] + t * m0[1],
                                  m0[0] * a[1] - m0[1] * a[0] + t * m0[2]};
        v[i] = {double(std::ldexp(u[0], 1001)), double(std::ldexp(u[1], 1001)), double(std::ldexp(u[2], 1001))};
      }
    }
    const int c = trial % 3;
    if (trial % 5 == 1) (c == 0 ? v[std::size_t(trial) % n].x : c == 1 ? v[std::size_t(trial) % n].y : v[std::size_t(trial) % n].z) = trial % 2 ? inf : -inf;
    if (trial % 5 == 2) (c == 0 ? v[std::size_t(trial) % n].x : c == 1 ? v[std::size_t(trial) % n].y : v[std::size_t(trial) % n].z) = nans[trial % 2];
    const qc::detail::Rotation<double> r(q);
    // The kernels themselves, each width this CPU runs, over their multiple
    // of the width (the tail filled with qc::rotate's results beforehand).
    std::vector<std::vector<qc::Vec3<double>>> direct;
    if (r.dd_matrix()) {
      std::vector<qc::Vec3<double>> want(n);
      for (std::size_t i = 0; i < n; ++i) want[i] = qc::rotate(q, v[i]);
      for (const std::size_t lanes : {std::size_t(4), std::size_t(8)}) {
        if (lanes == 8 && !qc::detail::cpu_has_avx512()) continue;
        const std::size_t head = n - n % lanes;
        direct.push_back(want);  // AoS
        aos_dd(lanes)(r, *r.dd_matrix(), v.data(), direct.back().data(), head, open);
        direct.push_back(v);  // AoS in place (the tail: qc::rotate's)
        for (std::size_t i = head; i < n; ++i) direct.back()[i] = want[i];
        aos_dd(lanes)(r, *r.dd_matrix(), direct.back().data(), direct.back().data(), head, nullptr);
        std::vector<double> sx(n), sy(n), sz(n);  // SoA in place, read back as Vec3
        for (std::size_t i = 0; i < n; ++i) sx[i] = v[i].x, sy[i] = v[i].y, sz[i] = v[i].z;
        const qc::Vec3SoaConst<double> in{sx.data(), sy.data(), sz.data(), head};
        const qc::Vec3Soa<double> o{sx.data(), sy.data(), sz.data(), head};
        soa_dd(lanes)(r, *r.dd_matrix(), in, o, head);
        direct.push_back(want);
        for (std::size_t i = 0; i < head; ++i) direct.back()[i] = {sx[i], sy[i], sz[i]};
      }
    }
    qc::rotate_batch(q, std::span<const qc::Vec3<double>>(v), std::span<qc::Vec3<double>>(aos));
    auto in_place = v;
    qc::rotate_batch(q, std::span<const qc::Vec3<double>>(in_place), std::span<qc::Vec3<double>>(in_place));
    std::vector<double> x(n), y(n), z(n), ox(n), oy(n), oz(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = v[i].x, y[i] = v[i].y, z[i] = v[i].z;
    qc::rotate_batch(q, qc::Vec3SoaConst<double>{x.data(), y.data(), z.data(), n},
                     qc::Vec3Soa<double>{ox.data(), oy.data(), oz.data(), n});
    qc::rotate_batch(q, qc::Vec3SoaConst<double>{x.data(), y.data(), z.data(), n},
                     qc::Vec3Soa<double>{x.data(), y.data(), z.data(), n});  // in place
    if (edit) edit(aos);
    for (std::size_t i = 0; i < n; ++i) {
      const auto e = qc::rotate(q, v[i]);
      bad += !identical(aos[i], e) + !identical(in_place[i], e) + !identical(qc::Vec3<double>{ox[i], oy[i], oz[i]}, e) +
             !identical(qc::Vec3<double>{x[i], y[i], z[i]}, e);
      for (const auto& d : direct) bad += !identical(d[i], e);
    }
  }
  return bad;
}

TEST(BatchKernels, dd_1xn_kernels_equal_rotate_bitwise) {
  std::size_t open = 0;
  EXPECT_EQ(dd_1xn_disagreements({}, &open), 0);
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 and FMA";
  const bool wide = qc::detail::cpu_has_avx512();
  std::printf("double 1 x N kernels (4 lanes%s): %zu hard lanes left to Rotation::apply\n", wide ? ", 8 lanes" : "", open);
  EXPECT_GT(open, 0u);  // the fallback ran too (range, NaN, Inf)
  // Random vectors: the kernel decides every lane, and rotate_batch runs it.
  std::mt19937 g(71);
  std::normal_distribution<double> nd;
  const qc::Quat<double> q{nd(g), nd(g), nd(g), nd(g)};
  const qc::detail::Rotation<double> r(q);
  ASSERT_NE(r.dd_matrix(), nullptr);
  const std::size_t n = 80000;
  std::vector<qc::Vec3<double>> v(n), out(n);
  for (auto& e : v) e = {nd(g), nd(g), nd(g)};
  for (const int lanes : {4, 8}) {
    if (lanes == 8 && !wide) continue;
    std::size_t open_random = 0;
    aos_dd(std::size_t(lanes))(r, *r.dd_matrix(), v.data(), out.data(), n, &open_random);
    std::printf("double 1 x N kernel, %d lanes: %zu of %zu random lanes open\n", lanes, open_random, n);
    EXPECT_LE(open_random, n / 1000);
    long bad_random = 0;
    for (std::size_t i = 0; i < n; ++i) bad_random += !identical(out[i], qc::rotate(q, v[i]));
    EXPECT_EQ(bad_random, 0) << lanes << " lanes";
  }
  std::vector<qc::Vec3<double>> out21(21);
  EXPECT_EQ(qc::detail::rotate_aos_d(r, v.data(), out21.data(), 21), wide ? 16u : 20u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_TRUE(identical(out21[i], qc::rotate(q, v[i]))) << i;
  // With the AVX-512 kernels switched off the dispatch takes the four-lane
  // kernel (20 of 21 elements), as on a CPU without AVX-512.
  std::vector<qc::Vec3<double>> narrow21(21);
  qc::detail::avx512_kernels_switch() = false;
  const std::size_t narrow = qc::detail::rotate_aos_d(r, v.data(), narrow21.data(), 21);
  qc::detail::avx512_kernels_switch() = true;
  EXPECT_EQ(narrow, 20u);
  for (std::size_t i = 0; i < 20; ++i) EXPECT_TRUE(identical(narrow21[i], qc::rotate(q, v[i]))) << i;
}

TEST(BatchKernels, dd_1xn_comparison_negative_control) {
  int calls = 0;  // one batch in 10 has one component 1 ulp off
  EXPECT_GE(dd_1xn_disagreements([&calls](std::vector<qc::Vec3<double>>& out) {
              if (++calls % 10 == 0) out[2].x = std::nextafter(out[2].x, std::numeric_limits<double>::infinity());
            }),
            25);
}

// The double 1 x N kernels' Ziv test where it decides at the edge of its
// bound: v = a x row_i + 2^-k row_i (row i of q's matrix, k = 8..64), so
// component i cancels to ~2^-k |v|_1 and its ulp falls past the bound as k
// grows (as FmaKernel.ApplyDdRoundsCancellingComponentsCorrectly does for
// apply_dd), and the same for the N x N kernels with each element's own q.
// Every kernel, AoS and SoA, each width this CPU runs, must still be
// qc::rotate bit for bit, which is correctly rounded wherever its own
// double-double forms decide. Fails with apply_dd8's upper bound t + err
// shrunk to t + 2^-120 |v|_1, a lane decided on one side only (406
// disagreements), and with rotate_nxn_dd8's lower one replaced by its upper
// one (25309). The same shrinking in rotate_nxn_dd8 is not seen (0): its
// value's error is far below its bound on these inputs too, which
// FmaKernel.RotateValueWithinItsErrorBound (test_exact.cpp) checks exactly.
// The 1 x N double kernels, AoS and SoA, 4 lanes and (where the CPU has
// AVX-512) 8, on v against want (qc::rotate's): the disagreements; open and
// total count the AoS lanes left to qc::rotate and run.
long dd_1xn_mismatches(const qc::detail::Rotation<double>& r, const std::vector<qc::Vec3<double>>& v,
                       const std::vector<qc::Vec3<double>>& want, std::size_t& open, std::size_t& total) {
  const std::size_t n = v.size();
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t j = 0; j < n; ++j) x[j] = v[j].x, y[j] = v[j].y, z[j] = v[j].z;
  long bad = 0;
  for (const std::size_t lanes : {std::size_t(4), std::size_t(8)}) {
    if (lanes == 8 && !qc::detail::cpu_has_avx512()) continue;
    std::vector<qc::Vec3<double>> aos(n);
    std::vector<double> ox(n), oy(n), oz(n);
    aos_dd(lanes)(r, *r.dd_matrix(), v.data(), aos.data(), n, &open);
    soa_dd(lanes)(r, *r.dd_matrix(), qc::Vec3SoaConst<double>{x.data(), y.data(), z.data(), n},
                  qc::Vec3Soa<double>{ox.data(), oy.data(), oz.data(), n}, n);
    total += n;
    for (std::size_t j = 0; j < n; ++j)
      bad += !identical(aos[j], want[j]) + !identical(qc::Vec3<double>{ox[j], oy[j], oz[j]}, want[j]);
  }
  return bad;
}

TEST(BatchKernels, dd_kernels_decide_cancelling_components_as_rotate) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 and FMA";
  std::mt19937_64 g(73);
  std::normal_distribution<double> nd;
  // (N x N: k where rotate_fma's bound, 2^-97 |v|_1, meets the component's ulp.)
  std::uniform_int_distribution<int> kd(8, 64), kn(38, 50), ed(-700, 800);
  long bad = 0;
  std::size_t open = 0, total = 0, open_nxn = 0, total_nxn = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const qc::Quat<double> q{nd(g), nd(g), nd(g), nd(g)};
    const qc::detail::Rotation<double> r(q);
    ASSERT_NE(r.dd_matrix(), nullptr);
    const auto mat = qc::to_matrix(q);
    const std::size_t n = 1024;
    std::vector<qc::Vec3<double>> v(n), want(n);
    for (std::size_t j = 0; j < n; ++j) {
      const int i = int(j % 3), k = kd(g), e = ed(g);
      const double a[3] = {nd(g), nd(g), nd(g)};
      v[j] = qct::cancelling_vector(mat, i, a, k, e);
      want[j] = qc::rotate(q, v[j]);
    }
    bad += dd_1xn_mismatches(r, v, want, open, total);
    // N x N: element j's own q (drifted from unit, at 2^+-40) and v cancelling against its row.
    std::vector<qc::Quat<double>> qs(n);
    for (std::size_t j = 0; j < n; ++j) {
      const double sq = std::ldexp(1 + 1e-3 * nd(g), int(j % 81) - 40);
      qs[j] = {nd(g) * sq, nd(g) * sq, nd(g) * sq, nd(g) * sq};
      const auto mj = qc::to_matrix(qs[j]);
      const int i = int(j % 3), k = kn(g), e = ed(g) / 2;
      const double a[3] = {nd(g), nd(g), nd(g)};
      v[j] = qct::cancelling_vector(mj, i, a, k, e);
      want[j] = qc::rotate(qs[j], v[j]);
    }
    for (const std::size_t lanes : {std::size_t(4), std::size_t(8)}) {
      if (lanes == 8 && !qc::detail::cpu_has_avx512()) continue;
      std::vector<qc::Vec3<double>> out(n);
      nxn_dd(lanes)(qs.data(), v.data(), out.data(), n, &open_nxn);
      total_nxn += n;
      for (std::size_t j = 0; j < n; ++j) bad += !identical(out[j], want[j]);
    }
  }
  std::printf("double kernels, cancelling components: 1 x N %zu of %zu AoS lanes open, N x N %zu of %zu; %ld "
              "disagreements\n",
              open, total, open_nxn, total_nxn, bad);
  EXPECT_EQ(bad, 0);
  EXPECT_GT(open, total / 10);  // deep cancellation is left open
  EXPECT_LT(open, total - total / 10);  // and the rest decided by the kernel
  EXPECT_GT(open_nxn, total_nxn / 10);
  EXPECT_LT(open_nxn, total_nxn - total_nxn / 10);
}

// Exact midpoints: q of small integers with |q|^2 not a power of two (so
// 2/|q|^2, the matrix's entries and the kernels' sums all round) and an
// integer v close to a row i of R, solved so that (R v)_i is exactly a
// midpoint between two doubles: an odd integer in [2^53, 1.4 * 2^53), times
// 2^e. Ziv's test cannot decide a value that sits on a rounding boundary, so
// every kernel must leave every such element open, and qc::rotate must round
// it to even (known here in integers: m - 1 or m + 1, whichever is a
// multiple of 4). With v along row i, the other two components cancel
// exactly, to 0 or to small rationals j/|q|^2: on this test's vectors 2492
// of the 9216 are 0 and the rest lie at 2^-57.2 .. 2^-52.2 |v|_1, most at
// 2^-53 .. 2^-55 (an independent review's measurement) -- about as deep as
// cancelling_vector reaches (it stalls near 2^-53, the rounding of its
// matrix), but exact. Those, more than the midpoints, are what a Ziv test
// without its bound gets wrong: the kernels' approximation alone, rounded,
// disagrees with qc::rotate on 7055 of the 9216 cancelled components and 27
// of the 4608 midpoints (the same review). Measured with mutants: the bound
// set to 0 in rotate_nxn_dd8 (4352 of 4608 lanes wrong), rotate_nxn_dd4,
// apply_dd8, apply_dd4x, rotate_fma and apply_dd fails this test; before
// it, no test caught the N x N kernels without a bound. A bound shrunk
// rather than removed (2^-104 or 2^-120 |v|_1 for 2^-97) is not caught:
// the approximation is within 2^-104.19 |v|_1 of these midpoints.
struct Midpoint {
  qc::Vec3<double> v;
  int row;
  double want;  // (R v)_row rounded to nearest even
};
// q's integer matrix M = |q|^2 R (the quaternion-to-matrix formula) and a
// row of it; false where the row is too close to an axis for v's components
// to stay below 2^53.
bool midpoint_for(const std::array<long long, 4>& q, std::mt19937_64& g, Midpoint& out) {
  const long long x = q[0], y = q[1], z = q[2], w = q[3], n = x * x + y * y + z * z + w * w;
  const long long M[3][3] = {{w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)},
                             {2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)},
                             {2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z}};
  const int i = int(g() % 3);
  int j = 0;
  for (int k = 1; k < 3; ++k)
    if (std::llabs(M[i][k]) > std::llabs(M[i][j])) j = k;
  if (10 * std::llabs(M[i][j]) > 7 * n) return false;
  const long long two53 = 1LL << 53, s = g() % 2 ? 1 : -1;
  long long m = (two53 + (long long)(g() % std::uint64_t(two53 / 10 * 4))) | 1;  // odd, in [2^53, 1.4 * 2^53)
  for (int tries = 0; tries < 256; ++tries, m += 2) {
    long long v[3], rest = 0;
    for (int k = 0; k < 3; ++k)
      if (k != j) v[k] = std::llround(double(s) * double(m) * double(M[i][k]) / double(n)), rest += M[i][k] * v[k];
    const long long t = s * n * m - rest;  // |n m| < 2^8 * 1.4 * 2^53
    if (t % M[i][j] != 0) continue;
    v[j] = t / M[i][j];
    if (std::llabs(v[0]) >= two53 || std::llabs(v[1]) >= two53 || std::llabs(v[2]) >= two53) return false;
    out = {{double(v[0]), double(v[1]), double(v[2])}, i, double(s * (m % 4 == 1 ? m - 1 : m + 1))};
    return true;
  }
  return false;
}

TEST(BatchKernels, dd_kernels_leave_exact_midpoints_open) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 and FMA";
  std::mt19937_64 g(83);
  std::uniform_int_distribution<int> qd(-8, 8), ed(-400, 400), fd(-30, 30);
  const std::size_t n = 96;  // elements per q (1 x N) and per batch (N x N)
  long scalar_bad = 0, batch_bad = 0;
  std::size_t open_1xn = 0, total_1xn = 0, open_nxn = 0, total_nxn = 0;
  int used = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // 1 x N: one q, n midpoint vectors for it, each at its own 2^e.
    std::array<long long, 4> qi{};
    long long nq = 0;
    while (nq == 0 || (nq & (nq - 1)) == 0) {
      for (auto& c : qi) c = qd(g);
      nq = qi[0] * qi[0] + qi[1] * qi[1] + qi[2] * qi[2] + qi[3] * qi[3];
    }
    const int f = fd(g);
    const qc::Quat<double> q{std::ldexp(double(qi[0]), f), std::ldexp(double(qi[1]), f), std::ldexp(double(qi[2]), f),
                             std::ldexp(double(qi[3]), f)};
    std::vector<qc::Vec3<double>> v, want;
    std::vector<int> rows;
    std::vector<double> wants;
    for (int guard = 0; v.size() < n && guard < 100000; ++guard) {
      Midpoint c;
      if (!midpoint_for(qi, g, c)) continue;
      const int e = ed(g);
      v.push_back({std::ldexp(c.v.x, e), std::ldexp(c.v.y, e), std::ldexp(c.v.z, e)});
      rows.push_back(c.row), wants.push_back(std::ldexp(c.want, e));
    }
    if (v.size() < n) continue;  // every row of this q too close to an axis
    ++used;
    for (std::size_t k = 0; k < n; ++k) {
      want.push_back(qc::rotate(q, v[k]));
      const double got = rows[k] == 0 ? want[k].x : rows[k] == 1 ? want[k].y : want[k].z;
      scalar_bad += !same_bits(got, wants[k]);
    }
    const qc::detail::Rotation<double> r(q);
    ASSERT_NE(r.dd_matrix(), nullptr);
    batch_bad += dd_1xn_mismatches(r, v, want, open_1xn, total_1xn);
    // N x N: each element its own q (this one, or the next trial's kind scaled
    // by another 2^f), the same vectors.
    std::vector<qc::Quat<double>> qs(n, q);
    for (std::size_t k = 0; k < n; k += 2) {
      const int f2 = fd(g);
      qs[k] = {std::ldexp(double(qi[0]), f2), std::ldexp(double(qi[1]), f2), std::ldexp(double(qi[2]), f2),
               std::ldexp(double(qi[3]), f2)};
    }
    for (const std::size_t lanes : {std::size_t(4), std::size_t(8)}) {
      if (lanes == 8 && !qc::detail::cpu_has_avx512()) continue;
      std::vector<qc::Vec3<double>> out(n);
      nxn_dd(lanes)(qs.data(), v.data(), out.data(), n, &open_nxn);
      total_nxn += n;
      for (std::size_t k = 0; k < n; ++k) batch_bad += !identical(out[k], qc::rotate(qs[k], v[k]));
    }
  }
  std::printf("exact midpoints, %d quaternions: qc::rotate %ld not rounded to even; kernels 1 x N %zu of %zu AoS "
              "lanes open, N x N %zu of %zu; %ld disagreements with qc::rotate\n",
              used, scalar_bad, open_1xn, total_1xn, open_nxn, total_nxn, batch_bad);
  EXPECT_GE(used, 40);
  EXPECT_EQ(scalar_bad, 0);
  EXPECT_EQ(batch_bad, 0);
  EXPECT_EQ(open_1xn, total_1xn);  // not one midpoint decided
  EXPECT_EQ(open_nxn, total_nxn);
}

// qc<double> rotate_batch(q[], v[]): the kernels (rotate_nxn_dd4 in AVX2
// lanes, rotate_nxn_dd8 in AVX-512 ones where the CPU has it: the lanes of
// rotate_fma) against qc::rotate element by element, bit for bit,
// also in place: hard q and v (wide exponents, zeros, integers), q = (0, 0,
// 1, 1) with integer v (exact zeros and ties Ziv's test must leave open), v
// rotated back from an axis (two components cancel to ~u |v|), |v|_1 and
// |q|^2 just inside and outside the kernel's ranges ([2^-500, 2^590] and
// [2^-400, 2^400]), NaN of either sign and +-Inf in q and v. Through
// rotate_batch and through the kernel itself (`open` counts the lanes it
// left to qc::rotate); `edit` may alter the batch results (negative control).
long dd_nxn_disagreements(const std::function<void(std::vector<qc::Vec3<double>>&)>& edit = {},
                          std::size_t* open = nullptr) {
  qct::HardValues<double> val(37);
  std::mt19937 g(73);
  std::normal_distribution<double> nd;
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::bit_cast<double>(0xfff8000000004321ULL);
  long bad = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = 8 * std::size_t(1 + trial % 5) + std::size_t(trial % 3);
    std::vector<qc::Quat<double>> q(n);
    std::vector<qc::Vec3<double>> v(n), out(n);
    for (std::size_t i = 0; i < n; ++i) {
      q[i] = {nd(g), nd(g), nd(g), nd(g)}, v[i] = {nd(g), nd(g), nd(g)};
      if (trial % 4 == 1) q[i] = {val(), val(), val(), val()}, v[i] = {val(), val(), val()};
      if (trial % 4 == 2) v[i] = qc::rotate(qc::conjugate(q[i]), qc::Vec3<double>{0.0, 0.0, nd(g)});
      if (trial % 8 == 3)
        q[i] = {0, 0, 1, 1}, v[i] = {double(int(nd(g) * 8)), double(int(nd(g) * 8)), double(int(nd(g) * 8))};
      switch ((trial + int(i)) % 19) {  // the range bounds
        case 0: v[i] = {0x1p-501, 0x1p-503 * nd(g), 0.0}; break;
        case 1: v[i] = {0x1p-499, -0x1p-502 * nd(g), 0x1p-560}; break;
        case 2: v[i] = {0x1.fffp589, -0x1p580 * nd(g), 0.0}; break;
        case 3: v[i] = {0x1p590, 1.0, -2.0}; break;
        case 4: q[i] = {0x1p-201, 0x1p-202 * nd(g), 0.0, 0x1p-203}; break;
        case 5: q[i] = {0x1p199, -0x1p198, 0x1p197 * nd(g), 0.0}; break;
        case 6: q[i] = {0x1p201, 1.0, 0.0, -1.0}; break;
        case 7:  // |q|^2 ~ 2^480, beyond the kernel's 2^400, with v near its top (2^590): qc::rotate's lane
          q[i] = {0x1p240 * nd(g), 0x1p240 * nd(g), 0x1p239 * nd(g), 0x1p240};
          v[i] = {0x1p587 * nd(g), 0x1p586, -0x1p587 * nd(g)};
          break;
        default: break;
      }
    }
    if (trial % 5 == 1) v[std::size_t(trial) % n].y = trial % 2 ? inf : -inf;
    if (trial % 5 == 2) v[std::size_t(trial) % n].z = nan;
    if (trial % 5 == 3) q[std::size_t(trial * 3) % n].x = trial % 2 ? inf : nan;
    if (trial % 5 == 4) q[std::size_t(trial * 3) % n] = {0, 0, 0, 0};
    std::vector<std::vector<qc::Vec3<double>>> direct;  // the kernels themselves, as in dd_1xn_disagreements
    if (qc::detail::use_fma_kernels()) {
      std::vector<qc::Vec3<double>> want(n);
      for (std::size_t i = 0; i < n; ++i) want[i] = qc::rotate(q[i], v[i]);
      for (const std::size_t lanes : {std::size_t(4), std::size_t(8)}) {
        if (lanes == 8 && !qc::detail::cpu_has_avx512()) continue;
        const std::size_t head = n - n % lanes;
        direct.push_back(want);
        nxn_dd(lanes)(q.data(), v.data(), direct.back().data(), head, open);
        direct.push_back(v);  // in place (the tail: qc::rotate's)
        for (std::size_t i = head; i < n; ++i) direct.back()[i] = want[i];
        nxn_dd(lanes)(q.data(), direct.back().data(), direct.back().data(), head, nullptr);
      }
    }
    qc::rotate_batch(std::span<const qc::Quat<double>>(q), std::span<const qc::Vec3<double>>(v),
                     std::span<qc::Vec3<double>>(out));
    auto in_place = v;
    qc::rotate_batch(std::span<const qc::Quat<double>>(q), std::span<const qc::Vec3<double>>(in_place),
                     std::span<qc::Vec3<double>>(in_place));
    if (edit) edit(out);
    for (std::size_t i = 0; i < n; ++i) {
      const auto e = qc::rotate(q[i], v[i]);
      bad += !identical(out[i], e) + !identical(in_place[i], e);
      for (const auto& d : direct) bad += !identical(d[i], e);
    }
  }
  return bad;
}

TEST(BatchKernels, dd_nxn_kernel_equals_rotate_bitwise) {
  std::size_t open = 0;
  EXPECT_EQ(dd_nxn_disagreements({}, &open), 0);
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "no AVX2 and FMA";
  const bool wide = qc::detail::cpu_has_avx512();
  std::printf("double N x N kernels (4 lanes%s): %zu hard lanes left to qc::rotate\n", wide ? ", 8 lanes" : "", open);
  EXPECT_GT(open, 0u);  // the fallback ran too (range, NaN, Inf, zeros)
  // Random q and v: the kernel decides every lane, and rotate_batch runs it.
  std::mt19937 g(79);
  std::normal_distribution<double> nd;
  const std::size_t n = 80000;
  std::vector<qc::Quat<double>> q(n);
  std::vector<qc::Vec3<double>> v(n), out(n);
  for (std::size_t i = 0; i < n; ++i) q[i] = {nd(g), nd(g), nd(g), nd(g)}, v[i] = {nd(g), nd(g), nd(g)};
  for (const int lanes : {4, 8}) {
    if (lanes == 8 && !wide) continue;
    std::size_t open_random = 0;
    nxn_dd(std::size_t(lanes))(q.data(), v.data(), out.data(), n, &open_random);
    std::printf("double N x N kernel, %d lanes: %zu of %zu random lanes open\n", lanes, open_random, n);
    EXPECT_LE(open_random, n / 1000);
    long bad_random = 0;
    for (std::size_t i = 0; i < n; ++i) bad_random += !identical(out[i], qc::rotate(q[i], v[i]));
    EXPECT_EQ(bad_random, 0) << lanes << " lanes";
  }
  std::vector<qc::Vec3<double>> out21(21);
  EXPECT_EQ(qc::detail::rotate_nxn_d(q.data(), v.data(), out21.data(), 21), wide ? 16u : 20u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_TRUE(identical(out21[i], qc::rotate(q[i], v[i]))) << i;
}

TEST(BatchKernels, dd_nxn_comparison_negative_control) {
  int calls = 0;  // one batch in 10 has one component 1 ulp off
  EXPECT_GE(dd_nxn_disagreements([&calls](std::vector<qc::Vec3<double>>& out) {
              if (++calls % 10 == 0) out[3].y = std::nextafter(out[3].y, std::numeric_limits<double>::infinity());
            }),
            30);
}

// The N-element forms are the per-element ops, bitwise.
// The from_matrix_batch kernel (from_matrix_n_avx2) against qc::from_matrix
// element by element, bitwise (NaNs' bits too), on: random rotations rounded
// to float (the fast path), the same moved off orthonormal by 1e-9 .. 1e-2
// (beyond the gap: declined), half turns about random and coordinate axes (w
// rounds to 0: declined), the identity and near-identity, reflections,
// matrices of hard values (zeros, wide exponents), NaN (both signs) and Inf
// entries in every position and lane; n not a multiple of 4. It decides nearly
// every random rotation itself (so the comparison is of its arithmetic).
// `edit` may alter the batch results first (negative control).
long from_matrix_disagreements(std::size_t& open_rotations, std::size_t& rotations,
                               const std::function<void(std::vector<qc::Quat<float>>&)>& edit = {}) {
  qct::HardValues<float> val(31);
  std::mt19937_64 g(71);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> ex(-30, -7);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  long bad = 0;
  for (int trial = 0; trial < 700; ++trial) {
    const std::size_t n = 4 * std::size_t(1 + trial % 9) + std::size_t(trial % 4);
    std::vector<qc::Mat3<float>> m(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto q = random_quat<float>(g);
      switch (trial % 7) {
        case 0:
        case 1:
        case 2: m[i] = qc::to_matrix(q); break;
        case 3:  // off orthonormal
          m[i] = qc::to_matrix(q);
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m[i](r, c) += float(std::ldexp(u(g), ex(g)));
          break;
        case 4: {  // half turns, some about coordinate axes; the identity; a reflection
          const qc::Vec3<float> axis = i % 3 == 0 ? qc::Vec3<float>{0, 0, 1} : qc::Vec3<float>{q.x, q.y, q.z};
          const auto h = qc::from_axis_angle(axis, 3.14159265f);
          m[i] = i % 5 == 0 ? qc::Mat3<float>::identity() : qc::to_matrix(qc::Quat<float>{h.x, h.y, h.z, i % 2 ? 0.0f : h.w});
          if (i % 7 == 0) m[i](2, 2) = -m[i](2, 2), m[i](2, 0) = -m[i](2, 0), m[i](2, 1) = -m[i](2, 1);
          break;
        }
        default:
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m[i](r, c) = val();
      }
    }
    const std::size_t k = std::size_t(trial) % n;
    const int entry = trial % 9;
    const bool rounded_rotations = trial % 7 < 3 && trial % 2 == 0;  // the rest get a NaN or Inf
    if (!rounded_rotations) m[k](entry / 3, entry % 3) = trial % 3 == 0 ? nan : trial % 3 == 1 ? -nan : trial % 2 ? inf : -inf;
    std::vector<qc::Quat<float>> out(n);
    std::size_t open = 0;
    const std::size_t head = n - n % 4;
    qc::detail::from_matrix_n_avx2(m.data(), out.data(), head, &open);
    for (std::size_t i = head; i < n; ++i) out[i] = qc::from_matrix(m[i]);
    if (rounded_rotations) open_rotations += open, rotations += head;
    if (edit) edit(out);
    for (std::size_t i = 0; i < n; ++i) bad += !identical(out[i], qc::from_matrix(m[i]));
  }
  return bad;
}

TEST(BatchKernels, from_matrix_kernel_equals_from_matrix_bitwise) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "qc::from_matrix runs no vector kernel here";
  std::size_t open = 0, rotations = 0;
  EXPECT_EQ(from_matrix_disagreements(open, rotations), 0);
  std::printf("from_matrix kernel: %zu of %zu rotations rounded to float left open\n", open, rotations);
  EXPECT_LE(open, rotations / 100);
  // rotate_batch's dispatch takes it (all but the last n % 4).
  std::mt19937_64 g(73);
  std::vector<qc::Mat3<float>> m(11);
  std::vector<qc::Quat<float>> out(11);
  for (auto& e : m) e = qc::to_matrix(random_quat<float>(g));
  EXPECT_EQ(qc::detail::from_matrix_n_f4(m.data(), out.data(), 11), 8u);
}

TEST(BatchKernels, from_matrix_comparison_negative_control) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "qc::from_matrix runs no vector kernel here";
  std::size_t open = 0, rotations = 0;
  int calls = 0;  // one batch in 10: one element's z one ulp up
  const long caught = from_matrix_disagreements(open, rotations, [&calls](std::vector<qc::Quat<float>>& out) {
    if (++calls % 10 == 0) out[1].z = std::nextafter(out[1].z, std::numeric_limits<float>::infinity());
  });
  std::printf("one ulp up in 70 results: %ld caught\n", caught);
  EXPECT_GE(caught, 50);  // (an edit that lands on a NaN result leaves it NaN)
}

// The from_matrix_batch<double> kernel (from_matrix_n_dd4) against
// qc::from_matrix element by element, bitwise (NaNs' bits too), on random
// rotations (decided by it nearly always), the same perturbed to near the
// kernel's gap (2^-43 relative) and beyond it (1e-9 .. 1e-2: declined),
// half turns (exact zeros: declined) and the identity, reflections (det -1:
// declined), matrices of hard values, NaN and Inf entries in every position
// and lane; n not a multiple of 4. `edit` may alter the batch results first
// (negative control).
long from_matrix_d_disagreements(std::size_t& open_rotations, std::size_t& rotations,
                                 const std::function<void(std::vector<qc::Quat<double>>&)>& edit = {}) {
  qct::HardValues<double> val(37);
  std::mt19937_64 g(79);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> ex(-30, -7);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  long bad = 0;
  for (int trial = 0; trial < 1400; ++trial) {
    const std::size_t n = 4 * std::size_t(1 + trial % 9) + std::size_t(trial % 4);
    std::vector<qc::Mat3<double>> m(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto q = random_quat<double>(g);
      m[i] = qc::to_matrix(q);
      switch (trial % 8) {
        case 0:
        case 1:
        case 2: break;
        case 3:  // near the gap
          for (auto& row : m[i].m)
            for (double& x : row) x *= 1 + 0x1p-43 * u(g);
          break;
        case 4:  // off orthonormal
          for (auto& row : m[i].m)
            for (double& x : row) x += std::ldexp(u(g), ex(g));
          break;
        case 5: {  // half turns, some about coordinate axes; the identity; a reflection
          const qc::Vec3<double> axis = i % 3 == 0 ? qc::Vec3<double>{0, 0, 1} : qc::Vec3<double>{q.x, q.y, q.z};
          const auto h = qc::from_axis_angle(axis, 3.141592653589793);
          m[i] = i % 5 == 0 ? qc::Mat3<double>::identity() : qc::to_matrix(qc::Quat<double>{h.x, h.y, h.z, i % 2 ? 0.0 : h.w});
          break;
        }
        case 6:
          for (auto& row : m[i].m)
            for (double& x : row) x = -x;
          break;
        default:
          for (auto& row : m[i].m)
            for (double& x : row) x = val();
      }
    }
    const std::size_t k = std::size_t(trial) % n;
    const int entry = trial % 9;
    const bool rounded_rotations = trial % 8 < 4 && trial % 2 == 0;  // the rest get a NaN or Inf
    if (!rounded_rotations) m[k](entry / 3, entry % 3) = trial % 3 == 0 ? nan : trial % 3 == 1 ? -nan : trial % 2 ? inf : -inf;
    std::vector<qc::Quat<double>> out(n);
    std::size_t open = 0;
    const std::size_t head = n - n % 4;
    qc::detail::from_matrix_n_dd4(m.data(), out.data(), head, &open);
    for (std::size_t i = head; i < n; ++i) out[i] = qc::from_matrix(m[i]);
    if (rounded_rotations) open_rotations += open, rotations += head;
    if (edit) edit(out);
    for (std::size_t i = 0; i < n; ++i) bad += !identical(out[i], qc::from_matrix(m[i]));
  }
  return bad;
}

TEST(BatchKernels, from_matrix_double_kernel_equals_from_matrix_bitwise) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "qc::from_matrix runs no vector kernel here";
  std::size_t open = 0, rotations = 0;
  EXPECT_EQ(from_matrix_d_disagreements(open, rotations), 0);
  std::printf("from_matrix double kernel: %zu of %zu rotations (rounded, near the gap) left open\n", open, rotations);
  EXPECT_GT(rotations, 5000u);
  EXPECT_LE(open, rotations / 1000);
  std::mt19937_64 g(83);
  std::vector<qc::Mat3<double>> m(11);
  std::vector<qc::Quat<double>> out(11);
  for (auto& e : m) e = qc::to_matrix(random_quat<double>(g));
  EXPECT_EQ(qc::detail::from_matrix_n_d4(m.data(), out.data(), 11), 8u);  // from_matrix_batch's dispatch
}

TEST(BatchKernels, from_matrix_double_comparison_negative_control) {
  if (!qc::detail::use_fma_kernels()) GTEST_SKIP() << "qc::from_matrix runs no vector kernel here";
  std::size_t open = 0, rotations = 0;
  int calls = 0;  // one batch in 10: one element's y one ulp up
  const long caught = from_matrix_d_disagreements(open, rotations, [&calls](std::vector<qc::Quat<double>>& out) {
    if (++calls % 10 == 0) out[2].y = std::nextafter(out[2].y, std::numeric_limits<double>::infinity());
  });
  std::printf("one ulp up in 140 results: %ld caught\n", caught);
  EXPECT_GE(caught, 100);  // (an edit that lands on a NaN result leaves it NaN)
}

TYPED_TEST(Batch, n_forms_equal_per_element_ops) {
  using T = TypeParam;
  std::mt19937_64 g(13);
  const std::size_t n = 101;
  std::vector<qc::Quat<T>> p(n), q(n), out(n), fm(n);
  std::vector<qc::Mat3<T>> m(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = random_quat<T>(g), q[i] = random_quat<T>(g), m[i] = qc::to_matrix(p[i]);
  q[7].w = std::numeric_limits<T>::infinity();
  const auto v = random_vecs<T>(g, n);
  std::vector<qc::Vec3<T>> rv(n);
  qc::rotate_batch(std::span<const qc::Quat<T>>(q), std::span<const qc::Vec3<T>>(v), std::span<qc::Vec3<T>>(rv));
  qc::mul_batch(std::span<const qc::Quat<T>>(p), std::span<const qc::Quat<T>>(q), std::span<qc::Quat<T>>(out));
  qc::from_matrix_batch(std::span<const qc::Mat3<T>>(m), std::span<qc::Quat<T>>(fm));
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(same_bits(rv[i], qc::rotate(q[i], v[i]))) << i;
    const auto e = qc::mul(p[i], q[i]);
    EXPECT_TRUE(same_bits(out[i].x, e.x) && same_bits(out[i].y, e.y) && same_bits(out[i].z, e.z) &&
                same_bits(out[i].w, e.w))
        << i;
    const auto f = qc::from_matrix(m[i]);
    EXPECT_TRUE(same_bits(fm[i].x, f.x) && same_bits(fm[i].w, f.w)) << i;
  }
  EXPECT_TRUE(all_nan(rv[7]));
  // Mismatched sizes: the common prefix only, nothing written past it.
  std::vector<qc::Quat<T>> shortp(p.begin(), p.begin() + 5), out2(n, qc::Quat<T>{T(9), T(9), T(9), T(9)});
  qc::mul_batch(std::span<const qc::Quat<T>>(shortp), std::span<const qc::Quat<T>>(q), std::span<qc::Quat<T>>(out2));
  EXPECT_EQ(out2[5].x, T(9));
  EXPECT_TRUE(same_bits(out2[4].w, qc::mul(p[4], q[4]).w));
}

// f() with the kernels as the CPU allows, with AVX-512 off, and with every
// kernel off; the switches restored after.
template <class F>
void for_each_kernel_config(const F& f) {
  bool& fma = qc::detail::fma_kernels_switch();
  bool& avx512 = qc::detail::avx512_kernels_switch();
  const bool fma_was = fma, avx512_was = avx512;
  for (const auto& [fm, a] : {std::pair{true, true}, std::pair{true, false}, std::pair{false, false}}) {
    fma = fm, avx512 = a;
    f();
  }
  fma = fma_was, avx512 = avx512_was;
}

// A quiet NaN (either sign) in one component of one element, among finite
// elements, in every position of a kernel block and of the scalar tail
// (lengths 1-19), for every batch form: that element all NaN, the others
// the per-element op's results bit for bit, and no FE_INVALID, FE_OVERFLOW
// or FE_DIVBYZERO -- with the kernels as the CPU allows, AVX-512 off, and
// every kernel off (the switches restored after). The batch side of
// subjects.Flags (whose batch entries repeat one element); a NaN vector
// reaching apply_dd's signalling range test was the defect it guards.
// `edit` may alter the batch's output first (negative control).
template <class T>
long batch_nan_lane_failures(const std::function<void(std::vector<qc::Vec3<T>>&)>& edit = {}) {
  std::mt19937_64 g(23);
  long bad = 0;
  const int flags_of_interest = FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO;
  for_each_kernel_config([&] {
    for (std::size_t n = 1; n <= 19; ++n)
      for (std::size_t k = 0; k < n; ++k) {
        const T nan = (n + k) % 2 ? std::numeric_limits<T>::quiet_NaN() : -std::numeric_limits<T>::quiet_NaN();
        auto v = random_vecs<T>(g, n);
        std::vector<qc::Quat<T>> qs(n), ps(n), qo(n);
        std::vector<qc::Mat3<T>> ms(n);
        for (std::size_t i = 0; i < n; ++i)
          qs[i] = random_quat<T>(g), ps[i] = random_quat<T>(g), ms[i] = qc::to_matrix(ps[i]);
        const auto q = random_quat<T>(g);
        const int slot = int((n * 7 + k) % 3);
        (slot == 0 ? v[k].x : slot == 1 ? v[k].y : v[k].z) = nan;
        (slot == 0 ? qs[k].y : slot == 1 ? qs[k].w : qs[k].x) = nan;
        ms[k](slot, (slot + k) % 3) = nan;
        std::vector<qc::Vec3<T>> out(n), soa(n);
        std::feclearexcept(FE_ALL_EXCEPT);
        qc::rotate_batch(q, std::span<const qc::Vec3<T>>(v), std::span<qc::Vec3<T>>(out));
        Soa::run(q, v, soa);
        const int f1 = std::fetestexcept(flags_of_interest);
        std::vector<qc::Vec3<T>> nxn(n);
        std::vector<qc::Quat<T>> fm(n);
        std::feclearexcept(FE_ALL_EXCEPT);
        qc::rotate_batch(std::span<const qc::Quat<T>>(qs), std::span<const qc::Vec3<T>>(v),
                         std::span<qc::Vec3<T>>(nxn));
        qc::mul_batch(std::span<const qc::Quat<T>>(ps), std::span<const qc::Quat<T>>(qs), std::span<qc::Quat<T>>(qo));
        qc::from_matrix_batch(std::span<const qc::Mat3<T>>(ms), std::span<qc::Quat<T>>(fm));
        const int f2 = std::fetestexcept(flags_of_interest);
        if (edit) edit(out);
        bool ok = f1 == 0 && f2 == 0;
        for (std::size_t i = 0; i < n; ++i) {
          const auto pm = qc::mul(ps[i], qs[i]), pf = qc::from_matrix(ms[i]);
          const qc::Quat<T> got_m = qo[i], got_f = fm[i];
          if (i == k) {
            ok = ok && all_nan(out[i]) && all_nan(soa[i]) && all_nan(nxn[i]) &&
                 std::isnan(got_m.x) && std::isnan(got_m.y) && std::isnan(got_m.z) && std::isnan(got_m.w) &&
                 std::isnan(got_f.x) && std::isnan(got_f.y) && std::isnan(got_f.z) && std::isnan(got_f.w);
          } else {
            ok = ok && same_bits(out[i], qc::rotate(q, v[i])) && same_bits(soa[i], out[i]) &&
                 same_bits(nxn[i], qc::rotate(qs[i], v[i])) && std::memcmp(&got_m, &pm, sizeof pm) == 0 &&
                 std::memcmp(&got_f, &pf, sizeof pf) == 0;
          }
        }
        bad += !ok;
      }
  });
  return bad;
}

TYPED_TEST(Batch, quiet_nan_lane_raises_no_flag) { EXPECT_EQ(batch_nan_lane_failures<TypeParam>(), 0); }

// Elements at the top of the double range (a component of 2^1000 or more,
// up to DBL_MAX) and quiet NaNs with such companions, one per batch among
// ordinary elements: the batch forms give qc::rotate's results bit for bit
// and raise no flag (FE_INVALID, FE_OVERFLOW, FE_DIVBYZERO) that the loop
// of qc::rotate over the same elements does not, and none at all where the
// element holds a quiet NaN (README's contract) -- with the kernels as the
// CPU allows, AVX-512 off, and every kernel off. Defects it guards (found
// by review): apply_dd's sigma, 2^1024 for a component in [2^1022,
// 2^1023), made fma(hi, v, sigma) - sigma Inf - Inf; and |v|_1 of a NaN
// element with two components near DBL_MAX overflowed. Returns the
// failing cases; `edit` may alter the batch's output first (negative
// control).
long huge_lane_failures(const std::function<void(std::vector<qc::Vec3<double>>&)>& edit = {}, int edit_form = 0) {
  std::mt19937_64 g(1022);
  const double big = std::numeric_limits<double>::max(), nan = std::numeric_limits<double>::quiet_NaN();
  const qc::Vec3<double> cases[] = {
      {0x1p1022, 0, 0},      {0x1.8p1022, 1, 1},    {-0x1p1023, 0.5, -2},  {big, 0, 0},
      {big, -big, 1},        {0x1p1000, 1, 1},      {1, 0x1.fp1023, -3},   {big, big, nan},
      {nan, -big, 0x1p1023}, {0x1p1021, nan, big},  {0x1p1000, 0x1p1000, nan}, {0x1p600, 1, -1},
      {0x1.fp590, 0x1p590, 2}, {0, 0, 0}};
  // N x N: q out of rotate_fma's range at both ends (a zero q: the
  // identity), each with an ordinary v and with the cases above.
  const qc::Quat<double> qcases[] = {{0, 0, 0, 0},       {0, 0, 0, 0x1p-515},  {0x1p-600, 0, 0, 0x1p-600},
                                     {0x1p-1074, 0, 0, 0}, {0, 0x1.fp-203, 0, 0}, {0x1p201, 0, 0, 1},
                                     {1, 0x1p300, -2, 0},  {0x1p200, 0x1p200, 0x1p200, 0x1p200},
                                     {0x1p600, 0, 1, 0},   {0x1p1000, 0, 0, -0x1p1000},
                                     {0x1p600, nan, 0, 1}, {nan, 0, 0, 0}};
  const int flags_of_interest = FE_INVALID | FE_OVERFLOW | FE_DIVBYZERO;
  long bad = 0;
  for_each_kernel_config([&] {
    const std::size_t nc = std::size(cases), nq = std::size(qcases);
    for (std::size_t ci = 0; ci < nc * (nq + 1); ++ci)
      for (const std::size_t n : {std::size_t(8), std::size_t(16), std::size_t(19)})
        for (std::size_t k : {std::size_t(0), std::size_t(5), n - 1}) {
          auto v = random_vecs<double>(g, n);
          std::vector<qc::Quat<double>> qs(n);
          for (auto& e : qs) e = random_quat<double>(g);
          const auto& c = cases[ci % nc];
          if (ci >= nc) qs[k] = qcases[ci / nc - 1];
          if (ci < nc || ci % 2) v[k] = c;
          const auto q = random_quat<double>(g);
          std::vector<qc::Vec3<double>> want(n), want_nxn(n), out(n), soa(n), nxn(n);
          std::feclearexcept(FE_ALL_EXCEPT);
          for (std::size_t i = 0; i < n; ++i) want[i] = qc::rotate(q, v[i]), want_nxn[i] = qc::rotate(qs[i], v[i]);
          const int loop = std::fetestexcept(flags_of_interest);
          std::feclearexcept(FE_ALL_EXCEPT);
          qc::rotate_batch(q, std::span<const qc::Vec3<double>>(v), std::span<qc::Vec3<double>>(out));
          Soa::run(q, v, soa);
          qc::rotate_batch(std::span<const qc::Quat<double>>(qs), std::span<const qc::Vec3<double>>(v),
                           std::span<qc::Vec3<double>>(nxn));
          if (edit) edit(edit_form == 0 ? out : edit_form == 1 ? soa : nxn);  // (a control may raise a flag)
          const int batch = std::fetestexcept(flags_of_interest);
          const bool has_nan = std::isnan(v[k].x) || std::isnan(v[k].y) || std::isnan(v[k].z) ||
                               std::isnan(qs[k].x) || std::isnan(qs[k].y) || std::isnan(qs[k].z) ||
                               std::isnan(qs[k].w);
          bool ok = (batch & ~loop) == 0 && !(has_nan && (batch | loop) != 0);
          for (std::size_t i = 0; i < n; ++i)
            ok = ok && same_bits(out[i], want[i]) && same_bits(soa[i], want[i]) && same_bits(nxn[i], want_nxn[i]);
          bad += !ok;
        }
  });
  return bad;
}
TEST(BatchKernels, huge_lanes_raise_no_flag_the_loop_does_not) {
  EXPECT_EQ(huge_lane_failures(), 0);
  // Negative controls: one output component of each form changed in one
  // case in 20, and a flag raised in the batch section, are caught.
  for (int form = 0; form < 3; ++form) {
    int n = 0;
    EXPECT_GT(huge_lane_failures(
                  [&n](std::vector<qc::Vec3<double>>& out) {
                    if (++n % 20 == 0) out[0].y = std::nextafter(out[0].y, 0.0);
                  },
                  form),
              0)
        << "form " << form;
  }
  int m = 0;
  EXPECT_GT(huge_lane_failures([&m](std::vector<qc::Vec3<double>>&) {
              if (++m % 20 == 0) std::feraiseexcept(FE_INVALID);
            }),
            0);
}

TYPED_TEST(Batch, quiet_nan_lane_negative_control) {
  using T = TypeParam;
  // The NaN element's output made finite in one case in 50: caught.
  int n = 0;
  EXPECT_GT(batch_nan_lane_failures<T>([&n](std::vector<qc::Vec3<T>>& out) {
              if (++n % 50 == 0)
                for (auto& o : out) o = {T(0), T(0), T(0)};
            }),
            0);
  // And a flag raised inside the checked region is seen (0/0: what an
  // ordered compare on a quiet NaN, as apply_dd's range test, raised under
  // GCC).
  volatile T zero = T(0);
  std::feclearexcept(FE_ALL_EXCEPT);
  volatile T q = zero / zero;
  EXPECT_TRUE(std::isnan(q));
  EXPECT_NE(std::fetestexcept(FE_INVALID), 0);
}

}  // namespace
