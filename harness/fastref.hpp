// The fast exact reference path: mul, conjugate, inverse, norm, normalize,
// dot, rotate, to_matrix, to_matrix4, forward/up/right and nlerp evaluated in
// plain double with error-free transformations (Dekker/Veltkamp TwoProduct,
// Knuth TwoSum, a triple-length running sum, double-double division and
// square root), each result component carrying an a-priori/a-posteriori
// error bound. A result is returned only when it is certified to be what the
// MPFR reference (harness/reference.cpp, 128 bits) returns for the same call:
//   * status ok (every other status -- nan, undefined, ambiguous -- and every
//     case the fast path cannot decide return nullopt, and the caller falls
//     back to MPFR);
//   * hi[i] equal to the MPFR reference's hi[i] bit for bit (the interval
//     value +- (fast bound + MPFR's own 128-bit error) contains no rounding
//     boundary of double), lo[i] within that bound, and lo[i] == 0 exactly
//     when MPFR's is (exact sums reproduce MPFR's 128-bit rounding; results
//     that may be exactly a double are proved so, or declined);
//   * |hi + lo - exact| <= 2^-100 times the norm of the result group (the
//     quaternion, the vector, the matrix column, the scalar itself); exact
//     zeros are exact.
// It declines (nullopt): non-finite inputs, any nonzero |input| outside
// [2^-200, 2^200] (the Dekker split and the error terms stay far from
// overflow and underflow there), the zero quaternion, a shorter-arc sign of
// nlerp that is not certain, |t| outside {0} u [2^-70, 2^60], a component
// whose rounding to double is too close to call or that may be exactly a
// double without proof, and every other op.
// Validated against MPFR by tests/harness/test_fastref.cpp.
#pragma once

#include <array>
#include <optional>
#include <span>

#include "harness/reference.hpp"

namespace qc::harness {

// Whether the fast path implements op at all (it may still decline a call).
bool fast_reference_handles(Op op);

// Which TwoProduct the fast path uses: automatic = the hardware fma when the
// CPU has it (and QC_FASTREF_NO_FMA is unset), else Dekker/Veltkamp; dekker
// forces the split. Both give bit-identical results.
enum class FastKernel : unsigned char { automatic, dekker };
bool fast_reference_fma();  // whether automatic uses the hardware fma

// The certified fast result (path == RefPath::fast), or nullopt.
std::optional<RefResult> fast_reference(const Call& call, FastKernel k = FastKernel::automatic);
// The same into `out` (no copy); false = declined (out is then unspecified).
bool fast_reference(const Call& call, RefResult& out, FastKernel k = FastKernel::automatic);

// Test hook for the four-lane accumulator (fastref.cpp's Acc4): row j of
// `rows` is added to lanes 0-3 as Acc4::prod(a, b) (prod: rows[j] = a0..a3,
// b0..b3) or Acc4::add(h, l) (rows[j] = h0..h3, l0..l3); returns each lane's
// value and error bound, so the two kernels can be compared bit for bit,
// error bounds included (tests/harness/test_fastref.cpp).
struct AccLane {
  double h = 0, l = 0, err = 0;
};
std::array<AccLane, 4> acc4_probe(std::span<const std::array<double, 8>> rows, bool prod, FastKernel k);

}  // namespace qc::harness
