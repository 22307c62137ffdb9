#!/usr/bin/env python3
"""Where a whole ctest run's CPU goes, per test and per program, and when the machine sits idle.

Runs `ctest --test-dir BUILD -jJOBS [CTEST_ARGS...]` under `perf record -a` (97 samples a second on
every CPU, with the fork and exec events), then charges each sample to the test whose process tree it
came from (the ctest child it descends from: services reparented to PID 1 are lost to it, see
test_cpu.py for those) and prints: the idle share of every 20 s of the run, and the tests by CPU
seconds with the five programs that took most of each. Needs root (perf -a) and Debian's
linux-perf. 97 samples make one CPU second.

  usage: sudo tests/bench/suite_cpu.py BUILD_DIR [JOBS] [CTEST_ARGS...]
         tests/bench/suite_cpu.py --from-perf FILE      (a recording of an earlier run)
"""
import collections
import os
import re
import subprocess
import sys
import tempfile

HZ = 97


def record(build, jobs, extra):
    out = os.path.join(tempfile.mkdtemp(prefix="pam-suite-cpu-"), "perf.data")
    cmd = ["perf", "record", "-a", "-F", str(HZ), "-o", out, "--", "ctest", "--test-dir", build, f"-j{jobs}"] + extra
    print("suite_cpu:", " ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    return out


def analyse(perf_file):
    script = subprocess.run(["perf", "script", "-i", perf_file, "--show-task-events", "-F", "comm,pid,tid,time"],
                            capture_output=True, text=True, check=True).stdout
    parent, first_comm, ctest = {}, {}, None
    by = collections.Counter()
    idle, total = collections.Counter(), collections.Counter()
    start = None
    fork = re.compile(r"PERF_RECORD_FORK\((\d+):(\d+)\):\((\d+):(\d+)\)")
    comm = re.compile(r"PERF_RECORD_COMM(?: exec)?: (.*):(\d+)/(\d+)")
    sample = re.compile(r"\s*(\S+)\s+(\d+)/(\d+)\s+([\d.]+):")
    for line in script.splitlines():
        m = fork.search(line)
        if m:  # events come in time order: a reused pid gets its new parent before its samples
            pid, tid, ppid = int(m.group(1)), int(m.group(2)), int(m.group(3))
            if pid == tid:
                parent[pid] = ppid
                first_comm.pop(pid, None)
            continue
        m = comm.search(line)
        if m:
            pid = int(m.group(2))
            first_comm.setdefault(pid, m.group(1))
            if m.group(1) == "ctest" and ctest is None:
                ctest = pid
            continue
        m = None if "PERF_RECORD" in line else sample.match(line)  # (exits, maps: not samples)
        if not m:
            continue
        name, pid, t = m.group(1), int(m.group(2)), float(m.group(4))
        start = t if start is None else start
        b = int((t - start) // 20)
        total[b] += 1
        if name == "swapper":
            idle[b] += 1
        q, hops = pid, 0
        while q in parent and parent[q] != ctest and hops < 100:
            q, hops = parent[q], hops + 1
        test = q if parent.get(q) == ctest else None
        by[(test, first_comm.get(test, "?") if test else "(no test)", name)] += 1
    print("idle share per 20 s of the run:")
    for b in sorted(total):
        print(f"  {b * 20:4d}-{b * 20 + 20:4d} s  {100.0 * idle[b] / total[b]:3.0f} %")
    per = collections.Counter()
    progs = collections.defaultdict(collections.Counter)
    for (test, label, name), n in by.items():
        if name == "swapper":
            continue
        per[(test, label)] += n
        progs[(test, label)][name] += n
    print("CPU seconds per test (its first program's name; 'bash' for a script run through env) and its five largest programs:")
    for key, n in per.most_common(40):
        top = ", ".join(f"{p} {c / HZ:.1f}" for p, c in progs[key].most_common(5))
        print(f"  {n / HZ:7.1f}  {key[1][:20]:20s} (pid {key[0]}): {top}")


def main():
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if args else 2
    if args[0] == "--from-perf":
        analyse(args[1])
        return 0
    build = args[0]
    jobs = args[1] if len(args) > 1 else "2"
    perf_file = record(build, jobs, args[2:])
    analyse(perf_file)
    print(f"(the recording: {perf_file})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
