// The quatcheck command line: one file per command, each registering a CLI11
// subcommand. Usage errors (bad flags, unknown subject/op, malformed numbers)
// throw UsageError and exit with status 2.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

#include "harness/subject.hpp"
#include "harness/values.hpp"

namespace qc::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Each command sets `rc` to its exit status.
void add_eval(CLI::App& app, int& rc);
void add_gate(CLI::App& app, int& rc);
void add_report(CLI::App& app, int& rc);
void add_merge(CLI::App& app, int& rc);
void add_sweep(CLI::App& app, int& rc);
void add_list(CLI::App& app, int& rc);

// Shared parsing with messages that name the accepted values.
const harness::Subject& subject_arg(const std::string& name);
const harness::Entry& entry_arg(const harness::Subject& s, const std::string& id);
EulerOrder order_arg(const std::string& name);
double number_arg(const std::string& text);

}  // namespace qc::cli
