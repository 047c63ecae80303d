#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz/ and runs each reader's
# fuzzer for an equal share of SECONDS_TOTAL (default 120), seeded with small valid files of
# every format (polyiso-fuzz-seeds, the io tests' writers). The corpus grows in
# build-fuzz/fuzz/corpus/ across runs. Exits non-zero if any fuzzer finds a crash, leak,
# timeout or sanitizer report; the input is copied to tests/io/fuzz-regressions/<reader>-<hash>
# so that tst_io_badinput keeps it as a regression test.
#   scripts/run-fuzzers.sh [SECONDS_TOTAL] [READER...]
# A READER may be given as NAME:RUNS, which stops that fuzzer after RUNS inputs.
# Environment: FUZZ_EACH=S gives every reader S seconds instead (SECONDS_TOTAL is then ignored);
# FUZZ_SEED=N makes a run reproducible (CI's gate): libFuzzer's random seed is N, the seeds are
# passed in name order, and each fuzzer starts from an empty corpus (corpus-seeded/), so with
# NAME:RUNS the same inputs are tried on every machine; S is then only a cap;
# FUZZ_PARALLEL=N runs N fuzzers at a time (default 1); FUZZ_BUILD_DIR (default build-fuzz);
# FUZZ_TESTS=ON also builds the test suite in that folder (scripts/ci-sanitizers.sh shares one
# ASan+UBSan build between the fuzzers and the sanitizer test run); FUZZ_OPT: the compiler's
# optimisation flags (default -O2 -g -DNDEBUG, CMake's RelWithDebInfo). JOBS: build jobs (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
total=${1:-120}
shift || true
readers=("$@")
[ ${#readers[@]} -gt 0 ] || readers=(nrrd nifti metaimage mrc cube vdb raw expr dicom tiff vti vtk points csv ply scene)
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-2}

# configure DIR SANITIZE CFLAGS [TESTS]: ASan+UBSan for every reader, OpenVDB included (the VDB
# reader's scan bounds what OpenVDB allocates before it reads: fuzz/known-issues/README.md).
configure() {
  cmake -S . -B "$1" -G Ninja \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPOLYISO_FUZZ=ON -DPOLYISO_SANITIZE="$2" -DPOLYISO_WERROR=OFF -DPOLYISO_BUILD_TESTS="${4:-OFF}" \
    -DCMAKE_C_FLAGS="$3" -DCMAKE_CXX_FLAGS="$3" \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=${FUZZ_OPT:--O2 -g -DNDEBUG}" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=${FUZZ_OPT:--O2 -g -DNDEBUG}" >/dev/null
}
declare -A runs=()
for i in "${!readers[@]}"; do
  r=${readers[$i]}
  if [[ $r == *:* ]]; then runs[${r%%:*}]=${r#*:}; readers[$i]=${r%%:*}; fi
done
targets=(polyiso-fuzz-seeds)
for r in "${readers[@]}"; do targets+=("fuzz_$r"); done
configure "$BUILD" ON "" "${FUZZ_TESTS:-OFF}" # fuzz/CMakeLists.txt adds the coverage flags where the inputs go
cmake --build "$BUILD" -j "$JOBS" --target "${targets[@]}"

out="$BUILD/fuzz"
rm -rf "$out/seeds"
mkdir -p "$out/seeds"
ASAN_OPTIONS=detect_leaks=0 "$out/polyiso-fuzz-seeds" "$out/seeds" >/dev/null
cp resources/scenes/*.json "$out/seeds/scene/"

per=$(( total / ${#readers[@]} ))
[ "$per" -ge 5 ] || per=5
[ -z "${FUZZ_EACH:-}" ] || per=$FUZZ_EACH
parallel=${FUZZ_PARALLEL:-1}
# A seeded run is reproducible only without address-space randomisation (libFuzzer feeds the
# operands of traced compares, pointers among them, into its mutation dictionary) and without
# -reload (it rereads the corpus folder on a timer). Measured on fuzz_tiff, 60000 inputs twice:
# 316 / 319 new units without ASLR, 348 / 331 with -reload=0 alone, 329 / 329 (the same corpus)
# with both. setarch -R needs the personality call, which some containers refuse; then the run
# goes on without it and says so.
norand=()
if [ -n "${FUZZ_SEED:-}" ]; then
  if setarch "$(uname -m)" -R true 2>/dev/null; then
    norand=(setarch "$(uname -m)" -R)
  else
    echo "run-fuzzers.sh: setarch -R is not permitted here; the seeded run keeps ASLR and is not exactly reproducible" >&2
  fi
fi
export POLYISO_THREADS=1
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# fuzz_one READER: runs one fuzzer, keeps what it found, writes its report to $out/fuzz_READER.report
# and exits non-zero on any finding.
fuzz_one() {
  local r=$1 exe="$out/fuzz_$1" rc=0 f h corpus="$out/corpus/$1" args=()
  mkdir -p "$out/crashes/$r" "$out/seeds/$r"
  rm -f "$out/fuzz_$r.rc"
  if [ -n "${FUZZ_SEED:-}" ]; then
    corpus="$out/corpus-seeded/$r"
    rm -rf "$corpus"
    args+=(-seed="$FUZZ_SEED" -reload=0 "-seed_inputs=$(find "$out/seeds/$r" -type f | LC_ALL=C sort | paste -sd, -)")
  else
    args+=("$out/seeds/$r")
  fi
  [ -z "${runs[$r]:-}" ] || args=(-runs="${runs[$r]}" "${args[@]}")
  mkdir -p "$corpus"
  {
    echo "== fuzz_$r for ${runs[$r]:+${runs[$r]} inputs or }${per}s${FUZZ_SEED:+, seed $FUZZ_SEED}"
    if ! "${norand[@]}" "$exe" -max_total_time="$per" -max_len=65536 -rss_limit_mb=2048 -timeout=20 \
          -print_final_stats=1 -artifact_prefix="$out/crashes/$r/" "$corpus" "${args[@]}" \
          > "$out/fuzz_$r.log" 2>&1; then
      echo "!! fuzz_$r failed; log: $out/fuzz_$r.log"
      tail -n 40 "$out/fuzz_$r.log"
      rc=1
    fi
    grep -E "^stat::(number_of_executed_units|peak_rss_mb)" "$out/fuzz_$r.log" | tr '\n' ' ' || true
    echo
    for f in "$out/crashes/$r"/*; do
      [ -f "$f" ] || continue
      h=$(sha1sum "$f" | cut -c1-12)
      keep=tests/io/fuzz-regressions # replayed by tst_io_badinput; scene files by tst_scene
      [ "$r" != scene ] || keep=tests/demo/fuzz-regressions
      cp "$f" "$keep/$r-$h"
      echo "!! kept $f as $keep/$r-$h"
      rm -f "$f"
      rc=1
    done
  } > "$out/fuzz_$r.report"
  echo $rc > "$out/fuzz_$r.rc"
  return $rc
}

status=0
declare -A pids=()
for r in "${readers[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
  fuzz_one "$r" &
  pids[$r]=$!
done
for r in "${readers[@]}"; do
  wait "${pids[$r]}" 2>/dev/null || true
  cat "$out/fuzz_$r.report"
  [ "$(cat "$out/fuzz_$r.rc" 2>/dev/null)" = 0 ] || status=1
done
exit $status
