#!/usr/bin/env bash
# How fast Modbus TCP polling goes against pam-rig-emulator on 127.0.0.1 (one write of both
# setpoints + one read of the angle per period, as pam-plant does). Usage:
#   tests/bench/modbus_rate.sh [BUILD_DIR] [PERIODS]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build}
source "$ROOT/tests/bench/bench_lib.sh"
POLL=$(bench_program "$BUILD" modbus_poll_bench) || exit 2
PERIODS=${2:-20000}
PORT=15199
LOG=$(mktemp)
"$BUILD/services/rig_emulator/pam-rig-emulator" --config "$ROOT/deploy/experiments/gateway-emulator.yaml" \
  --set gateway.port=$PORT --set plant.realtime_priority=0 --watchdog 10 --duration 120 > "$LOG" 2>&1 &
emu=$!
trap 'kill $emu 2> /dev/null; rm -f "$LOG"' EXIT
for _ in $(seq 1 50); do grep -q listening "$LOG" && break; sleep 0.1; done
"$POLL" --config "$ROOT/deploy/experiments/gateway-emulator.yaml" --set gateway.port=$PORT \
  --periods "$PERIODS"
