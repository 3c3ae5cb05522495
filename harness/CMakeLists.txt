# qc_harness: op table, values, metrics, reference dispatch, checks, budgets.
add_library(qc_harness STATIC
  reference.cpp
  fastref.cpp
  check.cpp
  budgets.cpp
  generators.cpp
  shrink.cpp
)
target_include_directories(qc_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(qc_harness PRIVATE QC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(qc_harness PUBLIC qc qc_reference)
# Error-free transformations (Dekker's product, TwoSum) need every operation
# rounded separately: no contraction into fma, whatever the flags.
set_source_files_properties(fastref.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")
# The per-sample structs (Values, RefResult, fastref's accumulators and
# groups: 100-400 bytes each) are zeroed on every checked sample; GCC's
# generic x86-64 tuning does that with `rep stos`, whose start-up cost
# showed as ~7% of a mul sample in perf. Plain stores instead: bench
# --qc_throughput, four interleaved A/B runs (2026-12-20, Zen 3), 4-9% less
# time per sample for mul, rotate, to_matrix and nlerp, both subjects.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(qc_harness PRIVATE -mstringop-strategy=unrolled_loop)
endif()
