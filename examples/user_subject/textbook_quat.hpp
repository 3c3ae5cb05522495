// A stand-in for "your library": a textbook float quaternion with its scalar
// FIRST (w, x, y, z), a Hamilton product, a matrix and a vector rotation.
// Nothing here knows about quatcheck.
#pragma once

namespace textbook {

struct quat {
  float w, x, y, z;
};
struct vec3 {
  float x, y, z;
};
// Row-major 3x3, v' = M v.
struct mat3 {
  float m[3][3];
};

inline quat operator*(const quat& a, const quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,  //
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,  //
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,  //
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline mat3 to_matrix(const quat& q) {
  const float w = q.w, x = q.x, y = q.y, z = q.z;
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}

inline vec3 rotate(const quat& q, const vec3& v) {
  const mat3 r = to_matrix(q);
  return {r.m[0][0] * v.x + r.m[0][1] * v.y + r.m[0][2] * v.z,
          r.m[1][0] * v.x + r.m[1][1] * v.y + r.m[1][2] * v.z,
          r.m[2][0] * v.x + r.m[2][1] * v.y + r.m[2][2] * v.z};
}

}  // namespace textbook
