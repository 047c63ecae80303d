# polyiso_gl: the only code that calls GL. Static with PIC (a shared widget library links it).
# It does not link libOSMesa: libOSMesa exports every gl* symbol, and loaded into a Qt GUI
# process it can capture Qt's own GL calls (docs/HEADLESS.md). The OSMesa context lives in
# polyiso_gl_osmesa, linked only by tools and tests that render without a display.
add_library(polyiso_gl STATIC
  colormaps.cpp colormaps.h
  glfunctions.cpp glfunctions.h
  globjects.h
  gridupload.cpp
  heatmap.cpp heatmap.h
  raycastprogram.cpp raycastprogram.h
  pipelinestate.h renderer.cpp renderer.h renderer_p.h startpass.cpp
  shaderbuilder.cpp shaderbuilder.h)
set_target_properties(polyiso_gl PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(polyiso_gl PUBLIC "${PROJECT_SOURCE_DIR}/widget")
target_link_libraries(polyiso_gl PUBLIC polyiso_core polyiso_sparse Qt6::Core)
polyiso_warnings(polyiso_gl)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(polyiso_gl_osmesa STATIC offscreencontext.cpp offscreencontext.h)
target_link_libraries(polyiso_gl_osmesa PUBLIC polyiso_gl PRIVATE PkgConfig::OSMESA)
polyiso_warnings(polyiso_gl_osmesa)

# Shader files, embedded under :/polyiso/shaders (POLYISO_SHADER_DIR overrides at run time).
set(POLYISO_SHADER_FILES
  raycast.vert raycast.frag
  options.glsl bspline.glsl roots.glsl shade.glsl composite.glsl traverse.glsl paper.glsl
  proxy.vert proxy.frag)
list(TRANSFORM POLYISO_SHADER_FILES PREPEND "${PROJECT_SOURCE_DIR}/shaders/" OUTPUT_VARIABLE _polyiso_shader_paths)
qt_add_resources(polyiso_gl polyiso_shaders
  PREFIX "/polyiso/shaders"
  BASE "${PROJECT_SOURCE_DIR}/shaders"
  FILES ${_polyiso_shader_paths})
