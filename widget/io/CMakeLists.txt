# polyiso_io: field sources (volume file readers, analytic and expression fields).
# Debian's TeemConfig.cmake and NIFTIConfig.cmake are broken (docs/DEPENDENCIES.md), so both are
# found by header + library.
find_path(TEEM_INCLUDE_DIR teem/nrrd.h REQUIRED)
find_library(TEEM_LIBRARY teem REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
find_package(ZLIB REQUIRED)
find_package(muparser CONFIG REQUIRED)
# GDCM's own GDCMConfig.cmake works in Debian 12 (libgdcm-dev 3.0): imported targets gdcmMSFF etc.
find_package(GDCM CONFIG REQUIRED)
find_package(TIFF REQUIRED)
find_package(tinyxml2 CONFIG REQUIRED)
if(NOT TARGET OpenVDB::openvdb)
  list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
  find_package(OpenVDB REQUIRED)
endif()

add_library(polyiso_io STATIC
  open.h open.cpp
  readers.h common.cpp
  nrrd.cpp nifti.cpp metaimage.cpp mrc.cpp cube.cpp vdb.cpp vdbscan.cpp vdbscan.h expr.cpp
  folder.cpp dicom.cpp dicomcheck.cpp dicomcheck.h tiff.cpp vti.cpp)
target_include_directories(polyiso_io PUBLIC "${PROJECT_SOURCE_DIR}/widget")
target_include_directories(polyiso_io SYSTEM PRIVATE "${TEEM_INCLUDE_DIR}" "${NIFTI_INCLUDE_DIR}")
target_link_libraries(polyiso_io
  PUBLIC polyiso_core
  PRIVATE ${TEEM_LIBRARY} ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB muparser::muparser OpenVDB::openvdb
          gdcmMSFF TIFF::TIFF tinyxml2::tinyxml2)
polyiso_warnings(polyiso_io)
if(POLYISO_SANITIZE)
  # TBB's concurrent_hash_map (used by OpenVDB's accessor registry) downcasts a sentinel
  # pointer by design; UBSan's alignment check would abort on it in every OpenVDB user.
  set_source_files_properties(vdb.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=alignment")
endif()

