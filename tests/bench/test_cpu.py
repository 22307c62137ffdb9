#!/usr/bin/env python3
"""The CPU each ctest test takes, beside its wall time: each test run by ctest in a cgroup of its own
(cgroup v1 cpuacct, root), JOBS at a time, so that the services it starts (daemons reparented to PID 1
included) and every process they start are counted. The two-at-a-time part of command 2 is CPU-bound on
2 cores, so its CPU seconds are what to cut (tests/README.md, "Tiers").

  usage: sudo tests/bench/test_cpu.py BUILD_DIR JOBS TEST [TEST ...]
  e.g.:  sudo tests/bench/test_cpu.py build 2 Distributed.equivalence Distributed.full_trial

Prints one line per test as it ends (wall s, CPU s, ok or FAIL) and the totals."""
import os
import queue
import subprocess
import sys
import threading
import time

ROOT = "/sys/fs/cgroup/cpuacct"


def main():
    if len(sys.argv) < 4:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    if not os.path.isdir(ROOT) or os.geteuid() != 0:
        print(f"test_cpu: needs root and cgroup v1 cpuacct at {ROOT}", file=sys.stderr)
        return 2
    build, jobs, names = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    todo = queue.Queue()
    for n in names:
        todo.put(n)
    lock = threading.Lock()
    totals = [0.0, 0.0]
    failed = []

    def worker(w):
        while True:
            try:
                name = todo.get_nowait()
            except queue.Empty:
                return
            cg = f"{ROOT}/pam_test_cpu_{os.getpid()}_{w}"
            os.makedirs(cg, exist_ok=True)
            start = time.time()
            p = subprocess.run(["bash", "-c", f"echo $$ > {cg}/tasks; exec ctest --test-dir {build} -R '^{name}$'"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            wall = time.time() - start
            time.sleep(1.0)  # what the test left to stop by itself
            with open(f"{cg}/cpuacct.usage") as f:
                cpu = int(f.read()) / 1e9
            with open(f"{cg}/tasks") as f:
                for pid in f.read().split():  # anything still there is killed (a test cleans up after itself)
                    try:
                        os.kill(int(pid), 9)
                    except OSError:
                        pass
            time.sleep(0.2)
            try:
                os.rmdir(cg)
            except OSError:
                pass
            ok = p.returncode == 0 and "100% tests passed" in p.stdout
            with lock:
                totals[0] += wall
                totals[1] += cpu
                if not ok:
                    failed.append(name)
                print(f"{wall:7.1f} s wall {cpu:7.1f} s CPU  {'ok  ' if ok else 'FAIL'} {name}", flush=True)

    threads = [threading.Thread(target=worker, args=(w,)) for w in range(jobs)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print(f"{len(names)} tests: {totals[0]:.0f} s of wall time, {totals[1]:.0f} s of CPU"
          + (f"; failed: {' '.join(failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
