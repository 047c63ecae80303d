# Sparse bricked grids (issue 9).
polyiso_add_test(tst_sparsegrid SOURCES tst_sparsegrid.cpp LIBS polyiso_sparse polyiso_io TIMEOUT 120)
polyiso_add_test(tst_resolution SOURCES tst_resolution.cpp LIBS polyiso_sparse TIMEOUT 120)
