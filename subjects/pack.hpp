// Shared unpack/pack glue for subject adapters.
//
// An adapter writes each op as a plain function over qc value types, e.g.
//   template <class T> Quat<T> mul(Quat<T> p, Quat<T> q);
// and lists it with entry<Op::mul, &mul<T>>("what it calls"). entry<> checks
// at compile time that the function's signature matches the op's row of the
// op table (argument kinds, result kind, EulerOrder for Euler ops) and wraps
// it into the harness's `Values fn(const Call&)`: the flat inputs (exact
// values of T held in doubles) are cast to T, the result is widened back.
//
// Type <-> Kind: T = scalar, Vec3<T> = vec3 or angles (angle i for axis i of
// the order's name), Quat<T> = quat (x y z w), Mat3<T> = mat3 (row-major),
// Mat4<T> = mat4 (row-major), AxisAngle<T> = axis_angle (axis x y z, angle).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "harness/subject.hpp"
#include "qc/types.hpp"

namespace qc::subjects {

using harness::Call;
using harness::Entry;
using harness::Kind;
using harness::Op;
using harness::Subject;
using harness::Unsupported;
using harness::Values;

// The axis_angle result kind (qc's own AxisAngle lives in qc/axis_angle.hpp;
// adapters convert into this one so pack.hpp depends on types.hpp only).
template <class T>
struct AxisAngle {
  Vec3<T> axis;
  T angle{};
};

// ---- reading one argument at a flat offset ---------------------------------

template <class X>
struct Arg;

template <class T>
  requires std::is_floating_point_v<T>
struct Arg<T> {
  static constexpr int width = 1;
  static constexpr bool fits(Kind k) { return k == Kind::scalar; }
  static T read(const Values& in, int i) { return static_cast<T>(in[i]); }
  static void write(Values& out, T x) { out.push(static_cast<double>(x)); }
};

template <class T>
struct Arg<Vec3<T>> {
  static constexpr int width = 3;
  static constexpr bool fits(Kind k) { return k == Kind::vec3 || k == Kind::angles; }
  static Vec3<T> read(const Values& in, int i) {
    return {static_cast<T>(in[i]), static_cast<T>(in[i + 1]), static_cast<T>(in[i + 2])};
  }
  static void write(Values& out, const Vec3<T>& v) {
    for (T x : {v.x, v.y, v.z}) out.push(static_cast<double>(x));
  }
};

template <class T>
struct Arg<Quat<T>> {
  static constexpr int width = 4;
  static constexpr bool fits(Kind k) { return k == Kind::quat; }
  static Quat<T> read(const Values& in, int i) {
    return {static_cast<T>(in[i]), static_cast<T>(in[i + 1]), static_cast<T>(in[i + 2]), static_cast<T>(in[i + 3])};
  }
  static void write(Values& out, const Quat<T>& q) {
    for (T x : {q.x, q.y, q.z, q.w}) out.push(static_cast<double>(x));
  }
};

template <class T>
struct Arg<Mat3<T>> {
  static constexpr int width = 9;
  static constexpr bool fits(Kind k) { return k == Kind::mat3; }
  static Mat3<T> read(const Values& in, int i) {
    Mat3<T> m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = static_cast<T>(in[i + 3 * r + c]);
    return m;
  }
  static void write(Values& out, const Mat3<T>& m) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out.push(static_cast<double>(m(r, c)));
  }
};

template <class T>
struct Arg<Mat4<T>> {
  static constexpr int width = 16;
  static constexpr bool fits(Kind k) { return k == Kind::mat4; }
  static void write(Values& out, const Mat4<T>& m) {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out.push(static_cast<double>(m(r, c)));
  }
};

template <class T>
struct Arg<AxisAngle<T>> {
  static constexpr int width = 4;
  static constexpr bool fits(Kind k) { return k == Kind::axis_angle; }
  static void write(Values& out, const AxisAngle<T>& a) {
    Arg<Vec3<T>>::write(out, a.axis);
    out.push(static_cast<double>(a.angle));
  }
};

// ---- signature of an adapter function --------------------------------------

template <class F>
struct Signature;

template <class R, class... A>
struct Signature<R (*)(A...)> {
  using result = std::remove_cvref_t<R>;
  using args = std::tuple<std::remove_cvref_t<A>...>;
  static constexpr std::size_t arity = sizeof...(A);
};
template <class R, class... A>
struct Signature<R (*)(A...) noexcept> : Signature<R (*)(A...)> {};

namespace detail {

template <class Tuple, std::size_t... I>
constexpr bool args_fit(const harness::OpSpec& s, std::index_sequence<I...>) {
  return ((Arg<std::tuple_element_t<I, Tuple>>::fits(s.args[I]) &&
           Arg<std::tuple_element_t<I, Tuple>>::width == harness::width(s.args[I])) &&
          ...);
}

template <Op op, class F>
constexpr bool matches() {
  using S = Signature<F>;
  constexpr const harness::OpSpec& s = harness::spec(op);
  constexpr std::size_t nvalues = static_cast<std::size_t>(s.nargs);
  if constexpr (S::arity != nvalues + (s.takes_order ? 1u : 0u)) {
    return false;
  } else {
    if constexpr (s.takes_order) {
      if (!std::is_same_v<std::tuple_element_t<nvalues, typename S::args>, EulerOrder>) return false;
    }
    return args_fit<typename S::args>(s, std::make_index_sequence<nvalues>{}) &&
           Arg<typename S::result>::fits(s.result) && Arg<typename S::result>::width == harness::width(s.result);
  }
}

template <class Tuple, std::size_t... I>
constexpr std::array<int, sizeof...(I)> offsets(std::index_sequence<I...>) {
  std::array<int, sizeof...(I)> widths{Arg<std::tuple_element_t<I, Tuple>>::width...};
  std::array<int, sizeof...(I)> off{};
  int at = 0;
  for (std::size_t i = 0; i < sizeof...(I); ++i) {
    off[i] = at;
    at += widths[i];
  }
  return off;
}

template <Op op, auto F, std::size_t... I>
Values invoke(const Call& call, std::index_sequence<I...> seq) {
  using S = Signature<decltype(F)>;
  constexpr auto off = offsets<typename S::args>(seq);
  Values out;
  if constexpr (harness::spec(op).takes_order) {
    Arg<typename S::result>::write(
        out, F(Arg<std::tuple_element_t<I, typename S::args>>::read(call.in, off[I])..., call.order));
  } else {
    Arg<typename S::result>::write(out, F(Arg<std::tuple_element_t<I, typename S::args>>::read(call.in, off[I])...));
  }
  return out;
}

template <Op op, auto F>
Values adapt(const Call& call) {
  return invoke<op, F>(call, std::make_index_sequence<static_cast<std::size_t>(harness::spec(op).nargs)>{});
}

}  // namespace detail

// One row of an adapter's table. `calls` names what the library call is;
// `orders` restricts Euler ops (Entry::orders); `notes` says anything a reader
// of the report must know (e.g. "no shorter-arc selection").
struct EntryOptions {
  std::string_view variant{};
  std::uint32_t orders = Entry::all_orders;
  std::string_view notes{};
};

template <Op op, auto F>
Entry entry(std::string_view calls, EntryOptions opt = {}) {
  static_assert(detail::matches<op, decltype(F)>(),
                "adapter function signature does not match the op table row (harness/ops.hpp)");
  return Entry{op, opt.variant, calls, &detail::adapt<op, F>, opt.orders, opt.notes};
}

// ---- Euler helpers ----------------------------------------------------------

// The bit of Entry::orders for one order, e.g. order_bit("xyz").
constexpr std::uint32_t order_bit(std::string_view name) {
  for (int i = 0; i < euler_order_count; ++i) {
    const auto n = name_chars(euler_order(i));
    if (std::string_view(n.data(), 3) == name) return 1u << i;
  }
  return 0;
}

// Extrinsic "abc"(t0, t1, t2) is R = Rc(t2) Rb(t1) Ra(t0), which is intrinsic
// "CBA"(t2, t1, t0). Libraries that only know intrinsic sequences are called
// with intrinsic_axes(o) and reversed(o, angles) in both directions.
constexpr std::array<int, 3> intrinsic_axes(EulerOrder o) {
  std::array<int, 3> a{int(o.a0), int(o.a1), int(o.a2)};
  if (o.frame == Frame::extrinsic) std::swap(a[0], a[2]);
  return a;
}

template <class T>
constexpr Vec3<T> reversed(EulerOrder o, Vec3<T> angles) {
  if (o.frame == Frame::extrinsic) std::swap(angles.x, angles.z);
  return angles;
}

// Index 0..11 of an axis sequence in qc::euler_sequences (XYZ XZY YXZ YZX ZXY
// ZYX XYX XZX YXY YZY ZXZ ZYZ), for libraries with one function per sequence.
constexpr int sequence_index(std::array<int, 3> axes) {
  for (std::size_t i = 0; i < euler_sequences.size(); ++i) {
    const auto& s = euler_sequences[i];
    if (int(s[0]) == axes[0] && int(s[1]) == axes[1] && int(s[2]) == axes[2]) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace qc::subjects
