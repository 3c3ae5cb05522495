// The budgets file: the gate's committed, human-readable maximum normwise ULP
// per (subject, entry, input class), in the spirit of glibc's libm-test-ulps.
//
//   # comment
//   cap 1048576                 hard cap: no budget may exceed it (once, first)
//   [qc<float>]                 a subject section (the type is in the name)
//   from_matrix  near_half_turn  0.62
//   slerp:mix    uniform         1.5    (entry ids as in subject.hpp)
//
// A malformed file is rejected with its line and reason; it never passes.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "harness/classes.hpp"
#include "harness/subject.hpp"

namespace qc::harness {

struct BudgetKey {
  std::string subject;  // "qc<float>"
  std::string entry;    // "from_matrix", "slerp:mix"
  InputClass cls;
  friend bool operator<(const BudgetKey& a, const BudgetKey& b) {
    return std::tie(a.subject, a.entry, a.cls) < std::tie(b.subject, b.entry, b.cls);
  }
};

struct Budgets {
  double cap = 0;
  std::map<BudgetKey, double> max_ulps;
  // Observed maxima of the run that wrote the file, written as a comment after
  // each budget (for qc the budget is the 1-ulp target, the comment what was
  // seen); not read back.
  std::map<BudgetKey, double> observed;
  const double* find(const BudgetKey& k) const {
    auto it = max_ulps.find(k);
    return it == max_ulps.end() ? nullptr : &it->second;
  }
};

struct BudgetError : std::runtime_error {
  int line;
  BudgetError(int line_, const std::string& what) : std::runtime_error(what), line(line_) {}
};

// Parses and validates against the given subjects (normally all_subjects())
// and the op table. Throws BudgetError naming the line and the reason.
Budgets parse_budgets(const std::string& text, const std::string& origin, const std::vector<Subject>& subjects);
Budgets load_budgets(const std::string& path, const std::vector<Subject>& subjects);

std::string format_budgets(const Budgets& b);
// Writes to path.tmp then renames, so a reader never sees half a file.
void write_budgets_atomically(const Budgets& b, const std::string& path);

// Rounds an observed maximum up to the budget granularity (0.01 ulp).
double budget_from_observed(double ulps);


// Default location of the committed file.
std::string default_budgets_path();

}  // namespace qc::harness
