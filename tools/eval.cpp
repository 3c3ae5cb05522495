// quatcheck eval SUBJECT OP [--order XYZ] VALUE...: the reproduce command that
// failing properties, fuzzers and reports print.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "harness/check.hpp"
#include "harness/format.hpp"
#include "harness/metrics.hpp"
#include "tools/cli.hpp"

namespace qc::cli {
namespace {

using harness::hex;

void run_eval(const std::string& subject_name, const std::string& op_name, const std::string& order_name,
              const std::vector<std::string>& raw, int& rc) {
  const auto& subject = subject_arg(subject_name);
  const auto& entry = entry_arg(subject, op_name);
  const auto& s = harness::spec(entry.op);
  harness::Call call{entry.op, {}, {}};
  if (s.takes_order) {
    if (order_name.empty()) throw UsageError(std::string(s.name) + " needs --order (e.g. --order XYZ or --order zyx)");
    call.order = order_arg(order_name);
    if (!entry.supports(call.order))
      throw UsageError(subject.name() + " " + entry.id() + " does not support order " + order_name);
  } else if (!order_name.empty()) {
    throw UsageError(std::string(s.name) + " takes no --order");
  }
  const int want = harness::input_width(s);
  if (static_cast<int>(raw.size()) != want) {
    std::string layout;
    for (int a = 0; a < s.nargs; ++a)
      layout += " " + std::string(harness::kind_name(s.args[static_cast<std::size_t>(a)])) + "[" +
                std::to_string(harness::width(s.args[static_cast<std::size_t>(a)])) + "]";
    throw UsageError(std::string(s.name) + " takes " + std::to_string(want) + " numbers (" + layout.substr(1) + "), got " +
                     std::to_string(raw.size()));
  }
  for (const auto& t : raw) {
    double v = number_arg(t);
    if (subject.precision == harness::Precision::f32) {
      const double r = static_cast<double>(static_cast<float>(v));
      if (r != v && !std::isnan(v))
        std::printf("note: %s is not a float; rounded to %s\n", t.c_str(), hex(r).c_str());
      v = r;
    }
    call.in.push(v);
  }

  const harness::Values got = entry.fn(call);
  const auto m = harness::measure(call, got, subject.precision, subject.gating);
  const auto text = harness::reference_text(call, 40);

  std::printf("subject   %s  (%s)\n", subject.name().c_str(), std::string(entry.calls).c_str());
  std::printf("op        %s%s%s\n", entry.id().c_str(), s.takes_order ? "  order " : "",
              s.takes_order ? name_chars(call.order).data() : "");
  std::printf("input     %s\n", harness::describe_inputs(call).c_str());
  std::printf("reference status %s (%d-bit MPFR)\n", std::string(harness::status_name(m.status)).c_str(), harness::working_bits);
  std::printf("%-4s %-26s %-26s %-44s %s\n", "i", "result", "reference (rounded)", "reference (exact)", "ulp err");
  for (int i = 0; i < got.n; ++i) {
    const bool have = i < m.exact.hi.n && m.status == harness::Status::ok;
    const double rounded = have ? harness::round_to(m.exact.hi[i], m.exact.lo[i], subject.precision) : NAN;
    const double cw = have ? harness::ulp_error(got[i], {m.exact.hi[i], m.exact.lo[i]}, subject.precision) : NAN;
    std::printf("%-4d %-26s %-26s %-44s %.3g\n", i, hex(got[i]).c_str(), hex(rounded).c_str(),
                i < static_cast<int>(text.size()) ? text[static_cast<std::size_t>(i)].c_str() : "-", cw);
  }
  std::printf("normwise error   %.4g ulp (%s metric)\n", m.ulps,
              s.metric == harness::Metric::normwise             ? "normwise"
              : s.metric == harness::Metric::normwise_sign_free ? "normwise, q == -q"
              : s.metric == harness::Metric::axis_angle_pair         ? "axis-angle"
                                                                : "reproduced rotation");
  std::printf("bits of error    %.3g\n", harness::bits_of_error(m.ulps));
  if (!std::isnan(m.angle)) std::printf("angular error    %.4g rad\n", m.angle);
  std::printf("finding          %s\n", std::string(harness::finding_name(m.finding)).c_str());
  std::printf("reproduce        %s\n", harness::eval_command(subject, entry, call).c_str());
  rc = 0;
}

}  // namespace

void add_eval(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("eval", "Evaluate one op of one subject on one input against the reference");
  static std::string subject, op, order;
  static std::vector<std::string> values;
  cmd->add_option("subject", subject, "subject, e.g. 'qc<float>' (see quatcheck list)")->required();
  cmd->add_option("op", op, "entry id, e.g. from_matrix or slerp:mix")->required();
  cmd->add_option("--order", order, "Euler order for Euler ops: XYZ (intrinsic) .. zyz (extrinsic)");
  cmd->add_option("values", values, "input numbers in the op's layout (hexfloat or decimal)")->required();
  cmd->callback([&rc] { run_eval(subject, op, order, values, rc); });
}

}  // namespace qc::cli
