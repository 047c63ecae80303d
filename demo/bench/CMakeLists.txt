# polyiso-bench: speed against error (frame time, build time, GPU bytes next to field and image
# error). Headless: GL through OSMesa, the plot through QPainter on Qt's offscreen platform.
add_executable(polyiso-bench
  main.cpp bench.h measure.cpp report.cpp plot.cpp)
target_include_directories(polyiso-bench PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(polyiso-bench PRIVATE POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(polyiso-bench PRIVATE polyiso_core polyiso_gl_osmesa polyiso_sources Qt6::Core Qt6::Gui)
polyiso_warnings(polyiso-bench)

# Its smoke test lives in tests/bench (tests/CMakeLists.txt has no entry for it, so it is
# added from here, into its own binary folder so that a later add_subdirectory(bench) in
# tests/ stays harmless; enable_testing() has already run at the top level).
if(POLYISO_BUILD_TESTS AND EXISTS "${PROJECT_SOURCE_DIR}/tests/bench/CMakeLists.txt")
  include(PolyIsoTesting)
  add_subdirectory("${PROJECT_SOURCE_DIR}/tests/bench" "${CMAKE_CURRENT_BINARY_DIR}/tests")
endif()
