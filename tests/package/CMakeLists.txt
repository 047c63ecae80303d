# Package tests: the installed CMake package, the Qt Designer plugin, the API docs.

# (1) Install into a temporary prefix, move the prefix, build examples/embed against it with
# find_package(PolyIso), run it under the suite's X display and check its grabbed frame
# against the CPU reference tracer.
polyiso_add_test(tst_package_install SOURCES tst_package_install.cpp
  LIBS PolyIso::Widget polyiso_sources polyiso_core polyiso_framecompare TIMEOUT 300)
target_compile_definitions(tst_package_install PRIVATE
  POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  POLYISO_BUILD_DIR="${CMAKE_BINARY_DIR}"
  POLYISO_CMAKE_COMMAND="${CMAKE_COMMAND}"
  POLYISO_CMAKE_GENERATOR="${CMAKE_GENERATOR}"
  POLYISO_CMAKE_MAKE_PROGRAM="${CMAKE_MAKE_PROGRAM}"
  POLYISO_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  POLYISO_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
  POLYISO_INSTALL_INCLUDEDIR="${CMAKE_INSTALL_INCLUDEDIR}"
  POLYISO_INSTALL_CMAKEDIR="${POLYISO_INSTALL_CMAKEDIR}"
  POLYISO_INSTALL_DESIGNERDIR="${POLYISO_INSTALL_DESIGNERDIR}"
  POLYISO_VERSION="${PROJECT_VERSION}"
  POLYISO_SOVERSION="${PROJECT_VERSION_MAJOR}")
# It installs what these targets build: make sure they are built first.
add_dependencies(tst_package_install PolyIsoWidget)
if(TARGET polyiso_designer)
  add_dependencies(tst_package_install polyiso_designer)
  target_compile_definitions(tst_package_install PRIVATE POLYISO_HAVE_DESIGNER_PLUGIN=1)
endif()

# (2) The Designer plugin: a .ui file loaded with QUiLoader through it (tst_designer_plugin),
# and the widget in Qt Designer's own form editor: widget database, property sheet, saved
# form, uic (tst_designer_editor). QDesignerComponents is declared in QtDesigner's public
# headers; Debian's CMake target for its library (Qt6::DesignerComponentsPrivate) wants the
# private headers, so the library is linked directly (both come with qt6-tools-dev).
if(TARGET polyiso_designer)
  find_package(Qt6 REQUIRED COMPONENTS UiTools Designer)
  polyiso_add_test(tst_designer_plugin SOURCES tst_designer_plugin.cpp
    LIBS PolyIso::Widget Qt6::UiTools Qt6::UiPlugin TIMEOUT 120)
  target_compile_definitions(tst_designer_plugin PRIVATE
    POLYISO_DESIGNER_PLUGIN_DIR="$<TARGET_FILE_DIR:polyiso_designer>"
    POLYISO_DESIGNER_PLUGIN_FILE="$<TARGET_FILE:polyiso_designer>"
    POLYISO_PACKAGE_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(tst_designer_plugin polyiso_designer)

  find_library(POLYISO_QT6_DESIGNER_COMPONENTS NAMES Qt6DesignerComponents REQUIRED)
  polyiso_add_test(tst_designer_editor SOURCES tst_designer_editor.cpp
    LIBS PolyIso::Widget Qt6::UiTools Qt6::Designer "${POLYISO_QT6_DESIGNER_COMPONENTS}" TIMEOUT 120)
  target_compile_definitions(tst_designer_editor PRIVATE
    POLYISO_PLUGIN_ROOT="${CMAKE_BINARY_DIR}/plugins"
    POLYISO_UIC="$<TARGET_FILE:Qt6::uic>"
    POLYISO_PACKAGE_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(tst_designer_editor polyiso_designer)
endif()

# (3) The API documentation builds with Doxygen warnings as errors (undocumented public API fails).
# Runs doxygen itself (not a nested build) with the Doxyfile of the `docs` target.
if(TARGET docs)
  get_target_property(_polyiso_doxygen docs POLYISO_DOXYGEN)
  get_target_property(_polyiso_doxyfile docs POLYISO_DOXYFILE)
  add_test(NAME docs_public_api COMMAND "${_polyiso_doxygen}" "${_polyiso_doxyfile}")
  set_tests_properties(docs_public_api PROPERTIES TIMEOUT 120)
endif()
