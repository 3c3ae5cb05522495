cmake_minimum_required(VERSION 3.25)
project(quatcheck VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(QC_WERROR "Treat warnings as errors" ON)
option(QC_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(QC_BUILD_BENCH "Build Google Benchmark binaries" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(QC_WERROR)
  add_compile_options(-Werror)
endif()

enable_testing()
include(GNUInstallDirs)

# Everything comes from Debian packages (scripts/install-deps.sh); nothing is
# downloaded at configure time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(glm REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_library(MPFR_LIBRARY mpfr REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)
find_path(MPFR_INCLUDE_DIR mpfr.h REQUIRED)

# src/: the production library, header-only.
add_library(qc INTERFACE)
target_include_directories(qc INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# __float128 math (sinq, atan2q) for the rare slow path of slerp (src/qc/exact.hpp).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_link_libraries(qc INTERFACE quadmath)
endif()

# reference/: the multiprecision reference (Boost.Multiprecision over MPFR).
add_subdirectory(reference)
# harness/: op table, values, metrics, reference dispatch, budgets.
add_subdirectory(harness)
# subjects/: the implementations under test behind one interface.
add_subdirectory(subjects)
# tools/: the quatcheck command line (eval, gate, report, sweep, merge, ...).
add_subdirectory(tools)
# tests/: unit tests of src/, reference/, harness/ and subjects/.
add_subdirectory(tests)
# properties/: RapidCheck property suites and the validation gate.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/properties/CMakeLists.txt)
  add_subdirectory(properties)
endif()
# fuzz/: libFuzzer targets and their standalone replay build.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
# bench/: Google Benchmark against Eigen and GLM.
if(QC_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# reports/: report generation helpers and the browser test.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reports/CMakeLists.txt)
  add_subdirectory(reports)
endif()
