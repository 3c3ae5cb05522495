// Pre-generated benchmark inputs: N random unit quaternions, vectors, unit
// axes, rotation matrices, angles and parameters, in qc, Eigen and GLM form
// (the SAME values in each, converted once outside the timed loops); and a
// structured set of the same shape -- the identity, quarter and half turns
// about the axes, the (+-1/2, ...) family, 3-4-5 rotations, coordinate axes
// and small-integer vectors, angles at multiples of pi/4, t at 0, 1/4, 1/2,
// 1 -- the inputs rotation code meets most, whose results have exact zeros
// and exact values a certified rounding must still decide.
#pragma once

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <glm/gtc/quaternion.hpp>

#include "qc/interop/eigen.hpp"
#include "qc/interop/glm.hpp"
#include "qc/qc.hpp"

namespace qc::bench {

inline constexpr std::size_t N = 4096;  // power of two: index = i & (N - 1)
inline constexpr std::size_t mask = N - 1;

enum class Inputs { random, structured };

template <class T>
struct Data {
  using EQ = Eigen::Quaternion<T>;
  using EV = Eigen::Matrix<T, 3, 1>;
  using EM = Eigen::Matrix<T, 3, 3>;
  using GQ = glm::qua<T>;
  using GV = glm::vec<3, T>;
  using GM = glm::mat<3, 3, T>;

  std::vector<Quat<T>> q, p;  // unit quaternions (rounded to T)
  std::vector<Vec3<T>> v, w;  // vectors in [-1, 1]^3
  std::vector<Vec3<T>> axis;  // unit axes
  std::vector<Vec3<T>> ang;   // Euler angles in [-pi, pi]
  std::vector<Mat3<T>> m;     // rotation matrices (of q, rounded)
  std::vector<T> a, t;        // angles in [-pi, pi], parameters in [0, 1]

  std::vector<EQ> eq, ep;
  std::vector<EV> ev, ew, eaxis;
  std::vector<EM> em;
  std::vector<GQ> gq, gp;
  std::vector<GV> gv, gw, gaxis, gang;
  std::vector<GM> gm;

  explicit Data(Inputs kind = Inputs::random) {
    if (kind == Inputs::structured)
      fill_structured();
    else
      fill_random();
    convert();
  }

 private:
  void fill_random() {
    std::mt19937_64 rng(20240601);
    std::normal_distribution<double> nd;
    std::uniform_real_distribution<double> ud(-1, 1), u01(0, 1);
    auto unit_quat = [&] {
      double c[4], n = 0;
      for (double& x : c) x = nd(rng), n += x * x;
      n = std::sqrt(n);
      return Quat<double>{c[0] / n, c[1] / n, c[2] / n, c[3] / n};
    };
    auto narrowq = [](const Quat<double>& x) { return Quat<T>{T(x.x), T(x.y), T(x.z), T(x.w)}; };
    for (std::size_t i = 0; i < N; ++i) {
      const Quat<double> qd = unit_quat();
      q.push_back(narrowq(qd));
      p.push_back(narrowq(unit_quat()));
      v.push_back({T(ud(rng)), T(ud(rng)), T(ud(rng))});
      w.push_back({T(ud(rng)), T(ud(rng)), T(ud(rng))});
      double x = nd(rng), y = nd(rng), z = nd(rng);
      const double n = std::sqrt(x * x + y * y + z * z);
      axis.push_back({T(x / n), T(y / n), T(z / n)});
      const double pi = 3.141592653589793;
      ang.push_back({T(pi * ud(rng)), T(pi * ud(rng)), T(pi * ud(rng))});
      const Mat3<double> md = to_matrix(qd);
      Mat3<T> mt;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) mt(r, c) = T(md(r, c));
      m.push_back(mt);
      a.push_back(T(pi * ud(rng)));
      t.push_back(T(u01(rng)));
    }
  }
  // Each list cycles with its own stride, so the pairs (q[i], p[i + 1]),
  // (q[i], v[i]) and the rest meet in many combinations.
  void fill_structured() {
    const double r = std::sqrt(0.5), h = 0.5, pi = 3.141592653589793;
    const Quat<double> qs[] = {{0, 0, 0, 1},  {1, 0, 0, 0},   {0, 1, 0, 0},   {0, 0, 1, 0},    {r, 0, 0, r},
                               {0, r, 0, r},  {0, 0, r, r},   {-r, 0, 0, r},  {0, 0, -r, r},   {0, r, 0, -r},
                               {h, h, h, h},  {-h, h, -h, h}, {h, -h, h, h},  {0.6, 0, 0, 0.8}, {0, 0.8, 0, -0.6},
                               {r, r, 0, 0}, {0, 0, 0, -1}};
    const Vec3<double> vs[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, 0, -1},
                               {1, 1, 0}, {0, 3, 4}, {1, 2, 3}, {0.5, 0, 0.5}, {0, -2, 0}};
    const Vec3<double> axes[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {r, r, 0}, {0, 0.6, 0.8}};
    const double angles[] = {0, pi / 2, pi, -pi / 2, pi / 4, -pi, 3 * pi / 4, pi / 3};
    const double ts[] = {0, 0.25, 0.5, 1, 0.75, 0.125};
    auto at = [](const auto& list, std::size_t i) { return list[i % (sizeof list / sizeof list[0])]; };
    auto vec = [](const Vec3<double>& x) { return Vec3<T>{T(x.x), T(x.y), T(x.z)}; };
    for (std::size_t i = 0; i < N; ++i) {
      const Quat<double> qd = at(qs, i);
      q.push_back({T(qd.x), T(qd.y), T(qd.z), T(qd.w)});
      const Quat<double> pd = at(qs, 3 * i + 5);
      p.push_back({T(pd.x), T(pd.y), T(pd.z), T(pd.w)});
      v.push_back(vec(at(vs, i / 3)));
      w.push_back(vec(at(vs, 7 * i + 2)));
      axis.push_back(vec(at(axes, i / 2)));
      ang.push_back({T(at(angles, i)), T(at(angles, i / 8 + 1)), T(at(angles, i / 64 + 3))});
      const Mat3<double> md = to_matrix(qd);
      Mat3<T> mt;
      for (int row = 0; row < 3; ++row)
        for (int c = 0; c < 3; ++c) mt(row, c) = T(md(row, c));
      m.push_back(mt);
      a.push_back(T(at(angles, i / 5)));
      t.push_back(T(at(ts, i / 17)));
    }
  }
  void convert() {
    for (std::size_t i = 0; i < N; ++i) {
      eq.push_back(to_eigen(q[i]));
      ep.push_back(to_eigen(p[i]));
      ev.push_back(to_eigen(v[i]));
      ew.push_back(to_eigen(w[i]));
      eaxis.push_back(to_eigen(axis[i]));
      em.push_back(to_eigen(m[i]));
      gq.push_back(to_glm(q[i]));
      gp.push_back(to_glm(p[i]));
      gv.push_back(to_glm(v[i]));
      gw.push_back(to_glm(w[i]));
      gaxis.push_back(to_glm(axis[i]));
      gang.push_back(to_glm(ang[i]));
      gm.push_back(to_glm(m[i]));
    }
  }
};

template <class T>
const Data<T>& data() {
  static const Data<T> d;
  return d;
}
template <class T>
const Data<T>& structured_data() {
  static const Data<T> d(Inputs::structured);
  return d;
}

}  // namespace qc::bench
