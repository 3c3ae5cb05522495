// Input generators for every (op, input class). See generators.hpp.
//
// Everything is built in long double (64-bit mantissa on x86-64) from exact
// mathematical constructions (unit quaternions from a Gaussian / axis-angle /
// Euler composition, matrices from those quaternions) and rounded ONCE to the
// target precision, so a float subject receives exact floats and rounded
// "unit" quaternions are not exactly unit (that is what callers pass).
#include "harness/generators.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "harness/ops.hpp"

namespace qc::harness {

// ---- Rng --------------------------------------------------------------------

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed) : s{} {
  std::uint64_t x = seed;
  for (auto& w : s) w = splitmix64(x);
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1p-53; }
double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
double Rng::log_uniform(double lo, double hi) { return std::exp2(uniform(std::log2(lo), std::log2(hi))); }
double Rng::normal() {
  // Box-Muller; u1 in (0, 1].
  const double u1 = 1.0 - uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

Rng rng_for(std::uint64_t seed, Op op, InputClass c, int order_index, std::uint64_t k) {
  std::uint64_t x = seed;
  std::uint64_t h = splitmix64(x);
  h ^= (static_cast<std::uint64_t>(op) << 40) ^ (static_cast<std::uint64_t>(c) << 32) ^
       (static_cast<std::uint64_t>(order_index & 0xff) << 24);
  std::uint64_t y = h;
  std::uint64_t h2 = splitmix64(y) ^ k;
  std::uint64_t z = h2;
  return Rng(splitmix64(z));
}

// ---- applicability ------------------------------------------------------------

namespace {
using IC = InputClass;

bool quat_input(Op op) {
  switch (op) {
    case Op::mul: case Op::conjugate: case Op::inverse: case Op::norm: case Op::normalize: case Op::dot:
    case Op::rotate: case Op::to_matrix: case Op::to_matrix4: case Op::to_axis_angle: case Op::to_euler:
    case Op::nlerp: case Op::slerp: case Op::forward: case Op::up: case Op::right:
      return true;
    default:
      return false;
  }
}
bool interp(Op op) { return op == Op::nlerp || op == Op::slerp; }
bool vec_pair(Op op) { return op == Op::from_two_vectors || op == Op::look_rotation; }
bool euler_angles_in(Op op) { return op == Op::from_euler || op == Op::euler_to_matrix; }
}  // namespace

bool applies(Op op, InputClass c) {
  switch (c) {
    case IC::adversarial:
      return true;
    case IC::uniform:
      return true;
    case IC::near_identity:
      return !interp(op) && !vec_pair(op);
    case IC::near_half_turn:
      return quat_input(op) || op == Op::from_matrix || op == Op::from_axis_angle;
    case IC::half_turn:
      // Not for interpolation: q0 * [a, 0] is exactly orthogonal to q0 in 4-D,
      // where "the shorter arc" is a tie decided by rounding noise.
      return (quat_input(op) && !interp(op)) || op == Op::from_matrix || op == Op::from_axis_angle;
    case IC::branch_tie:
      return op == Op::from_matrix;
    case IC::gimbal:
      return euler_angles_in(op) || op == Op::to_euler;
    case IC::near_parallel:
      return interp(op) || vec_pair(op);
    case IC::near_antipodal:
    case IC::antipodal:
    case IC::t_edges:
      return interp(op);
    case IC::parallel:
    case IC::antiparallel:
    case IC::near_antiparallel:
    case IC::zero_vector:
      return vec_pair(op);
    case IC::drifted:
      return quat_input(op);
    case IC::scaled:
      return op == Op::norm || op == Op::normalize || op == Op::inverse || op == Op::dot || op == Op::mul;
    case IC::non_orthonormal:
      return op == Op::from_matrix;
  }
  return false;
}

std::vector<InputClass> classes_for(Op op) {
  std::vector<InputClass> out;
  for (std::size_t i = 0; i < class_names.size(); ++i)
    if (applies(op, static_cast<InputClass>(i))) out.push_back(static_cast<InputClass>(i));
  return out;
}

// ---- exact constructions in long double --------------------------------------

namespace {
using L = long double;
constexpr L pi_l = 3.14159265358979323846264338327950288L;
constexpr double pi_d = std::numbers::pi;

struct Q {
  L x, y, z, w;
};
struct V {
  L x, y, z;
};

Q qmul(const Q& p, const Q& q) {
  return {p.w * q.x + q.w * p.x + (p.y * q.z - p.z * q.y), p.w * q.y + q.w * p.y + (p.z * q.x - p.x * q.z),
          p.w * q.z + q.w * p.z + (p.x * q.y - p.y * q.x), p.w * q.w - (p.x * q.x + p.y * q.y + p.z * q.z)};
}
Q qneg(const Q& q) { return {-q.x, -q.y, -q.z, -q.w}; }
Q qnormalize(const Q& q) {
  const L n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}
V vnormalize(const V& v) {
  const L n = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  return {v.x / n, v.y / n, v.z / n};
}
V vcross(const V& a, const V& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

Q from_axis_angle_l(const V& unit_axis, L angle) {
  const L s = std::sin(angle / 2), c = std::cos(angle / 2);
  return {unit_axis.x * s, unit_axis.y * s, unit_axis.z * s, c};
}

V random_dir(Rng& r) {
  for (;;) {
    V v{r.normal(), r.normal(), r.normal()};
    const L n2 = v.x * v.x + v.y * v.y + v.z * v.z;
    if (n2 > 1e-12L) return vnormalize(v);
  }
}

Q haar(Rng& r) {
  for (;;) {
    Q q{r.normal(), r.normal(), r.normal(), r.normal()};
    const L n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    if (n2 > 1e-12L) return qnormalize(q);
  }
}

Q random_sign(const Q& q, Rng& r) { return (r.next() & 1) ? qneg(q) : q; }

// Rotation by v (a vector) of angle `angle` about a random axis perpendicular to it.
V rotate_v(const Q& q, const V& v) {
  const Q p{v.x, v.y, v.z, 0};
  const Q qc{-q.x, -q.y, -q.z, q.w};
  const Q r = qmul(qmul(q, p), qc);
  return {r.x, r.y, r.z};
}

V perpendicular_axis(const V& a, Rng& r) {
  for (;;) {
    const V c = vcross(a, random_dir(r));
    const L n2 = c.x * c.x + c.y * c.y + c.z * c.z;
    if (n2 > 1e-6L) return vnormalize(c);
  }
}

double rnd(L x, Precision p) {
  if (p == Precision::f32) return static_cast<double>(static_cast<float>(x));
  return static_cast<double>(x);
}

void push_quat(Values& in, const Q& q, Precision p) {
  for (L c : {q.x, q.y, q.z, q.w}) in.push(rnd(c, p));
}
void push_vec(Values& in, const V& v, Precision p) {
  for (L c : {v.x, v.y, v.z}) in.push(rnd(c, p));
}

// M with M v = q v q^-1 for a unit q (row-major).
std::array<L, 9> matrix_of(const Q& q) {
  const L x = q.x, y = q.y, z = q.z, w = q.w;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}
void push_mat(Values& in, const std::array<L, 9>& m, Precision p) {
  for (L c : m) in.push(rnd(c, p));
}

// A rotation angle log-uniform in [2^-30, 2^-5], random sign.
L small_angle(Rng& r) {
  const L a = r.log_uniform(0x1p-30, 0x1p-5);
  return (r.next() & 1) ? -a : a;
}

// ---- rotation classes (exact unit quaternions) ----

// Half-turn axes: coordinate axes, face diagonals, space diagonals, random.
V half_turn_axis(Rng& r) {
  const int kind = static_cast<int>(r.next() % 4);
  auto sgn = [&r] { return (r.next() & 1) ? -1.0L : 1.0L; };
  switch (kind) {
    case 0: {
      V v{0, 0, 0};
      const int i = static_cast<int>(r.next() % 3);
      (i == 0 ? v.x : i == 1 ? v.y : v.z) = sgn();
      return v;
    }
    case 1: {
      V v{sgn(), sgn(), sgn()};
      const int i = static_cast<int>(r.next() % 3);
      (i == 0 ? v.x : i == 1 ? v.y : v.z) = 0;
      return vnormalize(v);
    }
    case 2:
      return vnormalize(V{sgn(), sgn(), sgn()});
    default:
      return random_dir(r);
  }
}

// The 24 rotations of the cube as exact-ish quaternions (components in
// {0, +-1/2, +-1/sqrt2, +-1}): matrices with entries in {0, +-1}, full of ties.
Q cube_rotation(Rng& r) {
  const L h = 0.5L, s = 0.70710678118654752440084436210484903928L;
  static const std::array<std::array<L, 4>, 24> table = [&] {
    std::array<std::array<L, 4>, 24> t{};
    int n = 0;
    t[static_cast<std::size_t>(n++)] = {0, 0, 0, 1};
    for (int i = 0; i < 3; ++i) {  // half turns about coordinate axes
      std::array<L, 4> q{0, 0, 0, 0};
      q[static_cast<std::size_t>(i)] = 1;
      t[static_cast<std::size_t>(n++)] = q;
    }
    for (int i = 0; i < 3; ++i)  // quarter turns about coordinate axes
      for (L sg : {1.0L, -1.0L}) {
        std::array<L, 4> q{0, 0, 0, s};
        q[static_cast<std::size_t>(i)] = sg * s;
        t[static_cast<std::size_t>(n++)] = q;
      }
    for (int i = 0; i < 3; ++i)  // half turns about face diagonals
      for (L sg : {1.0L, -1.0L}) {
        std::array<L, 4> q{0, 0, 0, 0};
        q[static_cast<std::size_t>((i + 1) % 3)] = s;
        q[static_cast<std::size_t>((i + 2) % 3)] = sg * s;
        t[static_cast<std::size_t>(n++)] = q;
      }
    for (L a : {1.0L, -1.0L})  // third turns about space diagonals
      for (L b : {1.0L, -1.0L})
        for (L c : {1.0L, -1.0L}) t[static_cast<std::size_t>(n++)] = {a * h, b * h, c * h, h};
    return t;
  }();
  (void)s;
  (void)h;
  const auto& e = table[r.next() % 24];
  return {e[0], e[1], e[2], e[3]};
}

// A unit quaternion with two components of equal magnitude (so two of the
// Shepperd candidates tr, R00, R11, R22 tie), optionally nudged by a few
// ulps of the target so the tie is "within a few ulp".
Q tie_quaternion(Rng& r, Precision p) {
  const int mode = static_cast<int>(r.next() % 4);
  if (mode == 0) return random_sign(cube_rotation(r), r);
  std::array<L, 4> c{r.normal(), r.normal(), r.normal(), r.normal()};
  const int i = static_cast<int>(r.next() % 4);
  int j = static_cast<int>(r.next() % 3);
  if (j >= i) ++j;
  c[static_cast<std::size_t>(j)] = ((r.next() & 1) ? -1 : 1) * std::fabs(c[static_cast<std::size_t>(i)]);
  if (mode == 2) {  // a third equal magnitude as well
    int k = static_cast<int>(r.next() % 4);
    while (k == i || k == j) k = (k + 1) % 4;
    c[static_cast<std::size_t>(k)] = ((r.next() & 1) ? -1 : 1) * std::fabs(c[static_cast<std::size_t>(i)]);
  }
  Q q = qnormalize(Q{c[0], c[1], c[2], c[3]});
  if (mode == 3) {  // within a few ulp: nudge component j relatively
    const L eps = p == Precision::f32 ? 0x1p-24L : 0x1p-53L;
    const L k = static_cast<L>(static_cast<int>(r.next() % 9) - 4);
    L* comp[4] = {&q.x, &q.y, &q.z, &q.w};
    *comp[j] *= (1 + k * eps);
    q = qnormalize(q);
  }
  return q;
}

// The exact unit quaternion of a "rotation class" sample (uniform, near_identity,
// near_half_turn, half_turn; other classes fall back to uniform).
Q rotation_of_class(InputClass c, Rng& r) {
  switch (c) {
    case IC::near_identity:
      return random_sign(from_axis_angle_l(random_dir(r), small_angle(r)), r);
    case IC::near_half_turn: {
      const L d = r.log_uniform(0x1p-30, 0x1p-5);
      return random_sign(from_axis_angle_l(random_dir(r), pi_l - d), r);
    }
    case IC::half_turn: {
      const V a = half_turn_axis(r);
      return random_sign(Q{a.x, a.y, a.z, 0}, r);
    }
    default:
      return haar(r);
  }
}

// ---- Euler ----

Q axis_quat(Axis a, L angle) {
  V e{0, 0, 0};
  (a == Axis::X ? e.x : a == Axis::Y ? e.y : e.z) = 1;
  return from_axis_angle_l(e, angle);
}

// Quaternion of Euler angles (angle i for axis i of the order's name).
Q euler_quat(EulerOrder o, const std::array<L, 3>& t) {
  const Q q0 = axis_quat(o.a0, t[0]), q1 = axis_quat(o.a1, t[1]), q2 = axis_quat(o.a2, t[2]);
  if (o.frame == Frame::intrinsic) return qmul(qmul(q0, q1), q2);  // R0 R1 R2
  return qmul(qmul(q2, q1), q0);                                     // R2 R1 R0
}

// Middle-angle singular values: +-pi/2 (Tait-Bryan), 0 or pi (proper).
L euler_singular(EulerOrder o, Rng& r) {
  if (o.proper()) return (r.next() & 1) ? pi_l : 0.0L;
  return (r.next() & 1) ? pi_l / 2 : -pi_l / 2;
}

std::array<L, 3> uniform_angles(EulerOrder o, Rng& r) {
  std::array<L, 3> t{r.uniform(-pi_d, pi_d), 0, r.uniform(-pi_d, pi_d)};
  t[1] = o.proper() ? r.uniform(0, pi_d) : r.uniform(-pi_d / 2, pi_d / 2);
  return t;
}

// Gimbal angles: middle angle at its singular value exactly (1 in 4) or
// within 2^-24..2^-5 of it (towards the inside of its range); exact_at
// decides whether "exactly" is the true value (quaternion inputs) or the
// rounded one (angle inputs, set by rounding).
std::array<L, 3> gimbal_angles(EulerOrder o, Rng& r) {
  std::array<L, 3> t = uniform_angles(o, r);
  const L s = euler_singular(o, r);
  if (r.next() % 4 == 0) {
    t[1] = s;
  } else {
    const L d = r.log_uniform(0x1p-24, 0x1p-5);
    // inside the canonical range: towards 0 for +-pi/2 and pi, away from 0 for 0.
    t[1] = s > 0 ? s - d : s < 0 ? s + d : d;
    if (r.next() % 4 == 0) t[1] = s > 0 ? s + d : s < 0 ? s - d : -d;  // outside, sometimes
  }
  return t;
}

// ---- adversarial ----

double special_value(Rng& r, Precision p, Op op) {
  const bool f = p == Precision::f32;
  const bool scale_free = op == Op::norm || op == Op::normalize || op == Op::inverse;
  // Huge, but with a representable exact result: |q| of two components of
  // max/4 is < max (a component of max itself makes |q| overflow legitimately).
  const double huge = scale_free ? (f ? 0x1p125 : 0x1p1021) : (f ? 0x1p60 : 0x1p500);
  const double tiny_sub = f ? static_cast<double>(std::numeric_limits<float>::denorm_min()) : std::numeric_limits<double>::denorm_min();
  const double big_sub = f ? 0x1.fffffcp-127 : 0x1.ffffffffffffep-1023;
  const double min_norm = f ? 0x1p-126 : 0x1p-1022;
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double sgn = (r.next() & 1) ? -1.0 : 1.0;
  switch (r.next() % 9) {
    case 0: return nan;
    case 1: return sgn * inf;
    case 2: return sgn * 0.0;
    case 3: return sgn * tiny_sub;
    case 4: return sgn * big_sub;
    case 5: return sgn * min_norm;
    case 6: return sgn * huge;
    case 7: return nan;
    default: return sgn * inf;
  }
}

}  // namespace

// ---- generate ----------------------------------------------------------------

namespace {

Call generate_rotation_input(Op op, InputClass c, Precision p, Rng& r, int order_index) {
  Call call{op, euler_order(order_index), {}};
  auto class_quat = [&](InputClass cls) -> Q {
    if (cls == IC::drifted) return haar(r);
    return rotation_of_class(cls, r);
  };
  auto push_q = [&](const Q& q) {
    if (c == IC::drifted) {
      const L e = r.log_uniform(1e-7, 1e-3) * ((r.next() & 1) ? -1 : 1);
      push_quat(call.in, Q{q.x * (1 + e), q.y * (1 + e), q.z * (1 + e), q.w * (1 + e)}, p);
    } else {
      push_quat(call.in, q, p);
    }
  };
  auto random_vec = [&]() {
    const V d = random_dir(r);
    const L s = std::exp2(static_cast<L>(r.uniform(-10, 10)));
    return V{d.x * s, d.y * s, d.z * s};
  };

  switch (op) {
    case Op::mul:
    case Op::dot:
      if (c == IC::scaled) {
        const bool f = p == Precision::f32;
        const double lo = f ? -140 : -1060, hi = f ? 120 : 1000;
        const double k1 = r.uniform(lo, hi);
        const double k2 = std::clamp(r.uniform(lo, hi) , lo - k1, hi - k1);
        for (double k : {k1, k2}) {
          const Q q = haar(r);
          const L s = std::exp2(static_cast<L>(k));
          push_quat(call.in, Q{q.x * s, q.y * s, q.z * s, q.w * s}, p);
        }
      } else {
        push_q(class_quat(c));
        push_q(class_quat(c));
      }
      break;
    case Op::conjugate: case Op::inverse: case Op::norm: case Op::normalize:
    case Op::to_matrix: case Op::to_matrix4: case Op::to_axis_angle:
    case Op::forward: case Op::up: case Op::right:
      if (c == IC::scaled) {
        const bool f = p == Precision::f32;
        const double k = f ? r.uniform(-140, 120) : r.uniform(-1060, 1000);
        Q q = haar(r);
        if (r.next() % 4 == 0) {  // very unequal components: some subnormal
          const double spread = r.uniform(10, f ? 60 : 200);
          L* comp[4] = {&q.x, &q.y, &q.z, &q.w};
          for (int i = 0; i < 4; ++i)
            if (r.next() & 1) *comp[i] *= std::exp2(static_cast<L>(-spread));
        }
        const L s = std::exp2(static_cast<L>(k));
        push_quat(call.in, Q{q.x * s, q.y * s, q.z * s, q.w * s}, p);
      } else {
        push_q(class_quat(c));
      }
      break;
    case Op::rotate:
      push_q(class_quat(c));
      push_vec(call.in, random_vec(), p);
      break;
    case Op::from_matrix: {
      if (c == IC::half_turn) {
        // 2 a a^T / (a.a) - I from the rounded axis a: an exact half turn about
        // the representable direction (exact for coordinate axes).
        const V a0 = half_turn_axis(r);
        const V a{rnd(a0.x, p), rnd(a0.y, p), rnd(a0.z, p)};
        const L n2 = a.x * a.x + a.y * a.y + a.z * a.z;
        const L v[3] = {a.x, a.y, a.z};
        std::array<L, 9> m{};
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) m[static_cast<std::size_t>(3 * i + j)] = 2 * v[i] * v[j] / n2 - (i == j ? 1 : 0);
        push_mat(call.in, m, p);
      } else if (c == IC::branch_tie) {
        push_mat(call.in, matrix_of(tie_quaternion(r, p)), p);
      } else if (c == IC::non_orthonormal) {
        auto m = matrix_of(haar(r));
        const L mag = r.log_uniform(1e-7, 1e-3);
        for (auto& x : m) x += mag * static_cast<L>(r.uniform(-1, 1));
        push_mat(call.in, m, p);
      } else {
        push_mat(call.in, matrix_of(rotation_of_class(c, r)), p);
      }
      break;
    }
    case Op::from_axis_angle: {
      L angle = 0;
      V axis = random_dir(r);
      switch (c) {
        case IC::near_identity: angle = small_angle(r); break;
        case IC::near_half_turn: {
          const L d = r.log_uniform(0x1p-30, 0x1p-5);
          angle = ((r.next() & 1) ? -1 : 1) * (pi_l - d);
          break;
        }
        case IC::half_turn:
          axis = half_turn_axis(r);
          angle = ((r.next() & 1) ? -1 : 1) * pi_l;  // rounds to the nearest representable
          break;
        default: angle = r.uniform(-2 * pi_d, 2 * pi_d); break;
      }
      push_vec(call.in, axis, p);
      call.in.push(rnd(angle, p));
      break;
    }
    case Op::from_euler:
    case Op::euler_to_matrix: {
      const EulerOrder o = call.order;
      std::array<L, 3> t{};
      if (c == IC::gimbal) {
        t = gimbal_angles(o, r);
      } else if (c == IC::near_identity) {
        t = {small_angle(r), small_angle(r), small_angle(r)};
        if (o.proper()) t[1] = std::fabs(t[1]);
      } else {
        t = uniform_angles(o, r);
      }
      for (L a : t) call.in.push(rnd(a, p));
      break;
    }
    case Op::to_euler: {
      if (c == IC::gimbal) {
        push_q(random_sign(euler_quat(call.order, gimbal_angles(call.order, r)), r));
      } else {
        push_q(class_quat(c));
      }
      break;
    }
    case Op::nlerp:
    case Op::slerp: {
      const Q q0 = haar(r);
      Q q1{};
      switch (c) {
        case IC::near_parallel:
          q1 = qmul(q0, from_axis_angle_l(random_dir(r), 2 * small_angle(r)));
          break;
        case IC::near_antipodal:
          q1 = qneg(qmul(q0, from_axis_angle_l(random_dir(r), 2 * small_angle(r))));
          break;
        case IC::near_half_turn: {
          const L d = r.log_uniform(0x1p-30, 0x1p-5);
          q1 = qmul(q0, from_axis_angle_l(random_dir(r), pi_l - d));
          break;
        }
        case IC::half_turn: {
          const V a = half_turn_axis(r);
          q1 = qmul(q0, Q{a.x, a.y, a.z, 0});
          break;
        }
        case IC::antipodal:
          q1 = qneg(q0);  // negation is exact after rounding
          break;
        default:
          q1 = haar(r);
          break;
      }
      push_q(q0);
      if (c == IC::antipodal) {
        for (int i = 0; i < 4; ++i) call.in.push(-call.in[i]);
      } else {
        push_q(q1);
      }
      double t = r.uniform();
      if (c == IC::t_edges) {
        const double eps = p == Precision::f32 ? 0x1p-24 : 0x1p-53;
        const double ts[] = {0.0, 1.0, 0x1p-24, 1 - 0x1p-24, eps, 1 - eps, 0.5, 0x1p-149, 0x1p-12, 1 - 0x1p-12};
        t = ts[r.next() % 10];
      }
      call.in.push(rnd(t, p));
      break;
    }
    case Op::from_two_vectors:
    case Op::look_rotation: {
      const V a = random_vec();
      V b{};
      const L sb = std::exp2(static_cast<L>(r.uniform(-10, 10)));
      const V ad = vnormalize(a);
      switch (c) {
        case IC::near_parallel:
        case IC::near_antiparallel: {
          const V ax = perpendicular_axis(ad, r);
          V d = rotate_v(from_axis_angle_l(ax, small_angle(r)), ad);
          if (c == IC::near_antiparallel) d = {-d.x, -d.y, -d.z};
          b = {d.x * sb, d.y * sb, d.z * sb};
          break;
        }
        case IC::parallel:
        case IC::antiparallel: {
          // exactly (anti)parallel after rounding: b = +-2^k a, a rounded first.
          const L k = std::exp2(static_cast<L>(static_cast<int>(r.next() % 9) - 4));
          const L s = (c == IC::antiparallel ? -k : k);
          const V ar{rnd(a.x, p), rnd(a.y, p), rnd(a.z, p)};
          push_vec(call.in, ar, p);
          push_vec(call.in, V{ar.x * s, ar.y * s, ar.z * s}, p);
          return call;
        }
        case IC::zero_vector: {
          const V z{0, 0, 0};
          if (r.next() & 1) {
            push_vec(call.in, z, p);
            push_vec(call.in, a, p);
          } else {
            push_vec(call.in, a, p);
            push_vec(call.in, z, p);
          }
          return call;
        }
        default: {
          const V d = random_dir(r);
          b = {d.x * sb, d.y * sb, d.z * sb};
          break;
        }
      }
      push_vec(call.in, a, p);
      push_vec(call.in, b, p);
      break;
    }
  }
  return call;
}

}  // namespace

Call generate(Op op, InputClass c, Precision p, Rng& rng, int order_index) {
  if (order_index < 0 || order_index >= euler_order_count) order_index = 0;
  if (c != IC::adversarial) return generate_rotation_input(op, c, p, rng, order_index);
  // Adversarial: a uniform input with 1..3 components replaced by NaN, +-Inf,
  // +-0, subnormals, the smallest normal or a huge value; 1 in 8 all zero.
  Call call = generate_rotation_input(op, IC::uniform, p, rng, order_index);
  if (rng.next() % 8 == 0) {
    // all zero (for interpolation: q0 only, so the pair stays meaningful)
    const int last = (op == Op::nlerp || op == Op::slerp) ? 4 : call.in.n;
    for (int i = 0; i < last; ++i) call.in[i] = 0.0;
    return call;
  }
  const int count = 1 + static_cast<int>(rng.next() % 3);
  for (int j = 0; j < count; ++j) {
    const int i = static_cast<int>(rng.next() % static_cast<std::uint64_t>(call.in.n));
    call.in[i] = special_value(rng, p, op);
  }
  return call;
}

// ---- feature ------------------------------------------------------------------

namespace {
constexpr double nan_d = std::numeric_limits<double>::quiet_NaN();

bool finite_all(const Values& v) {
  for (int i = 0; i < v.n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Rotation angle in [0, pi] of quaternion (x, y, z, w) (sign-free).
double quat_angle(const Values& in, int at) {
  const L x = in[at], y = in[at + 1], z = in[at + 2], w = in[at + 3];
  const L s = std::sqrt(x * x + y * y + z * z);
  if (s == 0 && w == 0) return nan_d;
  return static_cast<double>(2 * std::atan2(s, std::fabs(w)));
}

double matrix_angle(const std::array<L, 9>& m) {
  const L sx = (m[7] - m[5]) / 2, sy = (m[2] - m[6]) / 2, sz = (m[3] - m[1]) / 2;
  const L s = std::sqrt(sx * sx + sy * sy + sz * sz);
  const L c = (m[0] + m[4] + m[8] - 1) / 2;
  return static_cast<double>(std::atan2(s, c));
}

// Distance of the middle Euler angle of rotation matrix m (order o) from its
// singular value, from the first row of the intrinsic product (see below).
double gimbal_distance(const std::array<L, 9>& m, EulerOrder o) {
  int a0 = int(o.a0), a1 = int(o.a1), a2 = int(o.a2);
  if (o.frame == Frame::extrinsic) std::swap(a0, a2);  // R = R2 R1 R0: intrinsic a2 a1 a0
  auto at = [&m](int r, int c) { return m[static_cast<std::size_t>(3 * r + c)]; };
  if (o.proper()) {
    // R = RA(a) RB(b) RA(c): R[A][A] = cos b; |R[A][B]|, |R[A][C]| carry sin b.
    const int c3 = 3 - a0 - a1;
    const L s = std::sqrt(at(a0, a1) * at(a0, a1) + at(a0, c3) * at(a0, c3));
    return static_cast<double>(std::atan2(s, std::fabs(at(a0, a0))));
  }
  // R = RA(a) RB(b) RC(c): R[A][C] = +-sin b, R[A][A]^2 + R[A][B]^2 = cos^2 b.
  const L c = std::sqrt(at(a0, a0) * at(a0, a0) + at(a0, a1) * at(a0, a1));
  return static_cast<double>(std::atan2(c, std::fabs(at(a0, a2))));
}

std::array<L, 9> matrix_of_values(const Values& in, int at) {
  std::array<L, 9> m{};
  for (int i = 0; i < 9; ++i) m[static_cast<std::size_t>(i)] = in[at + i];
  return m;
}

}  // namespace

double feature(const Call& call) {
  const Values& in = call.in;
  if (!finite_all(in)) return nan_d;
  switch (call.op) {
    case Op::from_matrix:
      return matrix_angle(matrix_of_values(in, 0));
    case Op::from_axis_angle: {
      double a = std::fabs(std::fmod(in[3], 2 * pi_d));
      return a > pi_d ? 2 * pi_d - a : a;
    }
    case Op::from_euler:
    case Op::euler_to_matrix: {
      const Q q = euler_quat(call.order, {in[0], in[1], in[2]});
      return gimbal_distance(matrix_of(q), call.order);
    }
    case Op::to_euler: {
      const L n2 = L(in[0]) * in[0] + L(in[1]) * in[1] + L(in[2]) * in[2] + L(in[3]) * in[3];
      if (n2 == 0) return nan_d;
      return gimbal_distance(matrix_of(qnormalize(Q{in[0], in[1], in[2], in[3]})), call.order);
    }
    case Op::nlerp:
    case Op::slerp: {
      // Angle between q0 and q1 on S^3, in [0, pi] (pi = antipodal).
      const Q a = Q{in[0], in[1], in[2], in[3]}, b = Q{in[4], in[5], in[6], in[7]};
      const L na = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z + a.w * a.w);
      const L nb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z + b.w * b.w);
      if (na == 0 || nb == 0) return nan_d;
      L dm = 0, dp = 0;
      const L av[4] = {a.x / na, a.y / na, a.z / na, a.w / na}, bv[4] = {b.x / nb, b.y / nb, b.z / nb, b.w / nb};
      for (int i = 0; i < 4; ++i) {
        dm += (av[i] - bv[i]) * (av[i] - bv[i]);
        dp += (av[i] + bv[i]) * (av[i] + bv[i]);
      }
      return static_cast<double>(2 * std::atan2(std::sqrt(dm), std::sqrt(dp)));
    }
    case Op::from_two_vectors:
    case Op::look_rotation: {
      // Distance from antiparallel: pi - angle(a, b), in [0, pi].
      const V a{in[0], in[1], in[2]}, b{in[3], in[4], in[5]};
      const L na = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z), nb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z);
      if (na == 0 || nb == 0) return nan_d;
      const V c = vcross(a, b);
      const L s = std::sqrt(c.x * c.x + c.y * c.y + c.z * c.z);
      const L d = a.x * b.x + a.y * b.y + a.z * b.z;
      return static_cast<double>(pi_l - std::atan2(s, d));
    }
    default:
      // Every other op takes a quaternion first: its rotation angle.
      return quat_angle(in, 0);
  }
}

}  // namespace qc::harness
