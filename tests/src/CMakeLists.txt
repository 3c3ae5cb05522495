# Unit tests of the header-only library in src/qc (float and double, TYPED_TEST).
set(QC_SRC_TESTS algebra matrix euler axis_angle interpolate vectors contract interop batch exact trig trig_dd)
foreach(t IN LISTS QC_SRC_TESTS)
  add_executable(qc_src_test_${t} test_${t}.cpp)
  target_link_libraries(qc_src_test_${t} PRIVATE qc GTest::gtest_main Eigen3::Eigen glm::glm)
  gtest_discover_tests(qc_src_test_${t} TEST_PREFIX "qc_src.${t}." DISCOVERY_TIMEOUT 30)
endforeach()

# The no-SSE2 build of the headers (compile-only: a failure breaks the build).
add_library(qc_src_nosse2_check OBJECT nosse2_check.cpp)
target_link_libraries(qc_src_nosse2_check PRIVATE qc)
target_compile_options(qc_src_nosse2_check PRIVATE -U__SSE2__)

# Every op and batch form at -O0 (compile-only): GCC expands the intrinsics
# as macros there, which take only constant expressions as immediates.
add_library(qc_src_o0_check OBJECT o0_check.cpp)
target_link_libraries(qc_src_o0_check PRIVATE qc)
target_compile_options(qc_src_o0_check PRIVATE -O0)

# Every header of src/qc compiles on its own (compile-only, one translation
# unit per header, generated at configure time): a header that leans on what
# another happened to include first breaks the build.
file(GLOB QC_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src/qc/*.hpp)
set(QC_HEADER_TUS)
foreach(h IN LISTS QC_HEADERS)
  string(MAKE_C_IDENTIFIER ${h} id)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/standalone/${id}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include \"${h}\"\n")
  list(APPEND QC_HEADER_TUS ${tu})
endforeach()
add_library(qc_src_standalone_headers OBJECT ${QC_HEADER_TUS})
target_link_libraries(qc_src_standalone_headers PRIVATE qc)

# The same headers and tests under clang (tests/src/clang_syntax.sh), where
# clang is installed (scripts/install-deps.sh installs clang-14).
find_program(QC_CLANGXX NAMES clang++-14 clang++)
if(QC_CLANGXX)
  add_test(NAME qc_src.clang_syntax COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clang_syntax.sh ${QC_CLANGXX}
                                            ${PROJECT_SOURCE_DIR})
endif()
