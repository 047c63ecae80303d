# Embedding example. Inside the PolyIso tree it uses the in-tree target; on its own it finds
# an installed PolyIso:  cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.21)
project(PolyIsoEmbedExample LANGUAGES CXX)
if(NOT TARGET PolyIso::Widget)
  find_package(PolyIso REQUIRED)
endif()
find_package(Qt6 REQUIRED COMPONENTS Widgets)
add_executable(polyiso-embed main.cpp)
target_link_libraries(polyiso-embed PRIVATE PolyIso::Widget Qt6::Widgets)
