# polyiso-bench: speed against error (frame time, build time, GPU bytes next to field and image
# error). Headless: GL through OSMesa, the plot through QPainter on Qt's offscreen platform.
add_executable(polyiso-bench
  main.cpp bench.h measure.cpp report.cpp plot.cpp)
target_include_directories(polyiso-bench PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(polyiso-bench PRIVATE POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(polyiso-bench PRIVATE polyiso_tool_options polyiso_tool_gl polyiso_core polyiso_gl_osmesa polyiso_sources Qt6::Core Qt6::Gui)
polyiso_warnings(polyiso-bench)
# polyiso-bench --interactive runs this one: a real PolyIsoWidget on a display (Xvfb).
add_executable(polyiso-bench-interactive interactive.cpp)
target_compile_definitions(polyiso-bench-interactive PRIVATE POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(polyiso-bench-interactive PRIVATE polyiso_tool_options polyiso_demo_app)
add_dependencies(polyiso-bench polyiso-bench-interactive)
polyiso_warnings(polyiso-bench-interactive)

# polyiso-bench-sparse: sparse bricked grids against dense ones; makes its own OpenVDB level
# set with OpenVDB's tools.
if(NOT TARGET OpenVDB::openvdb)
  list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
  find_package(OpenVDB REQUIRED)
endif()
add_executable(polyiso-bench-sparse sparse_bench.cpp)
target_compile_definitions(polyiso-bench-sparse PRIVATE POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(polyiso-bench-sparse PRIVATE polyiso_tool_options polyiso_tool_gl polyiso_core polyiso_sparse polyiso_gl_osmesa polyiso_sources OpenVDB::openvdb Qt6::Core Qt6::Gui)
polyiso_warnings(polyiso-bench-sparse)

# polyiso-bench-reconstruct: every reconstruction of a sampled volume, speed against error
# (CPU only).
add_executable(polyiso-bench-reconstruct reconstruct_bench.cpp)
target_compile_definitions(polyiso-bench-reconstruct PRIVATE POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(polyiso-bench-reconstruct PRIVATE polyiso_tool_options polyiso_core polyiso_sources Qt6::Core)
polyiso_warnings(polyiso-bench-reconstruct)


# polyiso-bench-scattered: build time and peak memory of every interpolant for 10^3 .. 10^6
# points (a table on stdout); with --fidelity, the surface each method renders against the true
# one.
add_executable(polyiso-bench-scattered scattered_scale.cpp scattered_fidelity.cpp scattered_fidelity.h scattered_shapes.cpp scattered_shapes.h)
target_compile_definitions(polyiso-bench-scattered PRIVATE POLYISO_POINTS_DIR="${PROJECT_SOURCE_DIR}/tests/data/points")
target_link_libraries(polyiso-bench-scattered PRIVATE polyiso_tool polyiso_scattered)
polyiso_warnings(polyiso-bench-scattered)
