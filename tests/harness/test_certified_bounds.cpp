// The two error bounds of src/ that are validated rather than proven -- slerp's
// (transcendental: detail::slerp_err_eps) and from_matrix's (a converged power
// iteration: detail::from_matrix_err_eps) -- against the MPFR reference: over
// every applicable input class, float and double, the fast wide result's
// actual error per component is at most half its bound (a factor 2 to spare).
// Negative control: the same comparison with the bound shrunk 2^14 times
// reports violations, so the check can fail. Prints the worst ratio per op.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "harness/generators.hpp"
#include "harness/reference.hpp"
#include "qc/qc.hpp"

using namespace qc::harness;

namespace {

constexpr InputClass all_classes[] = {
    InputClass::uniform,       InputClass::near_identity, InputClass::near_half_turn, InputClass::half_turn,
    InputClass::branch_tie,    InputClass::near_parallel, InputClass::near_antipodal, InputClass::antipodal,
    InputClass::t_edges,       InputClass::drifted,       InputClass::non_orthonormal};

template <class T>
qc::Quat<T> quat_at(const Values& v, int i) {
  return {T(v[i]), T(v[i + 1]), T(v[i + 2]), T(v[i + 3])};
}

// Worst |r_i - X_i| / err_i over the inputs of op (slerp or from_matrix).
template <class T>
long double worst_ratio(Op op, long double shrink, int per_class) {
  using W = qc::detail::wide_t<T>;
  const Precision p = std::is_same_v<T, float> ? Precision::f32 : Precision::f64;
  long double worst = 0;
  for (InputClass c : all_classes) {
    if (!applies(op, c)) continue;
    Rng rng(0x5eedULL + unsigned(c));
    for (int i = 0; i < per_class; ++i) {
      const Call call = generate(op, c, p, rng);
      std::array<W, 4> r{}, err{};
      if (op == Op::slerp) {
        qc::detail::slerp_wide(quat_at<T>(call.in, 0), quat_at<T>(call.in, 4), T(call.in[8]), r, err);
      } else {
        std::array<std::array<W, 3>, 3> m;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) m[a][b] = W(T(call.in[a * 3 + b]));
        const auto q = qc::detail::from_matrix_w(m);
        r = {q.x, q.y, q.z, q.w};
        const W e = W(qc::detail::from_matrix_err_eps) * std::numeric_limits<W>::epsilon();
        err = {e, e, e, e};
      }
      const RefResult x = reference(call);
      if (x.status != Status::ok) continue;
      // from_matrix's reference has w >= 0; the wide result either sign.
      long double d = 0;
      for (int k = 0; k < 4; ++k) d += (long double)r[k] * x.hi[k];
      const long double s = (op == Op::from_matrix && d < 0) ? -1 : 1;
      for (int k = 0; k < 4; ++k) {
        const long double diff = std::abs(s * (long double)r[k] - (long double)x.hi[k] - (long double)x.lo[k]);
        const long double bound = (long double)err[k] * shrink;
        if (diff == 0) continue;
        worst = std::max(worst, bound > 0 ? diff / bound : INFINITY);
      }
    }
  }
  return worst;
}

TEST(CertifiedBounds, SlerpAndFromMatrixHoldWithMargin) {
  for (Op op : {Op::slerp, Op::from_matrix}) {
    const long double wf = worst_ratio<float>(op, 1, 4000), wd = worst_ratio<double>(op, 1, 4000);
    std::printf("%s: worst error / bound  float %.3Lg  double %.3Lg\n", op == Op::slerp ? "slerp" : "from_matrix", wf, wd);
    EXPECT_LE(wf, 0.5L);
    EXPECT_LE(wd, 0.5L);
  }
}

TEST(CertifiedBounds, NegativeControlShrunkBoundIsViolated) {
  for (Op op : {Op::slerp, Op::from_matrix}) {
    EXPECT_GT(worst_ratio<double>(op, 0x1p-14L, 500), 1.0L);
  }
}

}  // namespace
