# Unit tests of the header-only library in src/qc (float and double, TYPED_TEST).
set(QC_SRC_TESTS algebra matrix euler axis_angle interpolate vectors contract interop batch exact trig)
foreach(t IN LISTS QC_SRC_TESTS)
  add_executable(qc_src_test_${t} test_${t}.cpp)
  target_link_libraries(qc_src_test_${t} PRIVATE qc GTest::gtest_main Eigen3::Eigen glm::glm)
  gtest_discover_tests(qc_src_test_${t} TEST_PREFIX "qc_src.${t}." DISCOVERY_TIMEOUT 30)
endforeach()

# The no-SSE2 build of the headers (compile-only: a failure breaks the build).
add_library(qc_src_nosse2_check OBJECT nosse2_check.cpp)
target_link_libraries(qc_src_nosse2_check PRIVATE qc)
target_compile_options(qc_src_nosse2_check PRIVATE -U__SSE2__)
