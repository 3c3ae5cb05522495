# Unit tests, one folder per layer: tests/<layer>/CMakeLists.txt.
include(GoogleTest)
foreach(layer src reference harness subjects tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
