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
  for (int i = 0; i < r.hi.n; ++i) e[static_cast<std::size_t>(i)] = {r.hi[i], r.lo[i]};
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

// to_axis_angle: (a, t) == (-a, 2 pi - t) == (-a, -t). Canonicalise the
// subject's angle into [0, pi] in double-double (2 pi - t is exact by Sterbenz
// for t in [pi, 2 pi]) so a peer returning angles in [0, 2 pi] is not charged
// for our convention; then max(axis normwise error, angle ulp error).
double axis_angle_error(const Values& got, const std::array<Exact, 16>& e, Precision p) {
  constexpr double two_pi_hi = 6.283185307179586, two_pi_lo = 2.4492935982947064e-16;
  double a_hi = got[3], a_lo = 0;
  double sign = 1;
  if (a_hi > std::numbers::pi) {
    a_hi = two_pi_hi - got[3];
    a_lo = two_pi_lo;
    sign = -1;
  } else if (a_hi < 0) {
    a_hi = -a_hi;
    sign = -1;
  }
  bool handled = false;
  double angle_err = special_error(got[3], e[3], handled);
  if (!handled) angle_err = std::fabs((a_hi - e[3].hi) + (a_lo - e[3].lo)) / ulp(e[3].hi, p);
  if (e[3].hi == 0 && e[3].lo == 0) return angle_err;  // identity: any axis is right
  Values axis;
  for (int i = 0; i < 3; ++i) axis.push(sign * got[i]);
  double axis_err = group_error(axis, e, 0, 3, p);
  if (e[3].hi == std::numbers::pi) {  // half turn: a and -a are the same rotation
    std::array<Exact, 16> neg = e;
    for (int i = 0; i < 3; ++i) neg[static_cast<std::size_t>(i)] = {-e[static_cast<std::size_t>(i)].hi, -e[static_cast<std::size_t>(i)].lo};
    axis_err = std::min(axis_err, group_error(axis, neg, 0, 3, p));
  }
  return std::max(angle_err, axis_err);
}

bool all_finite(const Values& v) {
  for (int i = 0; i < v.n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}
bool all_nan(const Values& v) {
  for (int i = 0; i < v.n; ++i)
    if (!std::isnan(v[i])) return false;
  return true;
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

  const auto e = exact_of(m.exact);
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
      // themselves are ill-conditioned, the rotation is not.
      Call back{Op::from_euler, call.order, {}};
      for (int i = 0; i < 3; ++i) back.in.push(got[i]);
      Call unit{Op::normalize, {}, call.in};
      const RefResult rep = reference(back), want = reference(unit);
      if (!all_finite(got)) {
        m.ulps = std::numeric_limits<double>::infinity();
      } else {
        Values r;
        for (int i = 0; i < 4; ++i) r.push(rep.hi[i]);
        const auto w = exact_of(want);
        m.ulps = sign_free_error(r, w, p);
        m.angle = angular_error(std::span(r.v).first(4), std::span(w).first(4));
      }
      break;
    }
  }

  if (!all_finite(got)) {
    m.finding = Finding::nan_from_finite;
  } else if (s.result == Kind::quat) {
    m.angle = angular_error(std::span(got.v).first(4), std::span(e).first(4));
    const double en = exact_norm(e, 4);
    double rn = 0;
    for (int i = 0; i < 4; ++i) rn += got[i] * got[i];
    rn = std::sqrt(rn);
    const double eps = p == Precision::f32 ? 0x1p-23 : 0x1p-52;
    if (is_rotation_result(call.op) && std::fabs(en - 1) < 1e-12 && std::fabs(rn - 1) > 64 * eps)
      m.finding = Finding::non_unit;
    if (s.metric == Metric::normwise_sign_free || is_rotation_result(call.op))
      if (m.angle > 1e-3) m.finding = Finding::wrong_rotation;
  }
  if (m.finding == Finding::none && m.ulps > ulp_cap) m.finding = Finding::wrong_rotation;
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
