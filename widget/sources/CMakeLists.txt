# polyiso_sources: input string -> FieldInput (readers + scattered data), and fields handed over in memory.
add_library(polyiso_sources STATIC sources.cpp sources.h inmemory.cpp inmemory.h)
target_link_libraries(polyiso_sources PUBLIC polyiso_io polyiso_scattered)
polyiso_warnings(polyiso_sources)
