// The fast long double reference of `quatcheck sweep` (tools/sweep/sweep.hpp)
// agrees with the MPFR reference (harness::reference, 256 bits) to 2^-60
// relative -- normwise for quaternions and axes, relative for the angle --
// on edge and random inputs of every swept op and subspace. That agreement is
// what kReferenceMargin (2^-36 float ulp) rests on.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "harness/reference.hpp"
#include "qc/qc.hpp"
#include "tools/sweep/sweep.hpp"

namespace qc::sweep {
namespace {

constexpr long double kTol = 0x1p-60L;

LD value(const Exact& e) { return static_cast<LD>(e.hi) + static_cast<LD>(e.lo); }

// max_i |fast_i - ref_i| / ||ref|| over components [first, first + n).
LD rel_diff(const std::array<Exact, 4>& fast, const harness::RefResult& ref, int first, int n) {
  LD d = 0, nn = 0;
  for (int i = first; i < first + n; ++i) {
    const LD r = static_cast<LD>(ref.hi[i]) + static_cast<LD>(ref.lo[i]);
    d = std::max(d, fabsl(value(fast[static_cast<std::size_t>(i)]) - r));
    nn += r * r;
  }
  return nn == 0 ? d : d / sqrtl(nn);
}

std::vector<float> angles() {
  std::vector<float> v{0.0f, 0x1p-149f, 0x1p-126f, 0x1p-60f, 0x1p-30f, 0x1p-12f, 1e-3f, 0.5f, 1.0f};
  const float pi = static_cast<float>(std::numbers::pi), two_pi = static_cast<float>(2 * std::numbers::pi);
  for (float c : {pi / 2, pi, 3 * pi / 2, two_pi})
    for (float d : {std::nextafter(c, 0.0f), c, std::nextafter(c, 10.0f)}) v.push_back(d);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, two_pi);
  std::uniform_int_distribution<std::uint32_t> bits(0, std::bit_cast<std::uint32_t>(two_pi));
  for (int i = 0; i < 300; ++i) v.push_back(u(rng));
  for (int i = 0; i < 300; ++i) v.push_back(std::bit_cast<float>(bits(rng)));  // log-spread
  return v;
}

std::vector<float> ts() {
  std::vector<float> v{0.0f, 0x1p-149f, 0x1p-100f, 0x1p-24f, 0.25f, 0.5f, std::nextafter(1.0f, 0.0f), 1.0f};
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::uniform_int_distribution<std::uint32_t> bits(0, 0x3f800000u);
  for (int i = 0; i < 300; ++i) v.push_back(u(rng));
  for (int i = 0; i < 300; ++i) v.push_back(std::bit_cast<float>(bits(rng)));
  return v;
}

harness::Call call(Op op, std::initializer_list<double> in) {
  harness::Call c{op, {}, {}};
  for (double x : in) c.in.push(x);
  return c;
}

TEST(SweepReference, FromAxisAngleAgreesWithMpfr) {
  for (const char* ax : {"x", "y", "z", "diag"}) {
    const auto a = axis_named(ax);
    for (float t : angles()) {
      const auto ref = harness::reference(call(Op::from_axis_angle, {a[0], a[1], a[2], t}));
      ASSERT_EQ(ref.status, harness::Status::ok);
      EXPECT_LE(rel_diff(ref_from_axis_angle(a, t), ref, 0, 4), kTol) << ax << " t=" << hexf(t);
    }
  }
}

TEST(SweepReference, ToAxisAngleAgreesWithMpfr) {
  std::vector<std::array<float, 4>> qs;
  for (const char* ax : {"x", "y", "z", "diag"}) {
    const auto a = axis_named(ax);
    for (float t : angles()) {
      const auto q = from_axis_angle(Vec3<float>{a[0], a[1], a[2]}, t);
      qs.push_back({q.x, q.y, q.z, q.w});
    }
  }
  std::mt19937 rng(3);
  std::normal_distribution<float> nd;
  for (int i = 0; i < 300; ++i) qs.push_back({nd(rng), nd(rng), nd(rng), nd(rng)});
  for (const auto& q : qs) {
    const auto ref = harness::reference(call(Op::to_axis_angle, {q[0], q[1], q[2], q[3]}));
    ASSERT_EQ(ref.status, harness::Status::ok);
    const auto fast = ref_to_axis_angle(q);
    EXPECT_LE(rel_diff(fast, ref, 0, 3), kTol) << hexf(q[0]) << " " << hexf(q[1]) << " " << hexf(q[2]) << " " << hexf(q[3]);
    EXPECT_LE(rel_diff(fast, ref, 3, 1), kTol) << "angle of " << hexf(q[0]) << " " << hexf(q[3]);
  }
}

TEST(SweepReference, SlerpAndNlerpAgreeWithMpfr) {
  for (const char* name : {"near_parallel", "generic", "near_antipodal"}) {
    const Pair p = pair_named(name);
    const PairConst k = pair_constants(p);
    for (float t : ts()) {
      for (Op op : {Op::slerp, Op::nlerp}) {
        const auto c = call(op, {p.q0[0], p.q0[1], p.q0[2], p.q0[3], p.q1[0], p.q1[1], p.q1[2], p.q1[3], t});
        const auto ref = harness::reference(c);
        ASSERT_EQ(ref.status, harness::Status::ok);
        const auto fast = op == Op::slerp ? ref_slerp(k, t) : ref_nlerp(k, t);
        EXPECT_LE(rel_diff(fast, ref, 0, 4), kTol) << name << (op == Op::slerp ? " slerp" : " nlerp") << " t=" << hexf(t);
      }
    }
  }
}

// The float-key iteration visits every float in order, once.
TEST(SweepReference, KeysOrderFloats) {
  EXPECT_LT(key_of(-0.0f), key_of(0.0f));
  EXPECT_EQ(key_of(0x1p-149f), key_of(0.0f) + 1);
  EXPECT_EQ(float_of(key_of(1.0f) + 1), std::nextafter(1.0f, 2.0f));
  EXPECT_EQ(float_of(key_of(-1.0f) + 1), std::nextafter(-1.0f, 0.0f));
  EXPECT_EQ(std::uint64_t(key_of(1.0f)) - key_of(0.0f) + 1, 0x3f800001u);
}

}  // namespace
}  // namespace qc::sweep
