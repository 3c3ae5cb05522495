#include "harness/budgets.hpp"


#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace qc::harness {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

double parse_number(const std::string& tok, int line, const std::string& origin) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(tok, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != tok.size() || !std::isfinite(v))
    throw BudgetError(line, origin + ":" + std::to_string(line) + ": '" + tok + "' is not a finite number");
  if (v < 0) throw BudgetError(line, origin + ":" + std::to_string(line) + ": negative budget " + tok);
  return v;
}

}  // namespace

Budgets parse_budgets(const std::string& text, const std::string& origin, const std::vector<Subject>& subjects) {
  Budgets b;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  const Subject* subject = nullptr;
  bool have_cap = false;
  auto fail = [&](const std::string& why) {
    throw BudgetError(line, origin + ":" + std::to_string(line) + ": " + why);
  };
  while (std::getline(in, raw)) {
    ++line;
    std::string s = raw.substr(0, raw.find('#'));
    s = trim(s);
    if (s.empty()) continue;
    if (s.front() == '[') {
      if (s.back() != ']') fail("unterminated section header '" + s + "'");
      const std::string name = s.substr(1, s.size() - 2);
      subject = nullptr;
      for (const auto& sj : subjects)
        if (sj.name() == name) subject = &sj;
      if (!subject) {
        std::string known;
        for (const auto& sj : subjects) known += " " + sj.name();
        fail("unknown subject '" + name + "' (known:" + known + ")");
      }
      continue;
    }
    std::istringstream fields(s);
    std::vector<std::string> tok;
    for (std::string t; fields >> t;) tok.push_back(t);
    if (tok[0] == "cap") {
      if (tok.size() != 2) fail("'cap' takes one number");
      if (have_cap) fail("duplicate 'cap'");
      b.cap = parse_number(tok[1], line, origin);
      have_cap = true;
      continue;
    }
    if (!subject) fail("budget line before any [subject] section");
    if (tok.size() != 3) fail("expected '<entry> <class> <max_ulps>', got " + std::to_string(tok.size()) + " fields");
    if (!subject->find(tok[0])) fail("subject " + subject->name() + " has no entry '" + tok[0] + "'");
    const auto cls = find_class(tok[1]);
    if (!cls) fail("unknown input class '" + tok[1] + "'");
    const double v = parse_number(tok[2], line, origin);
    if (!have_cap) fail("'cap' must come before the first budget");
    if (v > b.cap) fail("budget " + tok[2] + " exceeds the cap " + std::to_string(b.cap));
    BudgetKey k{subject->name(), tok[0], *cls};
    if (!b.max_ulps.emplace(k, v).second)
      fail("duplicate budget for " + subject->name() + " " + tok[0] + " " + tok[1]);
  }
  if (!have_cap) throw BudgetError(line, origin + ": missing 'cap' line");
  return b;
}

Budgets load_budgets(const std::string& path, const std::vector<Subject>& subjects) {
  std::ifstream f(path);
  if (!f) throw BudgetError(0, path + ": cannot read budgets file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_budgets(ss.str(), path, subjects);
}

std::string format_budgets(const Budgets& b) {
  std::string out =
      "# quatcheck budgets: the maximum normwise ULP error the gate allows per\n"
      "# (subject, entry, input class). Regenerate the observed maxima with\n"
      "#   quatcheck gate --update-budgets\n"
      "# and review the change as a diff. qc budgets are never raised without\n"
      "# --allow-raise; outside the exempt classes (drifted, scaled, non_orthonormal)\n"
      "# a qc budget is the 1-ulp target and the comment records the observed\n"
      "# maximum. The adversarial class checks the contract only and has no budget.\n"
      "# Errors above the cap are findings, not accuracy.\n";
  char buf[128];
  std::snprintf(buf, sizeof buf, "cap %.0f\n", b.cap);
  out += buf;
  std::string current;
  for (const auto& [k, v] : b.max_ulps) {
    if (k.subject != current) {
      current = k.subject;
      out += "\n[" + current + "]\n";
    }
    std::snprintf(buf, sizeof buf, "%-22s %-18s %.2f", k.entry.c_str(), std::string(class_name(k.cls)).c_str(), v);
    out += buf;
    if (auto it = b.observed.find(k); it != b.observed.end()) {
      std::snprintf(buf, sizeof buf, "   # observed %.4g", it->second);
      out += buf;
    }
    out += '\n';
  }
  return out;
}

void write_budgets_atomically(const Budgets& b, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw BudgetError(0, tmp + ": cannot write");
    f << format_budgets(b);
    f.flush();
    if (!f) throw BudgetError(0, tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw BudgetError(0, path + ": rename failed");
  }
}

// Rounds up to a multiple of 0.01, so a budget never sits below what was seen
// (0 stays 0; any positive maximum gets at least 0.01).
double budget_from_observed(double ulps) { return ulps > 0 ? std::ceil(ulps * 100.0) / 100.0 : 0.0; }

std::string default_budgets_path() { return std::string(QC_SOURCE_DIR) + "/properties/budgets.txt"; }

}  // namespace qc::harness
