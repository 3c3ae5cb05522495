// qc value types: Vec3, Quat, Mat3, Mat4 and Euler axis orders.
//
// Conventions (fixed once for every layer of quatcheck; README "Conventions"):
//   * Quat storage is [x y z w] (game-development order, as in the seed).
//   * Product is Grassmann/Hamilton: p*q = "rotation q, then rotation p".
//   * Active rotation of column vectors, right-handed axes, radians.
//   * Mat3/Mat4 are stored row-major, m[r][c]; to_matrix(q) returns M with
//     v' = M * v. The seed document prints the transpose of M.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace qc {

template <class T>
struct Vec3 {
  T x{}, y{}, z{};
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

template <class T>
struct Quat {
  T x{}, y{}, z{}, w{};
  static constexpr Quat identity() { return {T(0), T(0), T(0), T(1)}; }
  friend constexpr bool operator==(const Quat&, const Quat&) = default;
};

template <class T>
struct Mat3 {
  std::array<std::array<T, 3>, 3> m{};
  constexpr T& operator()(int r, int c) { return m[r][c]; }
  constexpr const T& operator()(int r, int c) const { return m[r][c]; }
  static constexpr Mat3 identity() { return {{{{T(1), T(0), T(0)}, {T(0), T(1), T(0)}, {T(0), T(0), T(1)}}}}; }
  friend constexpr bool operator==(const Mat3&, const Mat3&) = default;
};

// Affine 4x4 form used by the seed's glm::mat4 example: rotation in the upper
// 3x3 block, last row and column (0, 0, 0, 1).
template <class T>
struct Mat4 {
  std::array<std::array<T, 4>, 4> m{};
  constexpr T& operator()(int r, int c) { return m[r][c]; }
  constexpr const T& operator()(int r, int c) const { return m[r][c]; }
  friend constexpr bool operator==(const Mat4&, const Mat4&) = default;
};

enum class Axis : std::uint8_t { X = 0, Y = 1, Z = 2 };

// Intrinsic order "XYZ" with angles (a, b, c): R = Rx(a) * Ry(b) * Rz(c)
//   (rotate about X, then about the moved Y, then about the moved Z).
// Extrinsic order "xyz" with angles (a, b, c): R = Rz(c) * Ry(b) * Rx(a)
//   (rotate about fixed x, then fixed y, then fixed z).
// Angle i always belongs to axis i of the name. Upper case = intrinsic,
// lower case = extrinsic, as in SciPy's Rotation.from_euler.
enum class Frame : std::uint8_t { intrinsic = 0, extrinsic = 1 };

struct EulerOrder {
  Axis a0 = Axis::X, a1 = Axis::Y, a2 = Axis::Z;
  Frame frame = Frame::intrinsic;
  friend constexpr bool operator==(const EulerOrder&, const EulerOrder&) = default;
  // Proper Euler (a0 == a2, e.g. ZXZ) versus Tait-Bryan (all distinct, e.g. XYZ).
  constexpr bool proper() const { return a0 == a2; }
};

// Every field holds one of its enumerators. Axis and Frame are uint8_t enums,
// so any byte is a legal value of them (a cast, a byte read from a file);
// from_euler, euler_to_matrix and to_euler treat an order holding any other
// value as bad input and return all NaN (they index tables by these fields).
constexpr bool in_range(EulerOrder o) {
  return std::uint8_t(o.a0) <= 2 && std::uint8_t(o.a1) <= 2 && std::uint8_t(o.a2) <= 2 && std::uint8_t(o.frame) <= 1;
}

// The 12 axis sequences: 6 Tait-Bryan then 6 proper Euler.
inline constexpr std::array<std::array<Axis, 3>, 12> euler_sequences{{
    {Axis::X, Axis::Y, Axis::Z}, {Axis::X, Axis::Z, Axis::Y}, {Axis::Y, Axis::X, Axis::Z},
    {Axis::Y, Axis::Z, Axis::X}, {Axis::Z, Axis::X, Axis::Y}, {Axis::Z, Axis::Y, Axis::X},
    {Axis::X, Axis::Y, Axis::X}, {Axis::X, Axis::Z, Axis::X}, {Axis::Y, Axis::X, Axis::Y},
    {Axis::Y, Axis::Z, Axis::Y}, {Axis::Z, Axis::X, Axis::Z}, {Axis::Z, Axis::Y, Axis::Z},
}};

// All 24 orders: index = 2 * sequence + frame.
constexpr EulerOrder euler_order(int index) {
  const auto& s = euler_sequences[static_cast<std::size_t>(index / 2)];
  return {s[0], s[1], s[2], index % 2 == 0 ? Frame::intrinsic : Frame::extrinsic};
}
inline constexpr int euler_order_count = 24;

constexpr int index_of(EulerOrder o) {
  for (int i = 0; i < euler_order_count; ++i)
    if (euler_order(i) == o) return i;
  return -1;
}

// "XYZ" (intrinsic) or "xyz" (extrinsic).
constexpr std::array<char, 4> name_chars(EulerOrder o) {
  const char base = o.frame == Frame::intrinsic ? 'X' : 'x';
  return {char(base + int(o.a0)), char(base + int(o.a1)), char(base + int(o.a2)), '\0'};
}

}  // namespace qc
