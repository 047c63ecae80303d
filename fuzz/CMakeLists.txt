# libFuzzer targets, one per reader, plus the seed generator (the tests' byte-level writers).
# Configure with clang and -DPOLYISO_FUZZ=ON; scripts/run-fuzzers.sh does all of it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "POLYISO_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# libFuzzer's coverage feedback (-fsanitize=fuzzer-no-link) only where the fuzzers' inputs are
# parsed: the readers (polyiso_io), the point-set parsers and the demo's scene JSON. The rest of
# the build the fuzzers share with the sanitizer test run (core, sparse, GL, widget, tests) stays
# uninstrumented: the coverage callbacks on every compare made that run several times slower
# (tst_demo's label-map reconstructions: 58 s with them, 23 s without, under ASan).
set(POLYISO_FUZZ_COVERAGE -fsanitize=fuzzer-no-link)
target_compile_options(polyiso_io PRIVATE ${POLYISO_FUZZ_COVERAGE})
if(TARGET polyiso_scattered)
  set_source_files_properties("${PROJECT_SOURCE_DIR}/widget/scattered/pointset.cpp" "${PROJECT_SOURCE_DIR}/widget/scattered/ply.cpp"
    TARGET_DIRECTORY polyiso_scattered PROPERTIES COMPILE_OPTIONS "${POLYISO_FUZZ_COVERAGE}")
endif()
if(TARGET polyiso_demo_app)
  set_source_files_properties("${PROJECT_SOURCE_DIR}/demo/app/scenejson.cpp"
    TARGET_DIRECTORY polyiso_demo_app PROPERTIES COMPILE_OPTIONS "${POLYISO_FUZZ_COVERAGE}")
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

# The point-set parsers (widget/scattered): text, CSV and PLY, from fuzz_pointset.cpp.
if(TARGET polyiso_scattered)
  foreach(parser points csv ply)
    add_executable(fuzz_${parser} fuzz_pointset.cpp)
    target_compile_definitions(fuzz_${parser} PRIVATE POLYISO_FUZZ_POINTS="${parser}")
    target_compile_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${parser} PRIVATE polyiso_scattered)
    add_dependencies(polyiso_fuzzers fuzz_${parser})
  endforeach()
endif()

# The demo's scene files (demo/app/scenejson), applied to PolyIsoWidgets: fuzz_scene.cpp.
if(TARGET polyiso_demo_app)
  add_executable(fuzz_scene fuzz_scene.cpp scenecheck.h)
  target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_scene PRIVATE polyiso_demo_app)
  add_dependencies(polyiso_fuzzers fuzz_scene)
endif()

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
