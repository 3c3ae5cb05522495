#include "properties/common.hpp"

#include <algorithm>
#include <bit>
#include <memory>
#include <ostream>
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

namespace {

bool same_inputs(const Call& a, const Call& b) {
  if (a.in.n != b.in.n) return false;
  for (int i = 0; i < a.in.n; ++i)
    if (std::bit_cast<std::uint64_t>(a.in[i]) != std::bit_cast<std::uint64_t>(b.in[i])) return false;
  return true;
}

// Simpler draws, most preferred first: the double input replaced by the float
// one; both inputs replaced by one shrink candidate of the float input (exact
// in both precisions, so every subject sees the same value); the float input
// alone replaced by it (where the joint one is not admissible, a float-rounded
// unit quaternion not being unit for a double subject, or where the double
// input must stay to fail); the double input alone replaced by a shrink
// candidate of its own (a failure only double subjects show). Rotation inputs of a class that promises them stay
// rotations (harness::rotation_inputs). Each candidate strictly lowers the summed Simplicity of the
// two inputs, so RapidCheck's shrinking terminates; the list starts where the
// previous accepted candidate stood (as harness::shrink does), and `used`
// counts the candidates RapidCheck tries against shrink_budget.
rc::Seq<Drawn> value_shrinks(const Drawn& d, const std::shared_ptr<int>& used) {
  const Call c32 = regenerate(d, d.op, Precision::f32), c64 = regenerate(d, d.op, Precision::f64);
  const Simplicity now = simplicity(c32, Precision::f32) + simplicity(c64, Precision::f64);
  const bool joint = same_inputs(c32, c64);
  // A class that promises rotation inputs keeps them (the drawn class's budget judges the shrunk input).
  const bool keep_rotations = !exempt_from_target(d.cls) && rotation_inputs(c32, Precision::f32) &&
                              rotation_inputs(c64, Precision::f64);
  std::vector<Drawn> out;
  auto push = [&](const Call& a, const Call& b) {
    if (!(simplicity(a, Precision::f32) + simplicity(b, Precision::f64) < now)) return;
    if (keep_rotations && !(rotation_inputs(a, Precision::f32) && rotation_inputs(b, Precision::f64))) return;
    Drawn n = d;
    n.shrunk = true;
    n.shrunk_f32 = a;
    n.shrunk_f64 = b;
    n.call = d.precision == Precision::f32 ? a : b;
    n.shrink_steps = d.shrink_steps + 1;
    out.push_back(std::move(n));
  };
  if (!joint) push(c32, c32);
  const std::vector<Call> xs = shrink_candidates(c32, Precision::f32);
  for (const Call& x : xs) push(x, x);
  for (const Call& x : xs) push(x, c64);
  for (const Call& y : shrink_candidates(c64, Precision::f64)) {
    bool float_exact = true;
    for (int i = 0; i < y.in.n; ++i) float_exact = float_exact && round_to_target(y.in[i], Precision::f32) == y.in[i];
    if (joint && float_exact && !keep_rotations) continue;  // the joint candidate (y, y) was tried
    push(c32, y);
  }
  const std::size_t n = out.size(), first = d.shrink_cursor < n ? d.shrink_cursor : 0;
  std::vector<Drawn> rotated;
  rotated.reserve(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = (first + j) % n;
    out[i].shrink_cursor = i;
    rotated.push_back(std::move(out[i]));
  }
  return rc::seq::takeWhile(rc::seq::fromContainer(std::move(rotated)),
                            [used](const Drawn&) { return (*used)++ < shrink_budget; });
}

// Always yields d; its shrinks are value_shrinks, recursively.
rc::Gen<Drawn> shrinking(const Drawn& d) {
  return rc::Gen<Drawn>([d](const rc::Random&, int) {
    auto used = std::make_shared<int>(0);
    return rc::shrinkable::shrinkRecur(d, [used](const Drawn& x) { return value_shrinks(x, used); });
  });
}

}  // namespace

Drawn draw(Op op, const std::vector<InputClass>& classes, Precision p, std::uint32_t orders) {
  RC_PRE(!classes.empty());
  Drawn d{};
  // The same picks as ever (the same samples for a given RC seed), without
  // their integer shrinking: RapidCheck shrinks the values instead.
  const auto ci = *rc::gen::noShrink(rc::gen::inRange<std::size_t>(0, classes.size()));
  d.cls = classes[ci];
  d.seed = *rc::gen::noShrink(rc::gen::arbitrary<std::uint64_t>());
  d.k = *rc::gen::noShrink(rc::gen::inRange<std::uint64_t>(0, 1u << 20));
  d.order = 0;
  if (spec(op).takes_order) {
    std::vector<int> ok;
    for (int i = 0; i < euler_order_count; ++i)
      if ((orders >> i) & 1u) ok.push_back(i);
    RC_PRE(!ok.empty());
    d.order = ok[*rc::gen::noShrink(rc::gen::inRange<std::size_t>(0, ok.size()))];
  }
  d.op = op;
  d.precision = p;
  d.call = original(d, op, p);
  return *shrinking(d);
}

Call original(const Drawn& d, Op op, Precision p) {
  Rng rng = rng_for(d.seed, op, d.cls, d.order, d.k);
  return generate(op, d.cls, p, rng, d.order);
}

Call regenerate(const Drawn& d, Op op, Precision p) {
  if (d.shrunk && op == d.op) return p == Precision::f32 ? d.shrunk_f32 : d.shrunk_f64;
  return original(d, op, p);
}

void showValue(const Drawn& d, std::ostream& os) {
  os << "class " << class_name(d.cls) << " seed " << hex_u64(d.seed) << " index " << d.k;
  if (spec(d.op).takes_order) os << " order " << name_chars(euler_order(d.order)).data();
  if (d.shrunk)
    os << ", shrunk in " << d.shrink_steps << " steps to float " << describe_inputs(d.shrunk_f32) << ", double "
       << describe_inputs(d.shrunk_f64);
  else
    os << ": " << describe_inputs(d.call);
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
  o << "\n  eval       " << eval_command(s, e, call);
  if (d && d->shrunk && call.op == d->op) {
    const Call orig = original(*d, d->op, s.precision);
    o << "\n  original   " << describe_inputs(orig) << "  (what the seed and index generate; shrunk in "
      << d->shrink_steps << " steps to the input above)\n  eval orig  " << eval_command(s, e, orig);
  }
  o << "\n";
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
