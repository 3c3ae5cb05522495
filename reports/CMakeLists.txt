# reports/: the precision report's tests (the report itself is `quatcheck
# report`, tools/report.cpp; its plots are reports/plot.py).

# Run metadata: the flags the build used, for the report's metadata table.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _qc_bt)
set(_qc_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_qc_bt}}")
get_directory_property(_qc_opts DIRECTORY ${PROJECT_SOURCE_DIR} COMPILE_OPTIONS)
string(JOIN " " _qc_opts_s ${_qc_opts})
string(STRIP "${_qc_flags} ${_qc_opts_s}" _qc_flags)
target_compile_definitions(qc_cli PRIVATE QC_CXX_FLAGS="${_qc_flags}" QC_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

# The interpreter with Debian's python3-matplotlib (a pyenv/venv python3 on
# PATH usually lacks it); QC_PYTHON overrides at run time.
find_program(QC_REPORT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT QC_REPORT_PYTHON)
  find_program(QC_REPORT_PYTHON NAMES python3 REQUIRED)
endif()
find_program(QC_CHROMIUM NAMES chromium chromium-browser google-chrome)

set(_qc_test ${CMAKE_CURRENT_SOURCE_DIR}/test_report.sh)
set(_qc_env "QC=$<TARGET_FILE:quatcheck>" "QC_PYTHON=${QC_REPORT_PYTHON}" "QC_SRC=${PROJECT_SOURCE_DIR}"
            "QC_TMP=${CMAKE_CURRENT_BINARY_DIR}/test-tmp")

foreach(t determinism merge bad_input interrupt)
  add_test(NAME report.${t} COMMAND bash ${_qc_test} ${t})
  set_tests_properties(report.${t} PROPERTIES ENVIRONMENT "${_qc_env}" TIMEOUT 180 LABELS report)
endforeach()

if(QC_CHROMIUM)
  add_test(NAME report.browser COMMAND bash ${_qc_test} browser)
  set_tests_properties(report.browser PROPERTIES ENVIRONMENT "${_qc_env};QC_CHROMIUM=${QC_CHROMIUM}" TIMEOUT 180 LABELS report)
endif()
