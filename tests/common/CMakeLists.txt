# Helpers shared by the frame tests (gl, widget, demo, package): one frame diff, one hit rule.
add_library(polyiso_framecompare STATIC framecompare.cpp framecompare.h)
target_include_directories(polyiso_framecompare PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(polyiso_framecompare PUBLIC polyiso_core Qt6::Gui)
target_compile_definitions(polyiso_framecompare PRIVATE POLYISO_TEST_OUT="${CMAKE_BINARY_DIR}/test-output")
polyiso_warnings(polyiso_framecompare)
