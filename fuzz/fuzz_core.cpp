// The generic fuzz target's logic (fuzz_core.hpp): decode raw bit patterns,
// run every subject entry of the chosen op, check robustness (the sanitizers),
// the bad-input contract and the differential accuracy against the budgets.
#include "fuzz/fuzz_core.hpp"

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>

#include "harness/budgets.hpp"
#include "harness/check.hpp"
#include "harness/format.hpp"
#include "harness/classes.hpp"
#include "harness/metrics.hpp"
#include "fuzz/select.hpp"

namespace qc::fuzz {

// Text of properties/budgets.txt at configure time (fuzz/budgets_embed.cpp.in):
// used when neither $QC_BUDGETS nor the source tree's file is readable (e.g.
// on an OSS-Fuzz / ClusterFuzzLite runner, which has $OUT but no sources).
extern const char* const embedded_budgets;

namespace {

using harness::Call;
using harness::Entry;
using harness::Kind;
using harness::Measurement;
using harness::OpSpec;
using harness::Precision;
using harness::Subject;
using harness::Values;

struct Plan {
  const Subject* subject;
  const Entry* entry;
  std::string budget_name;
  bool failing;
  std::optional<double> unit_budget;     // max over the non-exempt classes
  std::optional<double> drifted_budget;  // max over drifted / non_orthonormal / scaled
  std::optional<double> scaled_budget;   // scaled
};

struct Context {
  std::string family;
  std::vector<const OpSpec*> ops;
  // plans[precision][op index within family]
  std::array<std::vector<std::vector<Plan>>, 2> plans;
  std::string findings_path;
  std::string budgets_origin;
};

// Set once by initialize(); read-only afterwards.
const Context* ctx = nullptr;

std::vector<std::string> split_list(const char* s) {
  std::vector<std::string> out;
  std::string cur;
  for (const char* p = s; *p; ++p) {
    if (*p == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (*p != ' ') {
      cur += *p;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::optional<harness::Budgets> load_any_budgets(std::string& origin) {
  const auto& subjects = harness::all_subjects();
  if (const char* env = std::getenv("QC_BUDGETS"); env && *env) {
    origin = env;
    return harness::load_budgets(env, subjects);
  }
  const std::string path = harness::default_budgets_path();
  if (std::ifstream(path).good()) {
    origin = path;
    return harness::load_budgets(path, subjects);
  }
  if (embedded_budgets[0] != '\0') {
    origin = "embedded copy of properties/budgets.txt";
    return harness::parse_budgets(embedded_budgets, origin, subjects);
  }
  origin = "none";
  return std::nullopt;
}

void fill_budgets(Plan& p, const harness::Budgets& b) {
  using harness::InputClass;
  auto raise = [](std::optional<double>& slot, double v) { slot = slot ? std::max(*slot, v) : v; };
  for (std::size_t c = 0; c < harness::class_names.size(); ++c) {
    const auto cls = static_cast<InputClass>(c);
    const double* v = b.find({p.budget_name, p.entry->id(), cls});
    if (!v || cls == InputClass::adversarial) continue;  // adversarial: contract-only class
    if (!harness::exempt_from_target(cls)) raise(p.unit_budget, *v);
    if (cls == InputClass::drifted || cls == InputClass::non_orthonormal || cls == InputClass::scaled)
      raise(p.drifted_budget, *v);
    if (cls == InputClass::scaled) raise(p.scaled_budget, *v);
  }
}

// ---- decoding ---------------------------------------------------------------

double decode_number(const std::uint8_t* d, Precision p) {
  if (p == Precision::f32) {
    float f;
    std::memcpy(&f, d, sizeof f);
    return static_cast<double>(f);
  }
  double x;
  std::memcpy(&x, d, sizeof x);
  return x;
}

double round_ld(long double x, Precision p) {
  return p == Precision::f32 ? static_cast<double>(static_cast<float>(x)) : static_cast<double>(x);
}

// Normalises in[at, at + n) in long double, rounded to the target; leaves
// zero or non-finite groups as they are.
void project_group(Values& in, int at, int n, Precision p) {
  long double ss = 0;
  for (int i = 0; i < n; ++i) ss += static_cast<long double>(in[at + i]) * static_cast<long double>(in[at + i]);
  if (!(ss > 0) || !std::isfinite(ss)) return;
  const long double len = std::sqrt(ss);
  for (int i = 0; i < n; ++i) in[at + i] = round_ld(static_cast<long double>(in[at + i]) / len, p);
}

// A mat3 argument in project mode: the rotation matrix (row-major, M v =
// rotate(q, v)) of its first four numbers taken as a quaternion x y z w.
void project_matrix(Values& in, int at, Precision p) {
  long double q[4];
  long double ss = 0;
  for (int i = 0; i < 4; ++i) {
    q[i] = static_cast<long double>(in[at + i]);
    ss += q[i] * q[i];
  }
  if (!(ss > 0) || !std::isfinite(ss)) return;
  const long double len = std::sqrt(ss);
  for (auto& c : q) c /= len;
  const long double x = q[0], y = q[1], z = q[2], w = q[3];
  const long double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                            2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                            2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  for (int i = 0; i < 9; ++i) in[at + i] = round_ld(m[i], p);
}

long double eps_of(Precision p) {
  return p == Precision::f32 ? static_cast<long double>(std::numeric_limits<float>::epsilon())
                             : static_cast<long double>(std::numeric_limits<double>::epsilon());
}

// | |q| - 1 | of a quaternion argument (inf when not finite).
long double quat_drift(const Values& in, int at) {
  long double ss = 0;
  for (int i = 0; i < 4; ++i) ss += static_cast<long double>(in[at + i]) * static_cast<long double>(in[at + i]);
  if (!std::isfinite(ss)) return std::numeric_limits<long double>::infinity();
  return std::fabs(std::sqrt(ss) - 1);
}

// max |M^T M - I| of a mat3 argument; inf when not finite or not a rotation
// (det <= 0: a reflection is orthonormal but no rotation is near it).
long double matrix_drift(const Values& in, int at) {
  auto m = [&](int r, int c) { return static_cast<long double>(in[at + 3 * r + c]); };
  long double worst = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      long double g = 0;
      for (int k = 0; k < 3; ++k) g += m(k, i) * m(k, j);
      if (!std::isfinite(g)) return std::numeric_limits<long double>::infinity();
      worst = std::max(worst, std::fabs(g - (i == j ? 1 : 0)));
    }
  const long double det = m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) -
                          m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
                          m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
  return det > 0 ? worst : std::numeric_limits<long double>::infinity();
}

// Which budget judges an input (fuzz inputs belong to no class). The drift
// of an input is the largest | |q| - 1 | of its quaternion arguments and
// max |M^T M - I| of its matrix arguments (harness/classes.hpp):
//   unit           drift <= 8 eps: the subject's largest budget for the entry
//                  over the non-exempt classes
//   drifted        drift <= 1e-3 (the drifted / non_orthonormal classes): the
//                  largest of its drifted, non_orthonormal and scaled budgets
//   far            larger drift: its scaled budget (any finite magnitude), if any
//   contract_only  no budget's class covers the input: interpolation
//                  (quat, quat, t) with t outside [0, 1] (the extrapolated
//                  result is ill-conditioned in t: |t| theta mod 2 pi)
enum class Domain { unit, drifted, far, contract_only };

Domain input_domain(const OpSpec& s, const Values& in, Precision p) {
  if (s.nargs == 3 && s.args[0] == Kind::quat && s.args[1] == Kind::quat && s.args[2] == Kind::scalar) {
    const double t = in[8];
    if (!(t >= 0 && t <= 1)) return Domain::contract_only;
  }
  long double drift = 0;
  int at = 0;
  for (int a = 0; a < s.nargs; ++a) {
    const Kind k = s.args[static_cast<std::size_t>(a)];
    if (k == Kind::quat) drift = std::max(drift, quat_drift(in, at));
    if (k == Kind::mat3) drift = std::max(drift, matrix_drift(in, at));
    at += harness::width(k);
  }
  if (drift <= 8 * eps_of(p)) return Domain::unit;
  if (drift <= 1e-3L) return Domain::drifted;
  return Domain::far;
}

// A rotation-valued op (harness::is_rotation_result) whose exact result is not
// a unit quaternion (e.g. from_axis_angle of a non-unit axis) was not given a
// rotation: off_unit, whatever its argument kinds.
bool exact_result_unit(const Call& call, const Measurement& m, Precision p) {
  if (!harness::is_rotation_result(call.op) || harness::spec(call.op).result != Kind::quat) return true;
  long double ss = 0;
  for (int i = 0; i < 4; ++i) {
    const long double e = static_cast<long double>(m.exact.hi[i]) + static_cast<long double>(m.exact.lo[i]);
    ss += e * e;
  }
  return std::isfinite(ss) && std::fabs(std::sqrt(ss) - 1) <= 8 * eps_of(p);
}

// ---- reporting --------------------------------------------------------------

using harness::hex;

std::string raw_bits(double x, Precision p) {
  char b[32];
  if (p == Precision::f32) {
    const float f = static_cast<float>(x);
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    std::snprintf(b, sizeof b, "0x%08" PRIx32, u);
  } else {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    std::snprintf(b, sizeof b, "0x%016" PRIx64, u);
  }
  return b;
}

std::string join(const Values& v, auto&& f) {
  std::string s = "(";
  for (int i = 0; i < v.n; ++i) {
    if (i) s += ", ";
    s += f(v[i]);
  }
  return s + ")";
}

struct Verdict {
  std::string kind;  // finding_name(), or "budget"
  std::string budget_text;
};

std::string_view domain_name(Domain d) {
  switch (d) {
    case Domain::unit: return "unit";
    case Domain::drifted: return "drifted";
    case Domain::far: return "far-from-unit";
    case Domain::contract_only: return "contract-only";
  }
  return "?";
}

std::string message(const Plan& p, const Call& call, const Values& got, const Measurement& m, const Verdict& v,
                    Domain domain) {
  const Precision prec = p.subject->precision;
  const OpSpec& s = harness::spec(call.op);
  std::ostringstream o;
  o << "==== QC_FUZZ MISMATCH: " << v.kind << " ====\n";
  o << "family    " << ctx->family << "\n";
  o << "subject   " << p.subject->name() << (p.failing ? "  (failing)" : "  (report-only)") << "\n";
  o << "entry     " << p.entry->id() << "  (" << p.entry->calls << ")\n";
  if (s.takes_order) o << "order     " << name_chars(call.order).data() << "\n";
  o << "inputs    " << harness::describe_inputs(call) << "\n";
  o << "raw bits  " << join(call.in, [&](double x) { return raw_bits(x, prec); }) << "\n";
  o << "actual    " << join(got, [](double x) { return hex(x); }) << "\n";
  if (m.status == harness::Status::ok) {
    Values r;
    for (int i = 0; i < m.exact.hi.n; ++i) r.push(harness::round_to(m.exact.hi[i], m.exact.lo[i], prec));
    o << "expected  " << join(r, [](double x) { return hex(x); }) << "  (reference, rounded)\n";
  } else {
    o << "expected  reference status " << harness::status_name(m.status) << "\n";
  }
  char e[64];
  std::snprintf(e, sizeof e, "%.6g", m.ulps);
  o << "error     " << e << " ulp (normwise, op metric)";
  if (!std::isnan(m.angle)) {
    std::snprintf(e, sizeof e, "%.4g", m.angle);
    o << ", angular " << e << " rad";
  }
  o << "\n";
  o << "budget    " << v.budget_text << " (" << domain_name(domain) << " input, budgets of "
    << p.budget_name << ", from " << ctx->budgets_origin << ")\n";
  o << "finding   " << harness::finding_name(m.finding) << "\n";
  o << "reproduce " << harness::eval_command(*p.subject, *p.entry, call) << "\n";
  return o.str();
}

void append_findings_file(const Plan& p, const Call& call, const Measurement& m, const Verdict& v) {
  if (ctx->findings_path.empty()) return;
  char ulps[64];
  std::snprintf(ulps, sizeof ulps, "%.6g", m.ulps);
  const std::string line = p.subject->name() + "\t" + p.entry->id() + "\t" + v.kind + "\t" + ulps + "\t" +
                           v.budget_text + "\t" + (p.failing ? "failing" : "report-only") + "\t" +
                           harness::eval_command(*p.subject, *p.entry, call) + "\n";
  if (std::FILE* f = std::fopen(ctx->findings_path.c_str(), "a")) {
    std::fputs(line.c_str(), f);
    std::fclose(f);
  }
}

// Report-only findings are printed once per (subject, entry, kind) per
// process. This set only deduplicates output; it never changes what is run.
bool first_time(const std::string& key) {
  static std::mutex mu;
  static std::set<std::string> seen;
  const std::lock_guard<std::mutex> lock(mu);
  return seen.insert(key).second;
}

void report(const Plan& p, const Call& call, const Values& got, const Measurement& m, const Verdict& v,
            Domain domain) {
  if (p.failing) {
    const std::string msg = message(p, call, got, m, v, domain);
    append_findings_file(p, call, m, v);
    std::fputs(msg.c_str(), stderr);
    std::fflush(stderr);
    __builtin_trap();
  }
  if (!first_time(p.subject->name() + " " + p.entry->id() + " " + v.kind)) return;
  const std::string msg = message(p, call, got, m, v, domain);
  append_findings_file(p, call, m, v);
  std::fputs(msg.c_str(), stderr);
  std::fflush(stderr);
}

void check_entry(const Plan& p, const Call& call, Domain domain) {
  const Precision prec = p.subject->precision;
  const Values got = p.entry->fn(call);
  const Measurement m = harness::measure(call, got, prec, p.subject->gating);
  // A true result outside the target's range: an Inf is the right answer
  // (e.g. inverse of a tiny q), neither a NaN finding nor an accuracy one.
  if (m.status == harness::Status::ok) {
    for (int i = 0; i < m.exact.hi.n; ++i)
      if (!std::isfinite(harness::round_to(m.exact.hi[i], m.exact.lo[i], prec))) return;
    if (domain == Domain::unit && !exact_result_unit(call, m, prec)) domain = Domain::far;
  }
  const bool unit = domain == Domain::unit;
  // non_unit and wrong_rotation speak about rotations, and beyond_cap about
  // accuracy: on other inputs (the zero quaternion, a scaled matrix, a
  // non-unit axis) only a budget judges accuracy, and outside every budget's
  // domain only the contract applies.
  const bool rotation_finding = m.finding == harness::Finding::non_unit ||
                                m.finding == harness::Finding::wrong_rotation ||
                                m.finding == harness::Finding::beyond_cap;
  if (m.finding != harness::Finding::none && (unit || !rotation_finding)) {
    report(p, call, got, m, {std::string(harness::finding_name(m.finding)), "-"}, domain);
    return;
  }
  if (m.status != harness::Status::ok || domain == Domain::contract_only) return;
  const std::optional<double>& budget =
      unit ? p.unit_budget : domain == Domain::drifted ? p.drifted_budget : p.scaled_budget;
  if (!budget) return;  // no applicable budget: contract-checked only
  if (m.ulps > *budget) {
    char b[64];
    std::snprintf(b, sizeof b, "%.2f ulp", *budget);
    report(p, call, got, m, {"budget", b}, domain);
  }
}

}  // namespace

void initialize(std::string_view family, std::string_view selection) {
  if (ctx) return;
  auto* c = new Context;
  c->family = std::string(family);
  std::string error;
  const auto ops = select_ops(family, selection, error);
  if (!ops) {
    std::fprintf(stderr, "qc fuzz: %s\n", error.c_str());
    std::abort();
  }
  c->ops = *ops;

  const char* fail_env = std::getenv("QC_FUZZ_FAIL_SUBJECTS");
  const std::vector<std::string> failing = split_list(fail_env ? fail_env : "qc<float>,qc<double>");
  if (const char* f = std::getenv("QC_FUZZ_FINDINGS")) c->findings_path = f;

  std::optional<harness::Budgets> budgets;
  try {
    budgets = load_any_budgets(c->budgets_origin);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qc fuzz: malformed budgets: %s\n", e.what());
    std::abort();
  }
  if (!budgets)
    std::fprintf(stderr,
                 "qc fuzz: no budgets file (properties/budgets.txt, $QC_BUDGETS): differential accuracy check "
                 "disabled, contract checks only\n");

  const std::vector<FuzzSubject> subjects = subjects_under_test();
  for (auto& per_precision : c->plans) per_precision.resize(c->ops.size());
  for (std::size_t k = 0; k < c->ops.size(); ++k) {
    for (const auto& fs : subjects) {
      for (const auto& e : fs.subject->entries) {
        if (e.op != c->ops[k]->op) continue;
        Plan p{fs.subject, &e, fs.budget_name,
               std::find(failing.begin(), failing.end(), fs.subject->name()) != failing.end(), {}, {}, {}};
        if (budgets) fill_budgets(p, *budgets);
        c->plans[static_cast<std::size_t>(fs.subject->precision)][k].push_back(std::move(p));
      }
    }
  }
  ctx = c;
}

int test_one(const std::uint8_t* data, std::size_t size) {
  if (size < header_bytes) return 0;
  const std::size_t k = data[0] % ctx->ops.size();
  const OpSpec& s = *ctx->ops[k];
  const Precision prec = (data[1] & 1u) ? Precision::f64 : Precision::f32;
  const bool project = (data[1] & 2u) != 0;
  const std::size_t nb = prec == Precision::f32 ? 4 : 8;
  const int n = harness::input_width(s);
  if (size < header_bytes + static_cast<std::size_t>(n) * nb) return 0;

  Call call{s.op, euler_order(data[2] % euler_order_count), {}};
  for (int i = 0; i < n; ++i) call.in.push(decode_number(data + header_bytes + static_cast<std::size_t>(i) * nb, prec));
  if (project) {
    int at = 0;
    for (int a = 0; a < s.nargs; ++a) {
      const Kind kind = s.args[static_cast<std::size_t>(a)];
      if (kind == Kind::quat || kind == Kind::vec3) project_group(call.in, at, harness::width(kind), prec);
      if (kind == Kind::mat3) project_matrix(call.in, at, prec);
      at += harness::width(kind);
    }
  }
  const Domain domain = input_domain(s, call.in, prec);
  for (const Plan& p : ctx->plans[static_cast<std::size_t>(prec)][k]) {
    if (!p.entry->supports(call.order)) continue;
    check_entry(p, call, domain);
  }
  return 0;
}

}  // namespace qc::fuzz
