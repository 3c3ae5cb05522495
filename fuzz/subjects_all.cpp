// The fuzzers' subjects: every registered subject (all_subjects()), each with
// its own budgets.
#include "fuzz/fuzz_core.hpp"

namespace qc::fuzz {

std::vector<FuzzSubject> subjects_under_test() {
  std::vector<FuzzSubject> out;
  for (const auto& s : harness::all_subjects()) out.push_back({&s, s.name()});
  return out;
}

}  // namespace qc::fuzz
