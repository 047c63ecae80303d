# Sparse bricked grids: storage, tiled builds, resolution from an error target, OpenVDB input.
polyiso_add_test(tst_sparsegrid SOURCES tst_sparsegrid.cpp LIBS polyiso_sparse polyiso_io TIMEOUT 120)
polyiso_add_test(tst_sparsebuild SOURCES tst_sparsebuild.cpp LIBS polyiso_sparse TIMEOUT 120)
polyiso_add_test(tst_gpulayout SOURCES tst_gpulayout.cpp LIBS polyiso_sparse TIMEOUT 60)
polyiso_add_test(tst_resolution SOURCES tst_resolution.cpp LIBS polyiso_sparse TIMEOUT 120)
if(NOT TARGET OpenVDB::openvdb)
  list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
  find_package(OpenVDB REQUIRED)
endif()
polyiso_add_test(tst_sparse_vdb SOURCES tst_sparse_vdb.cpp LIBS polyiso_sparse polyiso_io OpenVDB::openvdb TIMEOUT 120)
if(TARGET polyiso-render)
  polyiso_add_test(tst_sparse_cli SOURCES tst_sparse_cli.cpp LIBS Qt6::Core TIMEOUT 300)
  target_compile_definitions(tst_sparse_cli PRIVATE POLYISO_RENDER_EXE="$<TARGET_FILE:polyiso-render>")
  add_dependencies(tst_sparse_cli polyiso-render)
endif()
# The widget's grid builder (widget/gridbuilder.cpp, compiled in: the library hides it) on plain
# std::threads: cancellation, sparse builds and re-bricks where ThreadSanitizer sees every hand-off.
if(TARGET polyiso_sources)
  polyiso_add_test(tst_builder_threads
    SOURCES tst_builder_threads.cpp "${PROJECT_SOURCE_DIR}/widget/gridbuilder.cpp" "${PROJECT_SOURCE_DIR}/widget/gridbuilder.h"
    LIBS polyiso_sources polyiso_sparse Qt6::Core TIMEOUT 300)
  target_include_directories(tst_builder_threads PRIVATE "${PROJECT_SOURCE_DIR}/widget")
endif()
