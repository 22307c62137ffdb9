#!/usr/bin/env python3
"""Tests.tiers: every ctest test carries exactly one tier label, unit, service or long
(tests/README.md, "Tiers"), so that `ctest -L unit` is the edit loop and a test added later cannot
forget its tier. Reads ctest's own list of the build tree (ctest --show-only=json-v1).

usage: tiers.py BUILD_DIR"""
import json
import os
import subprocess
import sys

TIERS = {"unit", "service", "long"}


def show_only(build: str) -> str:
    """ctest's list of the tests as JSON. Listing rewrites Testing/Temporary/LastTest.log, the
    record of the last run that tests/bench/suite_time.sh reads: it is put back afterwards."""
    log = os.path.join(build, "Testing", "Temporary", "LastTest.log")
    kept = open(log, "rb").read() if os.path.exists(log) else None
    try:
        return subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1"], check=True,
                              capture_output=True, text=True).stdout
    finally:
        if kept is not None:
            with open(log, "wb") as f:
                f.write(kept)


def main() -> int:
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    out = show_only(build)
    tests = json.loads(out)["tests"]
    counts = {t: 0 for t in TIERS}
    bad = []
    for t in tests:
        labels = []
        for p in t.get("properties", []):
            if p["name"] == "LABELS":
                labels = p["value"]
        tiers = sorted(TIERS.intersection(labels))
        if len(tiers) != 1:
            bad.append(f"{t['name']}: labels {labels or 'none'}")
        else:
            counts[tiers[0]] += 1
    print(f"{len(tests)} tests: " + ", ".join(f"{counts[t]} {t}" for t in ("unit", "service", "long")))
    if bad:
        print(f"{len(bad)} tests without exactly one of the tier labels unit, service, long "
              "(tests/README.md, \"Tiers\"):")
        for b in bad:
            print("  " + b)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
