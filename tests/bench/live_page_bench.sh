#!/usr/bin/env bash
# Does the live page slow the control loop? Runs the services in lockstep (pamctl run, the full
# Section V trial of 70,000 samples per iteration) with the page off (--http-port 0), on with no
# browser, with 1 and 4 headless Chromium pages open for the whole run, and with 4 plain SSE
# readers (curl: the monitor's serving cost without a browser's drawing), ROUNDS times each in
# turn, and prints the plant-controller samples per second of every iteration (from the
# controller's "iteration k done in X s").
#   tests/bench/live_page_bench.sh [iterations=3] [rounds=2]
#   (PAM_BENCH_MODES="off 1-browser" runs only those; PAM_BIN names the build's services folder)
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
source "$ROOT/tests/bench/bench_lib.sh"
N=${1:-3}
ROUNDS=${2:-2}
export PAM_DDS_DOMAIN=${PAM_DDS_DOMAIN:-97}
PORT=${PAM_BENCH_PORT:-28797}
URL=http://127.0.0.1:$PORT/
WORK=$(mktemp -d /tmp/pam-live-bench.XXXXXX)
readers=()
trap 'pkill -KILL -f -- "--user-data-dir=$WORK/" 2> /dev/null; [ ${#readers[@]} -gt 0 ] && kill "${readers[@]}" 2> /dev/null; for d in "$WORK"/run-*; do "$ROOT/deploy/pamctl" down --run-dir "$d" > /dev/null 2>&1; done; rm -rf "$WORK"' EXIT

browsers() {  # n: headless Chromium pages on the live page, left open
  for i in $(seq 1 "$1"); do
    "${HEADLESS_CHROMIUM[@]}" "--user-data-dir=$WORK/profile-$run-$i" "$URL" > /dev/null 2>&1 &
    disown
  done
}

echo "| page | round | samples/s per iteration (70,000 samples each) | mean |"
echo "|---|---|---|---|"
run=0
for round in $(seq 1 "$ROUNDS"); do
  for mode in ${PAM_BENCH_MODES:-off no-browser 1-browser 4-browsers 4-curl}; do
    run=$((run + 1))
    dir=$WORK/run-$run
    port=$PORT
    [ $mode = off ] && port=0
    PAM_HTTP_PORT=$port "$ROOT/deploy/pamctl" up --run-dir "$dir" --set rig=live_bench --set trial.iterations=$N \
      > "$WORK/up.txt" 2>&1 || { cat "$WORK/up.txt"; exit 1; }
    if [ $mode != off ]; then
      for _ in $(seq 1 100); do curl -sf "${URL}api/state" -o /dev/null && break; sleep 0.1; done
      case $mode in
        1-browser) browsers 1 ;;
        4-browsers) browsers 4 ;;
        4-curl) for _ in 1 2 3 4; do curl -sN "${URL}events" > /dev/null & readers+=($!); done ;;
      esac
    fi
    while [ ! -f "$dir/controller.exit" ]; do sleep 0.5; done
    clients=$([ $mode = off ] && echo - || curl -s "${URL}api/state" | grep -o '"clients":[0-9]*' | cut -d: -f2)
    pkill -KILL -f -- "--user-data-dir=$WORK/profile-$run-" 2> /dev/null
    [ ${#readers[@]} -gt 0 ] && { kill "${readers[@]}" 2> /dev/null; wait "${readers[@]}" 2> /dev/null; readers=(); }
    "$ROOT/deploy/pamctl" down --run-dir "$dir" > /dev/null
    grep -o "iteration [0-9]* done in [0-9.]* s" "$dir/controller.log" |
      awk -v mode="$mode" -v round="$round" -v c="$clients" '{ r = 70000 / $5; s = s sprintf("%s%.0f", n ? ", " : "", r); t += r; n++ }
        END { printf "| %s (browsers connected at the end: %s) | %d | %s | %.0f |\n", mode, c, round, s, t / n }'
  done
done
