# GL tests: OSMesa offscreen frames against the CPU reference. They need GL 4.5: without it they
# fail (POLYISO_ALLOW_NO_GL=1 turns that into a skip, for machines that cannot have GL).
set(CMAKE_AUTOMOC ON)
add_library(polyiso_gl_testhelpers STATIC glhelpers.cpp glhelpers.h)
target_link_libraries(polyiso_gl_testhelpers PUBLIC polyiso_gl_osmesa polyiso_framecompare Qt6::Gui Qt6::Test)
target_compile_definitions(polyiso_gl_testhelpers PRIVATE POLYISO_TEST_OUT="${CMAKE_BINARY_DIR}/test-output")
polyiso_warnings(polyiso_gl_testhelpers)

polyiso_add_test(tst_gl_frames SOURCES tst_gl_frames.cpp LIBS polyiso_gl_testhelpers polyiso_sources TIMEOUT 300)
polyiso_add_test(tst_gl_errors SOURCES tst_gl_errors.cpp LIBS polyiso_gl_testhelpers TIMEOUT 120)
target_compile_definitions(tst_gl_errors PRIVATE POLYISO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
polyiso_add_test(tst_gl_sparse SOURCES tst_gl_sparse.cpp LIBS polyiso_gl_testhelpers TIMEOUT 300)
polyiso_add_test(tst_gl_kernels SOURCES tst_gl_kernels.cpp LIBS polyiso_gl_testhelpers TIMEOUT 60)
target_compile_definitions(tst_gl_kernels PRIVATE POLYISO_KERNEL_SHADER="${CMAKE_CURRENT_SOURCE_DIR}/shaders/kernels.frag")
polyiso_add_test(tst_gl_workcounters SOURCES tst_gl_workcounters.cpp LIBS polyiso_gl_testhelpers TIMEOUT 300)
polyiso_add_test(tst_gl_shaders SOURCES tst_gl_shaders.cpp LIBS polyiso_gl_testhelpers TIMEOUT 120)
target_compile_definitions(tst_gl_shaders PRIVATE POLYISO_SHADER_SOURCE_DIR="${PROJECT_SOURCE_DIR}/shaders")
if(TARGET polyiso-render)
  polyiso_add_test(tst_gl_render_cli SOURCES tst_gl_render_cli.cpp LIBS Qt6::Gui TIMEOUT 300)
  target_compile_definitions(tst_gl_render_cli PRIVATE POLYISO_RENDER_EXE="$<TARGET_FILE:polyiso-render>")
  add_dependencies(tst_gl_render_cli polyiso-render)
endif()

# Not a test: the Exact-mode work profile (counters, heat maps, frame times) for docs/bench.
add_executable(polyiso-workprofile tools/workprofile.cpp)
target_link_libraries(polyiso-workprofile PRIVATE polyiso_gl_osmesa polyiso_sources Qt6::Gui)
polyiso_warnings(polyiso-workprofile)
