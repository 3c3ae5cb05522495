// Which ops a fuzz target exercises: the ops of one family of the op table
// (OpSpec::family), optionally narrowed by a selection string:
//   ""                 every op of the family
//   "norm,normalize"   only these (each must belong to the family)
//   "-norm,-normalize" every op of the family except these
// so a new op of a family joins its target with no edit to fuzz/.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "harness/ops.hpp"

namespace qc::fuzz {

// nullopt (with `error` set) when a named op is unknown or not in the family.
inline std::optional<std::vector<const harness::OpSpec*>> select_ops(std::string_view family,
                                                                     std::string_view selection, std::string& error) {
  std::vector<std::string_view> only, except;
  std::size_t at = 0;
  while (at <= selection.size()) {
    const std::size_t comma = std::min(selection.find(',', at), selection.size());
    std::string_view tok = selection.substr(at, comma - at);
    at = comma + 1;
    if (tok.empty()) continue;
    auto& list = tok.front() == '-' ? except : only;
    if (tok.front() == '-') tok.remove_prefix(1);
    const auto op = harness::find_op(tok);
    if (!op || harness::spec(*op).family != family) {
      error = "op '" + std::string(tok) + "' is not in family '" + std::string(family) + "'";
      return std::nullopt;
    }
    list.push_back(tok);
  }
  std::vector<const harness::OpSpec*> ops;
  for (const auto& s : harness::op_table) {
    if (s.family != family) continue;
    if (!only.empty() && std::find(only.begin(), only.end(), s.name) == only.end()) continue;
    if (std::find(except.begin(), except.end(), s.name) != except.end()) continue;
    ops.push_back(&s);
  }
  if (ops.empty()) {
    error = "no op selected from family '" + std::string(family) + "'";
    return std::nullopt;
  }
  return ops;
}

}  // namespace qc::fuzz
