// Negative control: "planted<float>", a copy of qc<float> whose mul is wrong by
// a few ulps (w += 6 eps |p||q|). Linked only into fuzz_planted_replay (a test
// binary), never into all_subjects(). Its budgets are qc<float>'s, so the
// differential check must fire on the algebra seed corpus when it is made
// failing (QC_FUZZ_FAIL_SUBJECTS=planted<float>); see fuzz/CMakeLists.txt.
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fuzz/fuzz_core.hpp"
#include "qc/algebra.hpp"

namespace qc::fuzz {
namespace {

harness::Values planted_mul(const harness::Call& c) {
  const Quat<float> p{static_cast<float>(c.in[0]), static_cast<float>(c.in[1]), static_cast<float>(c.in[2]),
                      static_cast<float>(c.in[3])};
  const Quat<float> q{static_cast<float>(c.in[4]), static_cast<float>(c.in[5]), static_cast<float>(c.in[6]),
                      static_cast<float>(c.in[7])};
  Quat<float> r = qc::mul(p, q);
  const double np = std::sqrt(c.in[0] * c.in[0] + c.in[1] * c.in[1] + c.in[2] * c.in[2] + c.in[3] * c.in[3]);
  const double nq = std::sqrt(c.in[4] * c.in[4] + c.in[5] * c.in[5] + c.in[6] * c.in[6] + c.in[7] * c.in[7]);
  const double scale = np * nq;
  if (std::isfinite(scale) && scale > 0)
    r.w = static_cast<float>(static_cast<double>(r.w) + 6.0 * std::numeric_limits<float>::epsilon() * scale);
  harness::Values out;
  for (float x : {r.x, r.y, r.z, r.w}) out.push(static_cast<double>(x));
  return out;
}

const harness::Subject& planted() {
  static const harness::Subject s = [] {
    const harness::Subject* base = harness::find_subject("qc<float>");
    if (!base) throw std::runtime_error("planted subject: qc<float> is not registered");
    harness::Subject copy = *base;
    copy.library = "planted";
    copy.gating = true;
    for (auto& e : copy.entries)
      if (e.op == harness::Op::mul) {
        e.fn = &planted_mul;
        e.calls = "qc::mul(p, q) with w += 6 eps |p||q| (planted bug)";
      }
    return copy;
  }();
  return s;
}

}  // namespace

std::vector<FuzzSubject> subjects_under_test() {
  std::vector<FuzzSubject> out;
  for (const auto& s : harness::all_subjects()) out.push_back({&s, s.name()});
  out.push_back({&planted(), "qc<float>"});
  return out;
}

}  // namespace qc::fuzz
