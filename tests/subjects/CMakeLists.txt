# tests/subjects: conventions of every registered subject, coverage of the op
# table, and the naive negative control. ctest -R '^subjects\.'
add_executable(qc_subjects_tests
  oracle.hpp
  compare.hpp
  test_registry.cpp
  test_conventions.cpp
  test_controls.cpp
  test_flags.cpp
)
target_link_libraries(qc_subjects_tests PRIVATE qc_subjects GTest::gtest_main)
gtest_discover_tests(qc_subjects_tests TEST_PREFIX "subjects." DISCOVERY_TIMEOUT 60)
