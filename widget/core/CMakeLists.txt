# polyiso_core: the Qt-free, GL-free mathematical core (GLM + std::thread).
add_library(polyiso_core STATIC
  analytic.cpp analytic.h
  bounds.cpp bounds.h
  bspline.cpp bspline.h
  build.cpp build.h
  camera.cpp camera.h
  field.cpp field.h
  framebudget.cpp framebudget.h
  mesher.cpp mesher.h mesherimpl.h mesherlattice.cpp meshertopology.cpp meshrefine.cpp meshrefine.h
  memory.cpp memory.h
  meshio.cpp meshio.h
  fielderror.cpp fielderror.h
  parallel.cpp parallel.h
  reconstruct.cpp reconstruct.h
  ray.cpp ray.h
  roots.cpp roots.h
  tracer.cpp tracer.h
  types.h)
target_include_directories(polyiso_core PUBLIC "${PROJECT_SOURCE_DIR}/widget")
target_link_libraries(polyiso_core PUBLIC glm::glm Threads::Threads)
target_compile_definitions(polyiso_core PUBLIC GLM_FORCE_CXX17)
polyiso_warnings(polyiso_core)
