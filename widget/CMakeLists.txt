# PolyIso::Widget: the embeddable QOpenGLWidget (shared library).
include(GenerateExportHeader)

# The widget's framebuffer helpers (GL layer; kept beside the renderer in widget/gl).
add_library(polyiso_gl_present STATIC gl/presenter.cpp gl/presenter.h)
set_target_properties(polyiso_gl_present PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(polyiso_gl_present PUBLIC polyiso_gl)
polyiso_warnings(polyiso_gl_present)

add_library(PolyIsoWidget SHARED
  polyiso/polyisowidget.h polyiso/polyisocamera.h polyiso/polyisotypes.h
  polyisowidget.cpp polyisowidget_p.cpp polyisowidget_p.h polyisocamera.cpp
  buildcontroller.cpp buildcontroller.h orbitinteractor.cpp orbitinteractor.h
  gridbuilder.cpp gridbuilder.h
  meshexporter.cpp meshexporter.h
  debugview.cpp)
add_library(PolyIso::Widget ALIAS PolyIsoWidget)
# A sanitizer build's library calls its sanitizer's runtime: whoever links it (the installed
# package's users, tests/package's example) links that runtime too.
if(POLYISO_SANITIZE)
  target_link_options(PolyIsoWidget INTERFACE -fsanitize=address,undefined)
elseif(POLYISO_TSAN)
  target_link_options(PolyIsoWidget INTERFACE -fsanitize=thread)
endif()
set_target_properties(PolyIsoWidget PROPERTIES
  OUTPUT_NAME polyiso-widget
  AUTOMOC ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
generate_export_header(PolyIsoWidget
  BASE_NAME POLYISO
  EXPORT_FILE_NAME "${CMAKE_CURRENT_BINARY_DIR}/include/polyiso/polyiso_export.h")
target_include_directories(PolyIsoWidget
  PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>" "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>"
  PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(PolyIsoWidget
  PUBLIC Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets
  PRIVATE polyiso_gl_present polyiso_sources polyiso_sparse)
# The GL layer also carries the OSMesa context for the tools; the widget never uses it, and
# --as-needed keeps libOSMesa (which exports every gl* symbol) out of the widget's process.
target_link_options(PolyIsoWidget PRIVATE -Wl,--as-needed)
polyiso_warnings(PolyIsoWidget)

# ---- Install and CMake package --------------------------------------------------------------
# `cmake --install` puts the shared library (SOVERSION), the public headers and a relocatable
# package config; consumers do find_package(PolyIso) and link PolyIso::Widget. The shaders are
# embedded resources inside the library. The static layers linked PRIVATELY above stay inside
# the .so and their shared libraries (OpenVDB, Teem, nifticlib, muparser, ...) are only its
# run-time dependencies: for a shared library CMake exports just the PUBLIC interface (Qt
# Widgets, OpenGL, OpenGLWidgets), so consumers never have to find them.
# Components: PolyIso_Runtime (the .so), PolyIso_Development (headers, namelink, CMake files).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(POLYISO_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/PolyIso" CACHE STRING
    "Where the PolyIso CMake package files are installed (relative to the prefix)")
set_target_properties(PolyIsoWidget PROPERTIES EXPORT_NAME Widget)
install(TARGETS PolyIsoWidget EXPORT PolyIsoTargets
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT PolyIso_Runtime NAMELINK_COMPONENT PolyIso_Development
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT PolyIso_Runtime
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(FILES polyiso/polyisowidget.h polyiso/polyisocamera.h polyiso/polyisotypes.h
              "${CMAKE_CURRENT_BINARY_DIR}/include/polyiso/polyiso_export.h"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/polyiso" COMPONENT PolyIso_Development)
install(EXPORT PolyIsoTargets NAMESPACE PolyIso:: FILE PolyIsoTargets.cmake
  DESTINATION "${POLYISO_INSTALL_CMAKEDIR}" COMPONENT PolyIso_Development)
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/PolyIsoConfig.cmake.in"
  "${CMAKE_CURRENT_BINARY_DIR}/PolyIsoConfig.cmake"
  INSTALL_DESTINATION "${POLYISO_INSTALL_CMAKEDIR}")
# 0.x: the SOVERSION is the major version, so the same major version is the compatible one.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/PolyIsoConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/PolyIsoConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/PolyIsoConfigVersion.cmake"
  DESTINATION "${POLYISO_INSTALL_CMAKEDIR}" COMPONENT PolyIso_Development)
