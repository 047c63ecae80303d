#!/usr/bin/env bash
# The sanitizer stages of CI (.ci/run calls this after `./polyiso.sh test`):
#   1. asan-build: one clang build with ASan + UBSan and libFuzzer's coverage instrumentation
#      ($SAN_BUILD_DIR, default build-san): the test suite and every fuzzer, sharing the
#      library objects (-O1, line tables);
#   2. asan-test: the test suite again in that build, under Xvfb, but for the two tests in
#      ASAN_SKIP (tst_sparse_vdb 149 s and tst_bench_reconstruct 83 s under ASan: numerics at
#      bench sizes; both pass clean, `ASAN_SKIP= scripts/ci-sanitizers.sh asan-test` runs them). The GL,
#      X and Mesa libraries' own leaks are suppressed by library name in
#      scripts/sanitizers/lsan-gl.supp; nothing of ours;
#   3. fuzz: the fuzzing gate from that build (scripts/run-fuzzers.sh): every reader and the
#      scene JSON, seed 1, a fixed number of inputs each (60-120 s here, 150 s cap), two at a time;
#   4. tsan: a ThreadSanitizer build ($TSAN_BUILD_DIR, default build-tsan) of only the grid
#      builder, mesher (and its chord refinement) and sparse test targets, and those tests under
#      TSan (see TSAN_TESTS).
# Each stage prints its wall time. Usage: scripts/ci-sanitizers.sh [STAGE...] (default: all of
# asan-build asan-test fuzz tsan). Environment: JOBS (default: number of cores), ASAN_SKIP (a
# ctest -E regex), FUZZ_EACH (the cap), FUZZ_GATE (the gate's NAME:RUNS list), SOAK_OPS.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
JOBS=${JOBS:-$(nproc)}
SAN=${SAN_BUILD_DIR:-build-san}
TSAN=${TSAN_BUILD_DIR:-build-tsan}
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(asan-build asan-test fuzz tsan)
# The fuzzing gate: inputs per target, at least 60 s each on this 2-core machine. The last
# ci-local run gave 49-90 s; the ten under 70 s were raised to about 75 s at its speed (76-118 s
# when run here afterwards), and every count here ran clean.
read -r -a gate <<< "${FUZZ_GATE:-nrrd:29000 nifti:134000 metaimage:178000 mrc:175000 cube:148000 raw:218000 \
expr:175000 tiff:152000 vti:160000 vtk:190000 vdb:44000 dicom:120000 points:2200000 csv:1950000 ply:1820000 scene:64000}"
# Left out of the ASan test run (asan-test above).
ASAN_SKIP=${ASAN_SKIP-^(tst_sparse_vdb|tst_bench_reconstruct)\$}

# The optimisation flags of the shared sanitizer build: -O1 with line tables keeps the build
# short on two cores and the reports readable. run-fuzzers.sh configures the same folder with
# the same arguments, so the fuzz stage rebuilds nothing.
export FUZZ_BUILD_DIR=$SAN FUZZ_TESTS=ON JOBS FUZZ_OPT="-O1 -g1 -DNDEBUG"
san_configure() {
  cmake -S . -B "$SAN" -G Ninja \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPOLYISO_FUZZ=ON -DPOLYISO_SANITIZE=ON -DPOLYISO_WERROR=OFF -DPOLYISO_BUILD_TESTS=ON \
    -DCMAKE_C_FLAGS= -DCMAKE_CXX_FLAGS= \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" >/dev/null
}

export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/polyiso-xdg.XXXXXX)}
chmod 700 "$XDG_RUNTIME_DIR"

# xvfb_ctest DIR [ctest args]: the README's way of running the suite (Xvfb, xcb), in DIR.
# CTEST_PRELOAD: libraries preloaded into ctest and the tests (not into Xvfb).
xvfb_ctest() {
  local dir=$1
  shift
  (cd "$dir" && QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1280x1024x24" \
    env ${CTEST_PRELOAD:+LD_PRELOAD=$CTEST_PRELOAD} ctest --output-on-failure -j 2 --timeout 1800 "$@")
  # A skipped test function passes in ctest: as in polyiso.sh test, any skip fails the stage
  # (it would hide a missing GL context or data file).
  local skipped
  skipped=$(grep -E '^SKIP   : ' "$dir/Testing/Temporary/LastTest.log" || true)
  if [ -n "$skipped" ]; then
    echo "ci-sanitizers: test functions were skipped in $dir:" >&2
    echo "$skipped" >&2
    return 1
  fi
  echo "ci-sanitizers: every test function in $dir ran (none skipped)"
}

# Mesa's GLX loads its DRI driver (llvmpipe here) with dlopen and unloads it when the display
# closes, before LeakSanitizer looks: the driver's own allocations then show as leaks from
# "<unknown module>", which no library-name suppression can match. Preloaded, it stays mapped
# and lsan-gl.supp names it.
dri_driver() {
  local f
  for f in /usr/lib/*/dri/swrast_dri.so /usr/lib/dri/swrast_dri.so; do
    [ -e "$f" ] && { echo "$f"; return; }
  done
}

stage() {
  local t0=$SECONDS
  echo "== ci-sanitizers: $1"
  "stage_$1"
  echo "== ci-sanitizers: $1 took $((SECONDS - t0)) s"
}

stage_asan-build() {
  san_configure
  cmake --build "$SAN" -j "$JOBS"
}

stage_asan-test() {
  # halt_on_error: the first report fails the test that made it. The io tests and fuzzers also
  # carry their own suppressions for Teem, OpenVDB and GDCM (tests/io/lsan_suppressions.cpp).
  ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$root/scripts/sanitizers/lsan-gl.supp:print_suppressions=0 \
  POLYISO_SOAK_OPS=${SOAK_OPS:-} CTEST_PRELOAD=$(dri_driver) \
    xvfb_ctest "$SAN" ${ASAN_SKIP:+-E "$ASAN_SKIP"}
}

stage_fuzz() {
  FUZZ_EACH=${FUZZ_EACH:-150} FUZZ_SEED=${FUZZ_SEED:-1} FUZZ_PARALLEL=${FUZZ_PARALLEL:-2} scripts/run-fuzzers.sh 0 "${gate[@]}"
}

# ThreadSanitizer over our own threads: the grid builder's worker (cancellation, progress,
# sparse builds and re-bricks) on std::threads (tst_builder_threads), and the parallel loops of
# core and sparse (prefilter, tiled sparse builds, re-bricking, the mesher). The widget tests are
# not here: Debian's Qt is not built with TSan, and its queued connections hand jobs between
# threads through futexes TSan cannot see, so every signal with an argument reads as a race (28
# reports in tst_widget_export alone, all on Qt's side of the hand-off).
TSAN_TESTS=(tst_builder_threads tst_mesher tst_meshrefine tst_sparsebuild tst_sparsegrid tst_resolution tst_gpulayout)
stage_tsan() {
  cmake -S . -B "$TSAN" -G Ninja \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPOLYISO_TSAN=ON -DPOLYISO_WERROR=OFF -DPOLYISO_BUILD_TESTS=ON \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" >/dev/null
  cmake --build "$TSAN" -j "$JOBS" --target "${TSAN_TESTS[@]}"
  local re
  re="^($(IFS='|'; echo "${TSAN_TESTS[*]}"))\$"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/scripts/sanitizers/tsan.supp"
  xvfb_ctest "$TSAN" -R "$re" -E '^tst_builder_threads$'
  # A race shows only when the threads interleave so that TSan holds both sides: a cancel flag
  # made a plain bool was caught in 7 of 10 runs of this test (16 rounds each), so it runs 4 times.
  xvfb_ctest "$TSAN" -R '^tst_builder_threads$' --repeat until-fail:4
}

t_all=$SECONDS
for s in "${stages[@]}"; do stage "$s"; done
echo "== ci-sanitizers: all stages took $((SECONDS - t_all)) s"
