# libFuzzer targets, one per reader, plus the seed generator (the tests' byte-level writers).
# Configure with clang and -DPOLYISO_FUZZ=ON; scripts/run-fuzzers.sh does all of it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "POLYISO_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(POLYISO_FUZZ_READERS nrrd nifti metaimage mrc cube vdb raw expr dicom tiff vti vtk)
add_custom_target(polyiso_fuzzers)
foreach(reader ${POLYISO_FUZZ_READERS})
  add_executable(fuzz_${reader} fuzz_reader.cpp "${PROJECT_SOURCE_DIR}/tests/io/lsan_suppressions.cpp")
  target_compile_definitions(fuzz_${reader} PRIVATE POLYISO_FUZZ_READER="${reader}")
  target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${reader} PRIVATE polyiso_io)
  add_dependencies(polyiso_fuzzers fuzz_${reader})
endforeach()

find_package(BZip2 REQUIRED)
if(NOT TARGET OpenVDB::openvdb)
  list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
  find_package(OpenVDB REQUIRED)
endif()
find_package(ZLIB REQUIRED)
find_path(NIFTI_SEED_INCLUDE_DIR nifti1.h PATH_SUFFIXES nifti REQUIRED)
find_package(GDCM CONFIG REQUIRED)
find_package(TIFF REQUIRED)
add_executable(polyiso-fuzz-seeds make_seeds.cpp "${PROJECT_SOURCE_DIR}/tests/io/testwriters.cpp"
  "${PROJECT_SOURCE_DIR}/tests/io/formatwriters.cpp")
target_include_directories(polyiso-fuzz-seeds PRIVATE "${PROJECT_SOURCE_DIR}/tests/io")
target_include_directories(polyiso-fuzz-seeds SYSTEM PRIVATE "${NIFTI_SEED_INCLUDE_DIR}")
target_link_libraries(polyiso-fuzz-seeds PRIVATE polyiso_io ZLIB::ZLIB BZip2::BZip2 OpenVDB::openvdb gdcmMSFF TIFF::TIFF)
add_dependencies(polyiso_fuzzers polyiso-fuzz-seeds)
# See widget/io/CMakeLists.txt: TBB's sentinel downcast in OpenVDB code.
set_source_files_properties(make_seeds.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=alignment")
