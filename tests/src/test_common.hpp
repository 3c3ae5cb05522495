// Shared helpers for the src/qc unit tests: long double references and
// normwise ulp errors (max_i |r_i - e_i| / ulp(|e|)).
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "qc/qc.hpp"

namespace qct {

using LD = long double;
using Types = ::testing::Types<float, double>;

struct QL {
  LD x, y, z, w;
};
struct VL {
  LD x, y, z;
};
using ML = std::array<std::array<LD, 3>, 3>;

template <class T>
QL ld(const qc::Quat<T>& q) {
  return {LD(q.x), LD(q.y), LD(q.z), LD(q.w)};
}
template <class T>
VL ld(const qc::Vec3<T>& v) {
  return {LD(v.x), LD(v.y), LD(v.z)};
}

// Values that make a certified kernel work (the kernel-versus-scalar-path
// tests): exact zeros of both signs, small integers (exact cancellations),
// wide exponents (tiny components, subnormals, huge ones) and ordinary
// normals, from a fixed seed.
template <class T>
class HardValues {
 public:
  explicit HardValues(unsigned seed) : g_(seed) {}
  T operator()() {
    switch (pick_(g_)) {
      case 0: return T(0);
      case 1: return -T(0);
      case 2: return std::ldexp(u_(g_), e_(g_));
      case 3: return T(int(u_(g_) * 4));
      default: return u_(g_);
    }
  }

 private:
  std::mt19937 g_;
  std::normal_distribution<T> u_;
  std::uniform_int_distribution<int> e_{std::numeric_limits<T>::min_exponent - 20,
                                        std::numeric_limits<T>::max_exponent - 8};
  std::uniform_int_distribution<int> pick_{0, 9};
};

inline LD pi_l() { return 3.14159265358979323846264338327950288L; }

// ulp of a positive magnitude, in T.
template <class T>
LD ulp_of(LD mag) {
  const T m = T(mag);
  if (!(m > T(0))) return LD(std::numeric_limits<T>::denorm_min());
  return LD(std::nextafter(m, std::numeric_limits<T>::infinity())) - LD(m);
}

template <class T, std::size_t N>
LD err_ulp(const std::array<LD, N>& r, const std::array<LD, N>& e) {
  LD n2 = 0, mx = 0;
  for (std::size_t i = 0; i < N; ++i) {
    n2 += e[i] * e[i];
    mx = std::max(mx, std::abs(r[i] - e[i]));
  }
  return mx / ulp_of<T>(std::sqrt(n2));
}

template <class T>
LD qerr(const qc::Quat<T>& r, const QL& e) {
  return err_ulp<T, 4>({LD(r.x), LD(r.y), LD(r.z), LD(r.w)}, {e.x, e.y, e.z, e.w});
}
// Against the nearer of e and -e.
template <class T>
LD qerr_sf(const qc::Quat<T>& r, const QL& e) {
  return std::min(qerr(r, e), qerr(r, QL{-e.x, -e.y, -e.z, -e.w}));
}
template <class T>
LD verr(const qc::Vec3<T>& r, const VL& e) {
  return err_ulp<T, 3>({LD(r.x), LD(r.y), LD(r.z)}, {e.x, e.y, e.z});
}
// Matrices: per column.
template <class T>
LD merr(const qc::Mat3<T>& r, const ML& e) {
  LD worst = 0;
  for (int c = 0; c < 3; ++c)
    worst = std::max(worst, err_ulp<T, 3>({LD(r(0, c)), LD(r(1, c)), LD(r(2, c))}, {e[0][c], e[1][c], e[2][c]}));
  return worst;
}

inline QL qmul(const QL& p, const QL& q) {
  return {p.w * q.x + q.w * p.x + p.y * q.z - p.z * q.y, p.w * q.y + q.w * p.y + p.z * q.x - p.x * q.z,
          p.w * q.z + q.w * p.z + p.x * q.y - p.y * q.x, p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z};
}
inline QL qnormalize(const QL& q) {
  const LD n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}
// Rodrigues rotation matrix about a unit axis, independent of the library.
inline ML rodrigues(VL a, LD ang) {
  const LD c = std::cos(ang), s = std::sin(ang), t = 1 - c;
  return {{{t * a.x * a.x + c, t * a.x * a.y - s * a.z, t * a.x * a.z + s * a.y},
           {t * a.x * a.y + s * a.z, t * a.y * a.y + c, t * a.y * a.z - s * a.x},
           {t * a.x * a.z - s * a.y, t * a.y * a.z + s * a.x, t * a.z * a.z + c}}};
}
inline ML mmul(const ML& a, const ML& b) {
  ML r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}
inline ML quat_matrix(QL q) {
  q = qnormalize(q);
  return {{{1 - 2 * (q.y * q.y + q.z * q.z), 2 * (q.x * q.y - q.z * q.w), 2 * (q.x * q.z + q.y * q.w)},
           {2 * (q.x * q.y + q.z * q.w), 1 - 2 * (q.x * q.x + q.z * q.z), 2 * (q.y * q.z - q.x * q.w)},
           {2 * (q.x * q.z - q.y * q.w), 2 * (q.y * q.z + q.x * q.w), 1 - 2 * (q.x * q.x + q.y * q.y)}}};
}
inline VL mv(const ML& m, const VL& v) {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

template <class T>
qc::Mat3<T> round_m(const ML& m) {
  qc::Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = T(m[i][j]);
  return r;
}

// Random unit quaternions (rounded to T) and vectors, deterministic.
struct Rng {
  std::mt19937_64 g{12345};
  LD uni(LD lo, LD hi) { return std::uniform_real_distribution<long double>(lo, hi)(g); }
  QL quat_l() {
    std::normal_distribution<long double> n;
    return qnormalize({n(g), n(g), n(g), n(g)});
  }
  template <class T>
  qc::Quat<T> quat() {
    const QL q = quat_l();
    return {T(q.x), T(q.y), T(q.z), T(q.w)};
  }
  VL unit_l() {
    std::normal_distribution<long double> n;
    VL v{n(g), n(g), n(g)};
    const LD l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    return {v.x / l, v.y / l, v.z / l};
  }
  template <class T>
  qc::Vec3<T> vec(LD scale = 1) {
    const VL v = unit_l();
    return {T(v.x * scale), T(v.y * scale), T(v.z * scale)};
  }
};

template <class T>
bool all_nan(const qc::Quat<T>& q) {
  return std::isnan(q.x) && std::isnan(q.y) && std::isnan(q.z) && std::isnan(q.w);
}
template <class T>
bool all_nan(const qc::Vec3<T>& v) {
  return std::isnan(v.x) && std::isnan(v.y) && std::isnan(v.z);
}
template <class T>
bool all_nan(const qc::Mat3<T>& m) {
  for (auto& r : m.m)
    for (T x : r)
      if (!std::isnan(x)) return false;
  return true;
}
template <class T>
bool all_nan(const qc::Mat4<T>& m) {
  for (auto& r : m.m)
    for (T x : r)
      if (!std::isnan(x)) return false;
  return true;
}

// Structured quaternions, as rotation code meets them: the identity, quarter
// and half turns about the axes and the diagonals' (+-1/2, ...) family, 3-4-5
// and sqrt(1/2) components, signed zeros; and sparse random ones (about half
// the components zero). Their products' components are often exact sums, or
// exact zeros -- the cases Ziv's test cannot decide from a bound.
template <class T>
std::vector<qc::Quat<T>> structured_quats(std::mt19937_64& g, int sparse) {
  const T r = T(std::sqrt(0.5)), h = T(0.5), a = T(0.6), b = T(0.8);
  std::vector<qc::Quat<T>> qs = {{0, 0, 0, 1},    {1, 0, 0, 0},        {0, 1, 0, 0},  {0, 0, 1, 0},  {r, 0, 0, r},
                                 {0, r, 0, r},    {0, 0, r, r},        {-r, 0, 0, r}, {0, 0, -r, r}, {r, r, 0, 0},
                                 {h, h, h, h},    {-h, h, -h, h},      {h, -h, h, h}, {a, 0, 0, b},  {0, b, 0, -a},
                                 {-0.0, 0, 0, 1}, {0, -0.0, -0.0, -1}, {3, 0, 4, 0}};
  std::normal_distribution<double> n;
  std::uniform_int_distribution<int> bit(0, 1);
  for (int k = 0; k < sparse; ++k) {
    T c[4];
    for (T& x : c) x = bit(g) ? T(0) : T(n(g));
    if (c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0) c[3] = 1;
    qs.push_back({c[0], c[1], c[2], c[3]});
  }
  return qs;
}

// Row i of m against a x row_i + 2^-k row_i, scaled by 2^e: orthogonal to
// the row but for the 2^-k part, so (m v)_i cancels to ~2^-k |v|_1 (the
// rounding of a x row_i keeps it near 2^-53 |v|_1 beyond k ~ 50). Drives a
// component's ulp past a kernel's Ziv bound as k grows.
inline qc::Vec3<double> cancelling_vector(const qc::Mat3<double>& m, int i, const double (&a)[3], int k, int e) {
  const double row[3] = {m(i, 0), m(i, 1), m(i, 2)};
  const double c[3] = {a[1] * row[2] - a[2] * row[1], a[2] * row[0] - a[0] * row[2], a[0] * row[1] - a[1] * row[0]};
  return {std::ldexp(c[0] + std::ldexp(row[0], -k), e), std::ldexp(c[1] + std::ldexp(row[1], -k), e),
          std::ldexp(c[2] + std::ldexp(row[2], -k), e)};
}

}  // namespace qct
