# Tests of the multiprecision reference (qc::ref) and its dispatcher.
add_executable(qc_reference_tests
  test_exact.cpp
  test_precision.cpp
  test_round.cpp
)
target_link_libraries(qc_reference_tests PRIVATE qc_harness GTest::gtest_main)
gtest_discover_tests(qc_reference_tests TEST_PREFIX "reference." DISCOVERY_TIMEOUT 60)
