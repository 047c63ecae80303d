# polyiso_add_test(NAME SOURCES... LIBS ... [LABELS ...] [TIMEOUT s])
# One Qt Test executable registered with ctest. Test data lives in tests/data
# (POLYISO_TEST_DATA), scratch output goes to the build tree (POLYISO_TEST_OUT).
function(polyiso_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${name} PRIVATE Qt6::Test ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    POLYISO_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    POLYISO_TEST_OUT="${CMAKE_BINARY_DIR}/test-output")
  polyiso_warnings(${name})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  if(POLYISO_SANITIZE OR POLYISO_TSAN)
    math(EXPR T_TIMEOUT "${T_TIMEOUT} * 4") # instrumented code runs 2-10x slower
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()
