#include <cstdio>

#include "harness/classes.hpp"
#include "tools/cli.hpp"

namespace qc::cli {

void add_list(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("list", "List subjects with their entries, the ops, and the input classes");
  cmd->callback([&rc] {
    std::printf("ops:\n");
    for (const auto& s : harness::op_table) std::printf("  %-18s %s\n", std::string(s.name).c_str(), std::string(s.summary).c_str());
    std::printf("subjects:\n");
    for (const auto& s : harness::all_subjects()) {
      std::printf("  %s (%s)%s\n", s.name().c_str(), s.version.c_str(), s.gating ? " [gating]" : "");
      for (const auto& e : s.entries) std::printf("    %-22s %s\n", e.id().c_str(), std::string(e.calls).c_str());
      for (const auto& u : s.unsupported)
        std::printf("    %-22s unsupported: %s\n", std::string(harness::spec(u.op).name).c_str(), std::string(u.reason).c_str());
    }
    std::printf("input classes:");
    for (auto c : harness::class_names) std::printf(" %s", std::string(c).c_str());
    std::printf("\n");
    rc = 0;
  });
}

}  // namespace qc::cli
