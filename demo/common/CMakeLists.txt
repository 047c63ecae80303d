# What the command-line tools share: the exit-code rule, the catch ladder and the number parsers
# (Qt-free: polyiso_tool), the QCommandLineParser options style (polyiso_tool_options) and the
# offscreen GL set-up (polyiso_tool_gl).
add_library(polyiso_tool STATIC tool.cpp tool.h)
target_include_directories(polyiso_tool PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/..") # "common/tool.h"
target_link_libraries(polyiso_tool PUBLIC polyiso_core)
polyiso_warnings(polyiso_tool)

add_library(polyiso_tool_options STATIC options.cpp options.h)
target_link_libraries(polyiso_tool_options PUBLIC polyiso_tool Qt6::Core)
polyiso_warnings(polyiso_tool_options)

add_library(polyiso_tool_gl STATIC offscreen.cpp offscreen.h)
target_link_libraries(polyiso_tool_gl PUBLIC polyiso_tool polyiso_gl_osmesa)
polyiso_warnings(polyiso_tool_gl)
