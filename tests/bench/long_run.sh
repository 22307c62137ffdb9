#!/usr/bin/env bash
# The long-run benchmark of the robust-learning variant (common/math/ROBUST_LEARNING.md):
#   tests/bench/long_run.sh [BUILD_DIR] [ITERATIONS] [SEEDS]      (defaults: build 1000 1-10)
# For each configuration, a table of iterations 1, 10, 50, 100, 200, 500, 1000 (J, max|e1| after 2 s,
# max|u|, rms u, clipped valve samples) for seed 1, the worst figures of every seed, and the verdict
# on the targets (long_run_bench's header lists them). Configurations:
#   printed       Section V as printed (0.1 ms), one seed: how the printed law degrades
#   fast-io-1khz  1 ms with the safeguard only, one seed
#   robust-1khz, robust-5ms   every seed, and each again with another reference (0.3 rad, 4 s) and
#                 with the disturbance noise doubled (plant.disturbance.c4: 0.4)
#   gateway       gateway_loop_bench on gateway-emulator.yaml, 200 iterations (its own targets)
# About 4 minutes on the 2-core VM. Prints figures; the exit code is 0 unless a program failed.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build}
N=${2:-1000}
SEEDS=${3:-1-10}
source "$ROOT/tests/bench/bench_lib.sh"
BENCH=$(bench_program "$BUILD" long_run_bench) || exit 2
GW=$(bench_program "$BUILD" gateway_loop_bench) || exit 2
[ -x "$BENCH" ] || { echo "long_run.sh: $BENCH is missing (deploy/build.sh builds it)" >&2; exit 2; }
EXP=$ROOT/deploy/experiments
echo "# long_run.sh $(date -u +%F), $(nproc) cores, $N iterations, seeds $SEEDS"
t0=$SECONDS
"$BENCH" --label printed --iterations "$N"
"$BENCH" --label fast-io-1khz --config "$EXP/fast-io-1khz.yaml" --iterations "$N"
for c in robust-1khz robust-5ms; do
  "$BENCH" --label "$c" --config "$EXP/$c.yaml" --iterations "$N"
  "$BENCH" --label "$c" --config "$EXP/$c.yaml" --iterations "$N" --seeds "$SEEDS" --brief | tail -n 1
  "$BENCH" --label "$c-reference-0.3rad-4s" --config "$EXP/$c.yaml" --iterations "$N" --seeds "$SEEDS" --brief \
    --set reference.amplitude=0.3 --set reference.period=4 | tail -n 1
  "$BENCH" --label "$c-noise-x2" --config "$EXP/$c.yaml" --iterations "$N" --seeds "$SEEDS" --brief \
    --set plant.disturbance.c4=0.4 | tail -n 1
done
echo
echo "== gateway: gateway_loop_bench --config gateway-emulator.yaml --set trial.iterations=200"
"$GW" --config "$EXP/gateway-emulator.yaml" --set trial.iterations=200 | awk -F, '/^#/ || $1 ~ /^(iter|1|6|10|50|100|200)$/'
echo
echo "# long_run.sh: $((SECONDS - t0)) s"
