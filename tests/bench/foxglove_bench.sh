#!/usr/bin/env bash
# What a Foxglove client costs a run, measured in one run on this machine: `pamctl run` without a
# client and with tests/tools/foxglove_check.js (Foxglove's own client libraries in node) reading
# plant/state, valve/command and controller/metrics (omgidl) and plant/state again (ros2msg) through
# pam-foxglove, alternated so that both see the same machine. Lockstep: seconds per iteration;
# real time at 1 kHz (robust-1khz.yaml, root for SCHED_FIFO): the plant's command response and the
# safe events, the client joining PAM_BENCH_JOIN seconds (8) after the start.
#   tests/bench/foxglove_bench.sh [repeats=2] [lockstep iteration seconds=2] [real-time iterations=3]
#   PAM_BENCH_REALTIME=0 skips the real-time rows.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${PAM_BUILD_DIR:-$ROOT/build}
REPEATS=${1:-2} DURATION=${2:-2} RT_ITERATIONS=${3:-3} JOIN=${PAM_BENCH_JOIN:-8}
WORK=$(mktemp -d /tmp/pam-foxglove-bench.XXXXXX)
trap '"$ROOT/deploy/pamctl" down --run-dir "$WORK/run" > /dev/null 2>&1; pkill -f "foxglove_check.js ws://127.0.0.1:$PORT" 2> /dev/null; rm -rf "$WORK"' EXIT
export PAM_KEYSTORE=$WORK/keys PAM_DDS_DOMAIN=64 PAM_BIN=$BUILD/services PAMCTL_RUNS=$WORK/runs
PORT=${PAM_BENCH_WS_PORT:-28765}
export PAM_WS_PORT=$PORT PAM_HTTP_PORT=${PAM_BENCH_HTTP_PORT:-28787}
"$ROOT/deploy/pamctl" keys init --quiet || exit 1
"$ROOT/tests/tools/npm_install.sh" > "$WORK/npm.log" 2>&1 || { cat "$WORK/npm.log"; exit 1; }
echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) CPUs, $(date +%F)"

# One run ($1: none or client; the rest: pamctl's options); the client starts $JOIN_AT s after it.
one() {
  local mode=$1; shift
  rm -rf "$WORK/run"
  "$ROOT/deploy/pamctl" run --run-dir "$WORK/run" --set rig=fxbench "$@" > "$WORK/out" 2>&1 &
  local rp=$! cp=""
  if [ "$mode" = client ]; then
    (sleep "$JOIN_AT"; cd "$ROOT/tests/tools" && exec node foxglove_check.js "ws://127.0.0.1:$PORT" fxbench 600 > "$WORK/client.json" 2> "$WORK/client.err") &
    cp=$!
  fi
  wait $rp || { cat "$WORK/out"; exit 1; }
  [ -n "$cp" ] && { wait "$cp" || { cat "$WORK/client.err"; exit 1; }; }
  frames=$(grep -o "stopped: [0-9]* frames sent, [0-9]* dropped" "$WORK/run/foxglove.log" | sed 's/stopped: //')
}

echo "== lockstep, $REPEATS x (3 iterations of $DURATION s at 0.1 ms), s per iteration"
JOIN_AT=0
for r in $(seq 1 "$REPEATS"); do
  for mode in none client; do
    one $mode --set trial.iterations=3 --set trial.duration="$DURATION"
    echo "$mode  run $r: $(grep -ho 'done in [0-9.]* s' "$WORK/run/controller.log" | awk '{ print $3 }' | tr '\n' ' ') ($frames)"
  done
done

[ "${PAM_BENCH_REALTIME:-1}" = 1 ] || exit 0
[ "$(id -u)" = 0 ] || { echo "(the real-time rows need root: SCHED_FIFO)"; exit 0; }
echo "== real time at 1 kHz, $REPEATS x ($RT_ITERATIONS iterations of robust-1khz.yaml), the client joining $JOIN s in"
JOIN_AT=$JOIN
for r in $(seq 1 "$REPEATS"); do
  for mode in none client; do
    one $mode --config "$ROOT/deploy/experiments/robust-1khz.yaml" --set plant.clock=realtime --set trial.iterations="$RT_ITERATIONS"
    resp=$(grep -o 'command response median [0-9]* us, p99 [0-9]* us' "$WORK/run/plant.log" | tail -n 1)
    echo "$mode  run $r: $resp; safe events $(grep -c 'went safe' "$WORK/run/controller.log") ($frames)"
  done
done
