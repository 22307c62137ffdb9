#!/usr/bin/env bash
# The measurements and figures of common/math/ROBUST_LEARNING.md (about 30 s):
#   tests/bench/learning_mechanism.sh [BUILD_DIR] [OUT_DIR]   (defaults: build, deploy/report/figures)
# Prints learning_mechanism's tables and writes mechanism-growth.png and mechanism-start.png.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build}
OUT=$(mkdir -p "${2:-$ROOT/deploy/report/figures}" && cd "${2:-$ROOT/deploy/report/figures}" && pwd)
source "$ROOT/tests/bench/bench_lib.sh"
M=$(bench_program "$BUILD" learning_mechanism) || exit 2
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
EXP=$ROOT/deploy/experiments
for c in printed cap robust; do mkdir -p "$D/$c" "$D/$c-start"; done
run() { local name=$1; shift; echo "== $name: learning_mechanism $*"; "$M" "$@"; echo; }
run printed --bands 50 --out "$D/printed"
run cap --config "$EXP/fast-io-1khz.yaml" --out "$D/cap"
run robust --config "$EXP/robust-1khz.yaml" --out "$D/robust"
"$M" --k1 1 --k2 200 --out "$D/printed-start" > /dev/null
"$M" --config "$EXP/fast-io-1khz.yaml" --k1 1 --k2 200 --out "$D/cap-start" > /dev/null
"$M" --config "$EXP/robust-1khz.yaml" --k1 1 --k2 200 --out "$D/robust-start" > /dev/null
(cd "$ROOT" && gnuplot -c tests/bench/learning_mechanism.gp "$D" "$OUT")
echo "learning_mechanism.sh: $OUT/mechanism-growth.png, $OUT/mechanism-start.png"
