#include "harness/shrink.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <utility>

#include "harness/metrics.hpp"
#include "harness/ops.hpp"

namespace qc::harness {
namespace {

// Significant bits of a finite nonzero double (1 for a power of two).
int significand_bits(double x) {
  int e = 0;
  const double m = std::frexp(std::fabs(x), &e);  // [0.5, 1)
  const auto mant = static_cast<std::uint64_t>(std::ldexp(m, 53));
  return 53 - std::countr_zero(mant);
}

bool exact_in(double v, Precision p) {
  return std::isfinite(v) && round_to_target(v, p) == v;
}

// k * pi/2 rounded to the precision (k = 1..4, with sign).
double half_pi_multiple(int k, Precision p) {
  const long double v = static_cast<long double>(k) * (std::numbers::pi_v<long double> / 2);
  return round_to_target(static_cast<double>(v), p);
}

// k (1..4) if |x| is k*pi/2 rounded to p, else 0.
int half_pi_index(double x, Precision p) {
  const double a = std::fabs(x);
  if (a < 1 || a > 7) return 0;
  for (int k = 1; k <= 4; ++k)
    if (a == half_pi_multiple(k, p)) return k;
  return 0;
}

// x rounded to nearest (ties to even) with b significant bits.
double round_bits(double x, int b) {
  const int s = b - 1 - std::ilogb(x);
  return std::ldexp(std::nearbyint(std::ldexp(x, s)), -s);
}

// x rounded to the nearest multiple of 2^-j.
double round_grid(double x, int j) { return std::ldexp(std::nearbyint(std::ldexp(x, j)), -j); }

constexpr int bit_steps[] = {1, 2, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52};
constexpr int grid_steps[] = {0, 1, 2, 3, 4, 6, 8, 12, 16, 20, 24};

// The round values component x may take (group 2), simplest first.
std::vector<double> round_values(double x, InputRole role, Precision p) {
  std::vector<double> v;
  const Simplicity here = simplicity(x, role, p);
  if (!std::isfinite(x)) {
    v = {1.0, -1.0};
  } else if (x != 0) {
    const double s = std::copysign(1.0, x);
    v.push_back(s);
    if (s < 0) v.push_back(1.0);
    for (double r : {std::nearbyint(x), std::trunc(x)})
      if (std::fabs(r) >= 2 && std::fabs(r) <= 16) v.push_back(r);
    const int e = std::ilogb(x);
    for (int pe : {e, e + 1, e / 2, e - (e > 0) + (e < 0)}) v.push_back(s * std::ldexp(1.0, pe));
    if (role == InputRole::angle)
      for (int k = 1; k <= 4; ++k) v.push_back(s * half_pi_multiple(k, p));
    if (role != InputRole::value)
      for (int j : grid_steps) v.push_back(round_grid(x, j));
  }
  std::vector<std::pair<Simplicity, double>> keyed;
  for (double c : v) {
    if (c == 0 || c == x || !exact_in(c, p)) continue;  // 0 is group 1
    const Simplicity sc = simplicity(c, role, p);
    if (sc < here) keyed.emplace_back(sc, c);
  }
  std::stable_sort(keyed.begin(), keyed.end(), [x](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return std::fabs(a.second - x) < std::fabs(b.second - x);
  });
  std::vector<double> out;
  for (const auto& [sc, c] : keyed)
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  return out;
}

// Offset in the inputs of the j-th quaternion argument of op, or -1.
int quat_offset(Op op, int j) {
  const OpSpec& s = spec(op);
  int at = 0, seen = 0;
  for (int a = 0; a < s.nargs; ++a) {
    const Kind k = s.args[static_cast<std::size_t>(a)];
    if (k == Kind::quat && seen++ == j) return at;
    at += width(k);
  }
  return -1;
}

// Component i of the quaternion at `at` set to 0 and the others scaled by
// |q| / |q without i|, rounded to p; nullopt when that is not finite or not
// strictly simpler (fewer nonzero components) than the call.
std::optional<Call> zero_keeping_norm(const Call& call, int at, int i, Precision p) {
  using L = long double;
  L all = 0, rest = 0;
  for (int c = at; c < at + 4; ++c) {
    const L x = call.in[c];
    all += x * x;
    if (c != i) rest += x * x;
  }
  if (!(rest > 0) || !std::isfinite(static_cast<double>(all))) return std::nullopt;
  const L scale = std::sqrt(all / rest);
  Call c = call;
  for (int k = at; k < at + 4; ++k) c.in[k] = k == i ? 0.0 : round_to_target(static_cast<double>(call.in[k] * scale), p);
  for (int k = at; k < at + 4; ++k)
    if (!exact_in(c.in[k], p)) return std::nullopt;
  if (!(simplicity(c, p) < simplicity(call, p))) return std::nullopt;
  return c;
}

// The unit quaternion of a (near-)rotation matrix, Shepperd's method in long
// double, for M v = rotate(q, v) (row-major M).
std::array<long double, 4> quat_of_matrix(const Values& m) {
  using L = long double;
  auto at = [&](int r, int c) { return static_cast<L>(m[3 * r + c]); };
  const L tr = at(0, 0) + at(1, 1) + at(2, 2);
  std::array<L, 4> q{};  // x y z w
  if (tr >= at(0, 0) && tr >= at(1, 1) && tr >= at(2, 2)) {
    const L w = std::sqrt(std::max(L(0), 1 + tr)) / 2;
    q = {(at(2, 1) - at(1, 2)) / (4 * w), (at(0, 2) - at(2, 0)) / (4 * w), (at(1, 0) - at(0, 1)) / (4 * w), w};
  } else if (at(0, 0) >= at(1, 1) && at(0, 0) >= at(2, 2)) {
    const L x = std::sqrt(std::max(L(0), 1 + at(0, 0) - at(1, 1) - at(2, 2))) / 2;
    q = {x, (at(0, 1) + at(1, 0)) / (4 * x), (at(0, 2) + at(2, 0)) / (4 * x), (at(2, 1) - at(1, 2)) / (4 * x)};
  } else if (at(1, 1) >= at(2, 2)) {
    const L y = std::sqrt(std::max(L(0), 1 - at(0, 0) + at(1, 1) - at(2, 2))) / 2;
    q = {(at(0, 1) + at(1, 0)) / (4 * y), y, (at(1, 2) + at(2, 1)) / (4 * y), (at(0, 2) - at(2, 0)) / (4 * y)};
  } else {
    const L z = std::sqrt(std::max(L(0), 1 - at(0, 0) - at(1, 1) + at(2, 2))) / 2;
    q = {(at(0, 2) + at(2, 0)) / (4 * z), (at(1, 2) + at(2, 1)) / (4 * z), z, (at(1, 0) - at(0, 1)) / (4 * z)};
  }
  return q;
}

// The rotation matrix of q / |q|, rounded to p (nullopt for q = 0).
std::optional<Values> matrix_of_quat(const Values& qv, Precision p) {
  using L = long double;
  L x = qv[0], y = qv[1], z = qv[2], w = qv[3];
  const L n = std::sqrt(x * x + y * y + z * z + w * w);
  if (!(n > 0) || !std::isfinite(static_cast<double>(n))) return std::nullopt;
  x /= n, y /= n, z /= n, w /= n;
  const L m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                  2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                  2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  Values out;
  for (L e : m) out.push(round_to_target(static_cast<double>(e), p));
  return out;
}

// Rotation matrices of simpler quaternions: a rotation input moves as a
// rotation (zeroing one entry of a rotation matrix leaves the rotations).
void rotation_matrix_candidates(const Call& call, Precision p, std::vector<Call>& out) {
  const auto q = quat_of_matrix(call.in);
  Call qc{Op::normalize, {}, {}};
  for (long double c : q) qc.in.push(round_to_target(static_cast<double>(c), p));
  const Simplicity here = simplicity(call, p);
  for (const Call& q2 : shrink_candidates(qc, p)) {
    const auto m = matrix_of_quat(q2.in, p);
    if (!m) continue;
    Call c = call;
    c.in = *m;
    if (simplicity(c, p) < here) out.push_back(c);
  }
}

}  // namespace

InputRole input_role(Op op, int component) {
  switch (op) {
    case Op::from_axis_angle: return component == 3 ? InputRole::angle : InputRole::value;
    case Op::from_euler:
    case Op::euler_to_matrix: return InputRole::angle;
    case Op::nlerp:
    case Op::slerp: return component == 8 ? InputRole::t : InputRole::value;
    default: return InputRole::value;
  }
}

bool rotation_inputs(const Call& call, Precision p) {
  const double tol = 64 * (p == Precision::f32 ? 0x1p-23 : 0x1p-52);
  for (int j = 0; j < 3; ++j) {
    const int at = quat_offset(call.op, j);
    if (at < 0) break;
    long double n = 0;
    for (int i = at; i < at + 4; ++i) n += static_cast<long double>(call.in[i]) * call.in[i];
    if (!(std::fabs(std::sqrt(static_cast<double>(n)) - 1) <= tol)) return false;
  }
  if (call.op == Op::from_matrix) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        long double d = 0;
        for (int k = 0; k < 3; ++k) d += static_cast<long double>(call.in[k * 3 + i]) * call.in[k * 3 + j];
        if (!(std::fabs(static_cast<double>(d) - (i == j ? 1.0 : 0.0)) <= tol)) return false;
      }
  }
  return true;
}

Simplicity simplicity(double x, InputRole role, Precision p) {
  Simplicity s;
  s.negative = !std::isnan(x) && std::signbit(x) ? 1 : 0;
  if (x == 0) return s;
  s.nonzero = 1;
  if (!std::isfinite(x)) {
    s.bits = 64;
    return s;
  }
  if (role == InputRole::angle)
    if (const int k = half_pi_index(x, p)) {
      s.bits = significand_bits(k);
      s.exponent = std::ilogb(k);
      return s;
    }
  s.bits = significand_bits(x);
  s.exponent = std::abs(std::ilogb(x));
  return s;
}

Simplicity simplicity(const Call& call, Precision p) {
  Simplicity s;
  for (int i = 0; i < call.in.n; ++i) s = s + simplicity(call.in[i], input_role(call.op, i), p);
  return s;
}

std::vector<Call> shrink_candidates(const Call& call, Precision p) {
  std::vector<Call> out;
  const int n = call.in.n;
  auto with = [&](int i, double v) {
    Call c = call;
    c.in[i] = v;
    out.push_back(c);
  };
  // 0. a rotation matrix input: the matrix of a simpler quaternion
  if (call.op == Op::from_matrix && rotation_inputs(call, p)) rotation_matrix_candidates(call, p, out);
  // 1. a component set to 0; in a quaternion argument, also with the others
  //    rescaled to keep the norm (a unit input stays unit within rounding, so
  //    a failure that needs rotation inputs survives)
  const int quat_at[3] = {quat_offset(call.op, 0), quat_offset(call.op, 1), quat_offset(call.op, 2)};
  for (int i = 0; i < n; ++i) {
    if (call.in[i] == 0) continue;  // NaN != 0: NaN is set to 0 too
    with(i, 0.0);
    for (int at : quat_at)
      if (at >= 0 && i >= at && i < at + 4)
        if (auto c = zero_keeping_norm(call, at, i, p)) out.push_back(*c);
  }
  // 2. a component set to a round value
  for (int i = 0; i < n; ++i)
    for (double v : round_values(call.in[i], input_role(call.op, i), p)) with(i, v);
  // 3. a component rounded to fewer significand bits
  for (int i = 0; i < n; ++i) {
    const double x = call.in[i];
    if (!std::isfinite(x) || x == 0) continue;
    const InputRole role = input_role(call.op, i);
    const Simplicity here = simplicity(x, role, p);
    double last = x;
    for (int b : bit_steps) {
      const double r = round_bits(x, b);
      if (r == x) break;  // x has no more than b bits
      if (r == last || !exact_in(r, p) || !(simplicity(r, role, p) < here)) continue;
      last = r;
      with(i, r);
    }
  }
  // 4. a component made positive
  for (int i = 0; i < n; ++i) {
    const double x = call.in[i];
    if (!std::isnan(x) && std::signbit(x)) with(i, -x);
  }
  // Groups 2 and 3 may coincide (a power of two is a 1-bit rounding): keep the first.
  std::vector<Call> unique;
  for (const Call& c : out) {
    const bool seen = std::any_of(unique.begin(), unique.end(), [&](const Call& u) {
      for (int i = 0; i < n; ++i)
        if (std::bit_cast<std::uint64_t>(u.in[i]) != std::bit_cast<std::uint64_t>(c.in[i])) return false;
      return true;
    });
    if (!seen) unique.push_back(c);
  }
  return unique;
}

Call shrink(const Call& call, Precision p, const StillFails& still_fails, int budget, ShrinkStats* stats) {
  Call cur = call;
  ShrinkStats st;
  std::size_t cursor = 0;
  for (;;) {
    const std::vector<Call> cands = shrink_candidates(cur, p);
    if (cands.empty()) break;
    const std::size_t n = cands.size(), first = cursor < n ? cursor : 0;
    bool accepted = false;
    for (std::size_t j = 0; j < n && !accepted; ++j) {
      if (st.evaluations >= budget) {
        st.exhausted = true;
        break;
      }
      const std::size_t i = (first + j) % n;
      ++st.evaluations;
      if (still_fails(cands[i])) {
        cur = cands[i];
        cursor = i;
        ++st.steps;
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  if (stats) *stats = st;
  return cur;
}

}  // namespace qc::harness
