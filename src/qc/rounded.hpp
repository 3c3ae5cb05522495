// Certified rounding of a group of components from approximations with
// rigorous error bounds: Ziv's test, and the normwise acceptance of
// components far below the group's largest (round_normwise). The exact slow
// path that decides what these leave open is qc/exact.hpp; this header has
// no dependency on it, so the SIMD kernels (qc/simd*.hpp) use it too.
// Internal to the op headers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

namespace qc::detail {

// Ziv's test: with |r - X| <= err (err including the rounding of r -+ err in
// W, i.e. err >= 2 ulp_W(r) suffices), X rounds to one of the T values in
// [T(r - err), T(r + err)] (rounding is monotone). One value: done.
template <class T, class W>
inline bool ziv_bounds(W r, W err, T& lo, T& hi) {
  lo = T(r - err);
  hi = T(r + err);
  return lo == hi && std::signbit(lo) == std::signbit(hi);
}

// The largest power of two <= x, for normal positive x (clears the
// significand bits; no libm call).
template <class T>
inline T pow2_floor(T x) {
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  U b;
  std::memcpy(&b, &x, sizeof b);
  b &= ~U(0) << (std::numeric_limits<T>::digits - 1);
  std::memcpy(&x, &b, sizeof b);
  return x;
}

// std::nextafter(x, T(0)) for x >= 0 or NaN without the libm call (~5 % of
// a structured rotate<float>): the value one below in its bits (+Inf ->
// max); +-0 and NaN give 0.
template <class T>
inline T next_below(T x) {
  if (!(x > T(0))) return T(0);
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  U b;
  std::memcpy(&b, &x, sizeof b);
  --b;
  std::memcpy(&x, &b, sizeof b);
  return x;
}

// A group of K components (a quaternion, a vector, a matrix column: the unit
// of the normwise metric) rounded from approximations r[i] with rigorous
// bounds |r[i] - X[i]| <= err[i]. v[i] is final unless bit i of `open` is set;
// then the exact X[i] rounds to one of v[i] .. hi[i] and round_by_sign decides.
template <class T, std::size_t K>
struct Rounded {
  std::array<T, K> v{}, hi{};
  unsigned open = 0;
};

// Accepts a component when Ziv's test decides it (then it is correctly
// rounded), or when it lies below half the group's scale with a small enough
// error bound (normwise rounding): with big a lower bound of max |X_j| (so of
// ||X||) and half = 2^(floor(log2 big) - 1), a component with |r| + err < half
// sits where T's spacing is at most ulp_T(half)/2, so T(r) is within
// ulp_T(half)/4 + err <= ulp_T(half)/2 <= ulp_T(||X||)/4 of X: half an ulp
// normwise with a factor 2 to spare (also against a norm estimate one binade
// low). Without it, components much smaller than the result's norm (where
// the wide evaluation's absolute error is large in their own ulps) would all
// take the slow path for qc<double>, whose wide type has only 11 extra bits.
// The second step alone, on the components of g that a Ziv test (this one's
// or a kernel's) left open.
template <class T, class W, std::size_t K>
inline void accept_normwise(const std::array<W, K>& r, const std::array<W, K>& err, Rounded<T, K>& g) {
  W big = W(0);
  for (std::size_t i = 0; i < K; ++i) big = std::max(big, std::abs(r[i]) - err[i]);
  // In T (rounding down to T keeps a lower bound; below T's normal range the
  // group's ulp is the subnormal spacing and the test below is never needed).
  // half >= 2 min_T keeps both steps of the argument in the normal range
  // (below min_T the spacing is denorm_min, not ulp(half)/2).
  const T bt = next_below(T(big));
  if (!(bt >= T(4) * std::numeric_limits<T>::min()) || std::isinf(bt)) return;
  const W half = W(pow2_floor(bt)) / W(2);
  const W quarter_ulp = half * W(std::numeric_limits<T>::epsilon()) / W(4);
  for (std::size_t i = 0; i < K; ++i)
    if ((g.open >> i & 1u) && std::abs(r[i]) + err[i] < half && err[i] <= quarter_ulp) {
      g.v[i] = g.hi[i] = T(r[i]);
      g.open &= ~(1u << i);
    }
}
template <class T, class W, std::size_t K>
[[gnu::noinline]] inline Rounded<T, K> round_normwise(const std::array<W, K>& r, const std::array<W, K>& err) {
  Rounded<T, K> g;
  for (std::size_t i = 0; i < K; ++i)
    if (!ziv_bounds(r[i], err[i], g.v[i], g.hi[i])) g.open |= 1u << i;
  if (g.open != 0) accept_normwise(r, err, g);
  return g;
}

}  // namespace qc::detail
