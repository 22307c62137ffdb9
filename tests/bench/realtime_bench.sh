#!/usr/bin/env bash
# The real-time loop at each period: all four services with plant.clock=realtime, run the way a user
# runs them (pamctl run --config deploy/experiments/robust-1khz.yaml --set plant.clock=realtime: the
# experiment's SCHED_FIFO, CPU and memory-lock settings, no extra flag), N iterations per period.
# Just before each period's run, cyclictest (rt-tests) measures this machine's own wake-up latency
# at that interval, on the loop's CPU and priority: that is the floor under the services' figures.
# Prints one table row per period (and with PAM_BENCH_PAGE=1 one more at 1 ms with the live page on
# and a headless Chromium connected, with PAM_BENCH_NOSEC=1 one at 1 ms with DDS Security off; the
# other rows have the page off and security on, the default):
#   late commands (count, % of ticks), the command's lateness past its tick (median, p99, p99.9,
#   max; negative = in time), its response time, dropped commands, safe events (any cause: the
#   watchdog, a state fault), the plant's own tick wake-up delay, and cyclictest's figures.
#   tests/bench/realtime_bench.sh [iterations=15] [periods...=0.005 0.002 0.001 0.0005 0.0002]
#   (PAM_BENCH_CONFIG names another experiment; PAM_CYCLICTEST_SECONDS the cyclictest time, 10)
# Beside each row's late share: cyclictest's share of wake-ups later than the period, and beside the
# response median the pipe round trip (pam_roundtrip_bench pipe) measured just before on the same CPU
# and priority, with their ratio.
# PAM_BENCH_ROWS adds rows "SETTING:PERIOD", SETTING one of page (the live page on, one headless
# Chromium kept off the loop's CPUs, as deploy/README.md says to run a dashboard's browser; the CPUs
# in PAM_BENCH_BROWSER_CPUS if set), page-any (the same browser on any CPU, the loop's included: on a
# kernel whose preemption model is none, as the header says, it holds up a SCHED_FIFO wake-up on its
# CPU for up to 100 ms, tests/bench/browser_wakeup.sh), nosec (DDS Security off), ctl=LIST (controller.realtime_cpus=LIST: 0 puts the
# controller on CPU 0, beside the plant's last CPU; plant = on the plant's CPUs) or set=K=V+K=V (any
# keys, e.g. set=plant.watchdog=0.005+controller.realtime_cpus=0), e.g.
#   PAM_BENCH_ROWS="ctl=0:0.0005 ctl=0:0.0002" tests/bench/realtime_bench.sh 15 0.001 0.0005 0.0002
# The kernel's DAMON memory monitor, where it is on, stalls the CPUs at each of its samplings (every
# 500 ms on the VMs measured; tests/README.md, "Real time"): the header says whether it is on;
# PAM_BENCH_DAMON=off turns it off for the bench and back on at the end (root). PAM_BENCH_KEEP=1 keeps
# the run folders (their logs) and prints where.
# Needs root (or CAP_SYS_NICE and a memory-lock limit) for SCHED_FIFO and mlockall, as the services do.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
source "$ROOT/tests/bench/bench_lib.sh"
N=${1:-15}; shift || true
PERIODS=${*:-"0.005 0.002 0.001 0.0005 0.0002"}
CONFIG=${PAM_BENCH_CONFIG:-$ROOT/deploy/experiments/robust-1khz.yaml}
CT_SECONDS=${PAM_CYCLICTEST_SECONDS:-10}
export PAM_DDS_DOMAIN=${PAM_DDS_DOMAIN:-91}
PORT=${PAM_BENCH_PORT:-28791}
WORK=$(mktemp -d /tmp/pam-rt-bench.XXXXXX)
DAMON_DIR=/sys/kernel/mm/damon/admin/kdamonds
damon_on() { for f in "$DAMON_DIR"/*/state; do [ -f "$f" ] && [ "$(cat "$f")" = on ] && echo "$f"; done; }
DAMON_TURNED_OFF=()
restore_damon() { for f in "${DAMON_TURNED_OFF[@]}"; do echo on > "$f" 2> /dev/null; done; }
perf_pid=""  # PAM_BENCH_PERF=1: the row's perf recording, stopped at the row's end or on any exit
stop_perf() { [ -n "$perf_pid" ] && { kill -INT "$perf_pid" 2> /dev/null; wait "$perf_pid" 2> /dev/null; }; perf_pid=""; }
trap 'stop_perf; restore_damon; pkill -KILL -f -- "--user-data-dir=$WORK/" 2> /dev/null; for d in "$WORK"/run-*; do [ -d "$d" ] && "$ROOT/deploy/pamctl" down --run-dir "$d" > /dev/null 2>&1; done; if [ "${PAM_BENCH_KEEP:-}" = 1 ]; then echo "# kept $WORK"; else rm -rf "$WORK"; fi' EXIT
command -v cyclictest > /dev/null || { echo "realtime_bench: cyclictest is missing (deploy/setup.sh installs rt-tests)" >&2; exit 1; }

# The loop's CPU and priority as the experiment sets them (pam-sim resolves the file and defaults).
print_key() { "$ROOT/build/services/sim/pam-sim" --config "$CONFIG" --print-config 2> /dev/null | sed -nE "s/^ *$1: *\"?([^\"#]*)\"?.*/\1/p" | head -1 | tr -d ' '; }
PRIO=$(print_key realtime_priority); CPUS=$(print_key realtime_cpus)
[ "$CPUS" = last ] && CPUS=$(($(nproc) - 1))
[ -n "$PRIO" ] && [ "$PRIO" != 0 ] || PRIO=80
# The CPUs the loop does not use, for the page rows' browser: every online CPU but the plant's and the
# controller's (controller.realtime_cpus: plant = the plant's).
expand_cpus() { tr ',' '\n' <<< "$1" | awk -F- 'NF == 2 { for (c = $1; c <= $2; c++) print c; next } NF == 1 && $1 != "" { print $1 }'; }
CTL_CPUS=$("$ROOT/build/services/sim/pam-sim" --config "$CONFIG" --print-config 2> /dev/null |
  awk '/^[a-z]/ { c = ($1 == "controller:") } c && $1 == "realtime_cpus:" { gsub(/"/, "", $2); print $2; exit }')
[ "$CTL_CPUS" = plant ] && CTL_CPUS=$CPUS
[ -n "$CTL_CPUS" ] || CTL_CPUS=0-$(($(nproc) - 1))  # not pinned: any CPU may be the loop's
[ -n "$CPUS" ] || CTL_CPUS=0-$(($(nproc) - 1))
[ "$CTL_CPUS" = last ] && CTL_CPUS=$(($(nproc) - 1))
loop_cpus=$( { expand_cpus "$CPUS"; expand_cpus "$CTL_CPUS"; } | sort -un | paste -sd, -)
BROWSER_CPUS=${PAM_BENCH_BROWSER_CPUS:-$(seq 0 $(($(nproc) - 1)) | grep -vxF -f <(tr ',' '\n' <<< "$loop_cpus") | paste -sd, -)}

echo "# $(date -u +%Y-%m-%dT%H:%MZ), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) CPUs, kernel $(uname -r)"
echo "# kernel preemption model: $(preemption_model); the loop on CPUs $loop_cpus (SCHED_FIFO $PRIO); the page rows' browser on CPUs ${BROWSER_CPUS:-any} (page-any: any)"
if [ "${PAM_BENCH_DAMON:-}" = off ]; then
  for f in $(damon_on); do echo off > "$f" && DAMON_TURNED_OFF+=("$f"); done
  echo "# DAMON: turned off for the bench (${#DAMON_TURNED_OFF[@]} monitors), on again at its end"
else
  n_on=$(damon_on | wc -l)
  echo "# DAMON: $([ "$n_on" -gt 0 ] && echo "$n_on monitors on (PAM_BENCH_DAMON=off turns them off for the bench)" || echo off)"
fi
RT=$(bench_program "$ROOT/build" pam_roundtrip_bench) || exit 2
# The pipe round trip's median (us) on the loop's CPU and priority: the machine's floor for a hop.
pipe_median() {
  [ -x "$RT" ] || { echo "?"; return; }
  local aff=(); [ -n "$CPUS" ] && aff=(taskset -c "$CPUS")
  "${aff[@]}" chrt -f "$PRIO" "$RT" 10000 pipe 2> /dev/null | sed -nE 's/.*median +([0-9.]+) us.*/\1/p'
}

# cyclictest at interval p (s) for CT_SECONDS: "median p99 p99.9 max over-period count" in us.
cyclic() {
  local us=$(awk -v p="$1" 'BEGIN { printf "%d", p * 1e6 }') loops
  loops=$(awk -v p="$1" -v s="$CT_SECONDS" 'BEGIN { printf "%d", s / p }')
  local aff=(); [ -n "$CPUS" ] && aff=(-a "$CPUS")
  cyclictest -m -q -p "$PRIO" "${aff[@]}" -t 1 -i "$us" -l "$loops" -h 50000 > "$WORK/ct.txt" 2>&1
  awk -v period="$us" '
    /^[0-9]/ { bin = $1 + 0; c = $2 + 0; n += c; h[bin] += c; if (bin >= period) over += c }
    /# Max Latencies/ { max = $4 + 0 }
    /# Histogram Overflows/ { over_hist = $4 + 0 }
    END {
      n += over_hist; over += over_hist
      split("0.5 0.99 0.999", q, " ")
      for (i = 1; i <= 3; i++) { r[i] = q[i] * n; v[i] = max }
      seen = 0; j = 1
      for (b = 0; b < 50000 && j <= 3; b++) { seen += h[b]; while (j <= 3 && seen >= r[j]) { v[j] = b; j++ } }
      printf "%d %d %d %d %d %d\n", v[1], v[2], v[3], max, over, n
    }' "$WORK/ct.txt"
}

# PAM_BENCH_PERF=1: the plant's CPU recorded with perf through each run, and its slow ticks (no answer
# within a period, as the scheduler saw it) put down to their cause after the table
# (tests/bench/loop_stalls.py: the vCPU not run by the hypervisor, other tasks, the loop only).
PERF_CPU=""
causes=()
if [ "${PAM_BENCH_PERF:-0}" = 1 ]; then
  command -v perf > /dev/null || { echo "realtime_bench: PAM_BENCH_PERF=1 needs perf (Debian's linux-perf)" >&2; exit 2; }
  PERF_CPU=$(expand_cpus "$CPUS" | head -1)
  [ -n "$PERF_CPU" ] || { echo "realtime_bench: PAM_BENCH_PERF=1 needs plant.realtime_cpus set (the CPU to record)" >&2; exit 2; }
  echo "# perf: CPU $PERF_CPU recorded through each run (sched_switch, local timer); the slow ticks' causes after the table"
fi
echo "| period | setting | ticks | late | late % | cyclictest later than a period % | lateness median / p99 / p99.9 / max (us) | response median / p99 / p99.9 / max (us) | pipe round trip median (us) | response / pipe | dropped | safe events | plant wake-up p99 / max (us) | cyclictest median / p99 / p99.9 / max (us) | cyclictest wake-ups later than a period |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
runs="$PERIODS"
[ "${PAM_BENCH_PAGE:-0}" = 1 ] && runs="$runs page:0.001"
[ "${PAM_BENCH_NOSEC:-0}" = 1 ] && runs="$runs nosec:0.001"
runs="$runs ${PAM_BENCH_ROWS:-}"
i=0
for spec in $runs; do
  i=$((i + 1)); p=${spec##*:}; page=off; extra=(); browser=()
  ms=$(awk -v p="$p" 'BEGIN { printf "%g", p * 1000 }')
  case $spec in
    page:*) page=on; browser=(taskset -c "${BROWSER_CPUS:-0-$(($(nproc) - 1))}") ;;
    page-any:*) page="on, browser on any CPU"; browser=() ;;
    nosec:*) page="security off"; extra=(--set security.enabled=false) ;;
    ctl=*) c=${spec%:*}; c=${c#ctl=}; page="controller on CPUs $c"; extra=(--set "controller.realtime_cpus=$c") ;;
    set=*) c=${spec%:*}; c=${c#set=}; page="${c//+/, }"; IFS=+ read -ra kv <<< "$c"; for x in "${kv[@]}"; do extra+=(--set "$x"); done ;;
  esac
  read -r ct_med ct_99 ct_999 ct_max ct_over ct_n < <(cyclic "$p")
  pipe=$(pipe_median)
  dir=$WORK/run-$i
  port=0; [ "${page:0:2}" = on ] && port=$PORT
  if [ "${page:0:2}" = on ]; then  # one browser on the live page for the whole run
    ( for _ in $(seq 1 100); do curl -s -o /dev/null "http://127.0.0.1:$port/" && break; sleep 0.2; done
      exec "${browser[@]}" "${HEADLESS_CHROMIUM[@]}" "--user-data-dir=$WORK/profile-$i" "http://127.0.0.1:$port/" ) > /dev/null 2>&1 &
    disown
  fi
  t0=$SECONDS
  if [ -n "$PERF_CPU" ]; then  # the plant's CPU recorded through the run (loop_stalls.py reads it)
    perf record -q -k CLOCK_MONOTONIC -e sched:sched_switch -e irq_vectors:local_timer_entry -C "$PERF_CPU" \
      -o "$WORK/perf-$i.data" > "$WORK/perf-$i.log" 2>&1 &
    perf_pid=$!
  fi
  PAM_HTTP_PORT=$port "$ROOT/deploy/pamctl" run --run-dir "$dir" --config "$CONFIG" --set plant.clock=realtime \
    --set trial.period="$p" --set trial.iterations="$N" "${extra[@]}" > "$dir.out" 2>&1 &
  run_pid=$!
  # Bounded: a period the loop cannot hold reruns its iterations for ever (0.2 ms here).
  limit=$((N * 7 * 3 + 120))
  while kill -0 $run_pid 2> /dev/null && [ $((SECONDS - t0)) -lt $limit ]; do sleep 1; done
  if kill -0 $run_pid 2> /dev/null; then
    "$ROOT/deploy/pamctl" down --run-dir "$dir" > /dev/null 2>&1
    echo "| $ms ms | $page | did not finish in $limit s: $(grep -c 'info: committed iteration' "$dir/controller.log" 2> /dev/null) iterations committed, $(grep -c 'iteration [0-9]*: safe output:' "$dir/plant.log" 2> /dev/null) safe events, $(cat "$dir/plant.log" "$dir/controller.log" 2> /dev/null | grep "exited with" | grep -vc "not restarted") restarts; cyclictest $ct_over of $ct_n later than a period, pipe $pipe us ||||||||||||"
    wait $run_pid 2> /dev/null
    stop_perf; rm -f "$WORK/perf-$i.data"
    continue
  fi
  wait $run_pid
  rc=$?
  pkill -KILL -f -- "--user-data-dir=$WORK/profile-$i" 2> /dev/null
  if [ -n "$perf_pid" ]; then
    stop_perf
    causes+=("$ms ms, $page: $(python3 "$ROOT/tests/bench/loop_stalls.py" "$WORK/perf-$i.data" "$dir/plant.log" "$p" --summary 2>&1)")
    rm -f "$WORK/perf-$i.data"
  fi
  stop=$(grep -h "stopped:" "$dir/plant.log" 2> /dev/null | tail -1)
  timing=$(grep -h "timing:" "$dir/plant.log" 2> /dev/null | tail -1)
  if [ -z "$stop" ]; then
    echo "| $ms ms | $page | failed (exit $rc): $(tail -1 "$dir.out") ||||||||||||"
    continue
  fi
  restarts=$(cat "$dir/plant.log" "$dir/controller.log" 2> /dev/null | grep "exited with" | grep -vc "not restarted")
  num() { echo "$1" | sed -nE "s/.*$2.*/\1/p"; }  # the first group of a sed -E pattern, or nothing
  four() {  # "median / p99 / p99.9 / max" of one part (response, lateness, wake-up) of the timing line
    local part; part=$(echo "$timing" | sed -nE "s/.*$1 median (-?[0-9]+) us, p99 (-?[0-9]+) us, p99.9 (-?[0-9]+) us, max (-?[0-9]+) us.*/\1 \/ \2 \/ \3 \/ \4/p")
    echo "${part:-?}"
  }
  late=$(num "$stop" 'stopped: ([0-9]+) late'); ticks=$(num "$stop" 'late of ([0-9]+) ticks')
  dropped=$(num "$stop" ' ([0-9]+) dropped'); safe=$(num "$stop" ' ([0-9]+) safe events')
  wake=$(four "tick wake-up" | awk -F' / ' '{ print $2 " / " $4 }')
  note=""; [ "$restarts" -gt 0 ] && note=", ${restarts} service restarts"; [ $rc -ne 0 ] && note="$note, exit $rc"
  pct=$(awk -v late="$late" -v ticks="$ticks" 'BEGIN { printf "%.3f", (ticks > 0 ? 100 * late / ticks : 0) }')
  ct_pct=$(awk -v o="$ct_over" -v n="$ct_n" 'BEGIN { printf "%.3f", (n > 0 ? 100 * o / n : 0) }')
  resp=$(four "command response")
  ratio=$(awk -v r="${resp%% *}" -v q="$pipe" 'BEGIN { if (q + 0 > 0) printf "%.1fx", r / q; else print "?" }')
  drop_why=$(echo "$timing" | sed -nE 's/.*; dropped (.*)$/\1/p')
  echo "| $ms ms | $page | $ticks | $late | $pct % | $ct_pct % | $(four lateness) | $resp | $pipe | $ratio | $dropped${drop_why:+ ($drop_why)} | $safe$note | $wake | $ct_med / $ct_99 / $ct_999 / $ct_max | $ct_over of $ct_n ($((SECONDS - t0)) s) |"
done
if [ ${#causes[@]} -gt 0 ]; then
  echo
  echo "Slow ticks by cause (tests/bench/loop_stalls.py: no switch to the plant's receive thread within a period, or no tick for two):"
  for c in "${causes[@]}"; do echo "- $c"; done
fi
