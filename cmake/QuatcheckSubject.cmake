# quatcheck_add_subject(<factory> SOURCES <file.cpp>...)
#
# Registers one subject (an implementation under test): adds its adapter
# sources to the qc_subjects library (a file already added by an earlier call,
# e.g. one adapter defining the float and double factories, is added once) and
# records <factory>, a function
#   qc::harness::Subject <factory>();   // at global scope
# that the generated registry (subjects/registry.cpp.in) calls to build
# all_subjects(). Callable from any directory of the build, after
# subjects/CMakeLists.txt has been processed; the registry is written at the
# end of configuration, so it sees every call.
include_guard(GLOBAL)

function(quatcheck_add_subject factory)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "SOURCES")
  if(NOT factory MATCHES "^[A-Za-z_][A-Za-z0-9_]*$")
    message(FATAL_ERROR "quatcheck_add_subject: '${factory}' is not a C++ identifier at global scope")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "quatcheck_add_subject(${factory}): SOURCES is required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "quatcheck_add_subject(${factory}): unexpected ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET qc_subjects)
    message(FATAL_ERROR "quatcheck_add_subject(${factory}): qc_subjects is not defined yet (subjects/CMakeLists.txt)")
  endif()
  get_property(factories GLOBAL PROPERTY QUATCHECK_SUBJECT_FACTORIES)
  if(factory IN_LIST factories)
    message(FATAL_ERROR "quatcheck_add_subject: factory ${factory} registered twice")
  endif()
  get_property(added GLOBAL PROPERTY QUATCHECK_SUBJECT_SOURCES)
  set(sources)
  foreach(src IN LISTS ARG_SOURCES)
    get_filename_component(abs "${src}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    if(NOT abs IN_LIST added)
      list(APPEND sources "${abs}")
    endif()
  endforeach()
  if(sources)
    target_sources(qc_subjects PRIVATE ${sources})
    set_property(GLOBAL APPEND PROPERTY QUATCHECK_SUBJECT_SOURCES ${sources})
  endif()
  set_property(GLOBAL APPEND PROPERTY QUATCHECK_SUBJECT_FACTORIES ${factory})
endfunction()

# Writes the registry source from every recorded factory. Called deferred, at
# the end of the top-level directory (see subjects/CMakeLists.txt), with the
# template and output paths in global properties.
function(_quatcheck_write_subject_registry)
  get_property(template GLOBAL PROPERTY QUATCHECK_SUBJECT_REGISTRY_TEMPLATE)
  get_property(output GLOBAL PROPERTY QUATCHECK_SUBJECT_REGISTRY_OUTPUT)
  get_property(factories GLOBAL PROPERTY QUATCHECK_SUBJECT_FACTORIES)
  set(QUATCHECK_SUBJECT_DECLARATIONS "")
  set(QUATCHECK_SUBJECT_CALLS "")
  foreach(f IN LISTS factories)
    string(APPEND QUATCHECK_SUBJECT_DECLARATIONS "qc::harness::Subject ${f}();\n")
    string(APPEND QUATCHECK_SUBJECT_CALLS "      ${f}(),\n")
  endforeach()
  configure_file("${template}" "${output}" @ONLY)
endfunction()
