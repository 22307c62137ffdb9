#!/usr/bin/env bash
# Realtime mode: runs the services with plant.clock=realtime at each period (blf with the
# discrete-time safeguard, which periods above 0.1 ms need) and reports late commands and
# watchdog trips from the plant's final status line.
#   tests/bench/realtime_bench.sh [iterations] [periods...]
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
N=${1:-3}; shift || true
PERIODS=${*:-"0.001 0.002 0.005"}
export PAM_DDS_DOMAIN=${PAM_DDS_DOMAIN:-91}
echo "| period | iterations | samples run | late | late % | watchdog trips (reruns) | wall time |"
echo "|---|---|---|---|---|---|---|"
for p in $PERIODS; do
  dir=$(mktemp -d)
  t0=$SECONDS
  "$ROOT/deploy/pamctl" run --run-dir "$dir" --set plant.clock=realtime --set trial.period=$p \
    --set law.safeguard.mode=cap --set trial.iterations=$N > "$dir/out.txt" 2>&1
  if [ ! -f "$dir/plant.log" ]; then
    echo "| $p s | refused: $(grep -o 'config: .*' "$dir/out.txt" | head -1) |||||| "
    rm -rf "$dir"; continue
  fi
  line=$(grep "stopped:" "$dir/plant.log" | tail -1)
  late=$(echo "$line" | sed -E 's/.*stopped: ([0-9]+) late.*/\1/')
  total=$(echo "$line" | sed -E 's/.* of ([0-9]+) ticks.*/\1/')
  safe=$(echo "$line" | sed -E 's/.* ([0-9]+) safe events.*/\1/')
  awk -v p="$p" -v n="$N" -v late="$late" -v safe="$safe" -v total="$total" -v t=$((SECONDS - t0)) \
    'BEGIN { printf "| %g ms | %d | %d | %d | %.3f %% | %d | %d s |\n", p * 1000, n, total, late, 100 * late / total, safe, t }'
  rm -rf "$dir"
done
