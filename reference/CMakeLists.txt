# qc_reference: header-only multiprecision reference over Boost.Multiprecision + MPFR.
add_library(qc_reference INTERFACE)
target_include_directories(qc_reference INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${MPFR_INCLUDE_DIR})
target_link_libraries(qc_reference INTERFACE Boost::headers ${MPFR_LIBRARY} ${GMP_LIBRARY})
