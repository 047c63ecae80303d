# Qt Designer custom-widget plugin: PolyIsoWidget in Designer's widget box ("PolyIso" group),
# its properties editable in the property editor, and loadable by QUiLoader at run time.
find_package(Qt6 QUIET COMPONENTS UiPlugin)
if(NOT Qt6UiPlugin_FOUND)
  message(STATUS "PolyIso: Qt6 UiPlugin (Debian qt6-tools-dev) not found; the Designer plugin is not built")
  return()
endif()

add_library(polyiso_designer MODULE polyisodesignerplugin.cpp polyisodesignerplugin.h)
set_target_properties(polyiso_designer PROPERTIES
  AUTOMOC ON
  OUTPUT_NAME polyiso-designer
  # Designer and QUiLoader look in <plugin path>/designer; tests point QUiLoader here.
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/plugins/designer"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(polyiso_designer PRIVATE PolyIso::Widget Qt6::UiPlugin Qt6::Widgets)
polyiso_warnings(polyiso_designer)

# Installed under <prefix>/<libdir>/qt6/plugins/designer, beside Qt's own plugins when the
# prefix is Qt's (/usr); otherwise add <prefix>/<libdir>/qt6/plugins to QT_PLUGIN_PATH. The
# RUNPATH finds libpolyiso-widget in <prefix>/<libdir>, wherever the prefix is moved to.
include(GNUInstallDirs)
set(POLYISO_INSTALL_DESIGNERDIR "${CMAKE_INSTALL_LIBDIR}/qt6/plugins/designer" CACHE STRING
    "Where the Qt Designer plugin is installed (relative to the prefix)")
file(RELATIVE_PATH _polyiso_plugin_to_lib "/${POLYISO_INSTALL_DESIGNERDIR}" "/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(polyiso_designer PROPERTIES INSTALL_RPATH "$ORIGIN/${_polyiso_plugin_to_lib}")
install(TARGETS polyiso_designer LIBRARY DESTINATION "${POLYISO_INSTALL_DESIGNERDIR}" COMPONENT PolyIso_Designer)
