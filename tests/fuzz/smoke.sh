#!/usr/bin/env bash
# ctest fuzz_smoke: builds the libFuzzer harnesses with clang in a folder of the build tree (the
# default build is gcc's) and runs each for 15 s (PAM_FUZZ_SMOKE_SECONDS), two at a time, from
# the seed corpora of tests/fuzz/corpus. Fails on any crash, leak, hang or failed property, on a
# failed build, and when clang or libFuzzer is missing (deploy/setup.sh installs them): it never
# skips. About 2 minutes from nothing on 2 cores (the clang build of the cores), 50 s after.
#   usage: smoke.sh SOURCE_DIR OUT_DIR
set -uo pipefail
SRC=$(cd "$1" && pwd)
OUT=$2
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
# shellcheck source=fuzz_lib.sh
source "$SRC/tests/fuzz/fuzz_lib.sh"
seconds=${PAM_FUZZ_SMOKE_SECONDS:-15}

start=$(date +%s)
fuzz_build 2 -O1 || exit 1
built=$(date +%s)
echo "fuzz smoke: clang build of the harnesses $((built - start)) s"
# A fresh corpus each run (from the seeds): the smoke test checks the harnesses and the seeds, it
# does not accumulate.
rm -rf "$OUT/corpus"
fuzz_all "$seconds" 2 "$OUT/corpus"
rc=$?
end=$(date +%s)
echo "fuzz smoke: ${#PAM_FUZZ_TARGETS[@]} harnesses x ${seconds} s in $((end - built)) s; total $((end - start)) s"
if [ $rc -ne 0 ]; then
  echo "fuzz smoke: FAILED (logs and reproducers under $OUT/runs; replay: $OUT/build/tests/fuzz/fuzz_TARGET FILE)"
  exit 1
fi
echo "fuzz smoke: all ${#PAM_FUZZ_TARGETS[@]} harnesses clean"
