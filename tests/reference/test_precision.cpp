// The two-precision self-check: every op of the table evaluated at the working
// precision P = harness::working_bits (128) and at 2P must agree to 2^-100
// relative to the result's magnitude (2^-200 if P >= 256; per result group:
// the whole vector/quaternion/matrix, and for axis_angle the axis and the
// angle separately) -- far below half an ulp of double (2^-53) and of the
// double-double (2^-106) the harness keeps. This proves P bits suffice (every
// truncation in qc::ref depends on the precision, so an error at P is not
// repeated at 2P). A negative control shows the check detects a too-low
// precision.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "harness/generators.hpp"
#include "harness/ops.hpp"
#include "test_util.hpp"

namespace qc::reftest {
namespace {

using harness::Kind;
using harness::OpSpec;
using harness::Status;

// ---- input generation ----
struct Gen {
  std::mt19937_64 rng{20240611};
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); }
  std::array<double, 4> unit_quat() {
    std::array<double, 4> q{};
    double n = 0;
    do {
      for (auto& x : q) x = uni(-1, 1);
      n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    } while (n < 1e-3);
    for (auto& x : q) x /= n;
    return q;
  }
  std::array<double, 3> unit_vec() {
    const auto q = unit_quat();
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    return {q[0] / n, q[1] / n, q[2] / n};
  }
  // edge quaternions: near identity, near 180 deg, scaled huge/subnormal, exact
  std::array<double, 4> quat(int cls) {
    auto q = unit_quat();
    switch (cls % 7) {
      case 0: return q;
      case 1: {  // near identity
        const double e = std::ldexp(1.0, -pick(60) - 1);
        return {q[0] * e, q[1] * e, q[2] * e, 1.0};
      }
      case 2: {  // near a half turn
        const double e = std::ldexp(1.0, -pick(60) - 1);
        return {q[0], q[1], q[2], e * q[3]};
      }
      case 3: {  // huge
        const double s = std::ldexp(1.0, 900 + pick(120));
        for (auto& x : q) x *= s;
        return q;
      }
      case 4: {  // subnormal components
        const double s = std::ldexp(1.0, -1030 - pick(30));
        for (auto& x : q) x *= s;
        return q;
      }
      case 5: {  // exact small integers
        return {double(pick(5) - 2), double(pick(5) - 2), double(pick(5) - 2), double(pick(4) + 1)};
      }
      default: {  // non-unit
        const double s = uni(0.01, 100);
        for (auto& x : q) x *= s;
        return q;
      }
    }
  }
  std::array<double, 3> vec(int cls) {
    auto v = unit_vec();
    const double s = cls % 5 == 3 ? std::ldexp(1.0, 900) : cls % 5 == 4 ? std::ldexp(1.0, -1040) : uni(0.1, 10);
    for (auto& x : v) x *= s;
    if (cls % 5 == 2) v = {double(pick(3) - 1), double(pick(3) - 1), 1.0};
    return v;
  }
};

// Rotation matrix of q in double (inputs for from_matrix), optionally perturbed.
std::array<double, 9> matrix_of(const std::array<double, 4>& q, double noise, Gen& g) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  std::array<double, 9> m{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
  for (auto& e : m) e += noise * g.uni(-1, 1);
  return m;
}

std::vector<Call> inputs_for(const OpSpec& sp, Gen& g, int count) {
  std::vector<Call> calls;
  for (int n = 0; n < count; ++n) {
    Call c;
    c.op = sp.op;
    c.order = euler_order(n % euler_order_count);
    const int cls = n;
    // paired ops: relate the second argument to the first for near-equal / near-opposite pairs
    if (sp.op == Op::nlerp || sp.op == Op::slerp || sp.op == Op::mul || sp.op == Op::dot) {
      auto a = g.quat(cls % 7 == 1 || cls % 7 == 2 ? 0 : cls);
      auto b = g.unit_quat();
      const int rel = (n / 7) % 4;
      const double e = std::ldexp(1.0, -g.pick(50) - 3);
      if (rel == 1) b = {a[0] + e * b[0], a[1] + e * b[1], a[2] + e * b[2], a[3] + e * b[3]};
      if (rel == 2) b = {-a[0] + e * b[0], -a[1] + e * b[1], -a[2] + e * b[2], -a[3] + e * b[3]};
      for (double x : a) c.in.push(x);
      for (double x : b) c.in.push(x);
      if (sp.nargs == 3) {
        const double ts[] = {0.0, 0.5, 1.0, 0.25, -0.5, 1.5, 1.0 / 3};
        c.in.push(n % 3 == 0 ? g.uni(0, 1) : ts[g.pick(7)]);
      }
      calls.push_back(c);
      continue;
    }
    if (sp.op == Op::from_two_vectors || sp.op == Op::look_rotation) {
      auto a = g.vec(cls);
      auto b = g.unit_vec();
      const int rel = (n / 5) % 4;
      const double e = std::ldexp(1.0, -g.pick(45) - 3);
      if (rel == 1) b = {a[0] + e * b[0] * std::fabs(a[0] + a[1] + a[2]), a[1], a[2] - e * a[0]};
      if (rel == 2) b = {-a[0] + e * b[0] * std::fabs(a[0]), -a[1] + e * b[1] * std::fabs(a[1]), -a[2]};
      for (double x : a) c.in.push(x);
      for (double x : b) c.in.push(x);
      calls.push_back(c);
      continue;
    }
    for (int a = 0; a < sp.nargs; ++a) {
      switch (sp.args[static_cast<std::size_t>(a)]) {
        case Kind::quat: {
          auto q = g.quat(cls);
          // to_euler: also near and at gimbal lock (x w = y z type configurations)
          if (sp.op == Op::to_euler && n % 6 == 5) {
            const double e = std::ldexp(1.0, -g.pick(60) - 1);
            const double r = g.uni(-1, 1);
            q = {r, 1.0 + e, 1 - r, (n % 12 == 5 ? 1.0 : 0.5)};
          }
          for (double x : q) c.in.push(x);
          break;
        }
        case Kind::vec3:
          for (double x : g.vec(cls)) c.in.push(x);
          break;
        case Kind::angles: {
          const double lock = (n % 4 == 0) ? M_PI / 2 : (n % 4 == 1 ? M_PI : g.uni(-3, 3));
          c.in.push(g.uni(-M_PI, M_PI));
          c.in.push(n % 2 == 0 ? lock : g.uni(-M_PI, M_PI));
          c.in.push(g.uni(-M_PI, M_PI));
          break;
        }
        case Kind::mat3: {
          const auto q = g.quat(cls % 3 == 0 ? 2 : cls % 3 == 1 ? 1 : 0);
          const double nq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
          const std::array<double, 4> u{q[0] / nq, q[1] / nq, q[2] / nq, q[3] / nq};
          const double noise = n % 4 == 0 ? 0.0 : n % 4 == 1 ? 1e-12 : n % 4 == 2 ? 1e-3 : 0.3;
          for (double x : matrix_of(u, noise, g)) c.in.push(x);
          break;
        }
        case Kind::scalar: {
          const double t = n % 5 == 0 ? std::ldexp(1.0, -g.pick(100)) : n % 5 == 1 ? M_PI : g.uni(-10, 10);
          c.in.push(t);
          break;
        }
        default: break;
      }
    }
    calls.push_back(c);
  }
  return calls;
}

// Result groups compared separately (axis_angle: axis, then angle).
std::vector<std::pair<int, int>> groups(Kind k) {
  if (k == Kind::axis_angle) return {{0, 3}, {3, 4}};
  return {{0, harness::width(k)}};
}

// Agreement of bits_a against bits_b; returns the worst log2 relative difference
// (-inf: identical) or +inf on a status mismatch.
double disagreement(const Call& c, int bits_a, int bits_b, std::string* why = nullptr) {
  MpOut a, b;
  const Status sa = harness::reference_mpfr(c, bits_a, a.ptr.data());
  const Status sb = harness::reference_mpfr(c, bits_b, b.ptr.data());
  if (sa != sb) {
    if (why) *why = std::string("status ") + std::string(status_name(sa)) + " vs " + std::string(status_name(sb));
    return INFINITY;
  }
  if (sa != Status::ok) return -INFINITY;
  double worst = -INFINITY;
  for (const auto& [lo, hi] : groups(harness::spec(c.op).result)) {
    double mag = -INFINITY;
    for (int i = lo; i < hi; ++i) mag = std::max(mag, log2_abs(b.v[static_cast<std::size_t>(i)]));
    for (int i = lo; i < hi; ++i) {
      const double d = log2_absdiff(a.v[static_cast<std::size_t>(i)], b.v[static_cast<std::size_t>(i)]);
      if (d == -INFINITY) continue;
      worst = std::max(worst, mag == -INFINITY ? INFINITY : d - mag);
    }
  }
  return worst;
}

std::string describe(const Call& c) {
  std::string s(harness::spec(c.op).name);
  s += " order " + std::to_string(index_of(c.order)) + " in:";
  for (int i = 0; i < c.in.n; ++i) {
    char buf[40];
    std::snprintf(buf, sizeof buf, " %a", c.in[i]);
    s += buf;
  }
  return s;
}

// Working precision P = harness::working_bits, checked against 2P.
constexpr int kP = harness::working_bits;
constexpr int k2P = 2 * harness::working_bits;
constexpr double kTolLog2 = kP >= 256 ? -200 : -100;
constexpr int kPerOp = 280;

TEST(RefPrecision, EveryOpOfTheTableAgreesAtPAnd2PBits) {
  Gen g;
  std::set<std::string> checked;
  for (const auto& sp : harness::op_table) {
    int ok = 0, special = 0;
    double worst = -INFINITY;
    for (const Call& c : inputs_for(sp, g, kPerOp)) {
      std::string why;
      const double d = disagreement(c, kP, k2P, &why);
      worst = std::max(worst, d);
      EXPECT_LE(d, kTolLog2) << describe(c) << " " << why;
      MpOut tmp;
      (harness::reference_mpfr(c, 64, tmp.ptr.data()) == Status::ok ? ok : special)++;
    }
    EXPECT_GT(ok, kPerOp / 2) << sp.name << ": too few ok evaluations to prove anything";
    checked.insert(std::string(sp.name));
    std::printf("  %-17s worst log2 rel. difference %d vs %d bits: %7.1f (%d ok, %d special)\n",
                std::string(sp.name).c_str(), kP, k2P, worst, ok, special);
  }
  EXPECT_EQ(checked.size(), harness::op_table.size()) << "an op of the table was not self-checked";
}

// The same check over the campaign generators' inputs: every op, every input
// class that applies to it (adversarial included: huge, subnormal and zero
// components mixed), float- and double-exact inputs.
TEST(RefPrecision, EveryOpAndInputClassOfTheCampaignsAgreesAtPAnd2PBits) {
  constexpr int kPerClass = 48;
  for (const auto& sp : harness::op_table) {
    double worst = -INFINITY;
    int n = 0;
    for (harness::InputClass cls : harness::classes_for(sp.op)) {
      for (int k = 0; k < kPerClass; ++k, ++n) {
        const int order = k % euler_order_count;
        harness::Rng rng = harness::rng_for(20240612, sp.op, cls, order, static_cast<std::uint64_t>(k));
        const Call c = harness::generate(sp.op, cls, k % 2 ? harness::Precision::f32 : harness::Precision::f64, rng, order);
        std::string why;
        const double d = disagreement(c, kP, k2P, &why);
        worst = std::max(worst, d);
        EXPECT_LE(d, kTolLog2) << describe(c) << " class " << harness::class_name(cls) << " " << why;
      }
    }
    std::printf("  %-17s worst log2 rel. difference %d vs %d bits over the campaign classes: %7.1f (%d samples)\n",
                std::string(sp.name).c_str(), kP, k2P, worst, n);
  }
}

// Negative control: the same check at a deliberately too-low precision fails
// for every op (30 bits: inputs and arithmetic lose bits; P - 38 bits, i.e. 90
// at P = 128: arithmetic only, inputs still exact).
TEST(RefPrecision, NegativeControlTooLowPrecisionIsDetected) {
  Gen g;
  for (const auto& sp : harness::op_table) {
    for (int low : {30, kP - 38}) {
      int detected = 0, tried = 0;
      for (const Call& c : inputs_for(sp, g, 40)) {
        if (disagreement(c, 512, 512) != -INFINITY) continue;  // sanity: identical at equal precision
        ++tried;
        if (disagreement(c, low, 512) > kTolLog2) ++detected;
      }
      // conjugate of doubles is exact from 53 bits on, mul and dot (exact
      // products, correctly rounded sums that fit) from 106 + a few bits: nothing
      // to detect there
      if (low >= 53 && sp.op == Op::conjugate) continue;
      if (low >= 120 && (sp.op == Op::mul || sp.op == Op::dot)) continue;
      EXPECT_GT(detected, 0) << sp.name << " at " << low << " bits: the self-check would not notice";
      EXPECT_GT(tried, 30) << sp.name;
    }
  }
}

}  // namespace
}  // namespace qc::reftest
