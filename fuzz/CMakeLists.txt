# fuzz/: one generic libFuzzer target (target.cpp) compiled once per fuzz
# target, each exercising the ops of one op-table family (fuzz/select.hpp).
#
#   any compiler            <target>_replay    standalone replayer (standalone_main.cpp),
#                                              ctest replays fuzz/corpus/<target> and
#                                              fuzz/regressions/<target> with it
#   QC_BUILD_FUZZERS=ON     <target>_fuzzer    libFuzzer binary (clang only); target
#                                              qc_fuzzers builds them all
#
# With QC_BUILD_FUZZERS=ON and no QC_FUZZ_ENGINE, this file instruments the
# libraries the fuzzers link (qc_harness, qc_subjects) with ASan + UBSan +
# float-divide-by-zero + libFuzzer coverage. With QC_FUZZ_ENGINE set (OSS-Fuzz /
# ClusterFuzzLite: -DQC_FUZZ_ENGINE=$LIB_FUZZING_ENGINE), the flags come from
# $CFLAGS/$CXXFLAGS instead and the fuzzers link with QC_FUZZ_ENGINE.
if(NOT TARGET qc_subjects OR NOT TARGET qc_harness)
  message(WARNING "fuzz/: qc_subjects or qc_harness is not defined; fuzz targets skipped")
  return()
endif()

set(QC_FUZZ_ENGINE "" CACHE STRING "Fuzzing engine link flags (OSS-Fuzz: $LIB_FUZZING_ENGINE); empty = our own libFuzzer + sanitizers")

# target  family  selection (fuzz/select.hpp)
set(QC_FUZZ_TARGET_TABLE
  "algebra|algebra|-norm,-normalize"
  "norm|algebra|norm,normalize"
  "rotate|rotate|"
  "matrix|matrix|"
  "axis_angle|axis_angle|"
  "euler|euler|"
  "interpolate|interpolate|"
  "vectors|vectors|"
)
set(QC_FUZZ_TARGETS)
foreach(row IN LISTS QC_FUZZ_TARGET_TABLE)
  string(REPLACE "|" ";" f "${row}")
  list(GET f 0 name)
  list(GET f 1 family)
  list(LENGTH f n)
  set(sel "")
  if(n GREATER 2)
    list(GET f 2 sel)
  endif()
  string(REPLACE ";" "," sel "${sel}")
  list(APPEND QC_FUZZ_TARGETS ${name})
  set(QC_FUZZ_${name}_FAMILY ${family})
  set(QC_FUZZ_${name}_SELECT "${sel}")
endforeach()
set(QC_FUZZ_TARGETS ${QC_FUZZ_TARGETS} PARENT_SCOPE)

# properties/budgets.txt, embedded for runs without the source tree.
set(QC_BUDGETS_FILE ${PROJECT_SOURCE_DIR}/properties/budgets.txt)
set(QC_BUDGETS_TEXT "")
if(EXISTS ${QC_BUDGETS_FILE})
  file(READ ${QC_BUDGETS_FILE} QC_BUDGETS_TEXT)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${QC_BUDGETS_FILE})
endif()
configure_file(budgets_embed.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/budgets_embed.cpp @ONLY)

# ---- instrumentation (fuzz build) -------------------------------------------
set(QC_FUZZ_COMPILE_FLAGS)
set(QC_FUZZ_LINK_FLAGS)
if(QC_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "QC_BUILD_FUZZERS=ON needs clang (libFuzzer); use the 'fuzz' preset")
  endif()
  if(QC_FUZZ_ENGINE STREQUAL "")
    # -O1 and line tables only: the usual fuzzing trade-off, and it keeps the
    # build of the fuzz preset quick (the peers' Eigen/GLM TUs dominate it).
    set(QC_SAN -fsanitize=address,undefined -fno-sanitize-recover=all)
    set(QC_FUZZ_COMPILE_FLAGS ${QC_SAN} -fsanitize=float-divide-by-zero -fsanitize=fuzzer-no-link
                              -fno-omit-frame-pointer -O1 -gline-tables-only)
    set(QC_FUZZ_LINK_FLAGS -fsanitize=fuzzer ${QC_SAN} -fsanitize=float-divide-by-zero)
    # The libraries the fuzzers link are instrumented too, and whatever links
    # them links the sanitizer runtimes.
    foreach(lib qc_harness qc_subjects)
      set_property(TARGET ${lib} APPEND PROPERTY COMPILE_OPTIONS ${QC_FUZZ_COMPILE_FLAGS})
    endforeach()
    foreach(lib qc_harness qc_subjects)
      set_property(TARGET ${lib} APPEND PROPERTY INTERFACE_LINK_OPTIONS ${QC_SAN} -fsanitize=float-divide-by-zero)
    endforeach()
  endif()
  # The harness is the measuring instrument, not the code under test: its
  # divisions by zero (metrics.hpp normwise_error for an all-zero exact
  # result, reported separately) must not stop the fuzzing of src/.
  set_property(TARGET qc_harness APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=float-divide-by-zero)
  # float-divide-by-zero applies to src/ (instantiated in subjects/qc.cpp)
  # and fuzz/, not to the peers (Eigen, GLM, naive,
  # example): their IEEE divisions by zero (e.g. glm::inverse of the zero
  # quaternion) are defined IEEE 754 behaviour, and a trap there would stop
  # every campaign. Also under OSS-Fuzz, whose UBSan flags include it.
  get_target_property(qc_subject_sources qc_subjects SOURCES)
  foreach(f IN LISTS qc_subject_sources)
    if(NOT f MATCHES "(/subjects/qc\\.cpp|registry\\.cpp)$")
      set_property(SOURCE ${f} DIRECTORY ${PROJECT_SOURCE_DIR}/subjects
                   APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=float-divide-by-zero)
    endif()
  endforeach()
  if(NOT QC_FUZZ_ENGINE STREQUAL "")
    separate_arguments(QC_FUZZ_LINK_FLAGS UNIX_COMMAND "${QC_FUZZ_ENGINE}")
  endif()
endif()

# ---- shared core -------------------------------------------------------------
add_library(qc_fuzz_core STATIC fuzz_core.cpp ${CMAKE_CURRENT_BINARY_DIR}/budgets_embed.cpp)
target_include_directories(qc_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_fuzz_core PUBLIC qc_subjects qc_harness)
target_compile_options(qc_fuzz_core PRIVATE ${QC_FUZZ_COMPILE_FLAGS})
# subjects_under_test() for the real fuzzers (objects, so the archive qc_fuzz_core
# that calls it resolves against them); planted_subject.cpp replaces it in tests.
add_library(qc_fuzz_subjects_all OBJECT subjects_all.cpp)
target_link_libraries(qc_fuzz_subjects_all PRIVATE qc_fuzz_core)
target_compile_options(qc_fuzz_subjects_all PRIVATE ${QC_FUZZ_COMPILE_FLAGS})

function(qc_fuzz_executable exe name)
  target_compile_definitions(${exe} PRIVATE QC_FUZZ_FAMILY="${QC_FUZZ_${name}_FAMILY}"
                                            QC_FUZZ_SELECT="${QC_FUZZ_${name}_SELECT}")
  target_link_libraries(${exe} PRIVATE qc_fuzz_core)
endfunction()

set(QC_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(QC_FUZZ_REGRESSIONS ${CMAKE_CURRENT_SOURCE_DIR}/regressions)

if(QC_BUILD_FUZZERS)
  # ---- libFuzzer binaries ----------------------------------------------------
  add_custom_target(qc_fuzzers)
  foreach(t IN LISTS QC_FUZZ_TARGETS)
    add_executable(${t}_fuzzer target.cpp $<TARGET_OBJECTS:qc_fuzz_subjects_all>)
    qc_fuzz_executable(${t}_fuzzer ${t})
    target_compile_options(${t}_fuzzer PRIVATE ${QC_FUZZ_COMPILE_FLAGS})
    target_link_options(${t}_fuzzer PRIVATE ${QC_FUZZ_LINK_FLAGS})
    add_dependencies(qc_fuzzers ${t}_fuzzer)
    add_test(NAME fuzz.${t}.libfuzzer_seeds
             COMMAND ${t}_fuzzer -runs=0 ${QC_FUZZ_CORPUS}/${t} ${QC_FUZZ_REGRESSIONS}/${t})
    set_tests_properties(fuzz.${t}.libfuzzer_seeds PROPERTIES LABELS fuzz)
  endforeach()
  return()  # the replayers and their tests belong to ordinary builds
endif()

# ---- standalone replayers (any compiler) --------------------------------------
foreach(t IN LISTS QC_FUZZ_TARGETS)
  add_executable(${t}_replay target.cpp standalone_main.cpp $<TARGET_OBJECTS:qc_fuzz_subjects_all>)
  qc_fuzz_executable(${t}_replay ${t})
  add_test(NAME fuzz.${t}.replay COMMAND ${t}_replay ${QC_FUZZ_CORPUS}/${t} ${QC_FUZZ_REGRESSIONS}/${t})
  set_tests_properties(fuzz.${t}.replay PROPERTIES LABELS fuzz FAIL_REGULAR_EXPRESSION " [1-9][0-9]* failed")
endforeach()

# ---- negative control: a planted wrong mul must be caught ----------------------
add_executable(fuzz_planted_replay target.cpp planted_subject.cpp standalone_main.cpp)
qc_fuzz_executable(fuzz_planted_replay algebra)
add_test(NAME fuzz.planted.fires
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/planted.sh fires $<TARGET_FILE:fuzz_planted_replay>
                 ${QC_FUZZ_CORPUS}/algebra ${PROJECT_SOURCE_DIR})
add_test(NAME fuzz.planted.report_only
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/planted.sh report_only $<TARGET_FILE:fuzz_planted_replay>
                 ${QC_FUZZ_CORPUS}/algebra ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz.planted.fires fuzz.planted.report_only PROPERTIES LABELS fuzz)

# ---- seed corpus and dictionary generator ---------------------------------------
# cmake --build --preset default --target fuzz_seeds   rewrites fuzz/corpus/*/seed-*
# and fuzz/dict/*.dict; fuzz.seeds.committed checks the committed ones match.
add_executable(qc_fuzz_seedgen seedgen.cpp)
target_include_directories(qc_fuzz_seedgen PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_fuzz_seedgen PRIVATE qc)
set(QC_FUZZ_SEEDGEN_ARGS)
foreach(t IN LISTS QC_FUZZ_TARGETS)
  list(APPEND QC_FUZZ_SEEDGEN_ARGS "${t}:${QC_FUZZ_${t}_FAMILY}:${QC_FUZZ_${t}_SELECT}")
endforeach()
add_custom_target(fuzz_seeds
  COMMAND qc_fuzz_seedgen ${CMAKE_CURRENT_SOURCE_DIR} ${QC_FUZZ_SEEDGEN_ARGS}
  COMMENT "Regenerating fuzz/corpus/*/seed-* and fuzz/dict/*.dict")
add_test(NAME fuzz.seeds.committed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/seeds_committed.sh $<TARGET_FILE:qc_fuzz_seedgen>
                 ${CMAKE_CURRENT_SOURCE_DIR} ${QC_FUZZ_SEEDGEN_ARGS})
set_tests_properties(fuzz.seeds.committed PROPERTIES LABELS fuzz)

# ---- campaign.sh argument checking (exit 2, before any build) -------------------
add_test(NAME fuzz.campaign.bad_args COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/campaign_args.sh
                                             ${CMAKE_CURRENT_SOURCE_DIR}/campaign.sh)
set_tests_properties(fuzz.campaign.bad_args PROPERTIES LABELS fuzz)

# ---- ClusterFuzzLite / OSS-Fuzz build.sh, run locally with clang-14 -------------
find_program(QC_CLANGXX14 clang++-14)
if(QC_CLANGXX14)
  add_test(NAME fuzz.cflite_build COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/cflite_build.sh ${PROJECT_SOURCE_DIR}
                                ${CMAKE_BINARY_DIR}/cflite-work)
  set_tests_properties(fuzz.cflite_build PROPERTIES LABELS fuzz-build TIMEOUT 900)
endif()
