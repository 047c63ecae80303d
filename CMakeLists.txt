cmake_minimum_required(VERSION 3.21)
project(PolyIso VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Real-time isosurfaces of smooth fields by GLSL ray casting of quadratic B-splines")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(POLYISO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(POLYISO_WERROR "Treat warnings in PolyIso's own code as errors" ON)
option(POLYISO_BUILD_TESTS "Build the test suite" ON)
option(POLYISO_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(PolyIsoWarnings)

if(POLYISO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(Qt6 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Test LinguistTools)

if(POLYISO_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(widget/core)
foreach(part widget/io widget/scattered widget/gl widget/sparse)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
if(TARGET polyiso_io AND TARGET polyiso_scattered)
  add_subdirectory(widget/sources)
endif()
# libFuzzer targets, one per reader (clang only): see scripts/run-fuzzers.sh.
if(POLYISO_FUZZ AND TARGET polyiso_io)
  add_subdirectory(fuzz)
endif()
if(TARGET polyiso_sources AND TARGET polyiso_gl)
  add_subdirectory(widget)
endif()
add_subdirectory(demo)
if(TARGET PolyIso::Widget)
  add_subdirectory(examples/embed)
  add_subdirectory(designer) # Qt Designer plugin
endif()
add_subdirectory(docs) # `docs` target: Doxygen API documentation
if(POLYISO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
