#!/usr/bin/env python3
"""Why the real-time loop's ticks went unanswered: a perf recording of the loop's CPU read against a run.

Reads `perf record -k CLOCK_MONOTONIC -e sched:sched_switch -e irq_vectors:local_timer_entry -C CPU`
(what `PAM_BENCH_PERF=1 tests/bench/realtime_bench.sh` records) and the run's plant.log (its iterations'
start and end, to look inside iterations only). The plant's tick thread is the pam-plant thread switched
in from idle most often, its receive thread the one switched in after pam-controller most often. A tick
is slow when the plant's receive thread was not switched in between it and one period later, or the next
tick came more than two periods after it (seen from the scheduler only: close to the plant's own count of
late ticks, not equal to it; a receive thread still running when the command comes is not switched in).
Each slow tick is put in one class:
  - vCPU not run: somewhere in it the CPU recorded nothing for longer than the 4 ms timer tick (no
    interrupt, no switch): the hypervisor did not run this vCPU (tests/bench/host_stalls.sh shows it
    with a spin loop alone);
  - other tasks: a task other than the loop's (plant or controller) ran on the CPU in it;
  - the loop's own threads only.
Prints the counts, the tasks met, and the event-free gaps over 10 ms inside iterations.

  usage: tests/bench/loop_stalls.py PERF_DATA PLANT_LOG PERIOD_S [--summary]
  (--summary: one line, "V vCPU not run, O other tasks, L loop only, of N slow ticks; ...")
The clocks: plant.log's wall-clock times are turned into CLOCK_MONOTONIC with this machine's offset now,
so read the recording on the machine that made it, before a clock step.
"""
import bisect
import collections
import datetime
import re
import subprocess
import sys
import time

LOOP = ("pam-plant", "pam-controller")


def iterations(plant_log):
    off = time.time() - time.monotonic()
    wins, start = [], None
    for line in open(plant_log, errors="replace"):
        m = re.match(r"(\S+ \S+) pam-plant info: iteration (\d+) (started|done)", line)
        if not m:
            continue
        wall = datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").replace(tzinfo=datetime.timezone.utc)
        t = wall.timestamp() - off
        if m.group(3) == "started":
            start = t
        elif start is not None:
            wins.append((start + 0.02, t - 0.02))  # the edges (start request, end) left out
            start = None
    return wins


def events(data, t_from, t_to):
    out = subprocess.run(["perf", "script", "-i", data, "--time", f"{t_from:.6f},{t_to:.6f}", "-F", "time,event,trace"],
                         capture_output=True, text=True, check=False).stdout
    times, switches = [], []
    for line in out.splitlines():
        m = re.match(r"\s*([0-9.]+):\s+(\S+):\s*(.*)", line)
        if not m:
            continue
        t = float(m.group(1))
        times.append(t)
        if m.group(2) == "sched:sched_switch":
            s = re.search(r"prev_comm=(.*?) prev_pid=(\d+).*next_comm=(.*?) next_pid=(\d+)", m.group(3))
            if s:
                switches.append((t, s.group(1), int(s.group(2)), s.group(3), int(s.group(4))))
    return times, switches


def main():
    args = [a for a in sys.argv[1:] if a != "--summary"]
    if len(args) != 3:
        sys.exit(next(p for p in __doc__.split("\n\n") if p.lstrip().startswith("usage:")))
    data, plant_log, period = args[0], args[1], float(args[2])
    wins = iterations(plant_log)
    if not wins:
        sys.exit(f"loop_stalls: no iteration started and done in {plant_log}")
    inside = lambda t: any(a <= t <= b for a, b in wins)
    times, sw = events(data, wins[0][0] - 1.0, wins[-1][1] + 1.0)
    idle_in = collections.Counter(s[4] for s in sw if s[1].startswith("swapper") and s[3] == "pam-plant")
    if not idle_in:
        sys.exit(f"loop_stalls: no pam-plant thread on the recorded CPU in {data} during the run")
    tick = idle_in.most_common(1)[0][0]
    after = collections.Counter(s[4] for s in sw if s[1] == "pam-controller" and s[3] == "pam-plant" and s[4] != tick)
    recv = after.most_common(1)[0][0] if after else -1
    T = [s[0] for s in sw if s[4] == tick]
    R = [s[0] for s in sw if s[4] == recv]
    late = []
    for k in range(len(T) - 1):
        if not inside(T[k]):
            continue
        j = bisect.bisect_right(R, T[k])
        r = R[j] if j < len(R) else None
        if r is None or r > T[k] + period or T[k + 1] - T[k] > 2 * period:
            late.append((T[k], max(T[k + 1], r or T[k + 1])))
    classes, tasks = collections.Counter(), collections.Counter()
    for a, b in late:
        i, j = bisect.bisect_left(times, a - period), bisect.bisect_right(times, b)
        ts = [a - period] + times[i:j] + [b]
        gap = max(ts[n + 1] - ts[n] for n in range(len(ts) - 1))
        if gap > 0.0045:
            classes["vCPU not run"] += 1
            continue
        others = {s[3].split("/")[0] for s in sw if a - period <= s[0] <= b and s[4] != 0 and s[3] not in LOOP}
        classes["other tasks" if others else "loop only"] += 1
        tasks.update(others)
    gaps = [(times[n + 1] - times[n], times[n]) for n in range(len(times) - 1)
            if times[n + 1] - times[n] > 0.010 and inside(times[n])]
    gap_text = ", ".join(f"{g * 1e3:.1f} ms" for g, _ in gaps) or "none"
    if "--summary" in sys.argv:
        print(f"{classes['vCPU not run']} vCPU not run, {classes['other tasks']} other tasks, {classes['loop only']} loop "
              f"only, of {len(late)} slow ticks; CPU silent over 10 ms: {gap_text}")
        return
    print(f"{len(wins)} iterations, {sum(b - a for a, b in wins):.1f} s inside them; tick thread {tick} ({len(T)} runs), "
          f"receive thread {recv} ({len(R)} runs)")
    print(f"slow ticks: {len(late)}")
    for c in ("vCPU not run", "other tasks", "loop only"):
        print(f"  {classes[c]:6d}  {c}")
    print("tasks met in the 'other tasks' ones (ticks with each):", ", ".join(f"{k} {v}" for k, v in tasks.most_common(12)) or "-")
    print("the CPU silent for over 10 ms inside iterations:", ", ".join(f"{g * 1e3:.1f} ms at {t:.3f}" for g, t in gaps) or "never")


if __name__ == "__main__":
    main()
