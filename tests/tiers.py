#!/usr/bin/env python3
"""Tests.tiers: every ctest test carries exactly one tier label, unit, service or long
(tests/README.md, "Tiers"), so that `ctest -L unit` is the edit loop and a test added later cannot
forget its tier. Reads ctest's own list of the build tree (ctest --show-only=json-v1).

usage: tiers.py BUILD_DIR"""
import json
import subprocess
import sys

TIERS = {"unit", "service", "long"}


def main() -> int:
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    out = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1"], check=True,
                         capture_output=True, text=True).stdout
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
