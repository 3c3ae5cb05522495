# qc_reference: header-only multiprecision reference over Boost.Multiprecision + MPFR
# (qc::ref, reference/qc/ref/*.hpp; see reference/README.md).
add_library(qc_reference INTERFACE)
target_include_directories(qc_reference INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${MPFR_INCLUDE_DIR})
target_link_libraries(qc_reference INTERFACE qc Boost::headers ${MPFR_LIBRARY} ${GMP_LIBRARY})
