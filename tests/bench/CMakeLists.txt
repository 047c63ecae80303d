# Smoke test of polyiso-bench: a tiny run checked against docs/bench/schema.md and known answers.
# Added from demo/bench/CMakeLists.txt; the guard keeps a second add_subdirectory harmless.
if(TARGET tst_bench OR NOT TARGET polyiso-bench)
  return()
endif()
polyiso_add_test(tst_bench SOURCES tst_bench.cpp LIBS Qt6::Core Qt6::Gui TIMEOUT 180)
target_compile_definitions(tst_bench PRIVATE
  POLYISO_BENCH_EXE="$<TARGET_FILE:polyiso-bench>"
  POLYISO_BENCH_SCHEMA="${PROJECT_SOURCE_DIR}/docs/bench/schema.md")
add_dependencies(tst_bench polyiso-bench)
if(TARGET polyiso-bench-sparse)
  polyiso_add_test(tst_bench_sparse SOURCES tst_bench_sparse.cpp LIBS Qt6::Core TIMEOUT 180)
  target_compile_definitions(tst_bench_sparse PRIVATE POLYISO_BENCH_SPARSE_EXE="$<TARGET_FILE:polyiso-bench-sparse>")
  add_dependencies(tst_bench_sparse polyiso-bench-sparse)
endif()
if(TARGET polyiso-bench-scattered)
  polyiso_add_test(tst_bench_scattered SOURCES tst_bench_scattered.cpp LIBS Qt6::Core TIMEOUT 180)
  target_compile_definitions(tst_bench_scattered PRIVATE POLYISO_BENCH_SCATTERED_EXE="$<TARGET_FILE:polyiso-bench-scattered>")
  add_dependencies(tst_bench_scattered polyiso-bench-scattered)
endif()
