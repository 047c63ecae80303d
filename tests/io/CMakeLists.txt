# io tests: readers against files the tests write, real files, expressions, bad input, OpenVDB.
find_package(BZip2 REQUIRED)
find_package(ZLIB REQUIRED)
find_path(NIFTI_TEST_INCLUDE_DIR nifti1.h PATH_SUFFIXES nifti REQUIRED)

# Byte-level writers of every format (also used by the fuzzers' seed generator).
add_library(polyiso_io_testwriters STATIC testwriters.cpp testwriters.h)
target_include_directories(polyiso_io_testwriters PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_include_directories(polyiso_io_testwriters SYSTEM PRIVATE "${NIFTI_TEST_INCLUDE_DIR}")
target_link_libraries(polyiso_io_testwriters PUBLIC polyiso_io PRIVATE ZLIB::ZLIB BZip2::BZip2)
polyiso_warnings(polyiso_io_testwriters)

set(IO_LIBS polyiso_io polyiso_io_testwriters)
polyiso_add_test(tst_io_formats SOURCES tst_io_formats.cpp iotest.h lsan_suppressions.cpp LIBS ${IO_LIBS} TIMEOUT 120)
polyiso_add_test(tst_io_real SOURCES tst_io_real.cpp iotest.h lsan_suppressions.cpp LIBS ${IO_LIBS} ZLIB::ZLIB TIMEOUT 120)
polyiso_add_test(tst_io_expr SOURCES tst_io_expr.cpp iotest.h lsan_suppressions.cpp LIBS ${IO_LIBS} TIMEOUT 120)
if(NOT TARGET OpenVDB::openvdb)
  list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
  find_package(OpenVDB REQUIRED)
endif()
polyiso_add_test(tst_io_vdb SOURCES tst_io_vdb.cpp iotest.h lsan_suppressions.cpp LIBS ${IO_LIBS} OpenVDB::openvdb TIMEOUT 120)
if(POLYISO_SANITIZE)
  # See widget/io/CMakeLists.txt: TBB's sentinel downcast in OpenVDB code.
  set_source_files_properties(tst_io_vdb.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=alignment")
endif()
# DICOM, TIFF and VTK writers through the libraries that own those formats (issue 18).
find_package(GDCM CONFIG REQUIRED)
add_library(polyiso_io_formatwriters STATIC formatwriters.cpp formatwriters.h)
target_include_directories(polyiso_io_formatwriters PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(polyiso_io_formatwriters PUBLIC polyiso_io PRIVATE gdcmMSFF)
polyiso_warnings(polyiso_io_formatwriters)
polyiso_add_test(tst_io_dicom SOURCES tst_io_dicom.cpp iotest.h lsan_suppressions.cpp LIBS ${IO_LIBS} polyiso_io_formatwriters TIMEOUT 120)
polyiso_add_test(tst_io_badinput SOURCES tst_io_badinput.cpp iotest.h lsan_suppressions.cpp LIBS ${IO_LIBS} TIMEOUT 120)
target_compile_definitions(tst_io_badinput PRIVATE POLYISO_IO_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz-regressions")
