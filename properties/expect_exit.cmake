# cmake -DCMD=<cmd;args> -DEXPECT=<exit code> [-DMATCH=<regex>] -P expect_exit.cmake
# Runs CMD and fails unless it exits with EXPECT (and its output matches MATCH).
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT "${rc}" STREQUAL "${EXPECT}")
  message(FATAL_ERROR "expected exit ${EXPECT}, got ${rc}")
endif()
if(DEFINED MATCH AND NOT "${out}${err}" MATCHES "${MATCH}")
  message(FATAL_ERROR "output does not match '${MATCH}'")
endif()
