// quatcheck merge SHARD.json... --out DIR: combines the shard files of one
// sharded campaign (quatcheck report --shard k/N) into the report a single
// run would have produced -- byte-identical results.json -- because every
// statistic in a cell merges exactly (tools/report/campaign.hpp).
#include <cstdio>
#include <set>

#include "tools/cli.hpp"
#include "tools/report/campaign.hpp"
#include "tools/report/output.hpp"

namespace qc::cli {
namespace {

using report::json;

const std::set<std::string>& acc_keys() {
  static const std::set<std::string> k{"samples", "status", "findings", "accuracy", "per_order", "worst", "finding_examples", "points"};
  return k;
}

json load_shard(const std::string& path) {
  if (!report::fs::is_regular_file(path)) throw UsageError("merge: '" + path + "' is not a readable file");
  json j;
  try {
    j = json::parse(report::slurp(path));
  } catch (const std::exception& e) {
    throw UsageError("merge: '" + path + "' is not valid JSON (corrupt or truncated shard file): " + e.what());
  }
  auto bad = [&](const std::string& why) { return UsageError("merge: '" + path + "' is not a quatcheck shard file: " + why); };
  if (!j.is_object() || !j.contains("schema_version")) throw bad("no schema_version");
  if (j.at("schema_version") != report::schema_version)
    throw bad("schema_version " + j.at("schema_version").dump() + ", this quatcheck reads " + std::to_string(report::schema_version));
  if (j.value("kind", "") != "shard") throw bad("kind is " + j.value("kind", std::string("missing")) + ", expected shard (made by report --shard k/N)");
  for (const char* k : {"shard", "build", "options", "cells"})
    if (!j.contains(k)) throw bad(std::string("missing '") + k + "'");
  return j;
}

void run_merge(const std::vector<std::string>& paths, const std::string& out, bool json_only, int& rc) {
  if (paths.empty()) throw UsageError("merge: give the shard files, e.g. quatcheck merge out/shard-*-of-4.json --out reports");
  std::vector<json> shards;
  for (const auto& p : paths) shards.push_back(load_shard(p));
  const json& first = shards[0];
  std::uint64_t count = 0;
  try {
    count = first.at("shard").at("count").get<std::uint64_t>();
  } catch (const std::exception& e) {
    throw UsageError("merge: '" + paths[0] + "': bad shard field: " + e.what());
  }
  std::set<std::uint64_t> seen;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const json& s = shards[i];
    const auto idx = s.at("shard").value("index", std::uint64_t(-1));
    const auto cnt = s.at("shard").value("count", std::uint64_t(0));
    if (cnt != count) throw UsageError(fmt::format("merge: '{}' is shard {}/{}, but '{}' is of {} shards: not one campaign", paths[i], idx, cnt, paths[0], count));
    if (idx >= cnt) throw UsageError(fmt::format("merge: '{}': shard index {} out of range 0..{}", paths[i], idx, cnt - 1));
    if (!seen.insert(idx).second) throw UsageError(fmt::format("merge: shard {}/{} given twice ('{}')", idx, cnt, paths[i]));
    if (s.at("options") != first.at("options"))
      throw UsageError("merge: '" + paths[i] + "' was run with different options (seed, samples, filters) than '" + paths[0] + "'");
    if (s.at("build") != first.at("build"))
      throw UsageError("merge: '" + paths[i] + "' comes from a different build (compiler, flags, library versions) than '" + paths[0] + "'");
    if (s.at("cells").size() != first.at("cells").size())
      throw UsageError("merge: '" + paths[i] + "' has a different cell list than '" + paths[0] + "'");
  }
  if (seen.size() != count) {
    std::string missing;
    for (std::uint64_t k = 0; k < count; ++k)
      if (!seen.count(k)) missing += fmt::format(" {}/{}", k, count);
    throw UsageError("merge: incomplete campaign, missing shards:" + missing);
  }

  report::Limits lim;
  const auto& o = first.at("options");
  lim.worst = o.at("worst_per_cell").get<std::size_t>();
  lim.examples = o.at("examples_per_finding").get<std::size_t>();
  lim.points = o.at("points_per_cell").get<std::size_t>();

  json cells = json::array();
  std::uint64_t samples = 0;
  for (std::size_t c = 0; c < first.at("cells").size(); ++c) {
    report::Acc acc;
    json meta;
    for (const auto& [k, v] : first.at("cells").at(c).items())
      if (!acc_keys().count(k)) meta[k] = v;
    for (std::size_t i = 0; i < shards.size(); ++i) {
      const json& cj = shards[i].at("cells").at(c);
      json m2;
      for (const auto& [k, v] : cj.items())
        if (!acc_keys().count(k)) m2[k] = v;
      if (m2 != meta) throw UsageError(fmt::format("merge: '{}': cell {} is not the same cell as in '{}'", paths[i], c, paths[0]));
      try {
        acc.merge(report::acc_from(cj), lim);
      } catch (const std::exception& e) {
        throw UsageError(fmt::format("merge: '{}': cell {} is corrupt: {}", paths[i], c, e.what()));
      }
    }
    if (acc.samples != meta.at("samples_requested").get<std::uint64_t>())
      throw UsageError(fmt::format("merge: cell {} has {} samples over all shards, {} were requested: the shards do not add up", c, acc.samples,
                                   meta.at("samples_requested").get<std::uint64_t>()));
    samples += acc.samples;
    json cell = meta;
    cell.update(report::acc_json(acc));
    cells.push_back(std::move(cell));
  }

  json r;
  r["schema_version"] = report::schema_version;
  r["kind"] = "report";
  for (const auto& [k, v] : first.items())
    if (k != "schema_version" && k != "kind" && k != "shard" && k != "cells" && k != "totals") r[k] = v;
  r["totals"] = {{"cells", cells.size()}, {"samples", samples}};
  r["cells"] = std::move(cells);

  // Run metadata: the shards' own metadata files (shard-k-of-N.metadata.json), when beside them.
  json meta;
  double wall = 0;
  bool all_meta = true;
  for (const auto& p : paths) {
    auto mp = report::fs::path(p);
    mp.replace_extension(".metadata.json");
    try {
      wall += json::parse(report::slurp(mp.string())).at("wall_seconds").get<double>();
    } catch (const std::exception&) {
      all_meta = false;
    }
  }
  meta["merged_from"] = fmt::format("{} shards", count);
  meta["wall_seconds_summed_over_shards"] = all_meta ? json(std::round(wall * 10) / 10) : json("unknown (shard metadata files not found)");

  const report::fs::path outp(out);
  const auto staging = report::make_staging(outp);
  report::install_signal_handlers();
  try {
    report::publish(outp, staging, r, meta, json_only);
  } catch (const report::Interrupted&) {
    std::fprintf(stderr, "quatcheck merge: interrupted; the previous report in %s is intact\n", out.c_str());
    rc = 130;
    return;
  }
  std::fprintf(stderr, "quatcheck merge: merged %zu shards (%llu samples) into %s\n", shards.size(), static_cast<unsigned long long>(samples), out.c_str());
  rc = 0;
}

}  // namespace

void add_merge(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("merge", "Merge the shard files of a sharded report campaign into one report");
  static std::vector<std::string> paths;
  static std::string out = "reports";
  static bool json_only = false;
  cmd->add_option("shards", paths, "shard files written by quatcheck report --shard k/N")->required();
  cmd->add_option("--out", out, "output directory (default reports)");
  cmd->add_flag("--json-only", json_only, "write results.json and metadata.json only");
  cmd->callback([&rc] { run_merge(paths, out, json_only, rc); });
}

}  // namespace qc::cli
