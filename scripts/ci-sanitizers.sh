#!/usr/bin/env bash
# The sanitizer stages of CI (.ci/run calls this after `./polyiso.sh test`):
#   1. one clang build with ASan + UBSan and libFuzzer's coverage instrumentation
#      ($SAN_BUILD_DIR, default build-san): the whole test suite and every fuzzer, sharing the
#      library objects;
#   2. the test suite again in that build, under Xvfb (the GL, X and Mesa libraries' own leaks
#      are suppressed by library name in scripts/sanitizers/lsan-gl.supp; nothing of ours);
#   3. the fuzzing gate: every reader's fuzzer for FUZZ_EACH seconds (default 60), two at a time,
#      from that build (scripts/run-fuzzers.sh);
#   4. a ThreadSanitizer build ($TSAN_BUILD_DIR, default build-tsan) of only the widget,
#      grid-builder and sparse test targets, and those tests under TSan.
# NOT YET CALLED BY .ci/run: the fuzz stage is what .ci/run runs (through run-fuzzers.sh, in
# build-fuzz); asan-build was run here only for the fuzzers, tst_io_badinput, tst_io_vdb and
# tst_soak, asan-test only for those tests, and tsan not at all (a 2-core machine shared by six
# builds had no time for them). Known before wiring it in: tst_soak under ASan once reported
# 112 bytes leaked from "<unknown module>" (a GL driver dlclose()d before LeakSanitizer ran, so
# the library-name suppressions cannot match it); preloading the driver
# (LD_PRELOAD=.../dri/swrast_dri.so) keeps it mapped.
# Each stage prints its wall time. Usage: scripts/ci-sanitizers.sh [STAGE...] (default: all of
# asan-build asan-test fuzz tsan). Environment: JOBS (default: number of cores), FUZZ_EACH,
# FUZZ_READERS (default: every reader in the gate below), SOAK_OPS (the soak test's count).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
JOBS=${JOBS:-$(nproc)}
SAN=${SAN_BUILD_DIR:-build-san}
TSAN=${TSAN_BUILD_DIR:-build-tsan}
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(asan-build asan-test fuzz tsan)
# fuzz_dicom and fuzz_vdb: see fuzz/known-issues/README.md.
read -r -a readers <<< "${FUZZ_READERS:-nrrd nifti metaimage mrc cube raw expr tiff vti vtk points csv ply}"

# The optimisation flags of the shared sanitizer build: -O1 with line tables keeps the build
# short on two cores and the reports readable. run-fuzzers.sh configures the same folder with
# the same arguments, so the fuzz stage rebuilds nothing.
export FUZZ_BUILD_DIR=$SAN FUZZ_TESTS=ON JOBS FUZZ_OPT="-O1 -g1 -DNDEBUG"
san_configure() {
  cmake -S . -B "$SAN" -G Ninja \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPOLYISO_FUZZ=ON -DPOLYISO_SANITIZE=ON -DPOLYISO_WERROR=OFF -DPOLYISO_BUILD_TESTS=ON \
    -DCMAKE_C_FLAGS=-fsanitize=fuzzer-no-link -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" >/dev/null
}

export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d /tmp/polyiso-xdg.XXXXXX)}
chmod 700 "$XDG_RUNTIME_DIR"

# xvfb_ctest DIR [ctest args]: the README's way of running the suite (Xvfb, xcb), in DIR.
xvfb_ctest() {
  local dir=$1
  shift
  (cd "$dir" && QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1280x1024x24" \
    ctest --output-on-failure -j 2 --timeout 1800 "$@")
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
  POLYISO_SOAK_OPS=${SOAK_OPS:-} \
    xvfb_ctest "$SAN"
}

stage_fuzz() {
  FUZZ_EACH=${FUZZ_EACH:-60} FUZZ_PARALLEL=${FUZZ_PARALLEL:-2} scripts/run-fuzzers.sh 0 "${readers[@]}"
}

# The widget (background grid builder, cancellation, re-bricking) and sparse tests: their
# targets only, in a ThreadSanitizer build.
TSAN_TESTS=(tst_widget tst_widget_export tst_sparsebuild tst_sparsegrid tst_resolution tst_gpulayout)
stage_tsan() {
  cmake -S . -B "$TSAN" -G Ninja \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPOLYISO_TSAN=ON -DPOLYISO_WERROR=OFF -DPOLYISO_BUILD_TESTS=ON \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$FUZZ_OPT" >/dev/null
  cmake --build "$TSAN" -j "$JOBS" --target "${TSAN_TESTS[@]}"
  local re
  re="^($(IFS='|'; echo "${TSAN_TESTS[*]}"))\$"
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/scripts/sanitizers/tsan.supp" \
    xvfb_ctest "$TSAN" -R "$re"
}

t_all=$SECONDS
for s in "${stages[@]}"; do stage "$s"; done
echo "== ci-sanitizers: all stages took $((SECONDS - t_all)) s"
