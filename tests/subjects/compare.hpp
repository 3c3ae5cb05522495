// Loose, convention-level comparison of a subject's result with an expected
// value, following the op's metric (harness/ops.hpp): sign-free for
// normwise_sign_free quaternions, canonical (axis, angle in [0, pi]) for
// axis_angle, and the rotation the angles reproduce for euler_rotation.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "harness/subject.hpp"
#include "oracle.hpp"

namespace subjects_test {

using namespace qc::harness;

inline double tolerance(Precision p) { return p == Precision::f32 ? 1e-4 : 1e-10; }

inline double max_abs_diff(const Values& r, const std::vector<double>& e, double sign = 1) {
  double d = 0;
  for (int i = 0; i < static_cast<int>(e.size()); ++i) {
    const double di = std::abs(r[i] - sign * e[static_cast<std::size_t>(i)]);
    if (std::isnan(di)) return INFINITY;
    d = std::max(d, di);
  }
  return d;
}

inline std::vector<double> canonical_axis_angle(std::vector<double> a) {
  constexpr double pi = std::numbers::pi;
  if (a[3] < 0) a = {-a[0], -a[1], -a[2], -a[3]};
  if (a[3] > pi) a = {-a[0], -a[1], -a[2], 2 * pi - a[3]};
  return a;
}

// Error of result r against the expected e for a call (e is the quaternion
// the angles must reproduce for to_euler).
inline double error(const Call& call, const Values& r, const std::vector<double>& e) {
  const OpSpec& s = spec(call.op);
  if (r.n != width(s.result)) return INFINITY;
  // Dispatch on the result kind first (the axis_angle and euler_rotation
  // metrics belong to exactly those kinds).
  if (s.result == Kind::axis_angle) {
    const auto c = canonical_axis_angle({r[0], r[1], r[2], r[3]});
    Values rc;
    for (double x : c) rc.push(x);
    return max_abs_diff(rc, canonical_axis_angle(e));
  }
  if (s.result == Kind::angles) {
    const oracle::Q q = oracle::euler({r[0], r[1], r[2]}, call.order);
    Values rq;
    for (double x : q) rq.push(x);
    return std::min(max_abs_diff(rq, e), max_abs_diff(rq, e, -1));
  }
  if (s.metric == Metric::normwise_sign_free) return std::min(max_abs_diff(r, e), max_abs_diff(r, e, -1));
  return max_abs_diff(r, e);
}

// Inputs rounded to the subject's precision (inputs are exact values of T).
inline Call make_call(Op op, qc::EulerOrder order, const std::vector<double>& in, Precision p) {
  Call c{op, order, {}};
  for (double x : in) c.in.push(p == Precision::f32 ? static_cast<double>(static_cast<float>(x)) : x);
  return c;
}

inline std::string text(const Values& v) {
  std::ostringstream o;
  o.precision(9);
  o << '[';
  for (int i = 0; i < v.n; ++i) o << (i ? " " : "") << v[i];
  o << ']';
  return o.str();
}
inline std::string text(const std::vector<double>& v) {
  Values x;
  for (double d : v) x.push(d);
  return text(x);
}

inline std::string test_name(const Subject& s) {
  std::string n = s.name();
  std::replace(n.begin(), n.end(), '<', '_');
  n.erase(std::remove(n.begin(), n.end(), '>'), n.end());
  return n;
}

}  // namespace subjects_test
