# Tests: Qt Test executables, all run by ctest.
include(PolyIsoTesting)

add_subdirectory(common)
add_subdirectory(core)
foreach(part io scattered gl widget demo package sparse bench)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
