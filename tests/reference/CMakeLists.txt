# Tests of the multiprecision reference (qc::ref) and its dispatcher.
add_executable(qc_reference_tests
  test_exact.cpp
  test_precision.cpp
  test_round.cpp
  test_atan2.cpp
)
target_link_libraries(qc_reference_tests PRIVATE qc_harness GTest::gtest_main)
gtest_discover_tests(qc_reference_tests TEST_PREFIX "reference." DISCOVERY_TIMEOUT 60)

# Throughput of reference() per op (prints only; no timing assertions).
add_executable(qc_reference_throughput reference_throughput.cpp)
target_link_libraries(qc_reference_throughput PRIVATE qc_harness)
add_test(NAME reference.throughput COMMAND qc_reference_throughput 0.2)
