# Property suites (RapidCheck over GoogleTest) and the validation gate tests.
#   ctest -L properties        the RapidCheck properties (RC_PARAMS for depth)
#   ctest -L gate              the gate and its negative controls
#   ctest -L seed              the seed-document claims
# Deeper: RC_PARAMS="max_success=5000" QC_GATE_CASES=4096 ctest -L "properties|gate"
include(GoogleTest)
add_executable(qc_properties
  main.cpp
  common.cpp
  accuracy.cpp
  structure.cpp
  seed_claims.cpp
)
target_include_directories(qc_properties PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_properties PRIVATE qc_subjects qc_harness rapidcheck rapidcheck_gtest GTest::gtest)
gtest_discover_tests(qc_properties
  TEST_PREFIX "props."
  PROPERTIES LABELS "properties" TIMEOUT 300
  DISCOVERY_TIMEOUT 60)

set(QC_GATE $<TARGET_FILE:quatcheck>)
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)

# The CI gate: fixed seed, every subject, JUnit next to the build.
add_test(NAME gate.ci COMMAND quatcheck gate --jobs 2 --junit ${CMAKE_CURRENT_BINARY_DIR}/gate-junit.xml)
set_tests_properties(gate.ci PROPERTIES LABELS "gate" TIMEOUT 900)

# Negative controls: the gate must FAIL (exit 1) ...
# ... naive<float> made gating: the seed's trace formula at/near 180 degrees,
add_test(NAME gate.negative.naive_from_matrix COMMAND ${CMAKE_COMMAND} -DEXPECT=1
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--subjects;naive<float>;--gating;naive<float>;--entries;from_matrix;--classes;near_half_turn,half_turn;--cases;64"
  -P ${EXPECT})
# ... and its LERP without shorter-arc selection.
add_test(NAME gate.negative.naive_nlerp COMMAND ${CMAKE_COMMAND} -DEXPECT=1
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--subjects;naive<float>;--gating;naive<float>;--entries;nlerp;--classes;near_antipodal,uniform;--cases;64"
  -P ${EXPECT})
# ... a lowered budget makes it fail for qc.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/lowered-budgets.txt "cap 1048576\n[qc<float>]\nmul uniform 0.0\n")
add_test(NAME gate.negative.lowered_budget COMMAND ${CMAKE_COMMAND} -DEXPECT=1
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--subjects;qc<float>;--entries;mul;--classes;uniform;--cases;64;--budgets;${CMAKE_CURRENT_BINARY_DIR}/lowered-budgets.txt"
  -DMATCH=budget -P ${EXPECT})
# Usage errors exit 2: malformed budgets (with its line), unknown subject/class, bad --cases.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/malformed-budgets.txt "cap 1048576\n[qc<float>]\nmul uniform -1\n")
add_test(NAME gate.usage.malformed_budgets COMMAND ${CMAKE_COMMAND} -DEXPECT=2
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--subjects;qc<float>;--cases;4;--budgets;${CMAKE_CURRENT_BINARY_DIR}/malformed-budgets.txt"
  "-DMATCH=malformed-budgets.txt:3" -P ${EXPECT})
add_test(NAME gate.usage.unknown_subject COMMAND ${CMAKE_COMMAND} -DEXPECT=2
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--subjects;nope<float>" -P ${EXPECT})
add_test(NAME gate.usage.unknown_class COMMAND ${CMAKE_COMMAND} -DEXPECT=2
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--classes;nope" -P ${EXPECT})
add_test(NAME gate.usage.bad_cases COMMAND ${CMAKE_COMMAND} -DEXPECT=2
  "-DCMD=$<TARGET_FILE:quatcheck>;gate;--cases;0" -P ${EXPECT})
set_tests_properties(gate.negative.naive_from_matrix gate.negative.naive_nlerp gate.negative.lowered_budget
  gate.usage.malformed_budgets gate.usage.unknown_subject gate.usage.unknown_class gate.usage.bad_cases
  PROPERTIES LABELS "gate" TIMEOUT 120)
