# Widget tests: the real PolyIsoWidget under Xvfb (QT_QPA_PLATFORM=xcb), as the README runs them.
polyiso_add_test(tst_widget SOURCES tst_widget.cpp LIBS PolyIso::Widget polyiso_core polyiso_framecompare TIMEOUT 900)
target_compile_definitions(tst_widget PRIVATE POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
polyiso_add_test(tst_widget_export SOURCES tst_widget_export.cpp LIBS PolyIso::Widget TIMEOUT 120)
# The property contract of every writable PolyIsoWidget property, from its QMetaObject.
polyiso_add_test(tst_widget_properties SOURCES tst_widget_properties.cpp LIBS PolyIso::Widget TIMEOUT 60)
# Soak: random seeded operations through the public API (POLYISO_SOAK_OPS, default 2000).
polyiso_add_test(tst_soak SOURCES tst_soak.cpp LIBS PolyIso::Widget TIMEOUT 1200)
# The debug view's heat maps against a Renderer of the test's own in the widget's context.
polyiso_add_test(tst_widget_debugview SOURCES tst_widget_debugview.cpp LIBS PolyIso::Widget polyiso_core polyiso_gl TIMEOUT 300)
