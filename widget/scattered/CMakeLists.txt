# polyiso_scattered: scattered values and oriented point clouds as smooth fields (RBF, MLS,
# partition of unity), with readers for text, CSV and PLY point files.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
# CGAL 5.5 (header-only, Debian libcgal-dev) for the Poisson peer method: poisson.cpp is the only
# file that includes it and is compiled on its own with CGAL's flags (-frounding-math), so they
# do not reach the other sources; polyiso_scattered takes only CGAL's link dependencies (GMP, MPFR).
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
add_library(polyiso_scattered_poisson OBJECT poisson.cpp poisson.h)
target_include_directories(polyiso_scattered_poisson PRIVATE "${PROJECT_SOURCE_DIR}/widget")
target_compile_definitions(polyiso_scattered_poisson PRIVATE CGAL_EIGEN3_ENABLED)
target_link_libraries(polyiso_scattered_poisson PRIVATE polyiso_core CGAL::CGAL Eigen3::Eigen nanoflann::nanoflann)
polyiso_warnings(polyiso_scattered_poisson)

add_library(polyiso_scattered STATIC
  scattered.cpp scattered.h
  interpolants.h rbf.cpp mls.cpp pu.cpp band.cpp
  pointset.cpp pointset.h
  ply.cpp ply.h
  kdtree.h
  $<TARGET_OBJECTS:polyiso_scattered_poisson>)
target_include_directories(polyiso_scattered PUBLIC "${PROJECT_SOURCE_DIR}/widget")
target_link_libraries(polyiso_scattered PRIVATE $<LINK_ONLY:CGAL::CGAL>)
target_link_libraries(polyiso_scattered PUBLIC polyiso_core Eigen3::Eigen nanoflann::nanoflann)
polyiso_warnings(polyiso_scattered)

