# qc_subjects: the implementations under test behind one interface
# (harness/subject.hpp). One adapter file per library, one line per subject:
#   quatcheck_add_subject(<factory> SOURCES <adapter.cpp>)
# The registry (all_subjects(), find_subject()) is generated from those lines.
cmake_path(GET CMAKE_CURRENT_SOURCE_DIR PARENT_PATH QC_SUBJECTS_ROOT)  # the repository root
include(${QC_SUBJECTS_ROOT}/cmake/QuatcheckSubject.cmake)

option(QC_EXAMPLE_SUBJECT "Register examples/user_subject (example<float>)" ON)

set(QC_SUBJECT_REGISTRY ${CMAKE_CURRENT_BINARY_DIR}/registry.cpp)
add_library(qc_subjects STATIC ${QC_SUBJECT_REGISTRY})
target_include_directories(qc_subjects PUBLIC ${QC_SUBJECTS_ROOT})
# Imported targets: Eigen and GLM headers are SYSTEM, their warnings don't fail -Werror.
target_link_libraries(qc_subjects PUBLIC qc_harness qc PRIVATE Eigen3::Eigen glm::glm)
target_compile_definitions(qc_subjects PRIVATE QC_PROJECT_VERSION="${PROJECT_VERSION}")

quatcheck_add_subject(make_subject_qc_float SOURCES qc.cpp)
quatcheck_add_subject(make_subject_qc_double SOURCES qc.cpp)
quatcheck_add_subject(make_subject_eigen_float SOURCES eigen.cpp)
quatcheck_add_subject(make_subject_eigen_double SOURCES eigen.cpp)
quatcheck_add_subject(make_subject_glm_float SOURCES glm.cpp)
quatcheck_add_subject(make_subject_glm_double SOURCES glm.cpp)
quatcheck_add_subject(make_subject_naive_float SOURCES naive.cpp)

if(QC_EXAMPLE_SUBJECT)
  add_subdirectory(${QC_SUBJECTS_ROOT}/examples/user_subject ${CMAKE_CURRENT_BINARY_DIR}/user_subject)
endif()

# Written once every directory has been configured, so a quatcheck_add_subject
# anywhere in the build is included.
set_property(GLOBAL PROPERTY QUATCHECK_SUBJECT_REGISTRY_TEMPLATE ${CMAKE_CURRENT_SOURCE_DIR}/registry.cpp.in)
set_property(GLOBAL PROPERTY QUATCHECK_SUBJECT_REGISTRY_OUTPUT ${QC_SUBJECT_REGISTRY})
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL _quatcheck_write_subject_registry)
