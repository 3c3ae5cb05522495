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
