#include "harness/check.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>

#include "harness/metrics.hpp"

namespace qc::harness {
namespace {

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();

std::array<Exact, 16> exact_of(const RefResult& r) {
  std::array<Exact, 16> e{};
  for (int i = 0; i < r.hi.n; ++i) e[static_cast<std::size_t>(i)] = {r.hi[i], r.lo[i], i < r.tail.n ? r.tail[i] : 0.0};
  return e;
}

double group_error(const Values& got, const std::array<Exact, 16>& e, int first, int count, Precision p) {
  return normwise_error(std::span(got.v).subspan(static_cast<std::size_t>(first), static_cast<std::size_t>(count)),
                        std::span(e).subspan(static_cast<std::size_t>(first), static_cast<std::size_t>(count)), p);
}

// Matrices are measured per column: each column of a rotation is a unit vector.
double matrix_error(const Values& got, const std::array<Exact, 16>& e, int n, Precision p) {
  double worst = 0;
  for (int c = 0; c < n; ++c) {
    std::array<double, 4> r{};
    std::array<Exact, 4> x{};
    for (int row = 0; row < n; ++row) {
      r[static_cast<std::size_t>(row)] = got[row * n + c];
      x[static_cast<std::size_t>(row)] = e[static_cast<std::size_t>(row * n + c)];
    }
    worst = std::max(worst, normwise_error(std::span(r).first(static_cast<std::size_t>(n)),
                                           std::span(x).first(static_cast<std::size_t>(n)), p));
  }
  return worst;
}

double sign_free_error(const Values& got, std::array<Exact, 16> e, Precision p) {
  const double plus = group_error(got, e, 0, 4, p);
  for (int i = 0; i < 4; ++i) e[static_cast<std::size_t>(i)] = {-e[static_cast<std::size_t>(i)].hi, -e[static_cast<std::size_t>(i)].lo};
  return std::min(plus, group_error(got, e, 0, 4, p));
}

// to_axis_angle: (a, t), (-a, 2 pi - t) and (-a, -t) are the same rotation.
// A peer returning angles in [0, 2 pi] is not charged for our [0, pi]
// convention, nor is an angle rounded just above pi (float(pi) > pi): the error
// is the smaller over the representations of the subject's answer. 2 pi - t is
// kept in double-double (exact by Sterbenz for t in [pi, 2 pi]). The error is
// max(axis normwise error, angle ulp error); at angle 0 any axis is right.
double axis_angle_error(const Values& got, const std::array<Exact, 16>& e, Precision p) {
  constexpr double two_pi_hi = 6.283185307179586, two_pi_lo = 2.4492935982947064e-16;
  bool handled = false;
  const double special = special_error(got[3], e[3], handled);
  if (handled) return special;
  auto one = [&](double a_hi, double a_lo, double sign) {
    const double angle_err = a_lo == 0 && tiny(e[3], p) ? ulp_error(a_hi, e[3], p)
                                                         : std::fabs((a_hi - e[3].hi) + (a_lo - e[3].lo)) / ulp(e[3].hi, p);
    if (e[3].hi == 0 && e[3].lo == 0) return angle_err;
    Values axis;
    for (int i = 0; i < 3; ++i) axis.push(sign * got[i]);
    double axis_err = group_error(axis, e, 0, 3, p);
    if (e[3].hi == std::numbers::pi) {  // half turn: a and -a are the same rotation
      std::array<Exact, 16> neg = e;
      for (std::size_t i = 0; i < 3; ++i) neg[i] = {-e[i].hi, -e[i].lo};
      axis_err = std::min(axis_err, group_error(axis, neg, 0, 3, p));
    }
    return std::max(angle_err, axis_err);
  };
  const double t = got[3];
  double best = one(t, 0, 1);
  if (t > std::numbers::pi / 2) best = std::min(best, one(two_pi_hi - t, two_pi_lo, -1));
  if (t < 0) best = std::min(best, one(-t, 0, -1));
  return best;
}

bool all_finite(const Values& v) {
  for (int i = 0; i < v.n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
// Every non-finite output component is matched by an exact +-Inf (overflow);
// any NaN, or an Inf where the exact value is finite, is a finding.
bool matches_nonfinite(const Values& got, const std::array<Exact, 16>& e) {
  for (int i = 0; i < got.n; ++i) {
    const double r = got[i];
    if (std::isnan(r)) return false;
    if (std::isinf(r) && r != e[static_cast<std::size_t>(i)].hi) return false;
  }
  return true;
}

bool all_nan(const Values& v) {
  for (int i = 0; i < v.n; ++i)
    if (!std::isnan(v[i])) return false;
  return true;
}

// Whether every quaternion argument of the call is unit within tol.
bool inputs_are_unit(const Call& call, double tol) {
  const OpSpec& s = spec(call.op);
  int k = 0;
  for (int a = 0; a < s.nargs; ++a) {
    const Kind kind = s.args[static_cast<std::size_t>(a)];
    if (kind == Kind::quat) {
      double n = 0;
      for (int i = 0; i < 4; ++i) n += call.in[k + i] * call.in[k + i];
      if (std::fabs(std::sqrt(n) - 1) > tol) return false;
    }
    k += width(kind);
  }
  return true;
}

// max |M^T M - I| for from_matrix's input (0 for other ops).
double orthonormality_defect(const Call& call) {
  if (call.op != Op::from_matrix) return 0;
  double worst = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += call.in[k * 3 + i] * call.in[k * 3 + j];
      worst = std::max(worst, std::fabs(d - (i == j ? 1.0 : 0.0)));
    }
  return worst;
}

double exact_norm(const std::array<Exact, 16>& e, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += e[static_cast<std::size_t>(i)].hi * e[static_cast<std::size_t>(i)].hi;
  return std::sqrt(s);
}

std::string hex(double x, Precision p) {
  char buf[64];
  if (p == Precision::f32)
    std::snprintf(buf, sizeof buf, "%a", static_cast<double>(static_cast<float>(x)));
  else
    std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

}  // namespace

PathCounts& path_counts() {
  static thread_local PathCounts c;
  return c;
}

bool is_rotation_result(Op op) {
  switch (op) {
    case Op::mul: case Op::conjugate: case Op::inverse: case Op::normalize:
    case Op::from_matrix: case Op::from_axis_angle: case Op::from_euler:
    case Op::nlerp: case Op::slerp: case Op::from_two_vectors: case Op::look_rotation:
      return true;
    default:
      return false;
  }
}

Measurement measure(const Call& call, const Values& got, Precision p, bool strict_nan_contract) {
  Measurement m;
  const OpSpec& s = spec(call.op);
  m.exact = reference(call);
  ++(m.exact.path == RefPath::fast ? path_counts().fast : path_counts().mpfr);
  m.status = m.exact.status;
  m.angle = nan_v;
  if (m.status == Status::nan) {
    if (strict_nan_contract && !all_nan(got))
      m.finding = Finding::not_all_nan;
    else if (all_finite(got))
      m.finding = Finding::finite_from_nonfinite;
    return m;
  }
  if (m.status != Status::ok) return m;

  auto e = exact_of(m.exact);
  // An exact value beyond the target's range correctly rounds to +-Inf.
  const double target_max = p == Precision::f32 ? 0x1.fffffep+127 : std::numeric_limits<double>::max();
  // (|hi| below the target's top binade cannot round beyond its range: the
  // MPFR rounding of hi + lo is needed only up there.)
  const double top_binade = p == Precision::f32 ? 0x1p127 : 0x1p1023;
  for (int i = 0; i < m.exact.hi.n; ++i) {
    auto& x = e[static_cast<std::size_t>(i)];
    if (std::fabs(x.hi) < top_binade) continue;
    if (std::fabs(round_to(x.hi, x.lo, p)) > target_max) x = {std::copysign(HUGE_VAL, x.hi), 0.0};
  }
  switch (s.metric) {
    case Metric::normwise:
      if (s.result == Kind::mat3) m.ulps = matrix_error(got, e, 3, p);
      else if (s.result == Kind::mat4) m.ulps = matrix_error(got, e, 4, p);
      else m.ulps = group_error(got, e, 0, width(s.result), p);
      break;
    case Metric::normwise_sign_free:
      m.ulps = sign_free_error(got, e, p);
      break;
    case Metric::axis_angle_pair:
      m.ulps = axis_angle_error(got, e, p);
      break;
    case Metric::euler_rotation: {
      // The angles are measured by the rotation they reproduce, computed
      // exactly from the subject's (exact) angles: near gimbal lock the angles
      // themselves are ill-conditioned, the rotation is not. The error is in
      // units of max(ulp(1), ulp(largest returned angle)): rounding three
      // angles in [2, pi] correctly already moves the rotation by up to 3/4 of
      // ulp(pi) = 2 ulp(1), so ulp(1) alone would charge a perfect answer 1.5 ulp.
      Call back{Op::from_euler, call.order, {}};
      for (int i = 0; i < 3; ++i) back.in.push(got[i]);
      Call unit{Op::normalize, {}, call.in};
      const RefResult rep = reference(back), want = reference(unit);
      if (!all_finite(got)) {
        m.ulps = std::numeric_limits<double>::infinity();
      } else if (want.status != Status::ok) {
        m.status = want.status;
        return m;
      } else {
        // Both sides are exact (double-double): compare hi and lo parts, or
        // the rounding of the reproduced quaternion to double would itself
        // cost a double subject up to half an ulp.
        Values r;
        for (int i = 0; i < 4; ++i) r.push(rep.hi[i]);
        const auto w = exact_of(want);
        double plus = 0, minus = 0;
        for (int i = 0; i < 4; ++i) {
          const auto k = static_cast<std::size_t>(i);
          plus = std::max(plus, std::fabs((rep.hi[i] - w[k].hi) + (rep.lo[i] - w[k].lo)));
          minus = std::max(minus, std::fabs((rep.hi[i] + w[k].hi) + (rep.lo[i] + w[k].lo)));
        }
        const double largest = std::max({std::fabs(got[0]), std::fabs(got[1]), std::fabs(got[2])});
        m.ulps = std::min(plus, minus) / std::max(ulp(exact_norm(w, 4), p), ulp(largest, p));
        m.angle = angular_error(std::span(r.v).first(4), std::span(w).first(4));
      }
      break;
    }
  }

  if (!matches_nonfinite(got, e)) {
    m.finding = Finding::nan_from_finite;
  } else if (s.result == Kind::quat) {
    m.angle = angular_error(std::span(got.v).first(4), std::span(e).first(4));
    const double eps = p == Precision::f32 ? 0x1p-23 : 0x1p-52;
    // Rotation findings (non-unit, wrong rotation) are claims about rotations:
    // they apply when the exact result is a unit quaternion and the inputs
    // were rotations too (unit quaternions, or any vectors, or a matrix near
    // orthonormal). Drifted, scaled or garbage inputs are measured in ulps
    // and budgeted, not called wrong.
    const bool rotation = is_rotation_result(call.op) && std::fabs(exact_norm(e, 4) - 1) < 1e-12 &&
                          inputs_are_unit(call, 64 * eps) && orthonormality_defect(call) < 0x1p-10;
    if (rotation) {
      double rn = 0;
      for (int i = 0; i < 4; ++i) rn += got[i] * got[i];
      if (std::fabs(std::sqrt(rn) - 1) > 64 * eps) m.finding = Finding::non_unit;
      if (m.angle > 1e-3) m.finding = Finding::wrong_rotation;
    }
  }
  if (m.finding == Finding::none && m.ulps > ulp_cap) m.finding = Finding::beyond_cap;
  if (m.finding == Finding::none && call.op == Op::to_euler && m.angle > 1e-3) m.finding = Finding::wrong_rotation;
  return m;
}

std::string describe_inputs(const Call& call) {
  const OpSpec& s = spec(call.op);
  std::string out;
  int k = 0;
  for (int a = 0; a < s.nargs; ++a) {
    const Kind kind = s.args[static_cast<std::size_t>(a)];
    if (a) out += ' ';
    out += kind_name(kind);
    out += '(';
    for (int i = 0; i < width(kind); ++i, ++k) {
      if (i) out += ", ";
      out += hex(call.in[k], Precision::f64);
    }
    out += ')';
  }
  if (s.takes_order) (out += " order ") += name_chars(call.order).data();
  return out;
}

std::string eval_command(const Subject& subj, const Entry& e, const Call& call) {
  std::string cmd = "quatcheck eval '" + subj.name() + "' " + e.id();
  if (spec(call.op).takes_order) (cmd += " --order ") += name_chars(call.order).data();
  for (int i = 0; i < call.in.n; ++i) (cmd += ' ') += hex(call.in[i], subj.precision);
  return cmd;
}

}  // namespace qc::harness
