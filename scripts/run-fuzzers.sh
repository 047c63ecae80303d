#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan; OpenVDB: UBSan only, see configure below)
# in build-fuzz/ (and build-fuzz-vdb/) and runs each reader's
# fuzzer for an equal share of SECONDS_TOTAL (default 120), seeded with small valid files of
# every format (polyiso-fuzz-seeds, the io tests' writers). The corpus grows in
# build-fuzz/fuzz/corpus/ across runs. Exits non-zero if any fuzzer finds a crash, leak,
# timeout or sanitizer report; the input is copied to tests/io/fuzz-regressions/<reader>-<hash>
# so that tst_io_badinput keeps it as a regression test.
#   scripts/run-fuzzers.sh [SECONDS_TOTAL] [READER...]
set -euo pipefail
cd "$(dirname "$0")/.."
total=${1:-120}
shift || true
readers=("$@")
[ ${#readers[@]} -gt 0 ] || readers=(nrrd nifti metaimage mrc cube vdb raw expr dicom tiff vti vtk)
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-2}

# configure DIR SANITIZE: ASan+UBSan for every reader except OpenVDB. OpenVDB allocates sizes
# read from the file (blosc chunk sizes); ASan aborts on such an allocation instead of throwing
# std::bad_alloc (which PolyIso reports as an InputError), so fuzz_vdb runs with UBSan only.
configure() {
  cmake -S . -B "$1" -G Ninja \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPOLYISO_FUZZ=ON -DPOLYISO_SANITIZE="$2" -DPOLYISO_WERROR=OFF -DPOLYISO_BUILD_TESTS=OFF \
    -DCMAKE_C_FLAGS="$3" -DCMAKE_CXX_FLAGS="$3" >/dev/null
}
targets=(polyiso-fuzz-seeds)
vdb=0
for r in "${readers[@]}"; do
  if [ "$r" = vdb ]; then vdb=1; else targets+=("fuzz_$r"); fi
done
configure "$BUILD" ON "-fsanitize=fuzzer-no-link"
cmake --build "$BUILD" -j "$JOBS" --target "${targets[@]}"
if [ $vdb = 1 ]; then
  configure "$BUILD-vdb" OFF "-fsanitize=fuzzer-no-link,undefined -fno-sanitize-recover=undefined -fno-sanitize=alignment"
  cmake --build "$BUILD-vdb" -j "$JOBS" --target fuzz_vdb
fi

out="$BUILD/fuzz"
rm -rf "$out/seeds"
mkdir -p "$out/seeds"
ASAN_OPTIONS=detect_leaks=0 "$out/polyiso-fuzz-seeds" "$out/seeds" >/dev/null

per=$(( total / ${#readers[@]} ))
[ "$per" -ge 5 ] || per=5
status=0
export POLYISO_THREADS=1
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for r in "${readers[@]}"; do
  mkdir -p "$out/corpus/$r" "$out/crashes/$r"
  echo "== fuzz_$r for ${per}s"
  exe="$out/fuzz_$r"
  [ "$r" != vdb ] || exe="$BUILD-vdb/fuzz/fuzz_vdb"
  if ! "$exe" -max_total_time="$per" -max_len=65536 -rss_limit_mb=2048 -timeout=20 \
        -print_final_stats=1 -artifact_prefix="$out/crashes/$r/" "$out/corpus/$r" "$out/seeds/$r" \
        > "$out/fuzz_$r.log" 2>&1; then
    echo "!! fuzz_$r failed; log: $out/fuzz_$r.log"
    tail -n 40 "$out/fuzz_$r.log"
    status=1
  fi
  grep -E "^stat::(number_of_executed_units|peak_rss_mb)" "$out/fuzz_$r.log" | tr '\n' ' ' || true
  echo
  for f in "$out/crashes/$r"/*; do
    [ -f "$f" ] || continue
    h=$(sha1sum "$f" | cut -c1-12)
    cp "$f" "tests/io/fuzz-regressions/$r-$h"
    echo "!! kept $f as tests/io/fuzz-regressions/$r-$h"
    rm -f "$f"
    status=1
  done
done
exit $status
