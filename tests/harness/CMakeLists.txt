# Unit tests of harness/: metrics, the budgets parser, the generators.
add_executable(qc_harness_tests test_metrics.cpp test_budgets.cpp test_generators.cpp)
target_include_directories(qc_harness_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_harness_tests PRIVATE qc_subjects qc_harness GTest::gtest_main)
gtest_discover_tests(qc_harness_tests TEST_PREFIX "harness." PROPERTIES LABELS "harness;unit" TIMEOUT 120)
# The fast double-double reference path against MPFR (>= 100k inputs per op).
add_executable(qc_fastref_tests test_fastref.cpp)
target_include_directories(qc_fastref_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_fastref_tests PRIVATE qc_subjects qc_harness GTest::gtest_main)
gtest_discover_tests(qc_fastref_tests TEST_PREFIX "harness." PROPERTIES LABELS "harness;unit" TIMEOUT 300)
# The validated (not proven) error bounds of src/ (slerp, from_matrix) against MPFR.
add_executable(qc_certified_bounds_tests test_certified_bounds.cpp)
target_include_directories(qc_certified_bounds_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_certified_bounds_tests PRIVATE qc_subjects qc_harness GTest::gtest_main)
gtest_discover_tests(qc_certified_bounds_tests TEST_PREFIX "harness." PROPERTIES LABELS "harness;unit" TIMEOUT 300)
# harness/shrink and the value shrinking of the property suites' draw().
add_executable(qc_shrink_tests test_shrink.cpp ${PROJECT_SOURCE_DIR}/properties/common.cpp)
target_include_directories(qc_shrink_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_shrink_tests PRIVATE qc_subjects qc_harness rapidcheck rapidcheck_gtest GTest::gtest_main)
gtest_discover_tests(qc_shrink_tests TEST_PREFIX "harness." PROPERTIES LABELS "harness;unit" TIMEOUT 120)
# The gate shrinks a failing cell's sample: the negative controls' findings
# shrink to these inputs (naive<float>: the seed's trace formula, its LERP).
add_test(NAME harness.gate_shrinks_naive_from_matrix COMMAND ${CMAKE_COMMAND} -DEXPECT=1
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--subjects;naive<float>;--gating;naive<float>;--entries;from_matrix;--classes;half_turn;--cases;64"
  "-DMATCH=shrunk in [0-9]+ steps.*eval       quatcheck eval 'naive<float>' from_matrix -0x1p\\+0 0x0p\\+0 0x0p\\+0 0x0p\\+0 0x1p\\+0 0x0p\\+0 0x0p\\+0 0x0p\\+0 -0x1p\\+0"
  -P ${PROJECT_SOURCE_DIR}/properties/expect_exit.cmake)
add_test(NAME harness.gate_shrinks_naive_nlerp COMMAND ${CMAKE_COMMAND} -DEXPECT=1
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--subjects;naive<float>;--gating;naive<float>;--entries;nlerp;--classes;near_antipodal;--cases;64"
  "-DMATCH=finding beyond_cap.*shrunk in [0-9]+ steps.*eval       quatcheck eval 'naive<float>' nlerp 0x0p\\+0 0x0p\\+0 0x0p\\+0 -0x1p\\+0 0x0p\\+0 0x0p\\+0 0x0p\\+0 0x1p\\+0 0x1p\\+0"
  -P ${PROJECT_SOURCE_DIR}/properties/expect_exit.cmake)
set_tests_properties(harness.gate_shrinks_naive_from_matrix harness.gate_shrinks_naive_nlerp
  PROPERTIES LABELS "harness;gate" TIMEOUT 120)
