// Lossless conversions between qc types and Eigen 3.4.
// Eigen::Quaternion's constructor takes (w, x, y, z); coeffs() is (x, y, z, w).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "qc/types.hpp"

namespace qc {

template <class T>
inline Eigen::Quaternion<T> to_eigen(const Quat<T>& q) {
  return Eigen::Quaternion<T>(q.w, q.x, q.y, q.z);
}
template <class T>
inline Quat<T> from_eigen(const Eigen::Quaternion<T>& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

template <class T>
inline Eigen::Matrix<T, 3, 3> to_eigen(const Mat3<T>& m) {
  Eigen::Matrix<T, 3, 3> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}
template <class T>
inline Mat3<T> from_eigen(const Eigen::Matrix<T, 3, 3>& m) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}

template <class T>
inline Eigen::Matrix<T, 3, 1> to_eigen(const Vec3<T>& v) {
  return Eigen::Matrix<T, 3, 1>(v.x, v.y, v.z);
}
template <class T>
inline Vec3<T> from_eigen(const Eigen::Matrix<T, 3, 1>& v) {
  return {v(0), v(1), v(2)};
}

}  // namespace qc
