# bench/: Google Benchmark of qc against Eigen and GLM (quatcheck_bench), the
# suite-throughput benchmarks (--qc_throughput), and the tests of the sweep
# command and its fast reference.
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

add_executable(quatcheck_bench quatcheck_bench.cpp throughput.cpp)
target_include_directories(quatcheck_bench PRIVATE ${PROJECT_SOURCE_DIR})
# Eigen and GLM are imported targets: their headers are SYSTEM (no -Werror on them).
target_link_libraries(quatcheck_bench PRIVATE qc Eigen3::Eigen glm::glm benchmark::benchmark Threads::Threads)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _qc_bt)
target_compile_definitions(quatcheck_bench PRIVATE
  QC_BENCH_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_qc_bt}}"
  QC_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  GLM_ENABLE_EXPERIMENTAL)
# Throughput needs the harness's generators and the subjects.
if(TARGET qc_subjects AND EXISTS ${PROJECT_SOURCE_DIR}/harness/generators.cpp)
  target_link_libraries(quatcheck_bench PRIVATE qc_subjects qc_harness)
  target_compile_definitions(quatcheck_bench PRIVATE QC_BENCH_THROUGHPUT=1)
endif()

# Smoke test: the binary runs (benchmarks are not tests: no time is checked).
add_test(NAME bench_smoke
  COMMAND quatcheck_bench --benchmark_min_time=0.001 "--benchmark_filter=^(mul|rotate|batch_rotate_1xN)/")
set_tests_properties(bench_smoke PROPERTIES LABELS bench)

# The fast long double reference of `quatcheck sweep` against the MPFR reference.
if(TARGET qc_harness)
  add_executable(test_sweep_reference test_sweep_reference.cpp)
  target_include_directories(test_sweep_reference PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(test_sweep_reference PRIVATE qc_harness GTest::gtest_main)
  add_test(NAME sweep_reference COMMAND test_sweep_reference)
endif()

# `quatcheck sweep` usage errors exit 2; a small real sweep, shards and merge work.
if(TARGET quatcheck)
  add_test(NAME sweep_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_cli.sh $<TARGET_FILE:quatcheck>
                                  ${CMAKE_CURRENT_BINARY_DIR}/sweep_cli)
endif()
