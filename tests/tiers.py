#!/usr/bin/env python3
"""Tests.tiers: every ctest test carries exactly one tier label, unit, service or long
(tests/README.md, "Tiers"), so that `ctest -L unit` is the edit loop and a test added later cannot
forget its tier. Reads ctest's own list of the build tree (ctest --show-only=json-v1).

usage: tiers.py BUILD_DIR        (the check)
       tiers.py --json BUILD_DIR (ctest's list, LastTest.log untouched)"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

TIERS = {"unit", "service", "long"}


def show_only(build: str) -> str:
    """ctest's list of the tests as JSON. Listing writes Testing/Temporary/LastTest.log where it
    runs, so it runs on a shadow of the build tree (its CTestTestfile.cmake files, which name the
    real binaries by absolute path): the build's own LastTest.log, being written by the ctest run
    this check is part of, or read by tests/bench/suite_time.sh, is never touched. (Putting it back
    after listing, as this did before, cut the log of the run in progress: seen 2026-12-21.)"""
    build = os.path.abspath(build)
    with tempfile.TemporaryDirectory(prefix="pam-tiers-") as shadow:
        for root, _dirs, files in os.walk(build):
            if "CTestTestfile.cmake" in files:
                dest = os.path.join(shadow, os.path.relpath(root, build))
                os.makedirs(dest, exist_ok=True)
                shutil.copy(os.path.join(root, "CTestTestfile.cmake"), dest)
        return subprocess.run(["ctest", "--test-dir", shadow, "--show-only=json-v1"], check=True,
                              capture_output=True, text=True).stdout


def main() -> int:
    if len(sys.argv) > 2 and sys.argv[1] == "--json":  # the list alone (tests/bench/suite_time.sh)
        sys.stdout.write(show_only(sys.argv[2]))
        return 0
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
