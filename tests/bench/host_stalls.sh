#!/usr/bin/env bash
# Does this machine stop a CPU for tens of milliseconds, and when? host_stall_bench (a pinned spin loop
# per CPU, SCHED_OTHER, no system call while it spins) under five loads, SECONDS each: one CPU busy, both
# busy, both at half duty, the loop's CPU at 30 % (about what the real-time loop takes at 0.5 ms), both
# at 20 %. With perf (Debian's linux-perf, root), each gap over 10 ms is checked against the timer ticks
# of its CPU (irq_vectors:local_timer_entry) and its context switches: a gap with neither is time the
# hypervisor did not run that vCPU (the guest kernel saw nothing happen: no interrupt, no task); one with
# a switch is a task of this machine's own (perf sched would name it).
#   usage: tests/bench/host_stalls.sh [SECONDS=40]      (about 5 x SECONDS)
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SECS=${1:-40}
[[ "$SECS" =~ ^[0-9]+$ ]] && [ "$SECS" -ge 5 ] && [ "$SECS" -le 3600 ] ||
  { echo "host_stalls: SECONDS must be a whole number in [5, 3600], got '$SECS'" >&2; exit 2; }
source "$ROOT/tests/bench/bench_lib.sh"
BENCH=$(bench_program "$ROOT/build" host_stall_bench) || exit 2
[ "$(nproc)" -ge 2 ] || { echo "host_stalls: needs two CPUs or more" >&2; exit 2; }
LAST=$(($(nproc) - 1))
WORK=$(mktemp -d /tmp/pam-host-stalls.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
use_perf=0
if [ "$(id -u)" = 0 ] && command -v perf > /dev/null &&
  perf record -q -k CLOCK_MONOTONIC -e irq_vectors:local_timer_entry -o "$WORK/probe.data" -- true > /dev/null 2>&1; then
  use_perf=1
fi

echo "# $(date -u +%Y-%m-%dT%H:%MZ), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) CPUs, kernel $(uname -r), preemption model $(preemption_model)"
echo "# host_stall_bench, $SECS s a row; $([ $use_perf = 1 ] && echo "each gap over 10 ms checked against its CPU's timer ticks and switches (perf)" || echo "no perf (root and linux-perf): gaps not checked against timer ticks")"
echo "| load | CPU | time spun % | gaps > 1 ms | > 10 ms | > 50 ms | longest (ms) | time in gaps > 10 ms | gaps > 10 ms with no tick and no switch on their CPU |"
echo "|---|---|---|---|---|---|---|---|---|"
# (each gap over 10 ms: what its CPU's timer and scheduler did inside it, after the table)
row() {  # NAME ARGS...
  local name=$1; shift
  if [ $use_perf = 1 ]; then
    perf record -q -a -k CLOCK_MONOTONIC -e irq_vectors:local_timer_entry -e sched:sched_switch -o "$WORK/row.data" -- \
      "$BENCH" "$@" --seconds "$SECS" > "$WORK/row.txt" 2> "$WORK/row.err" || { cat "$WORK/row.err" >&2; return 1; }
    perf script -i "$WORK/row.data" -F cpu,time,event 2> /dev/null |
      awk '{ gsub(/[\[\]:]/, "", $1); gsub(/:$/, "", $2); print $1 + 0, $2, $3 }' > "$WORK/events.txt"
  else
    "$BENCH" "$@" --seconds "$SECS" > "$WORK/row.txt" 2> "$WORK/row.err" || { cat "$WORK/row.err" >&2; return 1; }
    : > "$WORK/events.txt"
  fi
  python3 - "$name" "$use_perf" "$WORK/row.txt" "$WORK/events.txt" 2>> "$WORK/notes.txt" << 'EOF'
import bisect, re, sys
name, use_perf, out, events = sys.argv[1], sys.argv[2] == "1", sys.argv[3], sys.argv[4]
lines = open(out).read().splitlines()
t0 = float(next(l for l in lines if l.startswith("start:")).split()[2])
gaps = [(int(m.group(1)), float(m.group(2)), float(m.group(3)))
        for m in (re.match(r"  gap on cpu (\d+) at ([0-9.]+) s: ([0-9.]+) ms", l) for l in lines) if m]
ev = {}
for l in open(events):
    cpu, t, e = l.split()
    ev.setdefault((int(cpu), "switch" if "switch" in e else "tick"), []).append(float(t))
for v in ev.values(): v.sort()
def inside(cpu, kind, a, b):
    times = ev.get((cpu, kind), [])
    return bisect.bisect_left(times, b) - bisect.bisect_right(times, a)
notes = []
for l in lines:
    m = re.match(r"cpu (\d+): busy ([0-9.]+) %.*over 1 ms (\d+), over 10 ms (\d+), over 50 ms (\d+), longest ([0-9.]+) ms, ([0-9.]+) ms in gaps over 10 ms \(([0-9.]+) %\)", l)
    if not m: continue
    cpu = int(m.group(1))
    mine = [g for g in gaps if g[0] == cpu and g[2] > 10.0]
    quiet = "-"
    if use_perf:
        q = 0
        for _, at, ms in mine:
            a, b = t0 + at + 0.0005, t0 + at + ms / 1e3 - 0.0005  # inside the gap, edges left out
            ticks, switches = inside(cpu, "tick", a, b), inside(cpu, "switch", a, b)
            q += ticks + switches == 0
            notes.append(f"  ({name}: CPU {cpu} at {at:.3f} s: {ms:.1f} ms, {ticks} timer ticks and {switches} switches on it inside)")
        quiet = f"{q} of {len(mine)}"
    print(f"| {name} | {cpu} | {m.group(2)} | {m.group(3)} | {m.group(4)} | {m.group(5)} | {m.group(6)} | "
          f"{m.group(7)} ms ({m.group(8)} %) | {quiet} |")
for n in notes: print(n, file=sys.stderr)
EOF
}
row "CPU $LAST spinning, the others idle" --cpus "$LAST"
row "every CPU spinning" --cpus "$(seq -s, 0 "$LAST")"
row "every CPU at 50 % (0.5 of each 1 ms)" --cpus "$(seq -s, 0 "$LAST")" --duty 0.5
row "CPU $LAST at 30 % (the loop at 0.5 ms)" --cpus "$LAST" --duty 0.3
row "every CPU at 20 %" --cpus "$(seq -s, 0 "$LAST")" --duty 0.2
if [ -s "$WORK/notes.txt" ]; then echo; echo "gaps over 10 ms:"; sed 's/^  (/- /; s/)$//' "$WORK/notes.txt"; fi
