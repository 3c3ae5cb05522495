// Renders a results document (campaign.hpp, docs/report.md) into the
// published tables: summary.md and the HTML fragment that reports/plot.py
// places into index.html. Both come from the same Table values, so the page
// and the markdown always agree. Reads only JSON plus the optional side files
// (properties/budgets.txt, properties/seed_claims.md, reports/sweeps.json,
// the coverage summary), each of which may be absent: the report says so.
#pragma once

#include <algorithm>
#include <filesystem>
#include <functional>
#include <tuple>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "harness/budgets.hpp"
#include "tools/report/campaign.hpp"

namespace qc::report {

struct Table {
  std::string id, title, intro;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;
};

// A section: a heading, free paragraphs, tables, and optional raw markdown
// (an included file) rendered by the small converter below.
struct Section {
  std::string id, title;
  std::vector<std::string> paragraphs;
  std::vector<Table> tables;
  std::string included_markdown;
  std::vector<std::pair<std::string, std::string>> code;  // (caption, code block)
};

inline std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}
inline std::string md_cell(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += "\\|";
    else if (c == '\n') o += ' ';
    else o += c;
  }
  return o;
}

// `code` spans in table cells: backticks in markdown, <code> in HTML.
inline std::string code(const std::string& s) { return "\x01" + s + "\x02"; }
inline std::string md_text(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '\x01' || c == '\x02' ? std::string("`") : std::string(1, c);
  return o;
}
inline std::string html_text(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '\x01' ? std::string("<code>") : c == '\x02' ? std::string("</code>") : html_escape(std::string(1, c));
  return o;
}

inline std::string fmt_ulps(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return "inf";
  if (x == 0) return "0";
  if (x < 1e-3 || x >= 1e6) return fmt::format("{:.2e}", x);
  return fmt::format("{:.3g}", x);
}
inline std::string fmt_count(std::uint64_t n) {
  if (n >= 1000000 && n % 1000000 == 0) return fmt::format("{}M", n / 1000000);
  if (n >= 1000 && n % 1000 == 0) return fmt::format("{}k", n / 1000);
  return fmt::format("{}", n);
}

// ---- a tiny markdown subset, for included files (seed_claims.md) ----------------------

inline std::vector<std::string> split_row(std::string line) {
  std::vector<std::string> cells;
  auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  line = trim(line);
  if (!line.empty() && line.front() == '|') line.erase(0, 1);
  if (!line.empty() && line.back() == '|') line.pop_back();
  std::string cur;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cur += '|';
      ++i;
    } else if (line[i] == '|') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  cells.push_back(trim(cur));
  return cells;
}

inline std::string inline_md_to_html(const std::string& s) {
  std::string o;
  bool in_code = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '`') {
      o += in_code ? "</code>" : "<code>";
      in_code = !in_code;
    } else if (!in_code && s[i] == '*' && i + 1 < s.size() && s[i + 1] == '*') {
      ++i;  // bold markers dropped
    } else {
      o += html_escape(std::string(1, s[i]));
    }
  }
  if (in_code) o += "</code>";
  return o;
}

inline std::string markdown_to_html(const std::string& md) {
  std::istringstream in(md);
  std::string line, out, para;
  std::vector<std::string> table;
  bool in_fence = false;
  auto flush_para = [&] {
    if (!para.empty()) out += "<p>" + inline_md_to_html(para) + "</p>\n";
    para.clear();
  };
  auto flush_table = [&] {
    if (table.empty()) return;
    out += "<table>\n";
    for (std::size_t r = 0; r < table.size(); ++r) {
      const auto cells = split_row(table[r]);
      const bool sep = !cells.empty() && cells[0].find_first_not_of("-: ") == std::string::npos && !cells[0].empty();
      if (sep) continue;
      out += "<tr>";
      for (const auto& c : cells) out += (r == 0 ? "<th>" : "<td>") + inline_md_to_html(c) + (r == 0 ? "</th>" : "</td>");
      out += "</tr>\n";
    }
    out += "</table>\n";
    table.clear();
  };
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      flush_para();
      flush_table();
      out += in_fence ? "</pre>\n" : "<pre>";
      in_fence = !in_fence;
      continue;
    }
    if (in_fence) {
      out += html_escape(line) + "\n";
      continue;
    }
    if (!line.empty() && line.find_first_not_of(" ") != std::string::npos && line[line.find_first_not_of(" ")] == '|') {
      flush_para();
      table.push_back(line);
      continue;
    }
    flush_table();
    if (line.empty()) {
      flush_para();
    } else if (line[0] == '#') {
      flush_para();
      std::size_t level = line.find_first_not_of('#');
      const std::size_t h = std::min<std::size_t>(6, level + 2);  // nested below the section heading
      out += fmt::format("<h{}>{}</h{}>\n", h, inline_md_to_html(line.substr(std::min(line.size(), level + 1))), h);
    } else if (line.rfind("- ", 0) == 0 || line.rfind("* ", 0) == 0) {
      flush_para();
      out += "<p>&bull; " + inline_md_to_html(line.substr(2)) + "</p>\n";
    } else {
      para += (para.empty() ? "" : " ") + line;
    }
  }
  flush_para();
  flush_table();
  if (in_fence) out += "</pre>\n";
  return out;
}

// ---- rendering ---------------------------------------------------------------------------------

inline std::string render_md(const std::vector<Section>& sections, const std::string& title) {
  std::string o = "# " + title + "\n\n";
  for (const auto& s : sections) {
    o += "## " + s.title + "\n\n";
    for (const auto& p : s.paragraphs) o += md_text(p) + "\n\n";
    for (const auto& t : s.tables) {
      if (!t.title.empty()) o += "### " + t.title + "\n\n";
      if (!t.intro.empty()) o += md_text(t.intro) + "\n\n";
      if (t.rows.empty()) {
        o += "(none)\n\n";
      } else {
        o += "|";
        for (const auto& h : t.header) o += " " + md_cell(md_text(h)) + " |";
        o += "\n|";
        for (std::size_t i = 0; i < t.header.size(); ++i) o += i == 0 ? " :--- |" : " ---: |";
        o += "\n";
        for (const auto& r : t.rows) {
          o += "|";
          for (const auto& c : r) o += " " + md_cell(md_text(c)) + " |";
          o += "\n";
        }
        o += "\n";
      }
      for (const auto& n : t.notes) o += "- " + md_text(n) + "\n";
      if (!t.notes.empty()) o += "\n";
    }
    for (const auto& [cap, c] : s.code) o += md_text(cap) + "\n\n```\n" + c + "\n```\n\n";
    if (!s.included_markdown.empty()) {  // headings demoted below this section's
      std::istringstream in(s.included_markdown);
      bool fence = false;
      for (std::string line; std::getline(in, line);) {
        if (line.rfind("```", 0) == 0) fence = !fence;
        o += (!fence && !line.empty() && line[0] == '#' ? "##" : "") + line + "\n";
      }
      o += "\n";
    }
  }
  return o;
}

inline std::string render_html(const std::vector<Section>& sections) {
  std::string o;
  for (const auto& s : sections) {
    o += fmt::format("<section id=\"{}\">\n<h2>{}</h2>\n", s.id, html_escape(s.title));
    for (const auto& p : s.paragraphs) o += "<p>" + html_text(p) + "</p>\n";
    for (const auto& t : s.tables) {
      o += fmt::format("<div class=\"table-block\" id=\"{}\">\n", t.id);
      if (!t.title.empty()) o += "<h3>" + html_escape(t.title) + "</h3>\n";
      if (!t.intro.empty()) o += "<p>" + html_text(t.intro) + "</p>\n";
      if (t.rows.empty()) {
        o += "<p class=\"empty\">(none)</p>\n";
      } else {
        o += fmt::format("<table class=\"results\" id=\"{}-table\">\n<thead><tr>", t.id);
        for (const auto& h : t.header) o += "<th>" + html_text(h) + "</th>";
        o += "</tr></thead>\n<tbody>\n";
        for (const auto& r : t.rows) {
          o += "<tr>";
          for (std::size_t i = 0; i < r.size(); ++i) o += (i == 0 ? "<th>" : "<td>") + html_text(r[i]) + (i == 0 ? "</th>" : "</td>");
          o += "</tr>\n";
        }
        o += "</tbody>\n</table>\n";
      }
      if (!t.notes.empty()) {
        o += "<ul class=\"notes\">\n";
        for (const auto& n : t.notes) o += "<li>" + html_text(n) + "</li>\n";
        o += "</ul>\n";
      }
      o += "</div>\n";
    }
    for (const auto& [cap, c] : s.code) o += "<p>" + html_text(cap) + "</p>\n<pre>" + html_escape(c) + "</pre>\n";
    if (!s.included_markdown.empty()) o += "<div class=\"included\">\n" + markdown_to_html(s.included_markdown) + "</div>\n";
    o += "</section>\n";
  }
  return o;
}

// ---- building the sections from results ----------------------------------------------------------

struct SideFiles {
  std::string source_dir;     // repository root: properties/, reports/
  std::string sweeps_path;    // reports/sweeps.json (upper bounds), optional
  std::string coverage_path;  // coverage summary JSON from scripts/coverage.sh, optional
};

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

struct CellView {
  const json* j = nullptr;
  double max_ulps() const { return get_num(j->at("accuracy").at("max_ulps")); }
  double p999() const { return get_num(j->at("accuracy").at("p99_9_ulps")); }
  std::uint64_t n() const { return j->at("accuracy").at("n").get<std::uint64_t>(); }
  std::uint64_t findings() const {
    std::uint64_t t = 0;
    for (const auto& [k, v] : j->at("findings").items()) t += v.get<std::uint64_t>();
    return t;
  }
};

inline std::vector<Section> build_sections(const json& results, const json& metadata, const SideFiles& side) {
  std::vector<Section> out;
  const auto& cells = results.at("cells");

  // Index: (subject, entry, class) -> cell; subjects and entries in canonical order.
  std::map<std::tuple<std::string, std::string, std::string>, const json*> idx;
  std::vector<std::string> subjects;
  std::map<std::string, std::map<std::string, std::string>> unsupported;  // subject -> op -> reason
  for (const auto& s : results.at("build").at("subjects")) {
    subjects.push_back(s.at("name").get<std::string>());
    for (const auto& u : s.at("unsupported")) unsupported[subjects.back()][u.at("op").get<std::string>()] = u.at("reason").get<std::string>();
  }
  std::set<std::string> present_subjects;
  std::vector<std::string> entries;  // op-table order, main variant first
  std::map<std::string, std::string> entry_op;
  {
    std::map<std::string, std::vector<std::string>> by_op;
    for (const auto& c : cells) {
      idx[{c.at("subject").get<std::string>(), c.at("entry").get<std::string>(), c.at("class").get<std::string>()}] = &c;
      present_subjects.insert(c.at("subject").get<std::string>());
      const auto e = c.at("entry").get<std::string>(), op = c.at("op").get<std::string>();
      auto& v = by_op[op];
      if (std::find(v.begin(), v.end(), e) == v.end()) v.push_back(e);
      entry_op[e] = op;
    }
    for (const auto& s : harness::op_table) {
      auto it = by_op.find(std::string(s.name));
      if (it == by_op.end()) continue;
      auto v = it->second;
      std::stable_sort(v.begin(), v.end(), [](const std::string& a, const std::string& b) {
        return (a.find(':') == std::string::npos) > (b.find(':') == std::string::npos);
      });
      entries.insert(entries.end(), v.begin(), v.end());
    }
  }
  std::vector<std::string> cols;
  for (const auto& s : subjects)
    if (present_subjects.count(s)) cols.push_back(s);
  auto find = [&](const std::string& s, const std::string& e, const std::string& c) -> const json* {
    auto it = idx.find({s, e, c});
    return it == idx.end() ? nullptr : it->second;
  };
  const auto& opts = results.at("options");
  const std::vector<std::string> main_classes{"uniform", "near_identity", "near_half_turn"};

  // Upper bounds from exhaustive sweeps, when a sweeps file exists.
  std::map<std::pair<std::string, std::string>, std::vector<const json*>> sweeps;
  json sweeps_doc;
  bool have_sweeps = false;
  std::string sweeps_error;
  // reports/sweeps.json (quatcheck sweep --into): a JSON array of sweep results,
  // {subject, op, subspace, description, complete, count, max_ulp, upper_bound_ulp, eval}.
  // Only complete sweeps are upper bounds; the bound is upper_bound_ulp (the
  // observed maximum plus the sweep reference's margin).
  std::vector<json> sweep_list;
  if (!side.sweeps_path.empty() && std::filesystem::exists(side.sweeps_path)) {
    try {
      sweeps_doc = json::parse(slurp(side.sweeps_path));
      const json& arr = sweeps_doc.is_array() ? sweeps_doc : sweeps_doc.at("sweeps");
      for (const auto& sw : arr) {
        const std::string entry = sw.contains("entry") ? sw.at("entry").get<std::string>() : sw.at("op").get<std::string>();
        sweep_list.push_back(sw);
        if (sw.value("complete", true)) sweeps[{sw.at("subject").get<std::string>(), entry}].push_back(&sw);
      }
      have_sweeps = true;
    } catch (const std::exception& e) {
      sweeps_error = e.what();
    }
  }
  auto sweep_bound = [](const json& sw) {
    return get_num(sw.contains("upper_bound_ulp") ? sw.at("upper_bound_ulp") : sw.contains("max_ulp") ? sw.at("max_ulp") : sw.at("max_ulps"));
  };

  // ---- main table ----
  {
    Section s{"main", "Cross-library table", {}, {}, {}, {}};
    s.paragraphs.push_back(
        "Maximum normwise ULP error observed over the main input classes (uniform, near_identity, near_half_turn, "
        "where they apply to the op). Every number here is a sampled LOWER bound (marked >=): the true maximum over "
        "all inputs may be larger. An UPPER bound (marked <=) needs an exhaustive sweep or a proof; it is shown only "
        "where reports/sweeps.json provides one, over the subspace it names. A flag (!N) means N contract findings in "
        "those classes (see Findings). '-' = entry not in that subject (the reason is listed when the subject declares it).");
    Table t;
    t.id = "main-table";
    t.header.push_back("op");
    for (const auto& c : cols) t.header.push_back(c);
    std::set<std::string> reasons;
    for (const auto& e : entries) {
      std::vector<std::string> row{code(e)};
      for (const auto& subj : cols) {
        double mx = -1;
        std::uint64_t f = 0, n = 0;
        for (const auto& mc : main_classes)
          if (const json* c = find(subj, e, mc)) {
            CellView v{c};
            if (v.n()) mx = std::max(mx, v.max_ulps());
            n += v.n();
            f += v.findings();
          }
        std::string txt;
        if (n == 0 && mx < 0) {
          const bool any = std::any_of(idx.begin(), idx.end(), [&](const auto& kv) {
            return std::get<0>(kv.first) == subj && std::get<1>(kv.first) == e;
          });
          auto u = unsupported[subj].find(entry_op[e]);
          if (!any && u != unsupported[subj].end() && e == entry_op[e]) {
            txt = "- (unsupported)";
            reasons.insert(subj + " " + e + ": " + u->second);
          } else {
            txt = any ? "(no main class)" : "-";
          }
        } else {
          txt = ">= " + fmt_ulps(mx);
        }
        for (const json* sw : sweeps[{subj, e}]) txt += "; <= " + fmt_ulps(sweep_bound(*sw)) + " on " + sw->at("subspace").get<std::string>() + " (exhaustive)";
        if (f) txt += fmt::format(" !{}", f);
        row.push_back(txt);
      }
      t.rows.push_back(row);
    }
    for (const auto& r : reasons) t.notes.push_back("unsupported: " + r);
    t.notes.push_back(fmt::format("samples per cell: {} in each main class; seed {}.", opts.at("samples_main_classes").get<std::uint64_t>(),
                                  opts.at("seed").get<std::uint64_t>()));
    if (!have_sweeps)
      t.notes.push_back(sweeps_error.empty() ? "no upper bounds: no exhaustive sweep results (reports/sweeps.json) exist yet."
                                             : "reports/sweeps.json could not be read: " + sweeps_error);
    s.tables.push_back(std::move(t));
    if (have_sweeps) {
      Table u;
      u.id = "upper-bounds";
      u.title = "Upper bounds from exhaustive sweeps (reports/sweeps.json)";
      u.intro = "Exhaustive: every float input of the named 1-D subspace was evaluated, so the bound holds over that subspace "
                "(not over all inputs). The bound is the observed maximum plus the sweep reference's margin.";
      u.header = {"subject", "op", "subspace", "inputs", "max ULP observed", "upper bound (ULP)", "complete"};
      for (const auto& sw : sweep_list) {
        const bool complete = sw.value("complete", true);
        u.rows.push_back({sw.at("subject").get<std::string>(), code(sw.contains("entry") ? sw.at("entry").get<std::string>() : sw.at("op").get<std::string>()),
                          sw.value("description", sw.at("subspace").get<std::string>()), sw.contains("count") ? sw.at("count").dump() : "?",
                          sw.contains("max_ulp") ? fmt_ulps(get_num(sw.at("max_ulp"))) : "?",
                          complete ? "<= " + fmt_ulps(sweep_bound(sw)) : "(partial: no bound)", complete ? "yes" : "no"});
      }
      s.tables.push_back(std::move(u));
    }
    out.push_back(std::move(s));
  }

  // ---- per-class tables ----
  {
    Section s{"classes", "Per-class tables", {}, {}, {}, {}};
    s.paragraphs.push_back(
        "Per input class: max normwise ULP (sampled lower bound), with p99.9 in parentheses. Percentiles are the upper "
        "edge of their bin in a 16-per-octave histogram (within 4.4 % of the order statistic, never below it), clamped "
        "to the exact maximum. Samples whose reference is ambiguous or undefined are excluded from accuracy and counted "
        "in the status table below.");
    for (const auto cname : harness::class_names) {
      const std::string cn(cname);
      Table t;
      t.id = "class-" + cn;
      t.header.push_back("op");
      for (const auto& c : cols) t.header.push_back(c);
      std::uint64_t req = 0;
      for (const auto& e : entries) {
        std::vector<std::string> row{code(e)};
        bool any = false;
        for (const auto& subj : cols) {
          const json* c = find(subj, e, cn);
          if (!c) {
            row.push_back("-");
            continue;
          }
          any = true;
          req = c->at("samples_requested").get<std::uint64_t>();
          CellView v{c};
          std::string txt = v.n() ? fmt_ulps(v.max_ulps()) + " (" + fmt_ulps(v.p999()) + ")" : "no ok samples";
          if (v.findings()) txt += fmt::format(" !{}", v.findings());
          row.push_back(txt);
        }
        if (any) t.rows.push_back(row);
      }
      if (t.rows.empty()) continue;
      t.title = fmt::format("{} ({} samples per cell)", cn, req);
      s.tables.push_back(std::move(t));
    }
    Table st;
    st.id = "statuses";
    st.title = "Reference statuses per class (all cells)";
    st.header = {"class", "ok", "nan (non-finite input)", "ambiguous", "undefined"};
    for (const auto cname : harness::class_names) {
      std::array<std::uint64_t, 4> tot{};
      bool any = false;
      for (const auto& c : cells)
        if (c.at("class") == std::string(cname)) {
          any = true;
          int i = 0;
          for (const auto* k : {"ok", "nan", "ambiguous", "undefined"}) tot[static_cast<std::size_t>(i++)] += c.at("status").at(k).get<std::uint64_t>();
        }
      if (any) st.rows.push_back({std::string(cname), std::to_string(tot[0]), std::to_string(tot[1]), std::to_string(tot[2]), std::to_string(tot[3])});
    }
    s.tables.push_back(std::move(st));
    out.push_back(std::move(s));
  }

  // ---- findings ----
  {
    Section s{"findings", "Findings (contract violations)", {}, {}, {}, {}};
    s.paragraphs.push_back(
        "Counts of samples per finding kind: nan_from_finite (finite in-domain input, NaN/Inf out), "
        "finite_from_nonfinite (NaN/Inf in, every output finite), not_all_nan (NaN/Inf in, some output not NaN; qc's "
        "own stricter contract, gating subjects only), non_unit (a rotation result off unit length by more than 64 eps), "
        "wrong_rotation (a rotation from rotation inputs off by more than 1e-3 rad), beyond_cap (error above the 2^20 "
        "ulp cap: a wrong answer, not an inaccuracy). Kinds are as harness/check.hpp defines them. The worst example of each is "
        "given exactly (hexfloat) with the command that reproduces it.");
    for (const auto& subj : cols) {
      Table t;
      t.id = "findings-" + std::to_string(&subj - cols.data());
      t.title = subj;
      t.header = {"entry", "class", "kind", "count / samples", "worst input", "reproduce"};
      for (const auto& c : cells) {
        if (c.at("subject") != subj) continue;
        for (const auto& [kind, cnt] : c.at("findings").items()) {
          const auto n = cnt.get<std::uint64_t>();
          if (!n) continue;
          std::string inputs = "-", eval = "-";
          if (c.at("finding_examples").contains(kind) && !c.at("finding_examples").at(kind).empty()) {
            const auto& ex = c.at("finding_examples").at(kind).at(0);
            inputs = code(ex.at("inputs").get<std::string>());
            eval = code(ex.at("eval").get<std::string>());
          }
          t.rows.push_back({code(c.at("entry").get<std::string>()), c.at("class").get<std::string>(), kind,
                            fmt::format("{} / {}", n, c.at("samples").get<std::uint64_t>()), inputs, eval});
        }
      }
      if (t.rows.empty()) t.intro = "No findings.";
      s.tables.push_back(std::move(t));
    }
    // Worst accuracy inputs of the main table, for each subject.
    Table w;
    w.id = "worst-inputs";
    w.title = "Worst inputs per subject and entry (main classes)";
    w.header = {"subject", "entry", "class", "ulps", "input", "reproduce"};
    for (const auto& subj : cols)
      for (const auto& e : entries) {
        const json* best = nullptr;
        const json* best_cell = nullptr;
        for (const auto& mc : main_classes)
          if (const json* c = find(subj, e, mc))
            if (!c->at("worst").empty()) {
              const auto& x = c->at("worst").at(0);
              if (!best || get_num(x.at("ulps")) > get_num(best->at("ulps"))) best = &x, best_cell = c;
            }
        if (best)
          w.rows.push_back({subj, code(e), best_cell->at("class").get<std::string>(), fmt_ulps(get_num(best->at("ulps"))),
                            code(best->at("inputs").get<std::string>()), code(best->at("eval").get<std::string>())});
      }
    s.tables.push_back(std::move(w));
    out.push_back(std::move(s));
  }

  // ---- seed claims ----
  {
    Section s{"seed-claims", "Seed-claims verdicts", {}, {}, {}, {}};
    const std::string p = side.source_dir + "/properties/seed_claims.md";
    if (std::filesystem::exists(p)) {
      s.paragraphs.push_back("Included from properties/seed_claims.md (the property suite's verdict on each claim of the seed document).");
      s.included_markdown = slurp(p);
    } else {
      s.paragraphs.push_back("Pending: properties/seed_claims.md does not exist yet in this tree.");
    }
    out.push_back(std::move(s));
  }

  // ---- gate ----
  {
    Section s{"gate", "Budgets (gate cells)", {}, {}, {}, {}};
    const std::string p = harness::default_budgets_path();
    if (!std::filesystem::exists(p)) {
      s.paragraphs.push_back("Pending: properties/budgets.txt does not exist yet in this tree, so no cell has a budget.");
    } else {
      try {
        const auto b = harness::load_budgets(p, harness::all_subjects());
        s.paragraphs.push_back(
            "Observed (sampled) maximum of this report's samples against properties/budgets.txt, by the gate's rule "
            "(EXCEEDS when max > budget + 1e-9). The gate (quatcheck gate) runs its own samples and is the authority: a "
            "report with more samples than the gate's run can find larger maxima in peer and edge cells, and 'within' "
            "is necessary, not sufficient. Listed: every budgeted cell, and every measured cell of a gating subject.");
        Table t;
        t.id = "gate-table";
        t.header = {"subject", "entry", "class", "observed max (>=)", "budget", "verdict"};
        std::set<harness::BudgetKey> seen;
        std::map<std::string, int> tally;
        for (const auto& c : cells) {
          const auto cls = harness::find_class(c.at("class").get<std::string>());
          if (!cls) continue;
          harness::BudgetKey k{c.at("subject").get<std::string>(), c.at("entry").get<std::string>(), *cls};
          const double* bud = b.find(k);
          if (!bud && !c.at("gating").get<bool>()) continue;
          seen.insert(k);
          CellView v{&c};
          // The gate's rule: budgets have 0.01 granularity, exceeded when max > budget + 1e-9.
          std::string verdict = !bud ? "no budget" : v.n() == 0 ? "no ok samples" : v.max_ulps() <= *bud + 1e-9 ? "within" : "EXCEEDS";
          ++tally[verdict];
          t.rows.push_back({k.subject, code(k.entry), c.at("class").get<std::string>(), v.n() ? fmt::format("{:.6g}", v.max_ulps()) : "-",
                            bud ? fmt::format("{:.2f}", *bud) : "-", verdict});
        }
        for (const auto& [k, v] : b.max_ulps)
          if (!seen.count(k)) {
            t.rows.push_back({k.subject, code(k.entry), std::string(harness::class_name(k.cls)), "-", fmt_ulps(v), "not measured in this run"});
            ++tally["not measured in this run"];
          }
        std::string sum;
        for (const auto& [k, v] : tally) sum += fmt::format("{}{}: {}", sum.empty() ? "" : ", ", k, v);
        s.paragraphs.push_back("Tally: " + (sum.empty() ? std::string("no cells") : sum) + ".");
        s.tables.push_back(std::move(t));
      } catch (const std::exception& e) {
        s.paragraphs.push_back(std::string("properties/budgets.txt is invalid, so no verdicts: ") + e.what());
      }
    }
    out.push_back(std::move(s));
  }

  // ---- coverage ----
  {
    Section s{"coverage", "Coverage", {}, {}, {}, {}};
    if (!side.coverage_path.empty() && std::filesystem::exists(side.coverage_path)) {
      s.paragraphs.push_back("Source coverage of src/ by the fuzz corpora, from " + side.coverage_path + " (written by scripts/coverage.sh; its date is the file's, not this run's).");
      try {
        const json c = json::parse(slurp(side.coverage_path));
        Table t;
        t.id = "coverage-table";
        if (c.contains("data") && c.at("data").is_array() && !c.at("data").empty()) {
          // llvm-cov export -summary-only
          t.header = {"file", "lines", "branches", "functions"};
          auto pct = [](const json& sum, const char* k) {
            if (!sum.contains(k)) return std::string("-");
            const auto& x = sum.at(k);
            return fmt::format("{:.1f} % ({}/{})", x.value("percent", 0.0), x.value("covered", 0), x.value("count", 0));
          };
          const auto& d = c.at("data").at(0);
          const std::string root = side.source_dir + "/";
          for (const auto& f : d.value("files", json::array())) {
            std::string name = f.at("filename").get<std::string>();
            if (name.rfind(root, 0) == 0) name = name.substr(root.size());
            t.rows.push_back({code(name), pct(f.at("summary"), "lines"), pct(f.at("summary"), "branches"), pct(f.at("summary"), "functions")});
          }
          if (d.contains("totals"))
            t.rows.push_back({"total", pct(d.at("totals"), "lines"), pct(d.at("totals"), "branches"), pct(d.at("totals"), "functions")});
        } else {
          t.header = {"item", "value"};
          for (const auto& [k, v] : c.items()) t.rows.push_back({k, v.is_string() ? v.get<std::string>() : v.dump()});
        }
        s.tables.push_back(std::move(t));
      } catch (const std::exception& e) {
        s.paragraphs.push_back(std::string("could not read it: ") + e.what());
      }
    } else {
      s.paragraphs.push_back("Pending: no coverage summary found (run scripts/coverage.sh; looked for " +
                             (side.coverage_path.empty() ? std::string("nothing") : side.coverage_path) + ").");
    }
    out.push_back(std::move(s));
  }

  // ---- metadata ----
  {
    Section s{"metadata", "Run metadata", {}, {}, {}, {}};
    Table t;
    t.id = "metadata-table";
    t.header = {"item", "value"};
    const auto& b = results.at("build");
    t.rows.push_back({"compiler", b.at("compiler").get<std::string>()});
    t.rows.push_back({"build type", b.at("build_type").get<std::string>()});
    t.rows.push_back({"flags", code(b.at("flags").get<std::string>())});
    t.rows.push_back({"FMA contraction / fast-math", b.at("float_model").get<std::string>()});
    for (const auto& [k, v] : b.at("libraries").items()) t.rows.push_back({k, v.get<std::string>()});
    for (const auto& sj : b.at("subjects")) t.rows.push_back({"subject " + sj.at("name").get<std::string>(), sj.at("version").get<std::string>()});
    t.rows.push_back({"seed", std::to_string(opts.at("seed").get<std::uint64_t>())});
    t.rows.push_back({"samples per cell", fmt::format("{} in main classes, {} in other classes", opts.at("samples_main_classes").get<std::uint64_t>(),
                                                      opts.at("samples_other_classes").get<std::uint64_t>())});
    t.rows.push_back({"Euler orders", opts.at("euler_orders").get<std::string>()});
    t.rows.push_back({"cells", std::to_string(results.at("totals").at("cells").get<std::uint64_t>())});
    t.rows.push_back({"samples (total)", std::to_string(results.at("totals").at("samples").get<std::uint64_t>())});
    for (const auto& [k, v] : metadata.items()) t.rows.push_back({k, v.is_string() ? v.get<std::string>() : v.dump()});
    s.tables.push_back(std::move(t));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace qc::report
