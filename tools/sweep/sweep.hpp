// Exhaustive float sweeps (`quatcheck sweep`): every float of a 1-D range fed
// to one op of a float subject, each result measured against a FAST reference
// in long double (x86-64: 64-bit mantissa) with the harness's normwise
// metrics (harness/metrics.hpp, Precision::f32).
//
// Why long double is enough (docs/performance.md "Sweeps" has the full
// argument): every reference below is a short chain of long double
// operations (each rounded, relative error <= 2^-64) and glibc's ldbl-96
// sinl/cosl/atan2l (documented <= 2 ulp of long double, i.e. relative
// <= 2^-62, with exact argument reduction); the chains are well conditioned
// (no cancellation that is not exact), so the reference's error is below
// 2^-60 relative to the result's norm. A float ulp of that norm is >= 2^-24
// of it, so the measured float error is off by at most 2^-36 ulp: we add
// kReferenceMargin to the maximum and report an honest upper bound. The
// agreement to 2^-60 is checked against the MPFR reference
// (harness::reference) by bench/test_sweep_reference.cpp.
//
// Constants of the fixed slerp/nlerp pairs (normalised endpoints, angle,
// its sine) are computed once with MPFR (256 bits) and rounded to long double.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <boost/multiprecision/mpfr.hpp>

#include "harness/metrics.hpp"
#include "harness/values.hpp"

namespace qc::sweep {

using harness::Call;
using harness::Exact;
using harness::Op;
using harness::Precision;
using harness::Values;
using LD = long double;

static_assert(std::numeric_limits<LD>::digits >= 64, "the fast reference needs x87 long double (64-bit mantissa)");

// Added to every measured maximum (ulps): the fast reference's error bound.
inline constexpr double kReferenceMargin = 0x1p-36;
// The metric itself is evaluated in double: its relative error is < 2^-50.
inline constexpr double kMetricRelative = 0x1p-50;
inline double upper_bound(double measured) { return measured * (1 + kMetricRelative) + kReferenceMargin; }

struct SweepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---- float ordering keys: iterate floats in value order ---------------------
inline std::uint32_t key_of(float f) {
  const auto u = std::bit_cast<std::uint32_t>(f);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}
inline float float_of(std::uint32_t k) {
  const std::uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
  return std::bit_cast<float>(u);
}

inline std::string hexf(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%a", x);
  return b;
}

// ---- long double -> double-double ------------------------------------------
inline Exact dd(LD x) {
  const double hi = static_cast<double>(x);
  return {hi, static_cast<double>(x - static_cast<LD>(hi))};
}

// ---- fixed inputs ------------------------------------------------------------
// Axes: coordinate axes and the diagonal (1,1,1)/sqrt(3) rounded to float.
inline std::array<float, 3> axis_named(const std::string& name) {
  if (name == "x") return {1.0f, 0.0f, 0.0f};
  if (name == "y") return {0.0f, 1.0f, 0.0f};
  if (name == "z") return {0.0f, 0.0f, 1.0f};
  if (name == "diag") {
    const float c = static_cast<float>(1.0 / std::sqrt(3.0));  // 0x1.279a74p-1
    return {c, c, c};
  }
  throw SweepError("unknown axis '" + name + "' (expected x, y, z or diag)");
}

// Interpolation pairs, fixed float quaternions (x y z w), hexfloat so the
// sweep is reproducible everywhere:
//   generic:        q0 = 0.7 rad about (1,2,3)/|.|, q1 = 2.1 rad about (-2,1,0.5)/|.|
//   near_parallel:  q1 = q0 * (2^-12 rad about (0.36, -0.48, 0.8)): 4-D angle 2^-13
//   near_antipodal: q1 = -(that q1): the shorter arc flips it back
// (components computed in double, rounded to float; docs/performance.md).
struct Pair {
  std::array<float, 4> q0, q1;
};
inline Pair pair_named(const std::string& name) {
  // q0 = from_axis_angle((1,2,3)/sqrt(14), 0.7)
  const std::array<float, 4> q0{0x1.775ef6p-4f, 0x1.775ef6p-3f, 0x1.198738p-2f, 0x1.e0f576p-1f};
  if (name == "generic") return {q0, {-0x1.83a90ap-1f, 0x1.83a90ap-2f, 0x1.83a90ap-3f, 0x1.fd8344p-2f}};
  // q0 * from_axis_angle((0.36, -0.48, 0.8), 2^-12)
  const std::array<float, 4> q1{0x1.77ade8p-4f, 0x1.7743bep-3f, 0x1.199bc0p-2f, 0x1.e0f2d2p-1f};
  if (name == "near_parallel") return {q0, q1};
  if (name == "near_antipodal") return {q0, {-q1[0], -q1[1], -q1[2], -q1[3]}};
  throw SweepError("unknown pair '" + name + "' (expected near_parallel, generic or near_antipodal)");
}

// ---- fast references (mirror reference/qc/ref/*.hpp exactly) ---------------
// from_axis_angle(a, t) = [a sin(t/2), cos(t/2)] (axis as given).
inline std::array<Exact, 4> ref_from_axis_angle(const std::array<float, 3>& a, float t) {
  const LD h = static_cast<LD>(t) / 2;  // exact
  const LD s = sinl(h), c = cosl(h);
  return {dd(a[0] * s), dd(a[1] * s), dd(a[2] * s), dd(c)};
}

// to_axis_angle(q): of q/|q|, -q if w < 0; angle = 2 atan2(|v|, |w|),
// axis = v/|v|; v == 0 -> axis (1,0,0), angle 0. Returns axis x y z, angle.
inline std::array<Exact, 4> ref_to_axis_angle(const std::array<float, 4>& q) {
  const LD x = q[0], y = q[1], z = q[2], w = q[3];
  const LD n2 = x * x + y * y + z * z;  // float squares are exact in long double
  if (n2 == 0) return {Exact{1, 0}, Exact{}, Exact{}, Exact{}};
  LD n = sqrtl(n2);
  const LD sn = w < 0 ? -n : n;
  return {dd(x / sn), dd(y / sn), dd(z / sn), dd(2 * atan2l(n, fabsl(w)))};
}

// Slerp/nlerp constants of one fixed pair.
struct PairConst {
  std::array<LD, 4> a, b;   // q0 and shorter-arc q1' (nlerp: as given)
  std::array<LD, 4> u, v;   // slerp: normalised q0 and q1'
  LD th = 0, sth = 0;       // slerp: 4-D angle between u and v, sin(th)
};

inline PairConst pair_constants(const Pair& p) {
  using R = boost::multiprecision::number<boost::multiprecision::mpfr_float_backend<256>,
                                          boost::multiprecision::et_off>;
  PairConst k;
  R d = 0, n0 = 0, n1 = 0;
  for (int i = 0; i < 4; ++i) {
    d += R(p.q0[static_cast<std::size_t>(i)]) * R(p.q1[static_cast<std::size_t>(i)]);
    n0 += R(p.q0[static_cast<std::size_t>(i)]) * R(p.q0[static_cast<std::size_t>(i)]);
    n1 += R(p.q1[static_cast<std::size_t>(i)]) * R(p.q1[static_cast<std::size_t>(i)]);
  }
  const int sg = d < 0 ? -1 : 1;
  n0 = sqrt(n0), n1 = sqrt(n1);
  std::array<R, 4> u, v;
  R dm = 0, dp = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    k.a[i] = p.q0[i];
    k.b[i] = sg * static_cast<LD>(p.q1[i]);  // exact
    u[i] = R(p.q0[i]) / n0;
    v[i] = sg * R(p.q1[i]) / n1;
    dm += (u[i] - v[i]) * (u[i] - v[i]);
    dp += (u[i] + v[i]) * (u[i] + v[i]);
    k.u[i] = static_cast<LD>(u[i]);
    k.v[i] = static_cast<LD>(v[i]);
  }
  const R th = 2 * atan2(sqrt(dm), sqrt(dp));
  k.th = static_cast<LD>(th);
  k.sth = static_cast<LD>(sin(th));
  return k;
}

// slerp = sin((1-t) th)/sin(th) u + sin(t th)/sin(th) v; th == 0 -> u.
inline std::array<Exact, 4> ref_slerp(const PairConst& k, float t) {
  std::array<Exact, 4> r;
  if (k.th == 0) {
    for (std::size_t i = 0; i < 4; ++i) r[i] = dd(k.u[i]);
    return r;
  }
  const LD tl = t;
  const LD c0 = sinl((1 - tl) * k.th) / k.sth, c1 = sinl(tl * k.th) / k.sth;
  for (std::size_t i = 0; i < 4; ++i) r[i] = dd(c0 * k.u[i] + c1 * k.v[i]);
  return r;
}

// nlerp = normalize((1-t) q0 + t q1') (inputs as given).
inline std::array<Exact, 4> ref_nlerp(const PairConst& k, float t) {
  const LD tl = t, s = 1 - tl;
  std::array<LD, 4> m;
  LD n2 = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    m[i] = s * k.a[i] + tl * k.b[i];
    n2 += m[i] * m[i];
  }
  const LD n = sqrtl(n2);
  std::array<Exact, 4> r;
  for (std::size_t i = 0; i < 4; ++i) r[i] = dd(m[i] / n);
  return r;
}

// ---- metrics (as harness/check.cpp) ------------------------------------------
inline double normwise4(const Values& got, const std::array<Exact, 4>& e, int n = 4) {
  return harness::normwise_error(std::span(got.v).first(static_cast<std::size_t>(n)),
                                 std::span(e).first(static_cast<std::size_t>(n)), Precision::f32);
}

// Same as check.cpp's axis_angle_error (angle canonicalised into [0, pi]).
inline double axis_angle_metric(const Values& got, const std::array<Exact, 4>& e) {
  constexpr double two_pi_hi = 6.283185307179586, two_pi_lo = 2.4492935982947064e-16;
  double a_hi = got[3], a_lo = 0, sign = 1;
  if (a_hi > std::numbers::pi) {
    a_hi = two_pi_hi - got[3];
    a_lo = two_pi_lo;
    sign = -1;
  } else if (a_hi < 0) {
    a_hi = -a_hi;
    sign = -1;
  }
  bool handled = false;
  double angle_err = harness::special_error(got[3], e[3], handled);
  if (!handled) angle_err = std::fabs((a_hi - e[3].hi) + (a_lo - e[3].lo)) / harness::ulp(e[3].hi, Precision::f32);
  if (e[3].hi == 0 && e[3].lo == 0) return angle_err;
  Values axis;
  for (int i = 0; i < 3; ++i) axis.push(sign * got[i]);
  double axis_err = normwise4(axis, e, 3);
  if (e[3].hi == std::numbers::pi) {
    std::array<Exact, 4> neg = e;
    for (std::size_t i = 0; i < 3; ++i) neg[i] = {-e[i].hi, -e[i].lo};
    axis_err = std::min(axis_err, normwise4(axis, neg, 3));
  }
  return std::max(angle_err, axis_err);
}

// ---- the sweep -----------------------------------------------------------------
using Fn = Values (*)(const Call&);

struct Spec {
  Op op = Op::from_axis_angle;
  std::string axis = "x";      // from/to_axis_angle
  std::string pair = "generic";  // slerp/nlerp
  float from = 0, to = 0;      // inclusive float range of the swept parameter
  int shard_k = 0, shard_n = 1;
  int threads = 1;
  Fn fn = nullptr;   // the subject entry of `op`
  Fn fn_aux = nullptr;  // to_axis_angle: the subject's from_axis_angle (builds the input)
};

// Histogram bin upper edges (ulps): a value e goes to the first bin with e <= edge.
inline const std::vector<double>& histogram_edges() {
  static const std::vector<double> e{0x1p-4, 0.125, 0.25, 0.5, 0.5 + 0x1p-10, 0.75, 1, 1.5, 2, 4, 8, 16, 64, 256, 1024,
                                     std::numeric_limits<double>::infinity()};
  return e;
}

struct Result {
  std::uint64_t count = 0;
  double max_ulp = -1;
  float argmax = 0;
  std::uint32_t argmax_key = 0;
  std::vector<std::uint64_t> hist = std::vector<std::uint64_t>(histogram_edges().size() + 1, 0);  // last: NaN metric
  std::uint64_t first_key = 0, last_key = 0;  // this shard's key range
  double seconds = 0;
  void take(double err, std::uint32_t key) {
    ++count;
    if (err > max_ulp || (err == max_ulp && key < argmax_key)) max_ulp = err, argmax_key = key;
    const auto& e = histogram_edges();
    std::size_t b = 0;
    if (std::isnan(err)) b = e.size();
    else
      while (b + 1 < e.size() && err > e[b]) ++b;
    ++hist[b];
  }
  void merge(const Result& o) {
    count += o.count;
    if (o.count && (o.max_ulp > max_ulp || (o.max_ulp == max_ulp && o.argmax_key < argmax_key)))
      max_ulp = o.max_ulp, argmax_key = o.argmax_key;
    for (std::size_t i = 0; i < hist.size(); ++i) hist[i] += o.hist[i];
  }
};

// The call a swept value stands for (what `quatcheck eval` reproduces).
inline Call call_for(const Spec& s, float x) {
  Call c{s.op, {}, {}};
  if (s.op == Op::from_axis_angle) {
    for (float a : axis_named(s.axis)) c.in.push(a);
    c.in.push(x);
  } else if (s.op == Op::to_axis_angle) {
    Call f{Op::from_axis_angle, {}, {}};
    for (float a : axis_named(s.axis)) f.in.push(a);
    f.in.push(x);
    const Values q = s.fn_aux(f);
    for (int i = 0; i < 4; ++i) c.in.push(static_cast<double>(static_cast<float>(q[i])));
  } else {
    const Pair p = pair_named(s.pair);
    for (float a : p.q0) c.in.push(a);
    for (float a : p.q1) c.in.push(a);
    c.in.push(x);
  }
  return c;
}

namespace detail {
inline void sweep_range(const Spec& s, const PairConst& k, const std::array<float, 3>& axis, std::uint64_t k0,
                        std::uint64_t k1, Result& r) {
  Call c{s.op, {}, {}};
  if (s.op == Op::from_axis_angle) {
    for (float a : axis) c.in.push(a);
    c.in.push(0);
    for (std::uint64_t key = k0; key < k1; ++key) {
      const float x = float_of(static_cast<std::uint32_t>(key));
      c.in[3] = x;
      const Values got = s.fn(c);
      r.take(normwise4(got, ref_from_axis_angle(axis, x)), static_cast<std::uint32_t>(key));
    }
  } else if (s.op == Op::to_axis_angle) {
    Call f{Op::from_axis_angle, {}, {}};
    for (float a : axis) f.in.push(a);
    f.in.push(0);
    c.in.n = 4;
    for (std::uint64_t key = k0; key < k1; ++key) {
      const float x = float_of(static_cast<std::uint32_t>(key));
      f.in[3] = x;
      const Values q = s.fn_aux(f);
      std::array<float, 4> qf;
      for (int i = 0; i < 4; ++i) qf[static_cast<std::size_t>(i)] = static_cast<float>(q[i]), c.in[i] = qf[static_cast<std::size_t>(i)];
      const Values got = s.fn(c);
      r.take(axis_angle_metric(got, ref_to_axis_angle(qf)), static_cast<std::uint32_t>(key));
    }
  } else {
    for (std::size_t i = 0; i < 4; ++i) c.in.push(static_cast<double>(k.a[i]));
    const Pair p = pair_named(s.pair);
    for (float a : p.q1) c.in.push(a);
    c.in.push(0);
    const bool is_slerp = s.op == Op::slerp;
    for (std::uint64_t key = k0; key < k1; ++key) {
      const float x = float_of(static_cast<std::uint32_t>(key));
      c.in[8] = x;
      const Values got = s.fn(c);
      r.take(normwise4(got, is_slerp ? ref_slerp(k, x) : ref_nlerp(k, x)), static_cast<std::uint32_t>(key));
    }
  }
}
}  // namespace detail

inline Result run(const Spec& s) {
  if (!s.fn || (s.op == Op::to_axis_angle && !s.fn_aux)) throw SweepError("the subject has no entry for this sweep");
  const std::uint64_t lo = key_of(s.from), hi = std::uint64_t(key_of(s.to)) + 1;  // [lo, hi)
  const std::uint64_t n = hi - lo;
  const std::uint64_t a = lo + n * static_cast<std::uint64_t>(s.shard_k) / static_cast<std::uint64_t>(s.shard_n);
  const std::uint64_t b = lo + n * static_cast<std::uint64_t>(s.shard_k + 1) / static_cast<std::uint64_t>(s.shard_n);
  const bool interp = s.op == Op::slerp || s.op == Op::nlerp;
  const PairConst k = interp ? pair_constants(pair_named(s.pair)) : PairConst{};
  const std::array<float, 3> axis = interp ? std::array<float, 3>{} : axis_named(s.axis);

  constexpr std::uint64_t chunk = 1u << 16;
  std::atomic<std::uint64_t> next{a};
  const int T = std::max(1, s.threads);
  std::vector<Result> parts(static_cast<std::size_t>(T));
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&](int id) {
    for (;;) {
      const std::uint64_t c0 = next.fetch_add(chunk);
      if (c0 >= b) break;
      detail::sweep_range(s, k, axis, c0, std::min(b, c0 + chunk), parts[static_cast<std::size_t>(id)]);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < T; ++i) pool.emplace_back(worker, i);
  worker(0);
  for (auto& t : pool) t.join();
  Result r;
  for (const auto& p : parts) r.merge(p);
  r.first_key = a, r.last_key = b;
  r.argmax = float_of(r.argmax_key);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace qc::sweep
