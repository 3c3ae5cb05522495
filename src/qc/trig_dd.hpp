// sin, cos and atan2 of long double arguments in double-double (AVX2+FMA,
// four lanes): the sines, cosines and angles of the double ops
// (from_axis_angle, from_euler, euler_to_matrix, slerp; to_euler,
// to_axis_angle, slerp), whose working type is x87 long double.
//
// Why: glibc's ldbl-96 sinl and cosl cost 80-100 ns a call on the AMD EPYC
// bench machine -- every |x| > pi/4 goes through the generic Payne-Hanek
// reduction (__kernel_rem_pio2, 20-31 % of from_euler<double> under perf) --
// and were most of the time of those ops (from_euler<double>: 932 ns, six
// calls). This kernel takes about one call's time for four arguments.
//
// What it gives: sin x and cos x as hi + lo with a relative error below
// 2^-74 (proof below), so after the conversion to long double (one rounding)
// the result is within 0.5 + 2^-10 ulps of long double, inside the 1 ulp
// glibc documents for sinl and cosl and what the ops' error analyses assume.
// It declines (qc/trig.hpp then calls libm) NaN, Inf, |x| > 2^20 and
// 0 < |x| < 2^-250 (sincos_min, sincos_max below), and x within 2^-60 of a
// nonzero multiple of pi/2.
//
// Algorithm (the table method of Tang 1990 and CRlibm's sin/cos, with a
// 128-entry table): x = N pi/64 + r, |r| <= pi/128; sin x = S cos r + C sin r
// and cos x = C cos r - S sin r with S, C = sin, cos (k pi/64), k = N mod 128,
// from the table in double-double; sin r and cos r by their Taylor series,
// the leading terms in double-double. Low parts are carried as corrections,
// not renormalised after each step (|lo| up to 2^-26 |hi|; the bounds below
// carry them): each TwoSum left out is ~15 cycles of a dependent chain that
// is the kernel's whole cost.
//
// Error analysis. u = 2^-53; a product's error is exact by FMA, TwoSum and
// FastTwoSum (|a| >= |b|) are exact; every other operation rounds once
// (relative u). rho = 0.02455 bounds |r|; |S|, |C| <= 1.
// 1. N = round(xh 64/pi): the FMA adds the rounding constant to the exact
//    product, and |xh| <= 2^20 makes xh (64/pi - inv_step) and xl 64/pi below
//    2^-28.6 each, so |r| <= (1/2 + 2^-27.6) pi/64 < rho. r0 = xh - N P1 in
//    one FMA is exact: N P1 is a multiple of ulp(P1) = 2^-57, and N != 0 only
//    for |xh| >= 2^-6, a multiple of 2^-58; |r0| < 2^-5.3 fits in 53 bits.
// 2. x - N pi/64 = r0 - (ph + pl) + xl - N P3 - N d, with N P2 = ph + pl
//    exactly and d = pi/64 - P1 - P2 - P3 (|N d| < 2^-144). TwoSums give
//    r0 - ph = a + ae, a + xl = rh + be; rl = ((ae + be) - pl) - N P3 in
//    three roundings of values below u (2 |r| + |xl|) + 2^-86.5 (|pl| <=
//    2^-87.5, |N P3| <= 2^-89.6, |xl| <= u |xh| <= 2^-33): the computed
//    r^ = rh + rl is within E_r = 2^-103 |r| + 2^-135 of r. (For N = 0 it is
//    x itself.) Steps 3-6 bound the error against sin r^, cos r^; E_r is added
//    at the end (the derivatives are at most 1).
// 3. zh + zl = r^2 (rh^2 exactly as zh plus an FMA error, 2 rh rl added in
//    one rounding, rl^2 dropped) to 2^-103 relative where |rl| <= 2^-52 |rh|;
//    near a multiple of pi/2, rl can reach 2^-85.5 with |rh| >= 2^-60, and
//    the bound is 2^-170 absolute, which steps 4-6 carry as such. z2 =
//    zh (zh + 2 zl) = z^2 to 2.01u.
// 4. sin r = r (1 + U), U = z S1 + T, T = z^2 (S2 + z (S3 + z S4)), the
//    Taylor coefficients (S4's successor term is below rho^10 / 11! <
//    2^-78.7). T <= rho^4 / 120 < 2^-28.3, in double to 4.53u (z2 2.01u, the
//    coefficient S2 u/2, Horner's last FMA u -- the earlier ones are scaled by
//    z S3 / S2 < 2^-16 --, the product u): 2^-79.1. z S1 in double-double
//    (the cross terms rounded on values below 2^-66) and T added: the sum's
//    rounding u |T| < 2^-81.3, so U's error is below 2^-77.7. v = r^ U in the
//    same way (rl ul dropped: below 2^-80.3 |r| + 2^-150 since |ul| <=
//    z^2 / 119 + 2^-52 |U|; rh ul rounded: 2^-81.3 |r|); r^ +
//    v by FastTwoSum (|v| < 2^-13 |r|) and the corrections in two roundings
//    (2^-81.2 |r| + 2^-139): sin r^ within e_s = 2^-77 |r| + 2^-138.
// 5. cos r = 1 - z/2 + T', T' = z^2 (C2 + z (C3 + z (C4 + z C5))) (the next
//    term below rho^12 / 12! < 2^-93). T' < rho^4 / 24 < 2^-25.98 in double
//    to 4.53u as T: 2^-76.8; 1 - zh/2 by FastTwoSum, its error, -zl/2 and T'
//    summed in two roundings (2^-79): cos r^ within e_c = 2^-76.5.
// 6. sin x = S c + C s (cos x = C c - S s the same with S -> -S, C -> S):
//    the high products exact, one TwoSum, the cross terms and the errors
//    summed in double: the roundings and the dropped Sl crl come to
//    4 u 2^-25.98 |S| = 2^-77 |S|, the rounding of C srl + Cl srh to u |srl| <
//    2^-86.6 (|srl| < 2^-28.2 rho), the rest (scaled by u^2) below 2^-105;
//    the table's own 2^-106, and e_c |S| + e_s |C| + E_r: in all
//    2^-75.7 |S| + 2^-77 |r| + 2^-86.5.
//    k = 0, 64: S = 0 and C = +-1 make every step exact, sin x = +-sin r^:
//    2^-77 + E_r / |r| relative, below 2^-74.6 for |r| >= 2^-60 (the kernel
//    declines smaller r there unless N = 0, where E_r = 0). Other k: |S| >=
//    sin(pi/64) and |sin x| >= |S| cos rho - sin rho >= 0.49 |S|, so the
//    relative error is below 2^-75.7 / 0.49 + (2^-77 rho + 2^-86.5) /
//    (0.49 sin(pi/64)) < 2^-74.39. cos x likewise (k = 32, 96: C = 0).
//    (An independent review re-derived every constant and bound above with
//    MPFR and ran 80M adversarial arguments: worst 2^-75.51, at x next to
//    m pi +- pi/128, where |sin x| ~ |S|/2; the test covers those.)
//
// atan2 (atan2_dd4): atan2(y, x) as hi + lo with a relative error below 2^-78
// (within 0.5 + 2^-14 long double ulps after the conversion); glibc's atan2l
// costs 70-95 ns a call, and to_euler<double> makes three. It declines NaN,
// the larger of |x|, |y| outside [2^-125, 2^125] and the smaller nonzero
// below 2^-125 (atan2_min, atan2_max; the ops pass unit-scale values and
// norms).
// Algorithm: a = min(|x|, |y|), b = max (by the high halves); c = k/64 nearest
// a/b (from the high halves); atan(a/b) = atan c + atan delta with delta =
// (a - c b) / (b + c a), |delta| <= 2^-7 + 2^-51; atan c from a 65-entry
// double-double table, atan delta by its Taylor series; then the octant,
// K +- angle with K = 0, pi/2 or pi, and the sign of y.
// a1. c b = ph + pe exactly (c has 7 bits), a - ph by TwoSum, the low terms
//     al, c bl, pe (each below u b) in two roundings: num within 2^-103 b of
//     a - c b, exact for k = 0 (c = 0). den = b + c a, in [b, 2.01 b], within
//     2^-103 b the same way.
// a2. delta = th + tl: th = nh / dh, its remainder exact by FMA, tl =
//     (rem + nl - th dl) times 1/dh (a correction: its own roundings are u^2
//     |delta|): within 2^-102.5 of delta for k >= 1 (num's and den's errors
//     over den >= b), 2^-102 |delta| for k = 0.
// a3. atan delta = delta (1 + U), U = w A1 + w^2 (A2 + w A3 + w^2 (A4 + w A5)),
//     w = delta^2 < 2^-13.9, the next term w^6 / 13 < 2^-87; the tail (below
//     w^2 / 5 < 2^-30.1) in double to 5.5u (w2 = wh (wh + 2 wl) for w^2 2.01u
//     -- th + tl is not renormalised, |tl| reaches 3.5u |th| at k = 1, so
//     wh^2 alone would be 14u off --, Estrin's last FMA, a coefficient, the
//     product): 2^-80.6; w A1 in double-double and the sum's rounding
//     (2^-83.1): U within 2^-80.3. delta U and delta + delta U as in sin's
//     step 4: atan delta within 2^-79.5 |delta| + delta's error.
// a4. angle = T + atan delta, T = atan(k/64) to 2^-106 relative, FastTwoSum
//     (T >= atan(1/64) > |atan delta| for k >= 1; T = 0 for k = 0), the
//     corrections in two roundings (|gl| reaches 2^-30.3 |gh|, delta times
//     the tail: 2^-83.3 angle at k = 1). For k >= 1, angle >=
//     T - 2^-7 (1 + 2^-44) >= 0.49 T and |atan delta| <= 1.0002 angle: the
//     relative error is below 2^-79.3; for k = 0 angle = atan delta.
// a5. K +- angle: K = 0, or K >= pi/2 > angle (FastTwoSum), so |K +- angle| >=
//     angle and the relative error does not grow beyond K's 2^-107 and the
//     renormalisation's 2^-105: below 2^-79 in all (an independent review's
//     adversarial search, k = 1 with the low halves at +-u: 2^-79.1 before
//     the w2 fix of a3, 2^-80.6 after).
// tests/src/test_trig_dd.cpp measures both kernels against __float128 sinq,
// cosq and atan2q -- on the ops' arguments, random long doubles, arguments
// next to multiples of pi/64 and pi/2, next to m pi +- pi/128, ratios next
// to k/128 and the k = 1 family above (worst 2^-75.69 for sin and cos,
// 2^-80.68 for atan2) -- and checks the tables. Rounding to nearest is assumed throughout, as by the ops.
#pragma once

#include <array>
#include <bit>
#include <cstdint>

#include "qc/fma.hpp"

namespace qc::detail::trig_dd {

// pi/64 as P1 + P2 + P3 (each the double nearest what is left) and 64/pi
// (N by round_magic, qc/fma.hpp).
inline constexpr double P1 = 0x1.921fb54442d18p-5, P2 = 0x1.1a62633145c07p-59, P3 = -0x1.f1976b7ed8fbcp-115,
                        inv_step = 0x1.45f306dc9c883p+4;
// The ranges the kernels cover: sincos_dd4 |x| in [sincos_min, sincos_max]
// (and 0), atan2_dd4 both magnitudes in [atan2_min, atan2_max] (or one 0).
// The lower ends keep every intermediate normal: r^4 (sin and cos) and
// delta^4 (atan2, delta >= atan2_min / atan2_max) above 2^-1000, so no lane
// the kernels decide raises FE_UNDERFLOW where libm would not.
inline constexpr double sincos_min = 0x1p-250, sincos_max = 0x1p20, atan2_min = 0x1p-125, atan2_max = 0x1p125;
// -1/6 in double-double; the Taylor tails in double.
inline constexpr double S1h = -0x1.5555555555555p-3, S1l = -0x1.5555555555555p-57;
inline constexpr double S2 = 0x1.1111111111111p-7, S3 = -0x1.a01a01a01a01ap-13, S4 = 0x1.71de3a556c734p-19;
inline constexpr double C2 = 0x1.5555555555555p-5, C3 = -0x1.6c16c16c16c17p-10, C4 = 0x1.a01a01a01a01ap-16,
                        C5 = -0x1.27e4fb7789f5cp-22;

// sin(k pi/64) for k = 0..32, each the double-double nearest it (hi, lo),
// printed by scripts/trig_dd_table.py (mpmath at 400 bits).
inline constexpr double quadrant[33][2] = {
    {0x0.0p+0, 0x0.0p+0},
    {0x1.91f65f10dd814p-5, -0x1.912bd0d569a90p-61},
    {0x1.917a6bc29b42cp-4, -0x1.e2718d26ed688p-60},
    {0x1.2c8106e8e613ap-3, 0x1.13000a89a11e0p-58},
    {0x1.8f8b83c69a60bp-3, -0x1.26d19b9ff8d82p-57},
    {0x1.f19f97b215f1bp-3, -0x1.42deef11da2c4p-57},
    {0x1.294062ed59f06p-2, -0x1.5d28da2c4612dp-56},
    {0x1.58f9a75ab1fddp-2, -0x1.efdc0d58cf620p-62},
    {0x1.87de2a6aea963p-2, -0x1.72cedd3d5a610p-57},
    {0x1.b5d1009e15cc0p-2, 0x1.5b362cb974183p-57},
    {0x1.e2b5d3806f63bp-2, 0x1.e0d891d3c6841p-58},
    {0x1.073879922ffeep-1, -0x1.a5a014347406cp-55},
    {0x1.1c73b39ae68c8p-1, 0x1.b25dd267f6600p-55},
    {0x1.30ff7fce17035p-1, -0x1.efcc626f74a6fp-57},
    {0x1.44cf325091dd6p-1, 0x1.8076a2cfdc6b3p-57},
    {0x1.57d69348ceca0p-1, -0x1.75720992bfbb2p-55},
    {0x1.6a09e667f3bcdp-1, -0x1.bdd3413b26456p-55},
    {0x1.7b5df226aafafp-1, -0x1.0f537acdf0ad7p-56},
    {0x1.8bc806b151741p-1, -0x1.2c5e12ed1336dp-55},
    {0x1.9b3e047f38741p-1, -0x1.30ee286712474p-55},
    {0x1.a9b66290ea1a3p-1, 0x1.9f630e8b6dac8p-60},
    {0x1.b728345196e3ep-1, -0x1.bc69f324e6d61p-55},
    {0x1.c38b2f180bdb1p-1, -0x1.6e0b1757c8d07p-56},
    {0x1.ced7af43cc773p-1, -0x1.e7b6bb5ab58aep-58},
    {0x1.d906bcf328d46p-1, 0x1.457e610231ac2p-56},
    {0x1.e212104f686e5p-1, -0x1.014c76c126527p-55},
    {0x1.e9f4156c62ddap-1, 0x1.760b1e2e3f81ep-55},
    {0x1.f0a7efb9230d7p-1, 0x1.52c7adc6b4989p-56},
    {0x1.f6297cff75cb0p-1, 0x1.562172a361fd3p-56},
    {0x1.fa7557f08a517p-1, -0x1.7a0a8ca13571fp-55},
    {0x1.fd88da3d12526p-1, -0x1.87df6378811c7p-55},
    {0x1.ff621e3796d7ep-1, -0x1.c57bc2e24aa15p-57},
    {0x1.0000000000000p+0, 0x0.0p+0},
};

// sin(k pi/64) for k = 0..127 from the quarter turn above (sin(pi - a) =
// sin a, sin(pi + a) = -sin a): hi[k], lo[k]; cos(k pi/64) is entry k + 32.
struct Table {
  std::array<double, 128> hi, lo;
};
inline constexpr Table table = [] {
  Table t{};
  for (int k = 0; k < 128; ++k) {
    const int m = k & 63, q = m <= 32 ? m : 64 - m;
    const double sign = k < 64 ? 1.0 : -1.0;
    t.hi[k] = sign * quadrant[q][0];
    t.lo[k] = sign * quadrant[q][1];
  }
  return t;
}();

// atan2: -1/3 in double-double, the rest of atan's Taylor series in double,
// atan(k/64) for k = 0..64 (the double-double nearest each, printed by
// scripts/trig_dd_table.py), pi/2 and pi in double-double.
inline constexpr double A1h = -0x1.5555555555555p-2, A1l = -0x1.5555555555555p-56;
inline constexpr double A2 = 0x1.999999999999ap-3, A3 = -0x1.2492492492492p-3, A4 = 0x1.c71c71c71c71cp-4,
                        A5 = -0x1.745d1745d1746p-4;
inline constexpr double atan_table[65][2] = {
    {0x0.0p+0, 0x0.0p+0},
    {0x1.fff555bbb729bp-7, -0x1.220c39d4dff50p-61},
    {0x1.ffd55bba97625p-6, -0x1.5ec431444912cp-60},
    {0x1.7fb818430da2ap-5, -0x1.86ef8f794f105p-63},
    {0x1.ff55bb72cfdeap-5, -0x1.c934d86d23f1dp-60},
    {0x1.3f59f0e7c559dp-4, 0x1.ac4ce285df847p-58},
    {0x1.7ee182602f10fp-4, -0x1.cfb654c0c3d98p-58},
    {0x1.be39ebe6f07c3p-4, 0x1.f7b8f29a05987p-58},
    {0x1.fd5ba9aac2f6ep-4, -0x1.cd37686760c17p-59},
    {0x1.1e1fafb043727p-3, -0x1.b485914dacf8cp-59},
    {0x1.3d6eee8c6626cp-3, 0x1.61a3b0ce9281bp-57},
    {0x1.5c9811e3ec26ap-3, -0x1.054ab2c010f3dp-58},
    {0x1.7b97b4bce5b02p-3, 0x1.347b0b4f881cap-58},
    {0x1.9a6a8e96c8626p-3, 0x1.cf601e7b4348ep-59},
    {0x1.b90d7529260a2p-3, 0x1.17b10d2e0e5abp-61},
    {0x1.d77d5df205736p-3, 0x1.c648d1534597ep-57},
    {0x1.f5b75f92c80ddp-3, 0x1.8ab6e3cf7afbdp-57},
    {0x1.09dc597d86362p-2, 0x1.62e47390cb865p-56},
    {0x1.18bf5a30bf178p-2, 0x1.30ca4748b1bf9p-57},
    {0x1.278372057ef46p-2, -0x1.077cdd36dfc81p-56},
    {0x1.362773707ebccp-2, -0x1.963a544b672d8p-57},
    {0x1.44aa436c2af0ap-2, -0x1.5d5e43c55b3bap-56},
    {0x1.530ad9951cd4ap-2, -0x1.2566480884082p-57},
    {0x1.614840309cfe2p-2, -0x1.a725715711f00p-56},
    {0x1.6f61941e4def1p-2, -0x1.c63aae6f6e918p-56},
    {0x1.7d5604b63b3f7p-2, 0x1.69c885c2b249ap-56},
    {0x1.8b24d394a1b25p-2, 0x1.b6d0ba3748fa8p-56},
    {0x1.98cd5454d6b18p-2, 0x1.9e6c988fd0a77p-56},
    {0x1.a64eec3cc23fdp-2, -0x1.24dec1b50b7ffp-56},
    {0x1.b3a911da65c6cp-2, 0x1.ae187b1ca5040p-56},
    {0x1.c0db4c94ec9f0p-2, -0x1.cc1ce70934c34p-56},
    {0x1.cde53432c1351p-2, -0x1.a2cfa4418f1adp-56},
    {0x1.dac670561bb4fp-2, 0x1.a2b7f222f65e2p-56},
    {0x1.e77eb7f175a34p-2, 0x1.0e53dc1bf3435p-56},
    {0x1.f40dd0b541418p-2, -0x1.a3992dc382a23p-57},
    {0x1.0039c73c1a40cp-1, -0x1.b32c949c9d593p-55},
    {0x1.0657e94db30d0p-1, -0x1.d5b495f6349e6p-56},
    {0x1.0c6145b5b43dap-1, 0x1.974fa13b5404fp-58},
    {0x1.1255d9bfbd2a9p-1, -0x1.2bdaee1c0ee35p-58},
    {0x1.1835a88be7c13p-1, 0x1.c621cec00c301p-55},
    {0x1.1e00babdefeb4p-1, -0x1.928df287a668fp-58},
    {0x1.23b71e2cc9e6ap-1, 0x1.c421c9f38224ep-57},
    {0x1.2958e59308e31p-1, -0x1.09e73b0c6c087p-56},
    {0x1.2ee628406cbcap-1, 0x1.c5d5e9ff0cf8dp-55},
    {0x1.345f01cce37bbp-1, 0x1.1021137c71102p-55},
    {0x1.39c391cd4171ap-1, -0x1.2304331d8bf46p-55},
    {0x1.3f13fb89e96f4p-1, 0x1.ecf8b492644f0p-56},
    {0x1.445065b795b56p-1, -0x1.f76d0163f79c8p-56},
    {0x1.4978fa3269ee1p-1, 0x1.2419a87f2a458p-56},
    {0x1.4e8de5bb6ec04p-1, 0x1.4a33dbeb3796cp-55},
    {0x1.538f57b89061fp-1, -0x1.1bb74abda520cp-55},
    {0x1.587d81f732fbbp-1, -0x1.5e5c9d8c5a950p-56},
    {0x1.5d58987169b18p-1, 0x1.0028e4bc5e7cap-57},
    {0x1.6220d115d7b8ep-1, -0x1.2b785350ee8c1p-57},
    {0x1.66d663923e087p-1, -0x1.6ea6febe8bbbap-56},
    {0x1.6b798920b3d99p-1, -0x1.a80386188c50ep-55},
    {0x1.700a7c5784634p-1, -0x1.8c34d25aadef6p-56},
    {0x1.748978fba8e0fp-1, 0x1.7b2a6165884a1p-59},
    {0x1.78f6bbd5d315ep-1, 0x1.406a089803740p-55},
    {0x1.7d528289fa093p-1, 0x1.560821e2f3aa9p-55},
    {0x1.819d0b7158a4dp-1, -0x1.bf76229d3b917p-56},
    {0x1.85d69576cc2c5p-1, 0x1.6b66e7fc8b8c3p-57},
    {0x1.89ff5ff57f1f8p-1, -0x1.55b9a5e177a1bp-55},
    {0x1.8e17aa99cc05ep-1, -0x1.ec182ab042f61p-56},
    {0x1.921fb54442d18p-1, 0x1.1a62633145c07p-55},
};
inline constexpr double pio2_h = 0x1.921fb54442d18p+0, pio2_l = 0x1.1a62633145c07p-54, pi_h = 0x1.921fb54442d18p+1,
                        pi_l = 0x1.1a62633145c07p-53;

#if defined(__GNUC__) && defined(__x86_64__)
// The lanes where lo <= |v| <= hi, from the bit patterns of |v| (as integers
// they order like the magnitudes, NaN above Inf): Clang compiles the quiet
// compares _CMP_LE_OQ and _CMP_GE_OQ as signalling ones, which raise
// FE_INVALID on a NaN.
__attribute__((target("avx2,fma"), always_inline)) inline __m256d magnitude_in(__m256d v, double lo, double hi) {
  const __m256i m = _mm256_castpd_si256(_mm256_andnot_pd(_mm256_set1_pd(-0.0), v));
  const __m256i below = _mm256_cmpgt_epi64(_mm256_set1_epi64x(std::bit_cast<long long>(lo)), m);
  const __m256i above = _mm256_cmpgt_epi64(m, _mm256_set1_epi64x(std::bit_cast<long long>(hi)));
  return _mm256_castsi256_pd(_mm256_xor_si256(_mm256_or_si256(below, above), _mm256_set1_epi64x(-1)));
}

// a + b = s + e exactly when |a| >= |b| (or a = 0): FastTwoSum (Dekker),
// half of TwoSum's latency.
__attribute__((target("avx2,fma"), always_inline)) inline void fast_two_sum4(__m256d a, __m256d b, __m256d& s,
                                                                             __m256d& e) {
  s = _mm256_add_pd(a, b);
  e = _mm256_sub_pd(b, _mm256_sub_pd(s, a));
}

// a b + g d = h + l for double-doubles a, b, g, d (low parts as corrections):
// the products of the high parts exact, the cross terms in double, one TwoSum
// and one renormalisation (step 6).
__attribute__((target("avx2,fma"), always_inline)) inline void sum_products_dd4(__m256d ah, __m256d al, __m256d bh,
                                                                                __m256d bl, __m256d gh, __m256d gl,
                                                                                __m256d dh, __m256d dl, __m256d& h,
                                                                                __m256d& l) {
  const __m256d p = _mm256_mul_pd(ah, bh), pe = _mm256_fmsub_pd(ah, bh, p);
  const __m256d q = _mm256_mul_pd(gh, dh), qe = _mm256_fmsub_pd(gh, dh, q);
  __m256d t, te;
  two_sum4(p, q, t, te);
  const __m256d cross =
      _mm256_add_pd(_mm256_fmadd_pd(ah, bl, _mm256_mul_pd(al, bh)), _mm256_fmadd_pd(gh, dl, _mm256_mul_pd(gl, dh)));
  fast_two_sum4(t, _mm256_add_pd(_mm256_add_pd(te, _mm256_add_pd(pe, qe)), cross), h, l);
}

// sin x = sh + sl, cos x = ch + cl lane by lane, for x = xh + xl (xl the
// low half of a long double: |xl| <= 2^-53 |xh|); returns the lanes it covers
// (bit i: lane i). The others are computed with x = 0 (no FE_INVALID from
// Inf arithmetic) and must be replaced by the caller. Inlined into its
// caller: called out of line, it returned with the upper halves of the
// vector registers dirty (GCC saw only AVX callers and left out vzeroupper)
// and the next SSE code stalled (sincos_x 190 instead of 55 ns).
__attribute__((target("avx2,fma"), always_inline)) inline int sincos_dd4(__m256d xh, __m256d xl, __m256d& sh, __m256d& sl,
                                                          __m256d& ch, __m256d& cl) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d in_range =
      _mm256_or_pd(magnitude_in(xh, sincos_min, sincos_max), cmp_pd<_CMP_EQ_OQ>(xh, zero));
  const __m256d x = _mm256_and_pd(in_range, xh), x_lo = _mm256_and_pd(in_range, xl);
  const __m256d magic = _mm256_set1_pd(round_magic);
  const __m256d fn = _mm256_sub_pd(_mm256_fmadd_pd(x, _mm256_set1_pd(inv_step), magic), magic);
  // Steps 1-2: r = x - N pi/64 = rh + rl.
  const __m256d r0 = _mm256_fnmadd_pd(fn, _mm256_set1_pd(P1), x);
  const __m256d ph = _mm256_mul_pd(fn, _mm256_set1_pd(P2)), pl = _mm256_fmsub_pd(fn, _mm256_set1_pd(P2), ph);
  __m256d a, ae, rh, be;
  two_sum4(r0, _mm256_sub_pd(zero, ph), a, ae);
  two_sum4(a, x_lo, rh, be);
  const __m256d rl = _mm256_fnmadd_pd(fn, _mm256_set1_pd(P3), _mm256_sub_pd(_mm256_add_pd(ae, be), pl));
  // Step 3: z = r^2 = zh + zl; z2 = z^2 (zh (zh + 2 zl): the tails' bound).
  const __m256d zh = _mm256_mul_pd(rh, rh);
  const __m256d zl = _mm256_fmadd_pd(_mm256_add_pd(rh, rh), rl, _mm256_fmsub_pd(rh, rh, zh));
  const __m256d z2 = _mm256_mul_pd(zh, _mm256_fmadd_pd(_mm256_set1_pd(2.0), zl, zh));
  // Step 4: u = z S1 + tail = uh + ul, v = r u = vh + vl, sin r = r + v.
  const __m256d s_tail = _mm256_mul_pd(
      z2, _mm256_fmadd_pd(zh, _mm256_fmadd_pd(zh, _mm256_set1_pd(S4), _mm256_set1_pd(S3)), _mm256_set1_pd(S2)));
  const __m256d s1h = _mm256_set1_pd(S1h);
  const __m256d uh = _mm256_mul_pd(zh, s1h);
  const __m256d ul = _mm256_add_pd(
      _mm256_fmadd_pd(zh, _mm256_set1_pd(S1l), _mm256_fmadd_pd(zl, s1h, _mm256_fmsub_pd(zh, s1h, uh))), s_tail);
  const __m256d vh = _mm256_mul_pd(rh, uh);
  const __m256d vl = _mm256_fmadd_pd(rh, ul, _mm256_fmadd_pd(rl, uh, _mm256_fmsub_pd(rh, uh, vh)));
  __m256d srh, se;
  fast_two_sum4(rh, vh, srh, se);  // |v| < 2^-13 |r|
  const __m256d srl = _mm256_add_pd(_mm256_add_pd(se, rl), vl);
  // Step 5: cos r = (1 - z/2) + (-zl/2 + z^2 C(z)).
  const __m256d c_tail = _mm256_mul_pd(
      z2, _mm256_fmadd_pd(
              zh,
              _mm256_fmadd_pd(zh, _mm256_fmadd_pd(zh, _mm256_set1_pd(C5), _mm256_set1_pd(C4)), _mm256_set1_pd(C3)),
              _mm256_set1_pd(C2)));
  const __m256d half = _mm256_set1_pd(0.5);
  __m256d crh, ce;
  fast_two_sum4(one, _mm256_mul_pd(zh, _mm256_set1_pd(-0.5)), crh, ce);
  const __m256d crl = _mm256_add_pd(_mm256_fnmadd_pd(zl, half, ce), c_tail);
  // Step 6: rotate by k pi/64 (the table), k = N mod 128 (N's low bits in
  // the magic sum, two's complement): sin x = S c + C s, cos x = C c - S s.
  const __m256i n = _mm256_castpd_si256(_mm256_add_pd(fn, magic));
  const __m256i k = _mm256_and_si256(n, _mm256_set1_epi64x(127));
  const __m256i kc = _mm256_and_si256(_mm256_add_epi64(n, _mm256_set1_epi64x(32)), _mm256_set1_epi64x(127));
  const __m256d Sh = _mm256_i64gather_pd(table.hi.data(), k, 8), Sl = _mm256_i64gather_pd(table.lo.data(), k, 8);
  const __m256d Ch = _mm256_i64gather_pd(table.hi.data(), kc, 8), Cl = _mm256_i64gather_pd(table.lo.data(), kc, 8);
  sum_products_dd4(Sh, Sl, crh, crl, Ch, Cl, srh, srl, sh, sl);
  sum_products_dd4(Ch, Cl, crh, crl, _mm256_xor_pd(Sh, sign), _mm256_xor_pd(Sl, sign), srh, srl, ch, cl);
  // x = +-0: sin x = x (the sign kept, as libm), cos x = 1 (from the sums).
  const __m256d x_zero = cmp_pd<_CMP_EQ_OQ>(x, zero);
  sh = _mm256_blendv_pd(sh, x, x_zero);
  sl = _mm256_blendv_pd(sl, x, x_zero);
  // Declined: r within 2^-60 of a nonzero multiple of pi/2 (k = 0 mod 32).
  const __m256d on_axis = _mm256_andnot_pd(
      cmp_pd<_CMP_EQ_OQ>(fn, zero),
      _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(n, _mm256_set1_epi64x(31)), _mm256_setzero_si256())));
  const __m256d near_axis =
      _mm256_and_pd(on_axis, cmp_pd<_CMP_LT_OQ>(_mm256_andnot_pd(sign, rh), _mm256_set1_pd(0x1p-60)));
  return _mm256_movemask_pd(_mm256_andnot_pd(near_axis, in_range));
}

// atan2(y, x) = h + l lane by lane, for y = yh + yl and x = xh + xl (long
// doubles split as for sincos_dd4); returns the lanes it covers (bit i: lane
// i). The others are computed on (0, 1) (no FE_INVALID from Inf or NaN) and
// must be replaced by the caller. Analysis in the header comment (a1-a5).
__attribute__((target("avx2,fma"), always_inline)) inline int atan2_dd4(__m256d yh, __m256d yl, __m256d xh, __m256d xl,
                                                                       __m256d& h, __m256d& l) {
  const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  // |x| and |y| (both halves flipped with the high one's sign); a = min, b = max
  // by the high halves.
  const __m256d xs = _mm256_and_pd(xh, sign), ys = _mm256_and_pd(yh, sign);
  const __m256d axh = _mm256_xor_pd(xh, xs), axl = _mm256_xor_pd(xl, xs);
  const __m256d ayh = _mm256_xor_pd(yh, ys), ayl = _mm256_xor_pd(yl, ys);
  // (Magnitudes compared as integers, and x < 0 read off its sign bit: see
  // magnitude_in. x = -0 then counts as negative, which changes nothing: with
  // y != 0 both octants give pi/2, and y = x = 0 is declined.)
  const __m256d steep = _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_castpd_si256(ayh), _mm256_castpd_si256(axh)));
  const __m256d neg = xh;  // for blendv, which reads the sign bit
  const __m256d a_h = _mm256_blendv_pd(ayh, axh, steep), a_l = _mm256_blendv_pd(ayl, axl, steep);
  const __m256d b_h = _mm256_blendv_pd(axh, ayh, steep), b_l = _mm256_blendv_pd(axl, ayl, steep);
  const __m256d ok = _mm256_and_pd(magnitude_in(b_h, atan2_min, atan2_max),
                                   _mm256_or_pd(cmp_pd<_CMP_EQ_OQ>(a_h, zero),
                                                magnitude_in(a_h, atan2_min, __builtin_inf())));
  const __m256d ah = _mm256_and_pd(ok, a_h), al = _mm256_and_pd(ok, a_l);
  const __m256d bh = _mm256_blendv_pd(one, b_h, ok), bl = _mm256_and_pd(ok, b_l);
  // c = k/64 nearest a/b, from the high halves and one rounded division:
  // |a/b - c| <= 2^-7 + 2^-51.
  const __m256d kf = _mm256_round_pd(_mm256_div_pd(_mm256_mul_pd(ah, _mm256_set1_pd(64.0)), bh),
                                     _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m256d c = _mm256_mul_pd(kf, _mm256_set1_pd(0x1p-6));
  // num = a - c b, den = b + c a (high products exact).
  const __m256d ph = _mm256_mul_pd(c, bh), pe = _mm256_fmsub_pd(c, bh, ph);
  __m256d nh, ne, dh, de;
  two_sum4(ah, _mm256_sub_pd(zero, ph), nh, ne);
  const __m256d nl = _mm256_add_pd(ne, _mm256_sub_pd(_mm256_fnmadd_pd(c, bl, al), pe));
  const __m256d qh = _mm256_mul_pd(c, ah), qe = _mm256_fmsub_pd(c, ah, qh);
  two_sum4(bh, qh, dh, de);
  const __m256d dl = _mm256_add_pd(de, _mm256_add_pd(_mm256_fmadd_pd(c, al, bl), qe));
  // delta = num / den = th + tl (the remainder of th exact by FMA).
  // (tl, a correction, by the reciprocal computed alongside th: one division
  // fewer in the chain.)
  const __m256d th = _mm256_div_pd(nh, dh), inv_d = _mm256_div_pd(one, dh);
  const __m256d rem = _mm256_fnmadd_pd(th, dh, nh);
  const __m256d tl = _mm256_mul_pd(_mm256_fnmadd_pd(th, dl, _mm256_add_pd(rem, nl)), inv_d);
  // atan delta = delta + delta U, U = w A1 + w^2 (A2 + w A3 + w^2 (A4 + w A5)).
  const __m256d wh = _mm256_mul_pd(th, th);
  const __m256d wl = _mm256_fmadd_pd(_mm256_add_pd(th, th), tl, _mm256_fmsub_pd(th, th, wh));
  // w^2 as wh (wh + 2 wl): th + tl is not renormalised, and |tl| reaches
  // 3.5u |th| at k = 1, where wh^2 alone was 14u off (found by an
  // independent review: 2^-79.1 against the 2^-80.3 budgeted for U).
  const __m256d w2 = _mm256_mul_pd(wh, _mm256_fmadd_pd(_mm256_set1_pd(2.0), wl, wh));
  const __m256d tail = _mm256_mul_pd(
      w2, _mm256_fmadd_pd(w2, _mm256_fmadd_pd(wh, _mm256_set1_pd(A5), _mm256_set1_pd(A4)),
                          _mm256_fmadd_pd(wh, _mm256_set1_pd(A3), _mm256_set1_pd(A2))));
  const __m256d a1h = _mm256_set1_pd(A1h);
  const __m256d uh = _mm256_mul_pd(wh, a1h);
  const __m256d ul = _mm256_add_pd(
      _mm256_fmadd_pd(wh, _mm256_set1_pd(A1l), _mm256_fmadd_pd(wl, a1h, _mm256_fmsub_pd(wh, a1h, uh))), tail);
  const __m256d vh = _mm256_mul_pd(th, uh);
  const __m256d vl = _mm256_fmadd_pd(th, ul, _mm256_fmadd_pd(tl, uh, _mm256_fmsub_pd(th, uh, vh)));
  __m256d gh, ge;
  fast_two_sum4(th, vh, gh, ge);  // |v| < 2^-15 |delta|
  const __m256d gl = _mm256_add_pd(_mm256_add_pd(ge, tl), vl);
  // angle = atan(k/64) + atan delta (atan(k/64) > |atan delta| for k >= 1).
  const __m256i k = _mm256_castpd_si256(_mm256_add_pd(kf, _mm256_set1_pd(round_magic)));
  const __m256i idx = _mm256_and_si256(k, _mm256_set1_epi64x(127));
  const __m256d Th = _mm256_i64gather_pd(&atan_table[0][0], _mm256_slli_epi64(idx, 1), 8);
  const __m256d Tl = _mm256_i64gather_pd(&atan_table[0][1], _mm256_slli_epi64(idx, 1), 8);
  __m256d angh, ange;
  fast_two_sum4(Th, gh, angh, ange);
  const __m256d angl = _mm256_add_pd(_mm256_add_pd(ange, Tl), gl);
  // The octant: K + angle or K - angle, K = 0, pi/2 or pi; then y's sign.
  const __m256d flip = _mm256_and_pd(_mm256_xor_pd(steep, neg), sign);  // sign bits
  const __m256d Kh = _mm256_blendv_pd(_mm256_blendv_pd(zero, _mm256_set1_pd(pi_h), neg), _mm256_set1_pd(pio2_h), steep);
  const __m256d Kl = _mm256_blendv_pd(_mm256_blendv_pd(zero, _mm256_set1_pd(pi_l), neg), _mm256_set1_pd(pio2_l), steep);
  __m256d rh, re;
  fast_two_sum4(Kh, _mm256_xor_pd(angh, flip), rh, re);  // K = 0 or K > angle
  __m256d fh, fl;
  fast_two_sum4(rh, _mm256_add_pd(re, _mm256_add_pd(Kl, _mm256_xor_pd(angl, flip))), fh, fl);
  h = _mm256_xor_pd(fh, ys);
  l = _mm256_xor_pd(fl, ys);
  return _mm256_movemask_pd(ok);
}
#endif

}  // namespace qc::detail::trig_dd
