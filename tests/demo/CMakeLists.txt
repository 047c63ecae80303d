# The demo's main window driven as a person uses it (Xvfb, xcb), and the translations.
polyiso_add_test(tst_demo SOURCES tst_demo.cpp LIBS polyiso_demo_app polyiso_sources polyiso_core polyiso_framecompare TIMEOUT 900)
# The scripted screenshot run of the real executable is checked too.
add_dependencies(tst_demo polyiso-demo)
target_compile_definitions(tst_demo PRIVATE POLYISO_DEMO_EXE="$<TARGET_FILE:polyiso-demo>")
polyiso_add_test(tst_translations SOURCES tst_translations.cpp LIBS Qt6::Core)
list(JOIN POLYISO_LUPDATE_SOURCES "|" _lupdate_sources)
list(JOIN POLYISO_TS_FILES "|" _ts_files)
target_compile_definitions(tst_translations PRIVATE
  POLYISO_LUPDATE_SOURCES="${_lupdate_sources}"
  POLYISO_TS_FILES="${_ts_files}"
  POLYISO_LUPDATE="$<TARGET_FILE:Qt6::lupdate>")
# Scene files: hand-made scenes and the inputs fuzz_scene kept (the checks of fuzz/scenecheck.h).
polyiso_add_test(tst_scene SOURCES tst_scene.cpp "${PROJECT_SOURCE_DIR}/fuzz/scenecheck.h" LIBS polyiso_demo_app)
target_include_directories(tst_scene PRIVATE "${PROJECT_SOURCE_DIR}/fuzz")
target_compile_definitions(tst_scene PRIVATE
  POLYISO_DEFAULT_SCENE="${PROJECT_SOURCE_DIR}/resources/scenes/default.json"
  POLYISO_SCENE_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz-regressions")
# A window system that refuses OpenGL contexts: PolyIsoWidget::openGLProblem and the demo say why.
polyiso_add_test(tst_nogl SOURCES tst_nogl.cpp LIBS PolyIso::Widget TIMEOUT 300)
add_dependencies(tst_nogl polyiso-demo)
target_compile_definitions(tst_nogl PRIVATE POLYISO_DEMO_EXE="$<TARGET_FILE:polyiso-demo>")
