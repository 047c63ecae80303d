# polyiso_scattered: scattered values and oriented point clouds as smooth fields (RBF, MLS,
# partition of unity), with readers for text, CSV and PLY point files.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)

add_library(polyiso_scattered STATIC
  scattered.cpp scattered.h
  interpolants.h rbf.cpp mls.cpp pu.cpp
  pointset.cpp pointset.h
  ply.cpp ply.h
  kdtree.h)
target_include_directories(polyiso_scattered PUBLIC "${PROJECT_SOURCE_DIR}/widget")
target_link_libraries(polyiso_scattered PUBLIC polyiso_core Eigen3::Eigen nanoflann::nanoflann)
polyiso_warnings(polyiso_scattered)

# Build time and peak memory of every interpolant for 10^3 .. 10^6 points (a table on stdout).
add_executable(polyiso-bench-scattered "${PROJECT_SOURCE_DIR}/demo/bench/scattered_scale.cpp")
target_link_libraries(polyiso-bench-scattered PRIVATE polyiso_scattered)
polyiso_warnings(polyiso-bench-scattered)
