// quatcheck sweep: exhaustive float sweeps of one op over a 1-D subspace,
// measured against a fast long double reference (tools/sweep/sweep.hpp), with
// shards for job arrays, threads, atomic JSON output and shard merging.
//
//   quatcheck sweep --op from_axis_angle|to_axis_angle|slerp|nlerp
//                   [--axis x|y|z|diag] [--pair near_parallel|generic|near_antipodal]
//                   [--from HEX --to HEX] [--shard k/N] [--threads T]
//                   [--subject 'qc<float>'] [--out FILE.json] [--into reports/sweeps.json]
//   quatcheck sweep --merge A.json B.json ... [--out FILE.json] [--into ...]
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "harness/check.hpp"
#include "tools/cli.hpp"
#include "tools/sweep/report.hpp"

namespace qc::cli {
namespace {

struct SweepArgs {
  std::string op, axis, pair, shard = "0/1", subject = "qc<float>", out, into, from, to;
  int threads = 0;
  std::vector<std::string> merge;
};

void parse_shard(const std::string& text, int& k, int& n) {
  const auto slash = text.find('/');
  auto bad = [&] {
    return UsageError("bad --shard '" + text + "': expected k/N with integers 0 <= k < N (e.g. 0/4 .. 3/4)");
  };
  if (slash == std::string::npos || slash == 0 || slash + 1 >= text.size()) throw bad();
  for (std::size_t i = 0; i < text.size(); ++i)
    if (i != slash && (text[i] < '0' || text[i] > '9')) throw bad();
  if (slash > 6 || text.size() - slash - 1 > 6) throw bad();
  k = std::stoi(text.substr(0, slash));
  n = std::stoi(text.substr(slash + 1));
  if (n < 1 || k >= n) throw bad();
}

// A float bound from hexfloat/decimal: `up` rounds toward +inf (for --from).
float float_bound(const std::string& flag, const std::string& text, bool up) {
  const double v = number_arg(text);
  if (!std::isfinite(v)) throw UsageError(flag + " must be finite, got '" + text + "'");
  float f = static_cast<float>(v);
  if (!std::isfinite(f)) throw UsageError(flag + " " + text + " is outside the float range");
  if (up && static_cast<double>(f) < v) f = std::nextafter(f, INFINITY);
  if (!up && static_cast<double>(f) > v) f = std::nextafter(f, -INFINITY);
  return f;
}

void emit(const sweep::json& j, const SweepArgs& a) {
  if (!a.out.empty()) sweep::write_atomic(a.out, j.dump(2) + "\n");
  if (!a.into.empty()) sweep::upsert(a.into, j);
  if (a.out.empty() && a.into.empty()) std::printf("%s\n", j.dump(2).c_str());
}

void run_sweep(const SweepArgs& a, int& rc) {
  if (!a.merge.empty()) {
    if (!a.op.empty()) throw UsageError("--merge takes no --op (the files say what they are)");
    std::vector<sweep::json> parts;
    for (const auto& f : a.merge) {
      try {
        parts.push_back(sweep::read_json(f));
      } catch (const sweep::SweepError& e) {
        throw UsageError(e.what());
      }
    }
    sweep::json m;
    try {
      m = sweep::merge(parts);
    } catch (const sweep::SweepError& e) {
      throw UsageError(e.what());
    } catch (const sweep::json::exception& e) {
      throw UsageError(std::string("not a sweep result: ") + e.what());
    }
    std::fprintf(stderr, "merged %zu shard(s): %s %s %s: max %.6g ulp (upper bound %.6g), %s\n", parts.size(),
                 m["op"].get<std::string>().c_str(), m["subject"].get<std::string>().c_str(),
                 m["subspace"].get<std::string>().c_str(), m["max_ulp"].get<double>(),
                 m["upper_bound_ulp"].get<double>(), m["complete"].get<bool>() ? "complete" : "INCOMPLETE");
    emit(m, a);
    rc = 0;
    return;
  }
  if (a.op.empty()) throw UsageError("sweep needs --op (from_axis_angle, to_axis_angle, slerp or nlerp) or --merge");
  const auto op = harness::find_op(a.op);
  if (!op || (*op != harness::Op::from_axis_angle && *op != harness::Op::to_axis_angle &&
              *op != harness::Op::slerp && *op != harness::Op::nlerp))
    throw UsageError("unknown sweep op '" + a.op + "' (expected from_axis_angle, to_axis_angle, slerp or nlerp)");
  const bool interp = *op == harness::Op::slerp || *op == harness::Op::nlerp;
  if (interp && !a.axis.empty()) throw UsageError(a.op + " takes --pair, not --axis");
  if (!interp && !a.pair.empty()) throw UsageError(a.op + " takes --axis, not --pair");

  sweep::Spec s;
  s.op = *op;
  try {
    if (interp) s.pair = a.pair.empty() ? "generic" : a.pair, (void)sweep::pair_named(s.pair);
    else s.axis = a.axis.empty() ? "x" : a.axis, (void)sweep::axis_named(s.axis);
  } catch (const sweep::SweepError& e) {
    throw UsageError(e.what());
  }
  parse_shard(a.shard, s.shard_k, s.shard_n);
  if (a.threads < 0) throw UsageError("--threads must be >= 1");
  s.threads = a.threads > 0 ? a.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  // Range: all floats in [0, 2 pi] (to = float nearest 2 pi) or [0, 1].
  s.from = 0.0f;
  s.to = interp ? 1.0f : static_cast<float>(2 * std::numbers::pi);
  if (!a.from.empty()) s.from = float_bound("--from", a.from, true);
  if (!a.to.empty()) s.to = float_bound("--to", a.to, false);
  if (!a.from.empty() && !a.to.empty() && number_arg(a.from) > number_arg(a.to))
    throw UsageError("inverted range: --from " + a.from + " > --to " + a.to);
  if (s.from > s.to || (s.from == s.to && sweep::key_of(s.from) > sweep::key_of(s.to)))
    throw UsageError("empty range: no float in [" + sweep::hexf(s.from) + ", " + sweep::hexf(s.to) + "]");
  if (sweep::key_of(s.from) > sweep::key_of(s.to))
    throw UsageError("empty range: [" + sweep::hexf(s.from) + ", " + sweep::hexf(s.to) + "]");

  const auto& subject = subject_arg(a.subject);
  if (subject.precision != harness::Precision::f32)
    throw UsageError("sweeps are of float subjects; " + subject.name() + " is double");
  const auto& entry = entry_arg(subject, a.op);
  s.fn = entry.fn;
  if (s.op == harness::Op::to_axis_angle) s.fn_aux = entry_arg(subject, "from_axis_angle").fn;

  const auto r = sweep::run(s);
  const harness::Call c = sweep::call_for(s, r.argmax);
  const std::string cmd = harness::eval_command(subject, entry, c);
  const auto j = sweep::to_json(s, r, subject.name(), cmd, c);
  std::fprintf(stderr, "%s %s %s shard %d/%d: %llu values, max %.6g ulp at %s (upper bound %.6g), %.1f s on %d threads\n",
               a.op.c_str(), subject.name().c_str(), sweep::subspace_id(s).c_str(), s.shard_k, s.shard_n,
               static_cast<unsigned long long>(r.count), r.max_ulp, sweep::hexf(r.argmax).c_str(),
               sweep::upper_bound(r.max_ulp), r.seconds, s.threads);
  std::fprintf(stderr, "reproduce: %s\n", cmd.c_str());
  emit(j, a);
  rc = 0;
}

}  // namespace

void add_sweep(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("sweep", "Exhaustive float sweep of one op over a 1-D subspace (fast exact reference)");
  static SweepArgs a;
  cmd->add_option("--op", a.op, "from_axis_angle, to_axis_angle, slerp or nlerp");
  cmd->add_option("--axis", a.axis, "axis-angle ops: x, y, z or diag ((1,1,1)/sqrt(3) rounded); default x");
  cmd->add_option("--pair", a.pair, "slerp/nlerp: near_parallel, generic or near_antipodal; default generic");
  cmd->add_option("--from", a.from, "first value (hexfloat or decimal; default 0)");
  cmd->add_option("--to", a.to, "last value (default: float nearest 2 pi, or 1 for t)");
  cmd->add_option("--shard", a.shard, "k/N: sweep the k-th (0-based) of N equal parts of the range");
  cmd->add_option("--threads", a.threads, "worker threads (default: all cores)");
  cmd->add_option("--subject", a.subject, "float subject (default qc<float>)");
  cmd->add_option("--out", a.out, "write the result object to FILE (atomically)");
  cmd->add_option("--into", a.into, "insert/replace the result in the JSON array FILE (e.g. reports/sweeps.json)");
  cmd->add_option("--merge", a.merge, "merge shard result files of one sweep instead of sweeping")->expected(1, -1);
  cmd->callback([&rc] { run_sweep(a, rc); });
}

}  // namespace qc::cli
