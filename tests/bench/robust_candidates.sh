#!/usr/bin/env bash
# The candidates of the robust-learning variant one by one and combined, on the 1 ms experiment with
# the safeguard (fast-io-1khz.yaml): 1,000 iterations, one seed, a line each with the worst figures
# from iteration 6 on and the verdict on the targets (common/math/ROBUST_LEARNING.md, "The candidates").
#   tests/bench/robust_candidates.sh [BUILD_DIR] [ITERATIONS] [SEED]    (about 1 minute)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build}
N=${2:-1000}
SEED=${3:-1}
source "$ROOT/tests/bench/bench_lib.sh"
BENCH=$(bench_program "$BUILD" long_run_bench) || exit 2
[ -x "$BENCH" ] || { echo "robust_candidates.sh: $BENCH is missing (deploy/build.sh builds it)" >&2; exit 2; }
echo "# robust_candidates.sh $(date -u +%F): fast-io-1khz.yaml, $N iterations, seed $SEED"
one() {
  local name=$1; shift
  local sets=()
  for kv in "$@"; do sets+=(--set "law.robust.$kv"); done
  printf '%-28s ' "$name"
  "$BENCH" --config "$ROOT/deploy/experiments/fast-io-1khz.yaml" --iterations "$N" --seeds "$SEED" --brief "${sets[@]}" |
    sed 's/^seed *[0-9]*: worst: //'
}
one "none (safeguard only)"
one "leakage 0.01" leakage=0.01
one "leakage 0.05" leakage=0.05
one "dead zone 0.002" dead_zone=0.002
one "dead zone 0.01" dead_zone=0.01
one "learn_after 0.05 s" learn_after=0.05
one "projection" projection=true
one "Q 5 Hz" q_cutoff_hz=5
one "Q 10 Hz" q_cutoff_hz=10
one "Q 50 Hz" q_cutoff_hz=50
one "Q 150 Hz" q_cutoff_hz=150
one "Q 10 Hz + learn_after 0.05" q_cutoff_hz=10 learn_after=0.05
one "Q 10 Hz + dead zone 0.002" q_cutoff_hz=10 dead_zone=0.002
one "Q 10 Hz + leakage 0.001" q_cutoff_hz=10 leakage=0.001
