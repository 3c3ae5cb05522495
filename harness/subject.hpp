// The interface every implementation under test presents: a named library at
// one precision, with one entry per op (or per variant of an op) it supports.
// Unsupported ops are declared with a reason, never faked.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "harness/ops.hpp"
#include "harness/values.hpp"

namespace qc::harness {

// Evaluates one call; the inputs are exact values of the subject's type.
using EntryFn = Values (*)(const Call&);

struct Entry {
  Op op;
  std::string_view variant;  // "" for the main entry; e.g. "mix" for glm::mix as slerp
  std::string_view calls;    // what it calls, e.g. "glm::slerp(x, y, a)"
  EntryFn fn;
  // Euler ops: bit i set when qc::euler_order(i) is supported (GLM's quat(vec3)
  // constructor, for one, supports only extrinsic "xyz").
  std::uint32_t orders = all_orders;
  // What a reader of the report must know about this entry (e.g. GLM's lerp:
  // "no shorter-arc selection"); empty for most entries.
  std::string_view notes{};
  static constexpr std::uint32_t all_orders = (1u << euler_order_count) - 1u;
  bool supports(EulerOrder o) const { return !spec(op).takes_order || ((orders >> index_of(o)) & 1u) != 0; }
  // Entry id as used on the command line and in reports: "slerp" or "slerp:mix".
  std::string id() const {
    std::string s(spec(op).name);
    if (!variant.empty()) (s += ':') += variant;
    return s;
  }
};

struct Unsupported {
  Op op;
  std::string_view reason;
};

struct Subject {
  std::string_view library;  // "qc", "eigen", "glm", "naive", ...
  Precision precision;
  std::string version;  // library version string, for run metadata
  std::vector<Entry> entries;
  std::vector<Unsupported> unsupported;
  // When false, this subject's findings are reported, never fail a run
  // (peers such as Eigen and GLM); our own subjects set true.
  bool gating = false;

  std::string name() const { return std::string(library) + "<" + std::string(type_name(precision)) + ">"; }
  const Entry* find(std::string_view entry_id) const {
    for (const auto& e : entries)
      if (e.id() == entry_id) return &e;
    return nullptr;
  }
};

// Every registered subject (generated registry, see subjects/CMakeLists.txt).
const std::vector<Subject>& all_subjects();
const Subject* find_subject(std::string_view name);

}  // namespace qc::harness
