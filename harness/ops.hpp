// The operation table: declared once, as data. Subjects, the reference
// dispatcher, properties, fuzzers, the CLI and the report all iterate it.
// Adding an op = one row here + its function in src/qc/<family>.hpp and
// reference/qc/ref/<family>.hpp + its entry in each subject that has it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "qc/types.hpp"

namespace qc::harness {

// How a value is laid out in a flat array of doubles (see values.hpp).
enum class Kind : std::uint8_t {
  scalar,      // 1
  vec3,        // 3: x y z
  quat,        // 4: x y z w
  mat3,        // 9: row-major
  mat4,        // 16: row-major
  angles,      // 3: Euler angles, angle i for axis i of the order's name
  axis_angle,  // 4: axis x y z, angle
};

constexpr int width(Kind k) {
  switch (k) {
    case Kind::scalar: return 1;
    case Kind::vec3: return 3;
    case Kind::quat: return 4;
    case Kind::mat3: return 9;
    case Kind::mat4: return 16;
    case Kind::angles: return 3;
    case Kind::axis_angle: return 4;
  }
  return 0;
}

constexpr std::string_view kind_name(Kind k) {
  switch (k) {
    case Kind::scalar: return "scalar";
    case Kind::vec3: return "vec3";
    case Kind::quat: return "quat";
    case Kind::mat3: return "mat3";
    case Kind::mat4: return "mat4";
    case Kind::angles: return "angles";
    case Kind::axis_angle: return "axis_angle";
  }
  return "?";
}

// How the error of a result is measured (harness/metrics.hpp).
enum class Metric : std::uint8_t {
  normwise,            // max_i |r_i - e_i| / ulp(||e||); matrices per column
  normwise_sign_free,  // as normwise, against the nearer of e and -e (q == -q)
  axis_angle_pair,     // max(normwise(axis), |angle error| / ulp(angle)), after
                       // canonicalising angle into [0, pi]
  euler_rotation,      // normwise error of the quaternion the angles reproduce
};

enum class Op : std::uint8_t {
  mul, conjugate, inverse, norm, normalize, dot, rotate,
  to_matrix, to_matrix4, from_matrix,
  from_axis_angle, to_axis_angle,
  from_euler, to_euler, euler_to_matrix,
  nlerp, slerp,
  from_two_vectors, look_rotation,
  forward, up, right,
};

struct OpSpec {
  Op op;
  std::string_view name;    // qc::<name>, qc::ref::<name>, subject entry, report row
  std::string_view family;  // src/qc/<family>.hpp, reference/qc/ref/<family>.hpp
  std::array<Kind, 3> args;
  int nargs;
  Kind result;
  Metric metric;
  bool takes_order;  // Euler ops take an EulerOrder besides their values
  std::string_view summary;
};

namespace rows {
using enum Kind;
using enum Metric;
inline constexpr std::array<OpSpec, 22> table{{
    {Op::mul, "mul", "algebra", {quat, quat}, 2, quat, normwise, false, "Hamilton product p*q (rotation q, then p)"},
    {Op::conjugate, "conjugate", "algebra", {quat}, 1, quat, normwise, false, "q* = [-v, w]"},
    {Op::inverse, "inverse", "algebra", {quat}, 1, quat, normwise, false, "q^-1 = q* / |q|^2 (any nonzero q)"},
    {Op::norm, "norm", "algebra", {quat}, 1, scalar, normwise, false, "|q|, without overflow or underflow"},
    {Op::normalize, "normalize", "algebra", {quat}, 1, quat, normwise, false, "q / |q|, without overflow or underflow"},
    {Op::dot, "dot", "algebra", {quat, quat}, 2, scalar, normwise, false, "4-D dot product"},
    {Op::rotate, "rotate", "rotate", {quat, vec3}, 2, vec3, normwise, false, "v' = q v q^-1"},
    {Op::to_matrix, "to_matrix", "matrix", {quat}, 1, mat3, normwise, false, "M with M v = rotate(q, v)"},
    {Op::to_matrix4, "to_matrix4", "matrix", {quat}, 1, mat4, normwise, false, "affine 4x4 form of to_matrix"},
    {Op::from_matrix, "from_matrix", "matrix", {mat3}, 1, quat, normwise_sign_free, false, "quaternion of the rotation nearest to M"},
    {Op::from_axis_angle, "from_axis_angle", "axis_angle", {vec3, scalar}, 2, quat, normwise, false, "[a sin(t/2), cos(t/2)] for unit axis a"},
    {Op::to_axis_angle, "to_axis_angle", "axis_angle", {quat}, 1, axis_angle, axis_angle_pair, false, "unit axis and angle in [0, pi]"},
    {Op::from_euler, "from_euler", "euler", {angles}, 1, quat, normwise_sign_free, true, "quaternion of an Euler-angle rotation"},
    {Op::to_euler, "to_euler", "euler", {quat}, 1, angles, euler_rotation, true, "Euler angles that reproduce the rotation"},
    {Op::euler_to_matrix, "euler_to_matrix", "euler", {angles}, 1, mat3, normwise, true, "product of the three axis matrices"},
    {Op::nlerp, "nlerp", "interpolate", {quat, quat, scalar}, 3, quat, normwise, false, "normalized LERP along the shorter arc"},
    {Op::slerp, "slerp", "interpolate", {quat, quat, scalar}, 3, quat, normwise, false, "spherical LERP along the shorter arc"},
    {Op::from_two_vectors, "from_two_vectors", "vectors", {vec3, vec3}, 2, quat, normwise_sign_free, false, "shortest rotation taking direction a to direction b"},
    {Op::look_rotation, "look_rotation", "vectors", {vec3, vec3}, 2, quat, normwise_sign_free, false, "orientation whose forward (+z) is f and up (+y) is in the f-u plane"},
    {Op::forward, "forward", "rotate", {quat}, 1, vec3, normwise, false, "rotate(q, +z)"},
    {Op::up, "up", "rotate", {quat}, 1, vec3, normwise, false, "rotate(q, +y)"},
    {Op::right, "right", "rotate", {quat}, 1, vec3, normwise, false, "rotate(q, +x)"},
}};
}  // namespace rows

inline constexpr const auto& op_table = rows::table;

constexpr const OpSpec& spec(Op op) { return op_table[static_cast<std::size_t>(op)]; }

constexpr int input_width(const OpSpec& s) {
  int n = 0;
  for (int i = 0; i < s.nargs; ++i) n += width(s.args[static_cast<std::size_t>(i)]);
  return n;
}

constexpr std::optional<Op> find_op(std::string_view name) {
  for (const auto& s : op_table)
    if (s.name == name) return s.op;
  return std::nullopt;
}

}  // namespace qc::harness

namespace qc::harness {
constexpr bool table_is_indexed_by_op() {
  for (std::size_t i = 0; i < op_table.size(); ++i)
    if (static_cast<std::size_t>(op_table[i].op) != i) return false;
  return true;
}
static_assert(table_is_indexed_by_op(), "op_table rows must be in Op order");
}  // namespace qc::harness
