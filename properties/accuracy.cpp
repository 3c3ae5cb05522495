// (a) Accuracy of every op in every class it applies to, against the MPFR
// reference via harness::measure, for every subject that supports the op.
// Gating subjects (qc) must meet their budget (<= 1 ulp in non-exempt
// classes; in exempt classes 4x the committed budget, headroom for samples
// the gate has not seen) and have no findings. Peers are measured, not
// asserted (the gate records their budgets).
// (j) The bad-input contract on the adversarial class.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "properties/common.hpp"

namespace qc::props {
namespace {

void check_accuracy(Op op) {
  std::vector<InputClass> classes;
  for (InputClass c : classes_for(op))
    if (c != InputClass::adversarial) classes.push_back(c);
  const Drawn d = draw(op, classes, Precision::f64);
  RC_TAG(std::string(class_name(d.cls)));
  for (const auto& [s, e] : targets(op)) {
    if (!e->supports(euler_order(d.order))) continue;
    const Call call = regenerate(d, op, s->precision);
    const Values got = e->fn(call);
    const Measurement m = measure(call, got, s->precision, s->gating);
    if (!s->gating || m.status != Status::ok) continue;
    if (m.finding != Finding::none) RC_FAIL(explain(*s, *e, call, got, m, "finding on a gating subject", &d));
    const auto b = budget_of(*s, *e, d.cls);
    double limit = 1.0;
    if (exempt_from_target(d.cls)) {
      if (!b) continue;
      limit = std::max(4 * *b, 4.0);
    } else if (b) {
      limit = std::min(*b, 1.0);
    }
    if (!(m.ulps <= limit))
      RC_FAIL(explain(*s, *e, call, got, m, "error " + std::to_string(m.ulps) + " ulp > limit " + std::to_string(limit), &d));
  }
}

#define QC_ACCURACY(OP) \
  RC_GTEST_PROP(Accuracy, OP, ()) { check_accuracy(Op::OP); }
QC_ACCURACY(mul)
QC_ACCURACY(conjugate)
QC_ACCURACY(inverse)
QC_ACCURACY(norm)
QC_ACCURACY(normalize)
QC_ACCURACY(dot)
QC_ACCURACY(rotate)
QC_ACCURACY(to_matrix)
QC_ACCURACY(to_matrix4)
QC_ACCURACY(from_matrix)
QC_ACCURACY(from_axis_angle)
QC_ACCURACY(to_axis_angle)
QC_ACCURACY(from_euler)
QC_ACCURACY(to_euler)
QC_ACCURACY(euler_to_matrix)
QC_ACCURACY(nlerp)
QC_ACCURACY(slerp)
QC_ACCURACY(from_two_vectors)
QC_ACCURACY(look_rotation)
QC_ACCURACY(forward)
QC_ACCURACY(up)
QC_ACCURACY(right)
#undef QC_ACCURACY

// (j) NaN/Inf in -> all NaN out for qc (Finding::not_all_nan fails); peers'
// findings (finite_from_nonfinite, nan_from_finite) are tagged, not failed.
RC_GTEST_PROP(Contract, adversarial_inputs, ()) {
  const auto opi = *rc::gen::inRange<std::size_t>(0, op_table.size());
  const Op op = op_table[opi].op;
  const Drawn d = draw(op, {InputClass::adversarial}, Precision::f64);
  for (const auto& [s, e] : targets(op)) {
    if (!e->supports(euler_order(d.order))) continue;
    const Call call = regenerate(d, op, s->precision);
    const Values got = e->fn(call);
    const Measurement m = measure(call, got, s->precision, s->gating);
    if (!s->gating) {
      if (m.finding != Finding::none) RC_TAG(s->name() + " " + std::string(finding_name(m.finding)));
      continue;
    }
    if (m.status == Status::nan && m.finding != Finding::none)
      RC_FAIL(explain(*s, *e, call, got, m, "bad-input contract violated", &d));
  }
}

}  // namespace
}  // namespace qc::props
