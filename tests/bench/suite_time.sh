#!/usr/bin/env bash
# Where the test suite's time goes: the N slowest tests of the last ctest run in BUILD (from ctest's
# own record, Testing/Temporary/LastTest.log), each with its labels, and the time per tier
# (tests/README.md, "Tiers"). Run it after `ctest --test-dir build -j2`.
#   usage: tests/bench/suite_time.sh [BUILD_DIR] [N]      (default: build 20)
set -euo pipefail
BUILD=${1:-build}
N=${2:-20}
LOG=$BUILD/Testing/Temporary/LastTest.log
[ -f "$LOG" ] || { echo "suite_time: no $LOG: run ctest --test-dir $BUILD first" >&2; exit 2; }
# The labels from ctest's list, made on a shadow of the build tree so that LastTest.log stays as
# the run left it (tests/tiers.py).
copy=$(mktemp)
cp "$LOG" "$copy"
trap 'rm -f "$copy"' EXIT
python3 "$(dirname "$0")/../tiers.py" --json "$BUILD" | python3 -c '
import json, re, sys
log, n = sys.argv[1], int(sys.argv[2])
labels = {t["name"]: [v for p in t.get("properties", []) if p["name"] == "LABELS" for v in p["value"]]
          for t in json.load(sys.stdin)["tests"]}
times, name = {}, None
start = end = None
for line in open(log, errors="replace"):
    m = re.match(r"\d+/\d+ Testing: (\S+)", line)
    if m: name = m.group(1)
    m = re.match(r"Test time =\s*([0-9.]+) sec", line)
    if m and name: times[name] = float(m.group(1))
total = sum(times.values())
by = {"unit": 0.0, "service": 0.0, "long": 0.0}
count = {"unit": 0, "service": 0, "long": 0}
for k, t in times.items():
    for tier in by:
        if tier in labels.get(k, []): by[tier] += t; count[tier] += 1
print(f"{len(times)} tests in {log}: {total:.0f} s of test time (ctest -j2 runs two at a time where allowed)")
print("by tier: " + ", ".join(f"{tier} {count[tier]} tests {by[tier]:.0f} s" for tier in by))
print(f"the {n} slowest (seconds, labels, test):")
for k, t in sorted(times.items(), key=lambda kv: -kv[1])[:n]:
    tags = ",".join(labels.get(k, [])) or "-"
    print(f"{t:9.2f}  {tags:14s} {k}")
' "$copy" "$N"
