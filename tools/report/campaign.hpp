// Report campaigns: the per-cell accumulator, its exact merge, and the
// results JSON it is stored in (schema: docs/report.md).
//
// A cell is (subject, entry, input class); Euler entries cycle through their
// supported orders per sample (sample k uses the (k mod n)-th supported order)
// and keep a per-order breakdown. Everything in an accumulator merges exactly
// and commutatively -- maxima, integer counts, a fixed-point integer sum,
// histograms, and top lists under a strict total order -- so a campaign gives
// the same bytes whatever the thread count, chunking or sharding.
//
// Header-only: shared by tools/report.cpp and tools/merge.cpp.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/check.hpp"
#include "harness/classes.hpp"
#include "harness/generators.hpp"
#include "harness/metrics.hpp"
#include "harness/subject.hpp"

namespace qc::report {

using json = nlohmann::ordered_json;

inline constexpr int schema_version = 1;

// ---- fine histogram ------------------------------------------------------------
// Buckets of the normwise ULP error of accuracy samples (reference status ok):
//   zero      exactly 0
//   tiny      (0, 2^-40]
//   fine j    (lo_j, hi_j] for j = 1 .. fine_bins, 16 per octave over (2^-40, 2^20]:
//             hi_j = 2^(-40 + floor((j-1)/16)) * T[(j-1) % 16 + 1], T[s] ~= 2^(s/16)
//             (T[16] = 2 exactly, so octave edges are exact powers of two)
//   over_cap  (2^20, inf): beyond harness::ulp_cap, a wrong answer, not accuracy
//   inf, nan
inline constexpr int fine_per_octave = 16;
inline constexpr int fine_min_octave = -40;
inline constexpr int fine_max_octave = 20;
inline constexpr int fine_bins = (fine_max_octave - fine_min_octave) * fine_per_octave;

// T[s] = 2^(s/16) rounded to double, fixed here so every build bins alike.
inline constexpr std::array<double, 17> sub_edges{
    1.0, 0x1.0b5586cf9890fp+0, 0x1.172b83c7d517bp+0, 0x1.2387a6e756238p+0, 0x1.306fe0a31b715p+0,
    0x1.3dea64c123422p+0, 0x1.4bfdad5362a27p+0, 0x1.5ab07dd485429p+0, 0x1.6a09e667f3bcdp+0,
    0x1.7a11473eb0187p+0, 0x1.8ace5422aa0dbp+0, 0x1.9c49182a3f09p+0, 0x1.ae89f995ad3adp+0,
    0x1.c199bdd85529cp+0, 0x1.d5818dcfba487p+0, 0x1.ea4afa2a490dap+0, 2.0};

// Fine bin of x in (2^-40, 2^20]: 1 .. fine_bins.
inline int fine_bin(double x) {
  int e = 0;
  const double m = std::frexp(x, &e);  // x = m 2^e, m in [0.5, 1)
  double y = 2 * m;                    // x = y 2^(e-1), y in [1, 2)
  int oct = e - 1;
  if (y == 1.0) {  // exact power of two: top of the octave below
    y = 2.0;
    --oct;
  }
  int s = 1;
  while (s < 16 && y > sub_edges[static_cast<std::size_t>(s)]) ++s;
  return (oct - fine_min_octave) * fine_per_octave + s;
}

inline double fine_upper(int j) {
  const int oct = fine_min_octave + (j - 1) / fine_per_octave;
  return std::ldexp(sub_edges[static_cast<std::size_t>((j - 1) % fine_per_octave + 1)], oct);
}

// Coarse (display) histogram, unions of fine bins:
//   0, (0,0.5], (0.5,1], (1,2], (2,4], ..., (2^19,2^20], >2^20, inf, nan
inline constexpr int coarse_bins = 2 + 21 + 3;
inline std::vector<std::string> coarse_labels() {
  std::vector<std::string> l{"0", "(0,0.5]", "(0.5,1]"};
  for (int i = 1; i <= 20; ++i) {
    auto p = [](int k) { return k == 0 ? std::string("1") : k == 1 ? std::string("2") : "2^" + std::to_string(k); };
    l.push_back("(" + p(i - 1) + "," + p(i) + "]");
  }
  l.insert(l.end(), {">2^20", "inf", "nan"});
  return l;
}

// ---- exact fixed-point sum -------------------------------------------------------
// The mean is sum / n of the ulps of accuracy samples with ulps <= cap, each
// rounded to a multiple of 2^-32 ulp: integer addition, so it merges exactly.
__extension__ typedef unsigned __int128 u128;

inline std::string u128_str(u128 v) {
  if (v == 0) return "0";
  std::string s;
  while (v) {
    s.insert(s.begin(), char('0' + int(v % 10)));
    v /= 10;
  }
  return s;
}
inline u128 u128_parse(const std::string& s) {
  if (s.empty() || s.size() > 39) throw std::runtime_error("bad fixed-point sum '" + s + "'");
  u128 v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') throw std::runtime_error("bad fixed-point sum '" + s + "'");
    v = v * 10 + static_cast<unsigned>(c - '0');
  }
  return v;
}

// ---- numbers in JSON ---------------------------------------------------------------
// Finite doubles are JSON numbers (shortest round-trip form, so parse + dump is
// exact); inf, -inf and nan, which JSON lacks, are the strings "inf", "-inf", "nan".
inline json num(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}
inline double get_num(const json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  }
  throw std::runtime_error("expected a number, got " + j.dump());
}

// ---- examples and points ------------------------------------------------------------

struct Example {
  std::uint64_t k = 0;  // sample index in the cell
  int order = -1;       // Euler order index, -1 for other ops
  double ulps = 0, angle = 0, feature = 0;
  std::string status, finding, inputs, eval;
};

// Strict total order, "a is worse than b": larger ulps (NaN worst), then lower k.
inline bool worse(const Example& a, const Example& b) {
  const bool an = std::isnan(a.ulps), bn = std::isnan(b.ulps);
  if (an != bn) return an;
  if (!an && a.ulps != b.ulps) return a.ulps > b.ulps;
  return a.k < b.k;
}

inline void keep_top(std::vector<Example>& v, Example e, std::size_t cap) {
  if (v.size() >= cap && !worse(e, v.back())) return;
  v.insert(std::upper_bound(v.begin(), v.end(), e, worse), std::move(e));
  if (v.size() > cap) v.pop_back();
}

// Plot points: the (feature, ulps) of the `points_cap` samples with the
// smallest point_hash(k) (a bottom-k sample: uniform, and mergeable exactly).
// The same k is picked in every subject, so plots compare like with like.
struct Point {
  std::uint64_t k = 0;
  double feature = 0, ulps = 0;
};
inline std::uint64_t point_hash(std::uint64_t k) {
  std::uint64_t z = k + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
inline bool point_before(const Point& a, const Point& b) {
  const auto ha = point_hash(a.k), hb = point_hash(b.k);
  return ha != hb ? ha < hb : a.k < b.k;
}

// Plotted errors keep 4 significant digits (short JSON; plots need no more).
// Features stay exact: pi - angle near a half turn needs all their digits.
inline double round4(double x) {
  if (!std::isfinite(x) || x == 0) return x;
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return std::strtod(b, nullptr);
}

struct OrderStat {
  std::uint64_t n = 0;  // accuracy samples with this order
  double max_ulps = 0;
};

// ---- the accumulator ---------------------------------------------------------------------

// Number of harness::Finding values (none included) and of harness::Status
// values, counted from their name functions so a new kind is picked up.
constexpr int count_findings() {
  int n = 0;
  while (harness::finding_name(static_cast<harness::Finding>(n)) != "?") ++n;
  return n;
}
constexpr int count_statuses() {
  int n = 0;
  while (harness::status_name(static_cast<harness::Status>(n)) != "?") ++n;
  return n;
}
inline constexpr int finding_count = count_findings();
inline constexpr int status_count = count_statuses();
static_assert(finding_count >= 6 && finding_count < 32 && status_count >= 4 && status_count < 16);

struct Limits {
  std::size_t worst = 3, examples = 3, points = 128;
};

struct Acc {
  std::uint64_t samples = 0;
  std::array<std::uint64_t, status_count> status{};
  std::array<std::uint64_t, finding_count> findings{};
  // accuracy: samples whose reference status is ok
  std::uint64_t n = 0, zero = 0, tiny = 0, over_cap = 0, inf = 0, nan = 0;
  std::vector<std::uint64_t> fine = std::vector<std::uint64_t>(static_cast<std::size_t>(fine_bins) + 1, 0);
  u128 sum_fixed = 0;     // sum of round(ulps * 2^32) over accuracy samples with ulps <= cap
  std::uint64_t sum_n = 0;
  double max_ulps = 0;     // over accuracy samples, NaN excluded (counted in nan)
  double max_angle = -1;   // radians, over accuracy samples with an angle; -1 = none
  std::vector<Example> worst;
  std::array<std::vector<Example>, finding_count> examples;
  std::vector<Point> points;
  std::map<int, OrderStat> orders;

  void add_ulps(double u) {
    ++n;
    if (std::isnan(u)) {
      ++nan;
      return;
    }
    max_ulps = std::max(max_ulps, u);
    if (u == 0) ++zero;
    else if (std::isinf(u)) ++inf;
    else if (u > harness::ulp_cap) ++over_cap;
    else if (u <= std::ldexp(1.0, fine_min_octave)) ++tiny;
    else ++fine[static_cast<std::size_t>(fine_bin(u))];
    if (u <= harness::ulp_cap) {
      sum_fixed += static_cast<u128>(std::llround(std::ldexp(u, 32)));
      ++sum_n;
    }
  }

  void merge(const Acc& o, const Limits& lim) {
    samples += o.samples;
    for (int i = 0; i < status_count; ++i) status[static_cast<std::size_t>(i)] += o.status[static_cast<std::size_t>(i)];
    for (int i = 0; i < finding_count; ++i) findings[static_cast<std::size_t>(i)] += o.findings[static_cast<std::size_t>(i)];
    n += o.n;
    zero += o.zero;
    tiny += o.tiny;
    over_cap += o.over_cap;
    inf += o.inf;
    nan += o.nan;
    for (std::size_t j = 0; j < fine.size(); ++j) fine[j] += o.fine[j];
    sum_fixed += o.sum_fixed;
    sum_n += o.sum_n;
    max_ulps = std::max(max_ulps, o.max_ulps);
    max_angle = std::max(max_angle, o.max_angle);
    for (const auto& e : o.worst) keep_top(worst, e, lim.worst);
    for (int f = 0; f < finding_count; ++f)
      for (const auto& e : o.examples[static_cast<std::size_t>(f)]) keep_top(examples[static_cast<std::size_t>(f)], e, lim.examples);
    std::vector<Point> all = points;
    all.insert(all.end(), o.points.begin(), o.points.end());
    std::sort(all.begin(), all.end(), point_before);
    if (all.size() > lim.points) all.resize(lim.points);
    points = std::move(all);
    for (const auto& [oi, s] : o.orders) {
      auto& d = orders[oi];
      d.n += s.n;
      d.max_ulps = std::max(d.max_ulps, s.max_ulps);
    }
  }

  // ---- derived statistics ----
  double mean() const {
    if (sum_n == 0) return 0;
    const double hi = static_cast<double>(static_cast<std::uint64_t>(sum_fixed >> 64));
    const double lo = static_cast<double>(static_cast<std::uint64_t>(sum_fixed));
    return std::ldexp(hi * 0x1p64 + lo, -32) / static_cast<double>(sum_n);
  }
  // Nearest-rank percentile (rank ceil(p n) from the bottom, NaN sorted last),
  // reported as the upper edge of its fine bin, clamped to the exact maximum:
  // an upper bound within 2^(1/16) (4.4 %) of the true order statistic, exact
  // when it lies in the maximum's bin. Derived from counts only: merges exactly.
  double percentile(double p) const {
    if (n == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(n)));
    std::uint64_t c = zero;
    if (c >= rank) return 0;
    c += tiny;
    if (c >= rank) return std::min(std::ldexp(1.0, fine_min_octave), max_ulps);
    for (int j = 1; j <= fine_bins; ++j) {
      c += fine[static_cast<std::size_t>(j)];
      if (c >= rank) return std::min(fine_upper(j), max_ulps);
    }
    c += over_cap + inf;
    if (c >= rank) return max_ulps;
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::vector<std::uint64_t> coarse() const {
    std::vector<std::uint64_t> h(coarse_bins, 0);
    h[0] = zero;
    h[1] = tiny;
    for (int j = 1; j <= fine_bins; ++j) {
      const int oct = fine_min_octave + (j - 1) / fine_per_octave;  // bin within (2^oct, 2^(oct+1)]
      const int idx = oct < -1 ? 1 : oct + 3;                       // (0.5,1] -> 2, (1,2] -> 3, ...
      h[static_cast<std::size_t>(idx)] += fine[static_cast<std::size_t>(j)];
    }
    h[coarse_bins - 3] = over_cap;
    h[coarse_bins - 2] = inf;
    h[coarse_bins - 1] = nan;
    return h;
  }
  std::uint64_t finding_total() const {
    std::uint64_t t = 0;
    for (int f = 1; f < finding_count; ++f) t += findings[static_cast<std::size_t>(f)];
    return t;
  }
};

// ---- cells -------------------------------------------------------------------------------

struct Cell {
  const harness::Subject* subject = nullptr;
  const harness::Entry* entry = nullptr;
  harness::InputClass cls{};
  std::vector<int> orders;  // Euler entries: the supported order indices, cycled per sample
  std::uint64_t requested = 0;
  Acc acc;
  std::string key() const { return subject->name() + " " + entry->id() + " " + std::string(harness::class_name(cls)); }
};

inline bool is_main_class(harness::InputClass c) {
  return c == harness::InputClass::uniform || c == harness::InputClass::near_identity ||
         c == harness::InputClass::near_half_turn;
}

// One sample of a cell, measured and folded into `acc`.
inline void run_sample(const Cell& cell, std::uint64_t seed, std::uint64_t k, Acc& acc, const Limits& lim) {
  using namespace harness;
  const Op op = cell.entry->op;
  const int oi = cell.orders.empty() ? 0 : cell.orders[static_cast<std::size_t>(k % cell.orders.size())];
  Rng rng = rng_for(seed, op, cell.cls, oi, k);
  Call call = generate(op, cell.cls, cell.subject->precision, rng, oi);
  if (spec(op).takes_order) call.order = euler_order(oi);
  const Measurement m = check(*cell.subject, *cell.entry, call);
  ++acc.samples;
  ++acc.status[static_cast<std::size_t>(m.status)];
  ++acc.findings[static_cast<std::size_t>(m.finding)];
  const bool ok = m.status == Status::ok;
  double feat = std::numeric_limits<double>::quiet_NaN();
  auto example = [&] {
    Example e;
    e.k = k;
    e.order = cell.orders.empty() ? -1 : oi;
    e.ulps = m.ulps;
    e.angle = m.angle;
    e.feature = feat;
    e.status = std::string(status_name(m.status));
    e.finding = std::string(finding_name(m.finding));
    e.inputs = describe_inputs(call);
    e.eval = eval_command(*cell.subject, *cell.entry, call);
    return e;
  };
  if (ok) {
    feat = feature(call);
    acc.add_ulps(m.ulps);
    if (!std::isnan(m.angle)) acc.max_angle = std::max(acc.max_angle, m.angle);
    if (!cell.orders.empty()) {
      auto& s = acc.orders[oi];
      ++s.n;
      if (!std::isnan(m.ulps)) s.max_ulps = std::max(s.max_ulps, m.ulps);
    }
    Example probe;
    probe.k = k;
    probe.ulps = m.ulps;
    if (acc.worst.size() < lim.worst || worse(probe, acc.worst.back())) keep_top(acc.worst, example(), lim.worst);
    if (std::isfinite(feat)) {
      Point p{k, feat, round4(m.ulps)};
      if (acc.points.size() < lim.points || point_before(p, acc.points.back())) {
        acc.points.insert(std::upper_bound(acc.points.begin(), acc.points.end(), p, point_before), p);
        if (acc.points.size() > lim.points) acc.points.pop_back();
      }
    }
  }
  if (m.finding != Finding::none) {
    auto& ex = acc.examples[static_cast<std::size_t>(m.finding)];
    Example probe;
    probe.k = k;
    probe.ulps = m.ulps;
    if (ex.size() < lim.examples || worse(probe, ex.back())) keep_top(ex, example(), lim.examples);
  }
}

// ---- JSON ---------------------------------------------------------------------------------

inline std::string order_name(int oi) { return name_chars(euler_order(oi)).data(); }
inline int order_index(const std::string& s) {
  for (int i = 0; i < euler_order_count; ++i)
    if (order_name(i) == s) return i;
  throw std::runtime_error("unknown Euler order '" + s + "'");
}

inline json example_json(const Example& e) {
  json j;
  j["k"] = e.k;
  if (e.order >= 0) j["order"] = order_name(e.order);
  j["ulps"] = num(e.ulps);
  j["bits"] = num(harness::bits_of_error(e.ulps));
  j["angle_rad"] = num(e.angle);
  j["feature"] = num(e.feature);
  j["status"] = e.status;
  j["finding"] = e.finding;
  j["inputs"] = e.inputs;
  j["eval"] = e.eval;
  return j;
}
inline Example example_from(const json& j) {
  Example e;
  e.k = j.at("k").get<std::uint64_t>();
  e.order = j.contains("order") ? order_index(j.at("order").get<std::string>()) : -1;
  e.ulps = get_num(j.at("ulps"));
  e.angle = get_num(j.at("angle_rad"));
  e.feature = get_num(j.at("feature"));
  e.status = j.at("status").get<std::string>();
  e.finding = j.at("finding").get<std::string>();
  e.inputs = j.at("inputs").get<std::string>();
  e.eval = j.at("eval").get<std::string>();
  return e;
}

inline json acc_json(const Acc& a) {
  json j;
  j["samples"] = a.samples;
  json st = json::object();
  for (int i = 0; i < status_count; ++i)
    st[std::string(harness::status_name(static_cast<harness::Status>(i)))] = a.status[static_cast<std::size_t>(i)];
  j["status"] = st;
  json fd = json::object();
  for (int f = 1; f < finding_count; ++f)
    fd[std::string(harness::finding_name(static_cast<harness::Finding>(f)))] = a.findings[static_cast<std::size_t>(f)];
  j["findings"] = fd;
  json acc;
  acc["n"] = a.n;
  acc["max_ulps"] = num(a.max_ulps);
  acc["mean_ulps"] = num(a.mean());
  acc["p99_ulps"] = num(a.percentile(0.99));
  acc["p99_9_ulps"] = num(a.percentile(0.999));
  acc["max_bits"] = num(a.n ? harness::bits_of_error(a.max_ulps) : 0.0);
  acc["max_angle_rad"] = a.max_angle < 0 ? json(nullptr) : num(a.max_angle);
  acc["histogram"] = a.coarse();
  json fine;
  fine["zero"] = a.zero;
  fine["tiny"] = a.tiny;
  json bins = json::array();
  for (int jb = 1; jb <= fine_bins; ++jb)
    if (a.fine[static_cast<std::size_t>(jb)]) bins.push_back({jb, a.fine[static_cast<std::size_t>(jb)]});
  fine["bins"] = bins;
  fine["over_cap"] = a.over_cap;
  fine["inf"] = a.inf;
  fine["nan"] = a.nan;
  acc["fine"] = fine;
  acc["sum_fixed32"] = u128_str(a.sum_fixed);
  acc["sum_n"] = a.sum_n;
  j["accuracy"] = acc;
  if (!a.orders.empty()) {
    json po = json::object();
    for (const auto& [oi, s] : a.orders) po[order_name(oi)] = {{"n", s.n}, {"max_ulps", num(s.max_ulps)}};
    j["per_order"] = po;
  }
  json w = json::array();
  for (const auto& e : a.worst) w.push_back(example_json(e));
  j["worst"] = w;
  json ex = json::object();
  for (int f = 1; f < finding_count; ++f) {
    const auto& v = a.examples[static_cast<std::size_t>(f)];
    if (v.empty()) continue;
    json arr = json::array();
    for (const auto& e : v) arr.push_back(example_json(e));
    ex[std::string(harness::finding_name(static_cast<harness::Finding>(f)))] = arr;
  }
  j["finding_examples"] = ex;
  json pts = json::array();
  for (const auto& p : a.points) pts.push_back({p.k, num(p.feature), num(p.ulps)});
  j["points"] = pts;
  return j;
}

inline Acc acc_from(const json& j) {
  Acc a;
  a.samples = j.at("samples").get<std::uint64_t>();
  for (int i = 0; i < status_count; ++i)
    a.status[static_cast<std::size_t>(i)] =
        j.at("status").at(std::string(harness::status_name(static_cast<harness::Status>(i)))).get<std::uint64_t>();
  for (int f = 1; f < finding_count; ++f)
    a.findings[static_cast<std::size_t>(f)] =
        j.at("findings").at(std::string(harness::finding_name(static_cast<harness::Finding>(f)))).get<std::uint64_t>();
  std::uint64_t nonnone = 0;
  for (int f = 1; f < finding_count; ++f) nonnone += a.findings[static_cast<std::size_t>(f)];
  if (nonnone > a.samples) throw std::runtime_error("more findings than samples");
  a.findings[0] = a.samples - nonnone;
  const json& acc = j.at("accuracy");
  a.n = acc.at("n").get<std::uint64_t>();
  a.max_ulps = get_num(acc.at("max_ulps"));
  a.max_angle = acc.at("max_angle_rad").is_null() ? -1 : get_num(acc.at("max_angle_rad"));
  const json& fine = acc.at("fine");
  a.zero = fine.at("zero").get<std::uint64_t>();
  a.tiny = fine.at("tiny").get<std::uint64_t>();
  for (const auto& b : fine.at("bins")) {
    const int jb = b.at(0).get<int>();
    if (jb < 1 || jb > fine_bins) throw std::runtime_error("fine bin out of range");
    a.fine[static_cast<std::size_t>(jb)] = b.at(1).get<std::uint64_t>();
  }
  a.over_cap = fine.at("over_cap").get<std::uint64_t>();
  a.inf = fine.at("inf").get<std::uint64_t>();
  a.nan = fine.at("nan").get<std::uint64_t>();
  a.sum_fixed = u128_parse(acc.at("sum_fixed32").get<std::string>());
  a.sum_n = acc.at("sum_n").get<std::uint64_t>();
  std::uint64_t binned = a.zero + a.tiny + a.over_cap + a.inf + a.nan;
  for (auto c : a.fine) binned += c;
  if (binned != a.n || a.n != a.status[0]) throw std::runtime_error("histogram counts do not add up to the accuracy samples");
  if (j.contains("per_order"))
    for (const auto& [name, s] : j.at("per_order").items())
      a.orders[order_index(name)] = {s.at("n").get<std::uint64_t>(), get_num(s.at("max_ulps"))};
  for (const auto& e : j.at("worst")) a.worst.push_back(example_from(e));
  for (const auto& [name, arr] : j.at("finding_examples").items()) {
    int f = -1;
    for (int i = 1; i < finding_count; ++i)
      if (harness::finding_name(static_cast<harness::Finding>(i)) == name) f = i;
    if (f < 0) throw std::runtime_error("unknown finding kind '" + name + "'");
    for (const auto& e : arr) a.examples[static_cast<std::size_t>(f)].push_back(example_from(e));
  }
  for (const auto& p : j.at("points")) a.points.push_back({p.at(0).get<std::uint64_t>(), get_num(p.at(1)), get_num(p.at(2))});
  return a;
}

inline json cell_json(const Cell& c) {
  json j;
  j["subject"] = c.subject->name();
  j["library"] = std::string(c.subject->library);
  j["type"] = std::string(harness::type_name(c.subject->precision));
  j["gating"] = c.subject->gating;
  j["entry"] = c.entry->id();
  j["op"] = std::string(harness::spec(c.entry->op).name);
  j["calls"] = std::string(c.entry->calls);
  if (!c.entry->notes.empty()) j["notes"] = std::string(c.entry->notes);
  j["class"] = std::string(harness::class_name(c.cls));
  j["main_class"] = is_main_class(c.cls);
  if (!c.orders.empty()) {
    json o = json::array();
    for (int oi : c.orders) o.push_back(order_name(oi));
    j["orders"] = o;
  }
  j["samples_requested"] = c.requested;
  j.update(acc_json(c.acc));
  return j;
}

// ---- the campaign ------------------------------------------------------------------------

struct Options {
  std::uint64_t seed = 1;
  std::uint64_t main_samples = 0, other_samples = 0;  // per cell
  std::vector<std::string> subjects, ops, classes;     // filters as given ("" = all)
  Limits limits;
  json to_json() const {
    auto list = [](const std::vector<std::string>& v) { return v.empty() ? json("all") : json(v); };
    return {{"seed", seed},
            {"samples_main_classes", main_samples},
            {"samples_other_classes", other_samples},
            {"main_classes", {"uniform", "near_identity", "near_half_turn"}},
            {"subjects", list(subjects)},
            {"ops", list(ops)},
            {"classes", list(classes)},
            {"worst_per_cell", limits.worst},
            {"examples_per_finding", limits.examples},
            {"points_per_cell", limits.points},
            {"euler_orders", "cycled per sample: sample k uses the (k mod n)-th of the entry's n supported orders"}};
  }
};

struct Shard {
  std::uint64_t index = 0, count = 1;
};

}  // namespace qc::report
