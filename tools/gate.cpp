// quatcheck gate: the validation gate. For every subject (--subjects), entry
// (--entries), applicable input class (--classes) and, for Euler ops, every
// supported order, draws --cases samples from harness::generate with --seed,
// measures them against the reference and compares each cell's observed
// maximum normwise ULP error with its budget (properties/budgets.txt).
//
// A cell FAILS when
//   * its observed maximum exceeds its budget, or
//   * it has accuracy samples but no budget, or
//   * the subject is gating (qc, or named by --gating) and any sample has a
//     finding (NaN from finite input, not-all-NaN out of NaN input, non-unit
//     or wrong rotation), or the reference threw.
// For non-gating peers, findings are listed apart from accuracy, and samples
// with findings are excluded from the accuracy maximum.
//
// A failing cell's worst sample (error > budget) and first sample of each
// finding are shrunk (harness/shrink.hpp) with the same predicate, and the
// simplest input that still fails is printed next to the original, with its
// error, values and `quatcheck eval` line; --seed/--sample still replay the
// original. Shrinking runs only for failing cells.
//
// Exit status: 0 pass, 1 a cell failed, 2 usage error or malformed budgets.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "harness/budgets.hpp"
#include "harness/format.hpp"
#include "harness/check.hpp"
#include "harness/classes.hpp"
#include "harness/generators.hpp"
#include "harness/metrics.hpp"
#include "harness/shrink.hpp"
#include "tools/cli.hpp"

namespace qc::cli {
namespace {

using namespace qc::harness;

constexpr std::uint64_t default_seed = 0x5eed2024c0ffee01ULL;
constexpr int default_cases = 1024;  // ~45 s on 2 cores; budgets come from the same seed, so CI is their prefix

struct Options {
  std::vector<std::string> subjects, entries, classes, gating;
  std::string cases_text, seed_text, budgets_path, junit;
  int jobs = 0;
  long only_sample = -1;
  bool update = false, allow_raise = false, verbose = false;
};

struct Shrunk {
  Call call;
  Values got;
  RefResult exact;
  double ulps = 0, angle = 0;
  ShrinkStats stats;
};

struct Example {
  Call call;
  Values got;
  RefResult exact;
  double ulps = 0, angle = 0;
  std::uint64_t k = 0;
  bool set = false;
  std::optional<Shrunk> shrunk;  // the simplest input that fails the same way (failing cells only)
};

struct Cell {
  const Subject* subject;
  const Entry* entry;
  InputClass cls;
  std::vector<int> orders;  // Euler order indices (or {0})
  bool gating = false;
  // results
  long samples = 0, accuracy = 0, threw = 0;
  std::map<Status, long> status;
  double max_ulps = 0;
  Example worst;
  std::map<Finding, long> findings;
  std::map<Finding, Example> finding_example;
  std::string error;  // an exception from the reference
  // verdict
  const double* budget = nullptr;
  bool failed = false;
  std::string why;
};


std::string reference_hex(const RefResult& r, Precision p) {
  if (r.status != Status::ok) return std::string("(") + std::string(status_name(r.status)) + ")";
  std::string s = "(";
  for (int i = 0; i < r.hi.n; ++i) (s += i ? ", " : "") += hex(round_to(r.hi[i], r.lo[i], p));
  return s + ")";
}

std::vector<std::string> split_list(const std::vector<std::string>& raw) {
  std::vector<std::string> out;
  for (const auto& r : raw) {
    std::string cur;
    for (char ch : r) {
      if (ch == ',') {
        if (!cur.empty()) out.push_back(cur);
        cur.clear();
      } else if (ch != ' ') {
        cur += ch;
      }
    }
    if (!cur.empty()) out.push_back(cur);
  }
  return out;
}

long parse_positive(const std::string& text, const char* what) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 0);
  if (text.empty() || *end != '\0' || errno != 0 || v <= 0 || v > 100000000)
    throw UsageError(std::string("bad ") + what + " '" + text + "' (expected a positive integer)");
  return v;
}

std::uint64_t parse_seed(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 0);
  if (text.empty() || *end != '\0' || errno != 0 || text[0] == '-')
    throw UsageError("bad --seed '" + text + "' (expected an unsigned integer, decimal or 0x hex)");
  return v;
}

// Samples per order for Euler ops: the cell's budget of samples is spread over
// the supported orders, with at least 16 per order.
long samples_per_order(long cases, std::size_t orders) {
  if (orders <= 1) return cases;
  const long per = (cases * 4 + static_cast<long>(orders) - 1) / static_cast<long>(orders);
  return std::max(16L, per);
}

// One sample of a cell, judged as the gate judges it.
struct Judged {
  Values got;
  Measurement m;
  Finding finding = Finding::none;  // after the cell's rules (adversarial: contract only)
  bool accuracy = false;            // counts towards the cell's maximum
};

// Throws what the entry or the reference throws.
Judged judge(const Cell& c, const Call& call) {
  Judged j;
  j.got = c.entry->fn(call);
  j.m = measure(call, j.got, c.subject->precision, c.subject->gating || c.gating);
  Finding f = j.m.finding;
  // The adversarial class (NaN, Inf, huge, subnormal, t = 2^60) checks the
  // bad-input contract only: no accuracy or rotation claim is made there.
  const bool contract_only = c.cls == InputClass::adversarial;
  if (contract_only && (f == Finding::non_unit || f == Finding::wrong_rotation || f == Finding::beyond_cap))
    f = Finding::none;
  if (f == Finding::none && !contract_only && j.m.status == Status::ok && std::isnan(j.m.ulps)) f = Finding::wrong_rotation;
  j.finding = f;
  j.accuracy = f == Finding::none && j.m.status == Status::ok && !contract_only;
  return j;
}

void run_cell(Cell& c, std::uint64_t seed, long cases, long only_sample) {
  const Op op = c.entry->op;
  const Precision p = c.subject->precision;
  const long per = samples_per_order(cases, c.orders.size());
  for (int order : c.orders) {
    for (long k = 0; k < per; ++k) {
      if (only_sample >= 0 && k != only_sample) continue;
      Rng rng = rng_for(seed, op, c.cls, order, static_cast<std::uint64_t>(k));
      const Call call = generate(op, c.cls, p, rng, order);
      ++c.samples;
      Judged j;
      try {
        j = judge(c, call);
      } catch (const std::exception& e) {
        ++c.threw;
        if (c.error.empty()) c.error = std::string(e.what()) + " on " + describe_inputs(call);
        continue;
      }
      const Measurement& m = j.m;
      ++c.status[m.status];
      if (j.finding != Finding::none) {
        if (c.findings[j.finding]++ == 0)
          c.finding_example[j.finding] = Example{call, j.got, m.exact, m.ulps, m.angle, static_cast<std::uint64_t>(k), true, {}};
        continue;
      }
      if (!j.accuracy) continue;
      ++c.accuracy;
      if (!c.worst.set || m.ulps > c.max_ulps) {
        c.max_ulps = m.ulps;
        c.worst = Example{call, j.got, m.exact, m.ulps, m.angle, static_cast<std::uint64_t>(k), true, {}};
      }
    }
  }
}

// Shrinks ex with `fails` (a sample judged as failing the same way).
void shrink_example(const Cell& c, Example& ex, const std::function<bool(const Call&, const Judged&)>& fails) {
  auto still_fails = [&](const Call& call) {
    try {
      return fails(call, judge(c, call));
    } catch (const std::exception&) {
      return false;
    }
  };
  Shrunk s;
  s.call = shrink(ex.call, c.subject->precision, still_fails, 2000, &s.stats);
  if (s.stats.steps == 0) return;
  try {
    const Judged j = judge(c, s.call);
    s.got = j.got;
    s.exact = j.m.exact;
    s.ulps = j.m.ulps;
    s.angle = j.m.angle;
  } catch (const std::exception&) {
    return;
  }
  ex.shrunk = s;
}

// Shrinks what a failing cell prints: its worst sample when it exceeds the
// budget (predicate: still measured and above the budget), and for gating
// cells the first sample of each finding (predicate: the same finding). In a
// class that promises rotation inputs, a sample on rotations shrinks through
// rotations only, so the cell's budget stays a fair judge of the shrunk input
// (as the properties' shrinking does).
void shrink_cell(Cell& c) {
  const Precision p = c.subject->precision;
  auto keeps = [&](const Example& ex) { return !exempt_from_target(c.cls) && rotation_inputs(ex.call, p); };
  if (c.worst.set && c.budget && c.max_ulps > *c.budget + 1e-9) {
    const double budget = *c.budget;
    const bool keep = keeps(c.worst);
    shrink_example(c, c.worst, [=](const Call& call, const Judged& j) {
      return j.accuracy && j.m.ulps > budget + 1e-9 && (!keep || rotation_inputs(call, p));
    });
  }
  if (c.gating)
    for (auto& [f, ex] : c.finding_example) {
      const Finding want = f;
      const bool keep = keeps(ex);
      shrink_example(c, ex, [=](const Call& call, const Judged& j) {
        return j.finding == want && (!keep || rotation_inputs(call, p));
      });
    }
}

std::string cell_label(const Cell& c) {
  return c.subject->name() + " " + c.entry->id() + " " + std::string(class_name(c.cls));
}

std::string reproduce_line(const Cell& c, const Example& ex, std::uint64_t seed, long cases) {
  std::string s = "quatcheck gate --subjects '" + c.subject->name() + "' --entries " + c.entry->id() + " --classes " +
                  std::string(class_name(c.cls)) + " --seed " + hex_u64(seed) + " --cases " + std::to_string(cases) +
                  " --sample " + std::to_string(ex.k);
  if (c.gating && !c.subject->gating) s += " --gating '" + c.subject->name() + "'";
  return s;
}

std::string describe_example(const Cell& c, const Example& ex, std::uint64_t seed, long cases) {
  std::ostringstream o;
  o << "    input      " << describe_inputs(ex.call) << "\n";
  o << "    subject    " << values_hex(ex.got) << "\n";
  o << "    reference  " << reference_hex(ex.exact, c.subject->precision) << " (rounded to "
    << type_name(c.subject->precision) << ")\n";
  char b[160];
  std::snprintf(b, sizeof b, "    error      %.4g ulp normwise", ex.ulps);
  o << b;
  if (!std::isnan(ex.angle)) {
    std::snprintf(b, sizeof b, ", angular %.3g rad", ex.angle);
    o << b;
  }
  o << "\n    sample     seed " << hex_u64(seed) << " index " << ex.k;
  if (spec(c.entry->op).takes_order) o << " order " << name_chars(ex.call.order).data();
  o << "\n    reproduce  " << reproduce_line(c, ex, seed, cases) << "\n";
  o << "    eval       " << eval_command(*c.subject, *c.entry, ex.call) << "\n";
  if (ex.shrunk) {
    const Shrunk& s = *ex.shrunk;
    std::snprintf(b, sizeof b, "(shrunk in %d steps, %d evaluations%s; fails the same way)", s.stats.steps,
                  s.stats.evaluations, s.stats.exhausted ? ", budget exhausted" : "");
    o << "    shrunk     " << b << "\n";
    o << "      input      " << describe_inputs(s.call) << "\n";
    o << "      subject    " << values_hex(s.got) << "\n";
    o << "      reference  " << reference_hex(s.exact, c.subject->precision) << " (rounded to "
      << type_name(c.subject->precision) << ")\n";
    std::snprintf(b, sizeof b, "      error      %.4g ulp normwise", s.ulps);
    o << b;
    if (!std::isnan(s.angle)) {
      std::snprintf(b, sizeof b, ", angular %.3g rad", s.angle);
      o << b;
    }
    o << "\n      eval       " << eval_command(*c.subject, *c.entry, s.call) << "\n";
  }
  return o.str();
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    switch (ch) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      default: o += ch;
    }
  }
  return o;
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw std::runtime_error(tmp + ": cannot write");
    f << text;
    f.flush();
    if (!f) throw std::runtime_error(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": rename failed");
  }
}

void run_gate(const Options& opt, int& rc) {
  // ---- arguments ----
  long cases = default_cases;
  if (!opt.cases_text.empty()) {
    cases = parse_positive(opt.cases_text, "--cases");
  } else if (const char* env = std::getenv("QC_GATE_CASES"); env && *env) {
    cases = parse_positive(env, "QC_GATE_CASES");
  }
  const std::uint64_t seed = opt.seed_text.empty() ? default_seed : parse_seed(opt.seed_text);
  const auto& subjects = all_subjects();

  std::vector<const Subject*> chosen;
  const auto subject_names = split_list(opt.subjects);
  if (subject_names.empty()) {
    for (const auto& s : subjects) chosen.push_back(&s);
  } else {
    for (const auto& n : subject_names) chosen.push_back(&subject_arg(n));
  }
  std::set<std::string> gating_names;
  for (const auto& n : split_list(opt.gating)) gating_names.insert(subject_arg(n).name());

  std::set<InputClass> class_filter;
  for (const auto& n : split_list(opt.classes)) {
    const auto c = find_class(n);
    if (!c) {
      std::string known;
      for (auto k : class_names) (known += ' ') += k;
      throw UsageError("unknown input class '" + n + "'; known:" + known);
    }
    class_filter.insert(*c);
  }
  const auto entry_filter = split_list(opt.entries);
  for (const auto& e : entry_filter) {
    bool found = false;
    for (const auto* s : chosen) found = found || s->find(e) != nullptr;
    if (!found) throw UsageError("no chosen subject has an entry '" + e + "'");
  }

  const std::string budgets_path = opt.budgets_path.empty() ? default_budgets_path() : opt.budgets_path;
  Budgets budgets;
  bool have_budgets_file = true;
  try {
    budgets = load_budgets(budgets_path, subjects);
  } catch (const BudgetError& e) {
    if (opt.update && e.line == 0 && !std::ifstream(budgets_path)) {
      have_budgets_file = false;  // --update-budgets may create the file
      budgets.cap = ulp_cap;
    } else {
      throw UsageError(std::string("malformed budgets file: ") + e.what());
    }
  }

  // ---- cells ----
  std::vector<Cell> cells;
  for (const auto* s : chosen)
    for (const auto& e : s->entries) {
      if (!entry_filter.empty() && std::find(entry_filter.begin(), entry_filter.end(), e.id()) == entry_filter.end())
        continue;
      std::vector<int> orders;
      if (spec(e.op).takes_order) {
        for (int i = 0; i < euler_order_count; ++i)
          if (e.supports(euler_order(i))) orders.push_back(i);
        if (orders.empty()) continue;
      } else {
        orders.push_back(0);
      }
      for (InputClass c : classes_for(e.op)) {
        if (!class_filter.empty() && !class_filter.count(c)) continue;
        Cell cell{s, &e, c, orders, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
        cell.gating = s->gating || gating_names.count(s->name()) > 0;
        cells.push_back(std::move(cell));
      }
    }
  if (cells.empty()) throw UsageError("no cells selected (check --subjects/--entries/--classes)");

  unsigned jobs = opt.jobs > 0 ? static_cast<unsigned>(opt.jobs) : std::max(1u, std::thread::hardware_concurrency());
  jobs = std::min<unsigned>(jobs, static_cast<unsigned>(cells.size()));
  std::printf("quatcheck gate: seed %s, %ld cases per cell (Euler ops: spread over orders, >= 16 per order), %zu cells, %u jobs\n",
              hex_u64(seed).c_str(), cases, cells.size(), jobs);
  std::printf("budgets: %s%s\n", budgets_path.c_str(), have_budgets_file ? "" : " (absent; will be created)");
  std::fflush(stdout);

  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < cells.size();) run_cell(cells[i], seed, cases, opt.only_sample);
  };
  std::vector<std::thread> pool;
  for (unsigned j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();

  // ---- verdicts ----
  long failed = 0, peer_findings = 0;
  for (auto& c : cells) {
    c.budget = budgets.find({c.subject->name(), c.entry->id(), c.cls});
    std::vector<std::string> why;
    if (c.threw) why.push_back(std::to_string(c.threw) + " samples threw: " + c.error);
    if (c.accuracy > 0 && !c.budget) why.push_back("no budget for this cell (observed max " + std::to_string(c.max_ulps) + " ulp)");
    // Budgets have 0.01 granularity; 1e-9 absorbs budget_from_observed's own epsilon.
    if (c.budget && c.accuracy > 0 && c.max_ulps > *c.budget + 1e-9) {
      char b[128];
      std::snprintf(b, sizeof b, "max %.4g ulp > budget %.2f", c.max_ulps, *c.budget);
      why.push_back(b);
    }
    long nf = 0;
    for (const auto& [f, n] : c.findings) nf += n;
    if (c.gating && nf > 0) why.push_back(std::to_string(nf) + " samples with findings (gating subject)");
    if (!c.gating) peer_findings += nf;
    c.failed = !why.empty();
    for (std::size_t i = 0; i < why.size(); ++i) (c.why += i ? "; " : "") += why[i];
    if (c.failed) ++failed;
  }

  // ---- shrink what failing cells print (nothing when every cell passes) ----
  if (failed > 0 && !opt.update) {
    std::vector<Cell*> failing;
    for (auto& c : cells)
      if (c.failed) failing.push_back(&c);
    std::atomic<std::size_t> at{0};
    auto shrinker = [&] {
      for (std::size_t i; (i = at.fetch_add(1)) < failing.size();) shrink_cell(*failing[i]);
    };
    std::vector<std::thread> helpers;
    for (unsigned j = 1; j < std::min<unsigned>(jobs, static_cast<unsigned>(failing.size())); ++j)
      helpers.emplace_back(shrinker);
    shrinker();
    for (auto& t : helpers) t.join();
  }

  // ---- report ----
  if (opt.verbose) {
    std::printf("\n%-16s %-22s %-18s %8s %8s %10s %8s %s\n", "subject", "entry", "class", "samples", "accuracy", "max ulp",
                "budget", "verdict");
    for (const auto& c : cells) {
      char budget[32] = "-";
      if (c.budget) std::snprintf(budget, sizeof budget, "%.2f", *c.budget);
      std::printf("%-16s %-22s %-18s %8ld %8ld %10.4g %8s %s\n", c.subject->name().c_str(), c.entry->id().c_str(),
                  std::string(class_name(c.cls)).c_str(), c.samples, c.accuracy, c.max_ulps, budget,
                  c.failed ? "FAIL" : "ok");
    }
  }
  for (const auto& c : cells) {
    if (!c.failed) continue;
    std::printf("\nFAIL %s: %s (%ld samples, %ld measured)\n", cell_label(c).c_str(), c.why.c_str(), c.samples,
                c.accuracy);
    if (c.worst.set && (!c.budget || c.max_ulps > *c.budget)) {
      std::printf("  worst sample:\n%s", describe_example(c, c.worst, seed, cases).c_str());
    }
    if (c.gating)
      for (const auto& [f, ex] : c.finding_example)
        std::printf("  finding %s (%ld samples), first:\n%s", std::string(finding_name(f)).c_str(), c.findings.at(f),
                    describe_example(c, ex, seed, cases).c_str());
  }
  if (peer_findings > 0) {
    std::printf("\nfindings in non-gating subjects (reported, not failures; excluded from accuracy):\n");
    for (const auto& c : cells) {
      if (c.gating) continue;
      for (const auto& [f, n] : c.findings) {
        const auto& ex = c.finding_example.at(f);
        std::printf("  %-52s %-22s %5ld/%ld  eg. %s\n", cell_label(c).c_str(), std::string(finding_name(f)).c_str(), n,
                    c.samples, eval_command(*c.subject, *c.entry, ex.call).c_str());
      }
    }
  }

  // ---- JUnit ----
  if (!opt.junit.empty()) {
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x << "<testsuites name=\"quatcheck-gate\" tests=\"" << cells.size() << "\" failures=\"" << failed << "\">\n";
    x << "  <testsuite name=\"quatcheck-gate\" tests=\"" << cells.size() << "\" failures=\"" << failed << "\">\n";
    x << "    <properties><property name=\"seed\" value=\"" << hex_u64(seed) << "\"/><property name=\"cases\" value=\""
      << cases << "\"/></properties>\n";
    for (const auto& c : cells) {
      x << "    <testcase classname=\"" << xml_escape(c.subject->name() + "." + c.entry->id()) << "\" name=\""
        << xml_escape(std::string(class_name(c.cls))) << "\">";
      if (c.failed) {
        std::string body;
        if (c.worst.set) body += describe_example(c, c.worst, seed, cases);
        for (const auto& [f, ex] : c.finding_example)
          body += "finding " + std::string(finding_name(f)) + ":\n" + describe_example(c, ex, seed, cases);
        x << "\n      <failure message=\"" << xml_escape(c.why) << "\">" << xml_escape(body) << "</failure>\n    ";
      } else {
        char b[160];
        std::snprintf(b, sizeof b, "samples %ld, measured %ld, max %.4g ulp", c.samples, c.accuracy, c.max_ulps);
        x << "<system-out>" << xml_escape(b) << "</system-out>";
      }
      x << "</testcase>\n";
    }
    x << "  </testsuite>\n</testsuites>\n";
    write_atomically(opt.junit, x.str());
    std::printf("\njunit: %s\n", opt.junit.c_str());
  }

  // ---- --update-budgets ----
  if (opt.update) {
    Budgets out = budgets;
    if (out.cap == 0) out.cap = ulp_cap;
    std::vector<std::string> refused;
    for (const auto& c : cells) {
      const BudgetKey key{c.subject->name(), c.entry->id(), c.cls};
      if (c.accuracy == 0) {  // nothing measured (e.g. contract-only adversarial): no budget
        out.max_ulps.erase(key);
        continue;
      }
      out.observed[key] = c.max_ulps;
      double proposed = budget_from_observed(c.max_ulps) + 0.0;  // + 0.0: never write -0.00
      if (proposed + 1e-9 < c.max_ulps) proposed += 0.01;  // never below what was observed
      const bool gating_subject = c.subject->gating;  // the real gating set, not --gating
      const double* old = budgets.find(key);
      if (gating_subject && !exempt_from_target(c.cls)) {
        // qc's target is <= 1 ulp: the budget is the target, never more.
        if (proposed > 1.0 && !opt.allow_raise) {
          char b[200];
          std::snprintf(b, sizeof b, "%s: observed %.4g ulp misses qc's 1-ulp target; budget held at %.2f",
                        cell_label(c).c_str(), c.max_ulps, old ? std::min(*old, 1.0) : 1.0);
          refused.push_back(b);
          proposed = old ? std::min(*old, 1.0) : 1.0;
        } else {
          proposed = std::max(proposed, 1.0);
          if (old && *old < proposed && !opt.allow_raise) proposed = *old;
        }
      } else if (gating_subject && old && proposed > *old && !opt.allow_raise) {
        char b[200];
        std::snprintf(b, sizeof b, "%s: observed %.4g ulp > budget %.2f; not raised without --allow-raise",
                      cell_label(c).c_str(), c.max_ulps, *old);
        refused.push_back(b);
        proposed = *old;
      }
      if (proposed > out.cap) proposed = out.cap;
      out.max_ulps[key] = proposed;
    }
    write_budgets_atomically(out, budgets_path);
    std::printf("\nupdated budgets: %s\n", budgets_path.c_str());
    for (const auto& r : refused) std::printf("  refused: %s\n", r.c_str());
    std::printf("\ngate: %zu cells measured for --update-budgets, %zu refused; seed %s, %ld cases\n", cells.size(),
                refused.size(), hex_u64(seed).c_str(), cases);
    rc = refused.empty() ? 0 : 1;
    return;
  }

  std::printf("\ngate: %zu cells, %ld failed; seed %s, %ld cases\n", cells.size(), failed, hex_u64(seed).c_str(), cases);
  rc = failed > 0 ? 1 : 0;
}

}  // namespace

void add_gate(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("gate", "Validation gate: measure every cell against its budget (properties/budgets.txt)");
  static Options opt;
  cmd->add_option("--subjects", opt.subjects, "subjects to gate, comma separated (default: all)");
  cmd->add_option("--entries", opt.entries, "entry ids, comma separated (default: all)");
  cmd->add_option("--classes", opt.classes, "input classes, comma separated (default: all applicable)");
  cmd->add_option("--cases", opt.cases_text, "samples per cell (default 1024, or $QC_GATE_CASES)");
  cmd->add_option("--seed", opt.seed_text, "generator seed (default fixed; always printed)");
  cmd->add_option("--sample", opt.only_sample, "run only sample index K of each cell (reproduce)");
  cmd->add_option("--budgets", opt.budgets_path, "budgets file (default properties/budgets.txt)");
  cmd->add_option("--gating", opt.gating, "treat these subjects as gating (findings fail), comma separated");
  cmd->add_option("--junit", opt.junit, "write JUnit XML, one testcase per cell");
  cmd->add_option("--jobs", opt.jobs, "worker threads (default: hardware concurrency)");
  cmd->add_flag("--update-budgets", opt.update, "rewrite the budgets file from the observed maxima");
  cmd->add_flag("--allow-raise", opt.allow_raise, "with --update-budgets: allow raising a gating subject's budget");
  cmd->add_flag("-v,--verbose", opt.verbose, "print every cell");
  cmd->callback([&rc] { run_gate(opt, rc); });
}

}  // namespace qc::cli
