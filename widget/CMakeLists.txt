# PolyIso::Widget: the embeddable QOpenGLWidget (shared library).
include(GenerateExportHeader)

# The widget's framebuffer helpers (GL layer; kept beside the renderer in widget/gl).
add_library(polyiso_gl_present STATIC gl/presenter.cpp gl/presenter.h)
set_target_properties(polyiso_gl_present PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(polyiso_gl_present PUBLIC polyiso_gl)
polyiso_warnings(polyiso_gl_present)

add_library(PolyIsoWidget SHARED
  polyiso/polyisowidget.h polyiso/polyisocamera.h polyiso/polyisotypes.h
  polyisowidget.cpp polyisocamera.cpp
  gridbuilder.cpp gridbuilder.h)
add_library(PolyIso::Widget ALIAS PolyIsoWidget)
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
  PRIVATE polyiso_gl_present polyiso_sources)
# The GL layer also carries the OSMesa context for the tools; the widget never uses it, and
# --as-needed keeps libOSMesa (which exports every gl* symbol) out of the widget's process.
target_link_options(PolyIsoWidget PRIVATE -Wl,--as-needed)
polyiso_warnings(PolyIsoWidget)
