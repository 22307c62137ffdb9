#!/usr/bin/env bash
# What a browser on the loop's CPU does to a SCHED_FIFO wake-up on this machine, without the services'
# loop in the way: cyclictest on the loop's CPU and priority (robust-1khz.yaml's plant.realtime_cpus and
# plant.realtime_priority), 1 ms interval, for SECONDS each, (1) with no browser, (2) with one headless
# Chromium on the live page of a running lockstep `pamctl run` on the same CPU, (3) with it on the other
# CPUs. The kernel's preemption model is printed: under "none" a task in the kernel is not preempted until
# it gives the CPU up, so a browser's long system calls hold a FIFO thread's wake-up on its CPU.
#   usage: tests/bench/browser_wakeup.sh [SECONDS=60]      (root: SCHED_FIFO; about 3.5 x SECONDS)
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SECONDS_EACH=${1:-60}
[[ "$SECONDS_EACH" =~ ^[0-9]+$ ]] && [ "$SECONDS_EACH" -ge 5 ] && [ "$SECONDS_EACH" -le 600 ] ||
  { echo "browser_wakeup: SECONDS must be a whole number in [5, 600], got '$SECONDS_EACH'" >&2; exit 2; }
command -v cyclictest > /dev/null || { echo "browser_wakeup: cyclictest is missing (deploy/setup.sh installs rt-tests)" >&2; exit 2; }
command -v chromium > /dev/null || { echo "browser_wakeup: chromium is missing (deploy/setup.sh installs it)" >&2; exit 2; }
CONFIG=$ROOT/deploy/experiments/robust-1khz.yaml
SIM=$ROOT/build/services/sim/pam-sim
source "$ROOT/tests/bench/bench_lib.sh"
[ -x "$SIM" ] || { echo "browser_wakeup: build first (deploy/build.sh): no $SIM" >&2; exit 2; }
key() { "$SIM" --config "$CONFIG" --print-config 2> /dev/null | sed -nE "s/^  $1: *\"?([^\"#]*)\"?.*/\1/p" | head -1 | tr -d ' '; }
PRIO=$(key realtime_priority); CPU=$(key realtime_cpus)
[ "$CPU" = last ] && CPU=$(($(nproc) - 1))
[[ "$CPU" =~ ^[0-9]+$ ]] || { echo "browser_wakeup: takes one loop CPU, robust-1khz.yaml says '$CPU'" >&2; exit 2; }
OTHER=$(seq 0 $(($(nproc) - 1)) | grep -vx "$CPU" | paste -sd, -)
[ -n "$OTHER" ] || { echo "browser_wakeup: needs two CPUs or more" >&2; exit 2; }
WORK=$(mktemp -d /tmp/pam-browser-wakeup.XXXXXX)
export PAM_DDS_DOMAIN=${PAM_DDS_DOMAIN:-94}
PORT=${PAM_BENCH_PORT:-28794}
run_pid=""
stop_run() {  # the services down, then pamctl run itself (it would wait on for them), then the folder
  pkill -KILL -f -- "--user-data-dir=$WORK/" 2> /dev/null
  "$ROOT/deploy/pamctl" down --run-dir "$WORK/run" > /dev/null 2>&1
  if [ -n "$run_pid" ]; then
    for _ in $(seq 1 50); do kill -0 "$run_pid" 2> /dev/null || break; sleep 0.2; done
    kill "$run_pid" 2> /dev/null; wait "$run_pid" 2> /dev/null
  fi
  rm -rf "$WORK"
}
trap stop_run EXIT

echo "# $(date -u +%Y-%m-%dT%H:%MZ), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) CPUs, kernel $(uname -r), preemption model $(preemption_model)"
echo "# cyclictest on CPU $CPU at SCHED_FIFO $PRIO, 1 ms interval, $SECONDS_EACH s a row; a lockstep pamctl run of robust-1khz.yaml with the live page throughout"

# A run longer than the rows: robust-1khz.yaml in lockstep (its profiles of 7,000 samples; the default
# trial's 30 MB commits stall the machine on their own), 2,000 iterations of about 1.5 s, stopped at the end.
PAM_HTTP_PORT=$PORT "$ROOT/deploy/pamctl" run --run-dir "$WORK/run" --config "$CONFIG" --set trial.iterations=2000 > "$WORK/run.out" 2>&1 &
run_pid=$!
for _ in $(seq 1 150); do curl -s -o /dev/null "http://127.0.0.1:$PORT/" && break; sleep 0.2; done
curl -s -o /dev/null "http://127.0.0.1:$PORT/" || { cat "$WORK/run.out"; echo "browser_wakeup: no live page on port $PORT" >&2; exit 1; }

echo "| browser | wake-ups | median (us) | p99.9 (us) | max (us) | over 1 ms | over 10 ms |"
echo "|---|---|---|---|---|---|---|"
row() {  # NAME CPUS (empty: no browser)
  if [ -n "$2" ]; then
    ( exec taskset -c "$2" "${HEADLESS_CHROMIUM[@]}" "--user-data-dir=$WORK/profile-$2" "http://127.0.0.1:$PORT/" ) \
      > /dev/null 2>&1 &
    disown
    sleep 3  # the page loaded and streaming
  fi
  cyclictest -m -q -p "$PRIO" -a "$CPU" -t 1 -i 1000 -l $((SECONDS_EACH * 1000)) -h 200000 > "$WORK/ct.txt" 2>&1
  pkill -KILL -f -- "--user-data-dir=$WORK/" 2> /dev/null
  awk -v name="$1" '
    /^[0-9]/ { b = $1 + 0; c = $2 + 0; n += c; h[b] += c; if (b > 1000) o1 += c; if (b > 10000) o10 += c }
    /# Max Latencies/ { max = $4 + 0 }
    /# Histogram Overflows/ { of = $4 + 0 }
    END {
      n += of; o1 += of; o10 += of; s = 0; med = p999 = max; got_med = got_p999 = 0
      for (b = 0; b < 200000 && !got_p999; b++) { if (!(b in h)) continue; s += h[b]
        if (!got_med && s >= 0.5 * n) { med = b; got_med = 1 }
        if (s >= 0.999 * n) { p999 = b; got_p999 = 1 } }
      printf "| %s | %d | %d | %d | %d | %d | %d |\n", name, n, med, p999, max, o1, o10 }' "$WORK/ct.txt"
}
row "none" ""
row "on the loop's CPU $CPU" "$CPU"
row "on CPUs $OTHER" "$OTHER"
