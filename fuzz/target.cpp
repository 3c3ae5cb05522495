// The one fuzz target source: compiled once per op family by fuzz/CMakeLists.txt
// with QC_FUZZ_FAMILY="<family>" (harness/ops.hpp OpSpec::family) and
// QC_FUZZ_SELECT (fuzz/select.hpp; usually ""). The ops it exercises come from
// the op table, so adding an op needs no edit here.
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_core.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  qc::fuzz::initialize(QC_FUZZ_FAMILY, QC_FUZZ_SELECT);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return qc::fuzz::test_one(data, size);
}
