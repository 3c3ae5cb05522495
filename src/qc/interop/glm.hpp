// Lossless conversions between qc types and GLM 0.9.9 (core headers only).
// glm::qua<T>'s constructor takes (w, x, y, z); fields .x .y .z .w.
// glm matrices are column-major: m[c][r] is row r, column c.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "qc/types.hpp"

namespace qc {

template <class T>
inline glm::qua<T> to_glm(const Quat<T>& q) {
  return glm::qua<T>(q.w, q.x, q.y, q.z);
}
template <class T, glm::qualifier Q>
inline Quat<T> from_glm(const glm::qua<T, Q>& q) {
  return {q.x, q.y, q.z, q.w};
}

template <class T>
inline glm::mat<3, 3, T> to_glm(const Mat3<T>& m) {
  glm::mat<3, 3, T> r;
  for (int c = 0; c < 3; ++c)
    for (int rr = 0; rr < 3; ++rr) r[c][rr] = m(rr, c);
  return r;
}
template <class T, glm::qualifier Q>
inline Mat3<T> from_glm(const glm::mat<3, 3, T, Q>& m) {
  Mat3<T> r;
  for (int c = 0; c < 3; ++c)
    for (int rr = 0; rr < 3; ++rr) r(rr, c) = m[c][rr];
  return r;
}

template <class T>
inline glm::vec<3, T> to_glm(const Vec3<T>& v) {
  return glm::vec<3, T>(v.x, v.y, v.z);
}
template <class T, glm::qualifier Q>
inline Vec3<T> from_glm(const glm::vec<3, T, Q>& v) {
  return {v.x, v.y, v.z};
}

}  // namespace qc
