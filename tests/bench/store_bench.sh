#!/usr/bin/env bash
# The store benchmark (issue 14, part 3): tests/bench/store_bench on real blf profiles at 0.1 ms
# (the codec's ratio and times, the analysis of why the ratio is what it is, commit times, the
# database of a default 15-iteration run, COMMITS commits with the database size and RSS), then
# the best an offline compressor does on the same transformed planes (zstd -19, xz -9e), as the
# bound a faster codec could not beat by much.
#   tests/bench/store_bench.sh [COMMITS]     (default 1000: about 5 minutes on the 2-core VM)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build}
source "$ROOT/tests/bench/bench_lib.sh"
STORE=$(bench_program "$BUILD" store_bench) || exit 2
COMMITS=${1:-1000}
WORK=$(mktemp -d /tmp/pam_store_bench.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
"$STORE" --analyze --dump "$WORK/planes.bin" --commits "$COMMITS" --dir "$WORK/db"
raw=$(stat -c %s "$WORK/planes.bin")  # 8 planes of one byte a value: the raw size
for tool in "zstd -19 -T1 -c" "xz -9e -T1 -c"; do
  start=$(date +%s.%N)
  bytes=$($tool "$WORK/planes.bin" | wc -c)
  secs=$(echo "$(date +%s.%N) - $start" | bc)
  printf 'offline, %s on the planes: %.2f MB, ratio %.3f (%.0f s)\n' "${tool% -T1 -c}" "$(echo "$bytes / 1000000" | bc -l)" \
    "$(echo "$raw / $bytes" | bc -l)" "$secs"
done
