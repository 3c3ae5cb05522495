#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

#include "tools/cli.hpp"

namespace qc::cli {

const harness::Subject& subject_arg(const std::string& name) {
  if (const auto* s = harness::find_subject(name)) return *s;
  std::string known;
  for (const auto& s : harness::all_subjects()) known += " " + s.name();
  throw UsageError("unknown subject '" + name + "'; known subjects:" + known);
}

const harness::Entry& entry_arg(const harness::Subject& s, const std::string& id) {
  if (const auto* e = s.find(id)) return *e;
  for (const auto& u : s.unsupported)
    if (harness::spec(u.op).name == id)
      throw UsageError(s.name() + " does not support '" + id + "': " + std::string(u.reason));
  std::string known;
  for (const auto& e : s.entries) known += " " + e.id();
  throw UsageError("unknown op '" + id + "' for " + s.name() + "; its entries:" + known);
}

EulerOrder order_arg(const std::string& name) {
  for (int i = 0; i < euler_order_count; ++i)
    if (name == name_chars(euler_order(i)).data()) return euler_order(i);
  std::string known;
  for (int i = 0; i < euler_order_count; ++i) (known += ' ') += name_chars(euler_order(i)).data();
  throw UsageError("unknown Euler order '" + name + "' (upper case intrinsic, lower case extrinsic):" + known);
}

// Hexfloat (0x1.8p+0), decimal, inf and nan are all accepted, as by strtod.
double number_arg(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    throw UsageError("malformed number '" + text + "' (expected hexfloat like 0x1.8p-3, decimal, inf or nan)");
  return v;
}

}  // namespace qc::cli
