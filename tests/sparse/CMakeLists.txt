# Sparse bricked grids (issue 9).
polyiso_add_test(tst_sparsegrid SOURCES tst_sparsegrid.cpp LIBS polyiso_sparse polyiso_io TIMEOUT 120)
polyiso_add_test(tst_sparsebuild SOURCES tst_sparsebuild.cpp LIBS polyiso_sparse TIMEOUT 120)
polyiso_add_test(tst_resolution SOURCES tst_resolution.cpp LIBS polyiso_sparse TIMEOUT 120)
if(NOT TARGET OpenVDB::openvdb)
  list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
  find_package(OpenVDB REQUIRED)
endif()
polyiso_add_test(tst_sparse_vdb SOURCES tst_sparse_vdb.cpp LIBS polyiso_sparse polyiso_io OpenVDB::openvdb TIMEOUT 120)
