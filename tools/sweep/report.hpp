// JSON form of a sweep result, atomic writes, shard merging and the
// reports/sweeps.json collection (a JSON array, one object per sweep).
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include "harness/ops.hpp"
#include "tools/sweep/sweep.hpp"

namespace qc::sweep {

using nlohmann::json;

inline std::string subspace_id(const Spec& s) {
  if (s.op == Op::slerp || s.op == Op::nlerp) return "pair=" + s.pair;
  return "axis=" + s.axis;
}

inline std::string subspace_text(const Spec& s) {
  const std::string range = "[" + hexf(s.from) + ", " + hexf(s.to) + "]";
  if (s.op == Op::from_axis_angle)
    return "every float angle in " + range + ", axis " + s.axis + " (float)";
  if (s.op == Op::to_axis_angle)
    return "to_axis_angle(from_axis_angle(axis " + s.axis + ", t)) of the subject, every float t in " + range;
  return "every float t in " + range + ", fixed " + s.pair + " pair (q0, q1 in the inputs)";
}

// `json` of one sweep (or of a merge of shards).
inline json to_json(const Spec& s, const Result& r, const std::string& subject, const std::string& eval_cmd,
                    const Call& argmax_call) {
  json j;
  j["op"] = std::string(harness::spec(s.op).name);
  j["subject"] = subject;
  j["subspace"] = subspace_id(s);
  j["description"] = subspace_text(s);
  j["from"] = hexf(s.from);
  j["to"] = hexf(s.to);
  j["shard"] = std::to_string(s.shard_k) + "/" + std::to_string(s.shard_n);
  j["shards"] = json::array({j["shard"]});
  j["complete"] = s.shard_n == 1;
  j["first_key"] = r.first_key;
  j["end_key"] = r.last_key;
  j["count"] = r.count;
  j["metric"] = s.op == Op::to_axis_angle ? "axis_angle (normwise axis, angle ulp), f32" : "normwise, f32";
  j["reference"] = "long double (64-bit mantissa) sinl/cosl/atan2l; pair constants MPFR 256 bits";
  j["max_ulp"] = r.max_ulp;
  j["reference_margin_ulp"] = kReferenceMargin;
  j["upper_bound_ulp"] = upper_bound(r.max_ulp);
  j["argmax"] = hexf(r.argmax);
  json in = json::array();
  for (int i = 0; i < argmax_call.in.n; ++i) in.push_back(hexf(argmax_call.in[i]));
  j["argmax_input"] = in;
  j["eval"] = eval_cmd;
  j["histogram"] = {{"le_ulp", json::array()}, {"counts", r.hist}};
  for (double e : histogram_edges()) j["histogram"]["le_ulp"].push_back(std::isinf(e) ? json("inf") : json(e));
  j["histogram"]["le_ulp"].push_back("nan");
  j["threads"] = s.threads;
  j["seconds"] = r.seconds;
  return j;
}

// Write text to path atomically: a temporary in the same directory, then rename.
inline void write_atomic(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) throw std::runtime_error("cannot write " + tmp);
    o << text;
    o.flush();
    if (!o) throw std::runtime_error("write failed: " + tmp);
  }
  fs::rename(tmp, p);
}

inline json read_json(const std::string& path) {
  std::ifstream i(path);
  if (!i) throw SweepError("cannot read " + path);
  try {
    return json::parse(i);
  } catch (const json::exception& e) {
    throw SweepError(path + ": not JSON: " + e.what());
  }
}

// Merge shard results of ONE sweep (same op, subject, subspace, range):
// counts and histograms add, the maximum is the maximum (ties: lowest input),
// the key ranges must be disjoint. Returns the merged object.
inline json merge(const std::vector<json>& parts) {
  if (parts.empty()) throw SweepError("--merge needs at least one file");
  json m = parts[0];
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
  m["shards"] = json::array();
  std::uint64_t count = 0;
  std::vector<std::uint64_t> hist(m["histogram"]["counts"].size(), 0);
  double mx = -1;
  for (const auto& p : parts) {
    for (const char* k : {"op", "subject", "subspace", "from", "to"})
      if (p.at(k) != m.at(k))
        throw SweepError(std::string("cannot merge different sweeps: '") + k + "' differs (" + p.at(k).dump() + " vs " +
                         m.at(k).dump() + ")");
    const std::uint64_t a = p.at("first_key"), b = p.at("end_key");
    for (const auto& [x, y] : ranges)
      if (a < y && x < b) throw SweepError("shards overlap (shard " + p.at("shard").get<std::string>() + " given twice?)");
    ranges.emplace_back(a, b);
    count += p.at("count").get<std::uint64_t>();
    const auto& h = p.at("histogram").at("counts");
    if (h.size() != hist.size()) throw SweepError("histograms differ in shape");
    for (std::size_t i = 0; i < hist.size(); ++i) hist[i] += h[i].get<std::uint64_t>();
    const double v = p.at("max_ulp");
    if (v > mx || (v == mx && p.at("first_key").get<std::uint64_t>() < m.at("first_key").get<std::uint64_t>())) {
      mx = v;
      for (const char* k : {"argmax", "argmax_input", "eval"}) m[k] = p.at(k);
    }
    for (const auto& s : p.at("shards")) m["shards"].push_back(s);
    m["seconds"] = std::max(m.value("seconds", 0.0), p.value("seconds", 0.0));
  }
  std::sort(ranges.begin(), ranges.end());
  m["count"] = count;
  m["histogram"]["counts"] = hist;
  m["max_ulp"] = mx;
  m["upper_bound_ulp"] = upper_bound(mx);
  m["first_key"] = ranges.front().first;
  m["end_key"] = ranges.back().second;
  bool contiguous = true;
  for (std::size_t i = 1; i < ranges.size(); ++i) contiguous = contiguous && ranges[i].first == ranges[i - 1].second;
  // complete: the shards cover the whole range [from, to] without gaps.
  const std::uint64_t full_a = key_of(std::strtof(m.at("from").get<std::string>().c_str(), nullptr));
  const std::uint64_t full_b = std::uint64_t(key_of(std::strtof(m.at("to").get<std::string>().c_str(), nullptr))) + 1;
  m["complete"] = contiguous && ranges.front().first == full_a && ranges.back().second == full_b;
  m["shard"] = "merged";
  return m;
}

// Insert or replace (same op, subject, subspace) in the JSON array at path.
inline void upsert(const std::string& path, const json& result) {
  json arr = json::array();
  if (std::filesystem::exists(path)) {
    arr = read_json(path);
    if (!arr.is_array()) throw SweepError(path + " is not a JSON array");
  }
  bool replaced = false;
  for (auto& e : arr)
    if (e.value("op", "") == result["op"] && e.value("subject", "") == result["subject"] &&
        e.value("subspace", "") == result["subspace"]) {
      e = result;
      replaced = true;
    }
  if (!replaced) arr.push_back(result);
  write_atomic(path, arr.dump(2) + "\n");
}

}  // namespace qc::sweep
