// quatcheck report: the precision report of every subject. Evaluates every
// subject x entry x applicable input class (Euler entries cycle through their
// supported orders per sample) over N samples against the MPFR reference and
// publishes results.json, summary.md and index.html (docs/report.md,
// reports/README.md). --shard k/N runs the samples i with i mod N == k and
// writes a shard file for `quatcheck merge`.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "tools/cli.hpp"
#include "tools/report/campaign.hpp"
#include "tools/report/output.hpp"

namespace qc::cli {
namespace {

using report::json;

// Default samples per cell: sized so `make report` takes about five minutes
// on two cores (reports/README.md gives the measured numbers).
constexpr std::uint64_t default_main_samples = 100000;
constexpr std::uint64_t default_other_samples = 20000;

struct Args {
  std::int64_t samples = -1, other_samples = -1;
  std::uint64_t seed = 1;
  int threads = 0;
  std::vector<std::string> subjects, ops, classes;
  std::string shard, out = "reports";
  bool json_only = false;
};

report::Shard parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  auto digits = [](const std::string& t) { return !t.empty() && t.size() < 10 && t.find_first_not_of("0123456789") == std::string::npos; };
  if (slash == std::string::npos || !digits(s.substr(0, slash)) || !digits(s.substr(slash + 1)))
    throw UsageError("bad --shard '" + s + "': expected k/N with integers 0 <= k < N, e.g. 0/4");
  report::Shard sh{std::stoull(s.substr(0, slash)), std::stoull(s.substr(slash + 1))};
  if (sh.count == 0 || sh.index >= sh.count)
    throw UsageError("bad --shard '" + s + "': need 0 <= k < N and N >= 1 (shards of N are 0/N .. " + (sh.count ? std::to_string(sh.count - 1) : std::string("N-1")) + "/N)");
  return sh;
}

std::vector<report::Cell> plan_cells(const Args& a, const report::Options& o) {
  using namespace harness;
  std::vector<const Subject*> subs;
  for (const auto& name : a.subjects) {
    bool lib = false;
    for (const auto& s : all_subjects())
      if (s.library == name) subs.push_back(&s), lib = true;
    if (!lib) subs.push_back(&subject_arg(name));
  }
  if (a.subjects.empty())
    for (const auto& s : all_subjects()) subs.push_back(&s);
  std::set<const Subject*> want_subj(subs.begin(), subs.end());

  for (const auto& op : a.ops) {
    bool known = find_op(op).has_value();
    for (const auto& s : all_subjects())
      if (s.find(op)) known = true;
    if (!known) {
      std::string names;
      for (const auto& s : op_table) (names += ' ') += s.name;
      throw UsageError("unknown op '" + op + "' (an op name or an entry id such as slerp:mix); ops:" + names);
    }
  }
  std::vector<InputClass> want_classes;
  for (const auto& c : a.classes) {
    auto k = find_class(c);
    if (!k) {
      std::string names;
      for (auto n : class_names) (names += ' ') += n;
      throw UsageError("unknown input class '" + c + "'; classes:" + names);
    }
    want_classes.push_back(*k);
  }
  auto op_wanted = [&](const Entry& e) {
    if (a.ops.empty()) return true;
    for (const auto& op : a.ops)
      if (op == e.id() || op == spec(e.op).name) return true;
    return false;
  };
  std::vector<report::Cell> cells;
  for (const auto& s : all_subjects()) {
    if (!want_subj.count(&s)) continue;
    for (const auto& e : s.entries) {
      if (!op_wanted(e)) continue;
      std::vector<int> orders;
      if (spec(e.op).takes_order) {
        for (int i = 0; i < euler_order_count; ++i)
          if (e.supports(euler_order(i))) orders.push_back(i);
        if (orders.empty()) continue;
      }
      for (InputClass c : classes_for(e.op)) {
        if (!want_classes.empty() && std::find(want_classes.begin(), want_classes.end(), c) == want_classes.end()) continue;
        report::Cell cell;
        cell.subject = &s;
        cell.entry = &e;
        cell.cls = c;
        cell.orders = orders;
        cell.requested = report::is_main_class(c) ? o.main_samples : o.other_samples;
        cells.push_back(std::move(cell));
      }
    }
  }
  if (cells.empty()) throw UsageError("no cells match the given --subjects/--ops/--classes");
  return cells;
}

std::string human_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long>(s + 0.5);
  return t >= 60 ? fmt::format("{}m{:02}s", t / 60, t % 60) : fmt::format("{}s", t);
}

struct Item {
  std::size_t cell;
  std::uint64_t first, last;  // in shard-local sample numbering t: sample k = index + count * t
};

// Per cell: how many samples' exact values came from the fast double-double
// reference path (harness/fastref.hpp) and how many from MPFR.
struct PathTally {
  std::uint64_t fast = 0, mpfr = 0;
};

// Runs the campaign; returns false when interrupted.
bool run_campaign(std::vector<report::Cell>& cells, std::vector<PathTally>& paths, const report::Options& o, const report::Shard& sh,
                  int threads) {
  constexpr std::uint64_t chunk = 512;
  std::vector<Item> items;
  std::uint64_t total = 0;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const auto req = cells[c].requested;
    const std::uint64_t local = req > sh.index ? (req - sh.index + sh.count - 1) / sh.count : 0;
    total += local;
    for (std::uint64_t t = 0; t < local; t += chunk) items.push_back({c, t, std::min(local, t + chunk)});
  }
  std::vector<std::mutex> locks(cells.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::uint64_t> done{0};
  std::atomic<std::size_t> current{0};
  std::atomic<int> running{threads};
  std::atomic<bool> failed{false};
  std::mutex error_lock;
  std::string error;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= items.size() || report::g_interrupted || failed) break;
      const Item& it = items[i];
      current = it.cell;
      report::Cell& cell = cells[it.cell];
      report::Acc acc;
      const harness::PathCounts pc0 = harness::path_counts();
      std::uint64_t t = it.first;
      try {
        for (; t < it.last && !report::g_interrupted && !failed; ++t) report::run_sample(cell, o.seed, sh.index + sh.count * t, acc, o.limits);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> g(error_lock);
        if (!failed.exchange(true))
          error = fmt::format("sample {} of cell {} threw: {}", sh.index + sh.count * t, cell.key(), e.what());
      }
      if (report::g_interrupted || failed) break;
      {
        std::lock_guard<std::mutex> g(locks[it.cell]);
        cell.acc.merge(acc, o.limits);
        paths[it.cell].fast += harness::path_counts().fast - pc0.fast;
        paths[it.cell].mpfr += harness::path_counts().mpfr - pc0.mpfr;
      }
      done += it.last - it.first;
    }
    --running;
  };
  const bool tty = ::isatty(2) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  if (tty) {
    while (running > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto d = done.load();
      const double rate = el > 0 ? static_cast<double>(d) / el : 0;
      const auto& c = cells[current.load()];
      std::fprintf(stderr, "\r\033[K[report] cell %zu/%zu %s %s %s | %llu/%llu samples | %.0f/s | ETA %s", current.load() + 1,
                   cells.size(), c.subject->name().c_str(), c.entry->id().c_str(), std::string(harness::class_name(c.cls)).c_str(),
                   static_cast<unsigned long long>(d), static_cast<unsigned long long>(total), rate,
                   human_duration(rate > 0 ? static_cast<double>(total - d) / rate : -1).c_str());
    }
    std::fprintf(stderr, "\r\033[K");
  }
  for (auto& t : pool) t.join();
  if (failed) throw std::runtime_error(error + "; nothing written");
  return !report::g_interrupted;
}

json results_doc(const std::vector<report::Cell>& cells, const report::Options& o, const json& build, const report::Shard* sh) {
  json r;
  r["schema_version"] = report::schema_version;
  r["kind"] = sh ? "shard" : "report";
  if (sh) r["shard"] = {{"index", sh->index}, {"count", sh->count}};
  r["build"] = build;
  r["options"] = o.to_json();
  r["histogram_bins"] = report::coarse_labels();
  r["fine_histogram"] = {{"per_octave", report::fine_per_octave},
                         {"min_octave", report::fine_min_octave},
                         {"max_octave", report::fine_max_octave},
                         {"ulp_cap", harness::ulp_cap}};
  std::uint64_t samples = 0;
  json cj = json::array();
  for (const auto& c : cells) {
    samples += c.acc.samples;
    cj.push_back(report::cell_json(c));
  }
  r["totals"] = {{"cells", cells.size()}, {"samples", samples}};
  r["cells"] = std::move(cj);
  return r;
}

// Reference path per op over every cell of the run, in op-table order:
// {op: {fast, mpfr}} for metadata.json, and a short summary.md section.
json path_json(const std::vector<report::Cell>& cells, const std::vector<PathTally>& paths) {
  std::map<std::string, PathTally> per_op;
  json per_cell;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    auto& t = per_op[std::string(harness::spec(cells[c].entry->op).name)];
    t.fast += paths[c].fast, t.mpfr += paths[c].mpfr;
    per_cell[cells[c].key()] = {{"fast", paths[c].fast}, {"mpfr", paths[c].mpfr}};
  }
  json ops = json::object();
  for (const auto& s : harness::op_table) {
    auto it = per_op.find(std::string(s.name));
    if (it != per_op.end()) ops[std::string(s.name)] = {{"fast", it->second.fast}, {"mpfr", it->second.mpfr}};
  }
  return {{"per_op", ops}, {"per_cell", per_cell}};
}

std::string percent(std::uint64_t part, std::uint64_t all) {
  return all ? fmt::format("{:.1f}%", 100.0 * static_cast<double>(part) / static_cast<double>(all)) : "-";
}

std::string path_markdown(const json& pj) {
  std::string md =
      "\n## Reference path\n\nWhich reference produced the exact values of each op's samples (all subjects and classes of this "
      "run; per cell in metadata.json `reference_path.per_cell`): the certified double-double fast path (harness/fastref.hpp, "
      "results identical to MPFR's, validated by tests/harness/test_fastref.cpp) or MPFR (qc::ref, 128 bits).\n\n"
      "| op | fast (double-double) | MPFR |\n|---|---:|---:|\n";
  for (const auto& [op, v] : pj.at("per_op").items()) {
    const auto f = v.at("fast").get<std::uint64_t>(), m = v.at("mpfr").get<std::uint64_t>();
    md += fmt::format("| `{}` | {} | {} |\n", op, percent(f, f + m), percent(m, f + m));
  }
  return md;
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return b;
}

void run_report(const Args& a, int& rc) {
  report::Options o;
  if (a.samples == 0 || a.samples < -1) throw UsageError("--samples must be a positive number of samples per cell, got " + std::to_string(a.samples));
  if (a.other_samples == 0 || a.other_samples < -1)
    throw UsageError("--other-samples must be a positive number of samples per cell, got " + std::to_string(a.other_samples));
  if (a.threads < 0) throw UsageError("--threads must be >= 1 (0 = one per core)");
  o.main_samples = a.samples > 0 ? static_cast<std::uint64_t>(a.samples) : default_main_samples;
  o.other_samples = a.other_samples > 0 ? static_cast<std::uint64_t>(a.other_samples)
                    : a.samples > 0      ? o.main_samples
                                         : default_other_samples;
  o.seed = a.seed;
  o.subjects = a.subjects;
  o.ops = a.ops;
  o.classes = a.classes;
  report::Shard sh{0, 1};
  const bool sharded = !a.shard.empty();
  if (sharded) sh = parse_shard(a.shard);
  auto cells = plan_cells(a, o);
  const int threads = a.threads > 0 ? a.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  const report::fs::path out(a.out);
  const auto staging = report::make_staging(out);  // usage error (2) before any work if --out is unusable
  report::StagingGuard guard{staging};

  std::vector<const harness::Subject*> subs;
  for (const auto& c : cells)
    if (std::find(subs.begin(), subs.end(), c.subject) == subs.end()) subs.push_back(c.subject);
  const json build = report::build_info(subs);

  report::install_signal_handlers();
  std::uint64_t planned = 0;
  for (const auto& c : cells) planned += c.requested;
  std::fprintf(stderr, "quatcheck report: %zu cells, %llu samples per main-class cell, %llu per other cell, %llu samples%s, %d threads\n",
               cells.size(), static_cast<unsigned long long>(o.main_samples), static_cast<unsigned long long>(o.other_samples),
               static_cast<unsigned long long>(planned), sharded ? fmt::format(" (shard {}/{} runs 1/{} of them)", sh.index, sh.count, sh.count).c_str() : "",
               threads);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<PathTally> paths(cells.size());
  if (!run_campaign(cells, paths, o, sh, threads)) {
    std::fprintf(stderr, "quatcheck report: interrupted; nothing written, the previous report in %s is intact\n", a.out.c_str());
    rc = 130;
    return;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::uint64_t ran = 0;
  for (const auto& c : cells) ran += c.acc.samples;

  json meta;
  meta["date"] = now_utc();
  meta["wall_seconds"] = std::round(secs * 10) / 10;
  meta["threads"] = threads;
  meta["hardware_threads"] = std::thread::hardware_concurrency();
  meta["samples_run"] = ran;
  meta["samples_per_second"] = std::round(static_cast<double>(ran) / std::max(secs, 1e-9));
  if (sharded) meta["shard"] = fmt::format("{}/{}", sh.index, sh.count);
  const json pj = path_json(cells, paths);
  meta["reference_path"] = pj;
  {
    std::string line;
    for (const auto& [op, v] : pj.at("per_op").items()) {
      const auto f = v.at("fast").get<std::uint64_t>(), m = v.at("mpfr").get<std::uint64_t>();
      line += fmt::format(" {} {}", op, percent(f, f + m));
    }
    std::fprintf(stderr, "quatcheck report: reference path fast (double-double) per op:%s (rest MPFR)\n", line.c_str());
  }

  const json results = results_doc(cells, o, build, sharded ? &sh : nullptr);
  try {
    if (sharded) {
      const std::string base = fmt::format("shard-{}-of-{}", sh.index, sh.count);
      report::write_file(staging / (base + ".json"), report::dump(results));
      report::write_file(staging / (base + ".metadata.json"), report::dump(meta));
      report::fs::rename(staging / (base + ".metadata.json"), out / (base + ".metadata.json"));
      report::fs::rename(staging / (base + ".json"), out / (base + ".json"));
      std::fprintf(stderr, "quatcheck report: wrote %s (%llu samples in %s)\n", (out / (base + ".json")).c_str(),
                   static_cast<unsigned long long>(ran), human_duration(secs).c_str());
    } else {
      guard.dir.clear();  // publish owns the staging directory now
      report::publish(out, staging, results, meta, a.json_only);
      if (!a.json_only && report::fs::exists(out / "summary.md")) {  // the reference-path note, written atomically
        const auto tmp = out / ".summary.md.tmp";
        report::write_file(tmp, report::slurp((out / "summary.md").string()) + path_markdown(pj));
        report::fs::rename(tmp, out / "summary.md");
      }
      std::fprintf(stderr, "quatcheck report: wrote %s (%llu samples in %s)\n", out.c_str(), static_cast<unsigned long long>(ran),
                   human_duration(secs).c_str());
    }
  } catch (const report::Interrupted&) {
    std::fprintf(stderr, "quatcheck report: interrupted; the previous report in %s is intact\n", a.out.c_str());
    rc = 130;
    return;
  }
  rc = 0;
}

}  // namespace

void add_report(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("report", "Measure every subject against the reference and publish the precision report");
  static Args a;
  cmd->add_option("--samples", a.samples,
                  fmt::format("samples per cell in the main classes (uniform, near_identity, near_half_turn); also the other "
                              "classes unless --other-samples is given (default {})",
                              default_main_samples));
  cmd->add_option("--other-samples", a.other_samples, fmt::format("samples per cell in every other class (default {})", default_other_samples));
  cmd->add_option("--seed", a.seed, "campaign seed (sample k of a cell uses rng_for(seed, op, class, order, k))");
  cmd->add_option("--threads", a.threads, "worker threads (default: one per core); results do not depend on it");
  cmd->add_option("--subjects", a.subjects, "subjects to run, e.g. 'qc<float>',eigen (library = both types)")->delimiter(',');
  cmd->add_option("--ops", a.ops, "ops or entry ids to run, e.g. slerp,from_matrix,slerp:mix")->delimiter(',');
  cmd->add_option("--classes", a.classes, "input classes to run, e.g. uniform,near_half_turn")->delimiter(',');
  cmd->add_option("--shard", a.shard, "run shard k of N (samples i with i mod N == k); writes DIR/shard-k-of-N.json for merge");
  cmd->add_option("--out", a.out, "output directory (default reports)");
  cmd->add_flag("--json-only", a.json_only, "write results.json and metadata.json only (no summary.md, plots or index.html)");
  cmd->callback([&rc] { run_report(a, rc); });
}

}  // namespace qc::cli
