#!/usr/bin/env python3
"""Bench.compile: the bench programs are not in the default build (each bench script builds the ones it
runs, tests/bench/bench_lib.sh); this compiles every source of theirs with the build's own command line
(build/compile_commands.json) and -fsyntax-only, so that command 2 still fails on a bench that does not
compile. What it does not check is their link, which the scripts do when they build them.

    tests/bench/compile_check.py BUILD TARGET...
"""
import json
import os
import shlex
import subprocess
import sys
import time


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    build, targets = sys.argv[1], sys.argv[2:]
    db = os.path.join(build, "compile_commands.json")
    try:
        with open(db) as f:
            entries = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"Bench.compile: cannot read {db} ({e}): configure with CMAKE_EXPORT_COMPILE_COMMANDS (the default)")
    failed, done = [], 0
    for target in targets:
        marker = f"CMakeFiles/{target}.dir/"
        mine = [e for e in entries if marker in e.get("command", "") and "/tests/bench" in e["directory"]]
        if not mine:
            failed.append(f"{target}: no source of it in {db}")
            continue
        for e in mine:
            argv = shlex.split(e["command"])
            out = []
            skip = False
            for a in argv:  # drop "-o OBJECT" and "-c": nothing is written
                if skip:
                    skip = False
                    continue
                if a == "-o":
                    skip = True
                    continue
                if a == "-c":
                    continue
                out.append(a)
            out.append("-fsyntax-only")
            if e["file"] not in out:
                out.append(e["file"])
            t0 = time.monotonic()
            r = subprocess.run(out, cwd=e["directory"], capture_output=True, text=True)
            took = time.monotonic() - t0
            name = os.path.relpath(e["file"], os.path.abspath(build))
            if r.returncode != 0:
                failed.append(f"{target}: {name} does not compile:\n{r.stderr[-4000:]}")
            else:
                done += 1
                print(f"{target}: {name} compiles ({took:.1f} s)")
    if failed:
        print("\n".join(failed))
        sys.exit(1)
    print(f"Bench.compile: {done} sources of {len(targets)} bench programs compile")


if __name__ == "__main__":
    main()
