# polyiso_sparse: sparse bricked coefficient grids. Plain C++ + GLM, like the core.
add_library(polyiso_sparse STATIC gpulayout.cpp gpulayout.h sparsegrid.cpp sparsegrid.h sparsebuild.cpp sparsebuild.h resolution.cpp resolution.h)
target_include_directories(polyiso_sparse PUBLIC "${PROJECT_SOURCE_DIR}/widget")
target_link_libraries(polyiso_sparse PUBLIC polyiso_core)
polyiso_warnings(polyiso_sparse)
# Meshing sparse grids (marching cubes over the stored bricks).
target_sources(polyiso_sparse PRIVATE sparsemesh.cpp sparsemesh.h)
