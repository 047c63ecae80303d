# Command-line tools and (later) the demo application.
add_executable(polyiso-render
  render/main.cpp
  render/inputs.cpp render/inputs.h
  render/imageio.cpp render/imageio.h)
target_include_directories(polyiso-render PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(polyiso-render PRIVATE polyiso_core polyiso_gl Qt6::Core Qt6::Gui)
polyiso_warnings(polyiso-render)
