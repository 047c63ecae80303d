#!/usr/bin/env bash
# Regenerates the benchmark output that README.md quotes: builds polyiso-bench and runs its
# quick preset (headless, OSMesa) into docs/bench (results.json, results.md, summary.md,
# plot.png) and puts summary.md into README.md between its bench:begin/end marker lines; then
# polyiso-bench-sparse --full (sparse vs dense, about 5 minutes on 2 idle cores) into
# docs/bench/sparse.md and sparse.json, which README's "Sparse grids" section quotes.
#   scripts/bench.sh            the quick preset (under 3 minutes on 2 idle cores)
#   scripts/bench.sh --full     every dataset, N 16..256, three views, 512x512 (much longer)
# Environment: BUILD_DIR (default: build-bench), JOBS (default: 2), OUT (default: docs/bench).
# Any further arguments go to polyiso-bench (see polyiso-bench --help).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-bench}
JOBS=${JOBS:-2}
OUT=${OUT:-docs/bench}
preset=(--quick)
if [ "${1:-}" = "--full" ]; then
  preset=()
  shift
fi
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$JOBS" --target polyiso-bench polyiso-bench-sparse
"$BUILD_DIR/demo/bench/polyiso-bench" "${preset[@]}" --out "$OUT" "$@"
"$BUILD_DIR/demo/bench/polyiso-bench-sparse" --full --out "$OUT"
# README.md's "Speed against error" section is summary.md, between the two marker lines.
if [ "$OUT" = "docs/bench" ] && [ "${#preset[@]}" -gt 0 ]; then
  grep -q '^<!-- bench:begin -->$' README.md && grep -q '^<!-- bench:end -->$' README.md || {
    echo "bench.sh: README.md lacks the <!-- bench:begin --> / <!-- bench:end --> lines; not updated" >&2
    exit 1
  }
  awk -v f="$OUT/summary.md" '
    /^<!-- bench:begin -->$/ { print; while ((getline l < f) > 0) print l; skip = 1; next }
    /^<!-- bench:end -->$/ { skip = 0 }
    !skip { print }' README.md > README.md.bench-tmp
  mv README.md.bench-tmp README.md
  echo "bench.sh: README.md updated from $OUT/summary.md"
fi
