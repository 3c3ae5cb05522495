#include "properties/common.hpp"

#include <algorithm>
#include <sstream>

namespace qc::props {

const Budgets& budgets() {
  static const Budgets b = [] {
    try {
      return load_budgets(default_budgets_path(), all_subjects());
    } catch (const BudgetError& e) {
      std::fprintf(stderr, "properties: cannot load budgets: %s\n", e.what());
      return Budgets{};
    }
  }();
  return b;
}

std::vector<Target> targets(Op op) {
  std::vector<Target> out;
  for (const auto& s : all_subjects())
    for (const auto& e : s.entries)
      if (e.op == op) out.push_back({&s, &e});
  return out;
}

const Entry* main_entry(const Subject& s, Op op) {
  const Entry* any = nullptr;
  for (const auto& e : s.entries)
    if (e.op == op) {
      if (e.variant.empty()) return &e;
      if (!any) any = &e;
    }
  return any;
}

Drawn draw(Op op, const std::vector<InputClass>& classes, Precision p, std::uint32_t orders) {
  Drawn d{};
  const auto ci = *rc::gen::inRange<std::size_t>(0, classes.size());
  d.cls = classes[ci];
  d.seed = *rc::gen::arbitrary<std::uint64_t>();
  d.k = *rc::gen::inRange<std::uint64_t>(0, 1u << 20);
  d.order = 0;
  if (spec(op).takes_order) {
    std::vector<int> ok;
    for (int i = 0; i < euler_order_count; ++i)
      if ((orders >> i) & 1u) ok.push_back(i);
    RC_PRE(!ok.empty());
    d.order = ok[*rc::gen::inRange<std::size_t>(0, ok.size())];
  }
  d.call = regenerate(d, op, p);
  return d;
}

Call regenerate(const Drawn& d, Op op, Precision p) {
  Rng rng = rng_for(d.seed, op, d.cls, d.order, d.k);
  return generate(op, d.cls, p, rng, d.order);
}

std::string hex_seed(std::uint64_t x) { return hex_u64(x); }

std::string ref_hex(const RefResult& r) {
  if (r.status != Status::ok) return "(" + std::string(status_name(r.status)) + ")";
  return values_hex(r.hi);
}

std::string explain(const Subject& s, const Entry& e, const Call& call, const Values& got, const Measurement& m,
                    const std::string& what, const Drawn* d) {
  std::ostringstream o;
  o << what << "\n  subject    " << s.name() << " " << e.id() << "\n  input      " << describe_inputs(call)
    << "\n  got        " << values_hex(got) << "\n  reference  " << ref_hex(m.exact) << "\n  error      " << m.ulps
    << " ulp, angle " << m.angle << " rad, finding " << finding_name(m.finding);
  if (d)
    o << "\n  sample     class " << class_name(d->cls) << " seed " << hex_seed(d->seed) << " index " << d->k
      << "  (quatcheck gate --subjects '" << s.name() << "' --entries " << e.id() << " --classes " << class_name(d->cls)
      << " --seed " << hex_seed(d->seed) << " --sample " << d->k << " --cases " << (d->k + 1) << ")";
  o << "\n  eval       " << eval_command(s, e, call) << "\n";
  return o.str();
}

double distance_ulps(const Values& a, const Values& b, int first, int count, Precision p, bool sign_free) {
  auto one = [&](double sg) {
    double n2 = 0, worst = 0;
    for (int i = first; i < first + count; ++i) {
      n2 += b[i] * b[i];
      const double d = std::fabs(a[i] - sg * b[i]);
      if (std::isnan(d)) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, d);
    }
    return worst / ulp(std::sqrt(n2), p);
  };
  const double plus = one(1.0);
  return sign_free ? std::min(plus, one(-1.0)) : plus;
}

Values hi_of(const RefResult& r) { return r.hi; }

Call make_call(Op op, std::initializer_list<const Values*> args, EulerOrder order) {
  Call c{op, order, {}};
  for (const Values* v : args)
    for (int i = 0; i < v->n; ++i) c.in.push((*v)[i]);
  return c;
}

Values run(const Entry& e, Op op, std::initializer_list<const Values*> args, EulerOrder order) {
  return e.fn(make_call(op, args, order));
}

std::optional<double> budget_of(const Subject& s, const Entry& e, InputClass c) {
  if (const double* b = budgets().find({s.name(), e.id(), c})) return *b;
  return std::nullopt;
}

double compose_tolerance(const Subject& s, double gating_ulps) { return s.gating ? gating_ulps : 1 << 14; }

}  // namespace qc::props
