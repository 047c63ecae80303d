# Command-line tools and the demo application.
add_subdirectory(common) # what the command-line tools share: options, exit codes, offscreen GL
add_executable(polyiso-render
  render/main.cpp
  render/inputs.cpp render/inputs.h
  render/imageio.cpp render/imageio.h)
target_include_directories(polyiso-render PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(polyiso-render PRIVATE polyiso_tool_options polyiso_tool_gl polyiso_core polyiso_gl_osmesa polyiso_sources Qt6::Core Qt6::Gui)
polyiso_warnings(polyiso-render)
add_subdirectory(bench) # the benchmarks: speed against error

# polyiso-demo: the Qt Widgets application.
if(TARGET PolyIso::Widget)
  # The window and its parts, shared by the executable and the demo tests.
  add_library(polyiso_demo_app STATIC
    app/mainwindow.cpp app/mainwindow.h
    app/controls.cpp app/controls.h
    app/surfacepanel.cpp app/surfacepanel.h
    app/slicepanel.cpp app/slicepanel.h
    app/pointfitpanel.cpp app/pointfitpanel.h
    app/renderpanel.cpp app/renderpanel.h
    app/statuspanel.cpp app/statuspanel.h
    app/histogramslider.cpp app/histogramslider.h
    app/rawdialog.cpp app/rawdialog.h
    app/scenejson.cpp app/scenejson.h)
  set_target_properties(polyiso_demo_app PROPERTIES AUTOMOC ON)
  target_include_directories(polyiso_demo_app PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/app")
  target_link_libraries(polyiso_demo_app PUBLIC PolyIso::Widget Qt6::Widgets)
  polyiso_warnings(polyiso_demo_app)
  qt_add_resources(polyiso_demo_app demo_resources
    PREFIX "/polyiso"
    BASE "${PROJECT_SOURCE_DIR}/resources"
    FILES "${PROJECT_SOURCE_DIR}/resources/scenes/default.json" "${PROJECT_SOURCE_DIR}/resources/icons/polyiso.svg")

  add_executable(polyiso-demo app/main.cpp)
  set_target_properties(polyiso-demo PROPERTIES AUTOMOC ON)
  target_compile_definitions(polyiso-demo PRIVATE POLYISO_VERSION="${PROJECT_VERSION}")
  target_link_libraries(polyiso-demo PRIVATE polyiso_demo_app)
  polyiso_warnings(polyiso-demo)
  # Translations of the demo's and the widget's strings (lupdate scans both; `update_translations`
  # refreshes the .ts files, the build compiles them into :/i18n).
  find_package(Qt6 REQUIRED COMPONENTS LinguistTools)
  get_target_property(_widget_sources PolyIsoWidget SOURCES)
  list(TRANSFORM _widget_sources PREPEND "${PROJECT_SOURCE_DIR}/widget/")
  get_target_property(_demo_sources polyiso_demo_app SOURCES)
  list(APPEND _demo_sources app/main.cpp)
  list(FILTER _demo_sources INCLUDE REGEX "^app/")
  list(TRANSFORM _demo_sources PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/")
  set(POLYISO_TS_FILES "${PROJECT_SOURCE_DIR}/translations/polyiso_de.ts" "${PROJECT_SOURCE_DIR}/translations/polyiso_ja.ts")
  set(POLYISO_TS_FILES ${POLYISO_TS_FILES} PARENT_SCOPE)
  set(POLYISO_LUPDATE_SOURCES ${_demo_sources} ${_widget_sources} PARENT_SCOPE)
  qt_add_translations(polyiso-demo
    TS_FILES ${POLYISO_TS_FILES}
    SOURCES ${_demo_sources} ${_widget_sources}
    RESOURCE_PREFIX "/i18n"
    LUPDATE_OPTIONS -no-obsolete -locations none)
endif()
