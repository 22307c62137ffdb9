#!/usr/bin/env bash
# The long fuzz runs (issue 11, item 5): each libFuzzer harness of tests/fuzz for 10 minutes
# (PAM_FUZZ_SECONDS), PAM_FUZZ_JOBS at a time (default 2: the 2-core VM), on a corpus kept in
# OUT/corpus between runs (seeded from tests/fuzz/corpus). Prints, per harness, the executions
# and executions per second, the coverage at the end (libFuzzer's cov: edges and ft: features),
# the corpus (files, bytes) and the crashes (each reproducer's path); exits 1 if any crashed.
#   tests/bench/fuzz_long.sh [OUT_DIR]         (default build/fuzz-long; the clang build goes there)
#   PAM_FUZZ_SECONDS=120 tests/bench/fuzz_long.sh       two minutes each
#   PAM_FUZZ_TARGETS="memory controller" ...             some harnesses only
#   PAM_FUZZ_BUILD=build-fuzz ...   an existing -DPAM_FUZZ=ON build (its pam_fuzz target is brought
#                                   up to date) instead of OUT/build (-O1)
# A crash's input replays with OUT/build/tests/fuzz/fuzz_TARGET FILE. Loopback only: the
# harnesses create no DDS participant and open no socket.
set -uo pipefail
SRC=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${1:-$SRC/build/fuzz-long}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
targets_override=${PAM_FUZZ_TARGETS:-}
# shellcheck source=../fuzz/fuzz_lib.sh
source "$SRC/tests/fuzz/fuzz_lib.sh"
[ -n "$targets_override" ] && read -r -a PAM_FUZZ_TARGETS <<<"$targets_override"
seconds=${PAM_FUZZ_SECONDS:-600}
jobs=${PAM_FUZZ_JOBS:-2}

echo "# fuzz_long.sh $(date -u '+%F %H:%M') UTC, $(nproc) cores, ${#PAM_FUZZ_TARGETS[@]} harnesses x ${seconds} s, $jobs at a time"
t0=$(date +%s)
if [ -n "${PAM_FUZZ_BUILD:-}" ]; then
  cmake --build "$PAM_FUZZ_BUILD" -j"$jobs" --target pam_fuzz >"$OUT/build.log" 2>&1 ||
    { tail -20 "$OUT/build.log" >&2; exit 2; }
  FUZZ_BIN=$(cd "$PAM_FUZZ_BUILD" && pwd)/tests/fuzz
  echo "# harnesses of $PAM_FUZZ_BUILD ($(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' "$PAM_FUZZ_BUILD/CMakeCache.txt"))"
else
  fuzz_build "$jobs" -O1 || exit 2
  echo "# clang build: $(($(date +%s) - t0)) s ($OUT/build, -O1)"
fi
t1=$(date +%s)
fuzz_all "$seconds" "$jobs" "$OUT/corpus"
rc=$?
echo "# fuzzing: $(($(date +%s) - t1)) s; logs in $OUT/runs/TARGET/log"
exit $rc
