#!/usr/bin/env bash
# ctest fuzz_smoke.*: the libFuzzer harnesses built with clang in a folder of the build tree (the
# default build is gcc's) and each run for 15 s (PAM_FUZZ_SMOKE_SECONDS) from the seed corpora of
# tests/fuzz/corpus, one ctest test per harness so that each takes one CPU beside other tests and a
# failure names its harness. Fails on any crash, leak, hang or failed property, on a failed build, and
# when clang or libFuzzer is missing (deploy/setup.sh installs them): it never skips.
#   smoke.sh SOURCE_DIR OUT_DIR build          fuzz_smoke.build: the clang build (about a minute
#                                              from nothing on 2 cores), the fixture of the runs
#   smoke.sh SOURCE_DIR OUT_DIR run TARGET     fuzz_smoke.TARGET: that harness for 15 s
#   smoke.sh SOURCE_DIR OUT_DIR                both, every harness two at a time (as before)
set -uo pipefail
SRC=$(cd "$1" && pwd)
OUT=$2
mode=${3:-all}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
# shellcheck source=fuzz_lib.sh
source "$SRC/tests/fuzz/fuzz_lib.sh"
seconds=${PAM_FUZZ_SMOKE_SECONDS:-15}

build() {
  local start; start=$(date +%s)
  fuzz_build 2 -O1 || return 1
  echo "fuzz smoke: clang build of the harnesses $(($(date +%s) - start)) s"
}

case "$mode" in
  build) build ;;
  run)
    t=${4:?smoke.sh SOURCE_DIR OUT_DIR run TARGET}
    [[ " ${PAM_FUZZ_TARGETS[*]} " == *" $t "* ]] || { echo "fuzz smoke: no harness '$t' (${PAM_FUZZ_TARGETS[*]})" >&2; exit 2; }
    [ -x "$OUT/build/tests/fuzz/fuzz_$t" ] || { echo "fuzz smoke: $OUT/build/tests/fuzz/fuzz_$t is not built (fuzz_smoke.build)" >&2; exit 1; }
    # A fresh corpus each run (from the seeds): the smoke test checks the harness and its seeds, it
    # does not accumulate.
    rm -rf "$OUT/corpus/$t"
    fuzz_run "$t" "$seconds" "$OUT/corpus/$t"
    if ! fuzz_report "$t" "$OUT/corpus/$t"; then
      echo "fuzz smoke: $t FAILED (its log and reproducers under $OUT/runs/$t; replay: $OUT/build/tests/fuzz/fuzz_$t FILE)"
      exit 1
    fi
    echo "fuzz smoke: $t clean after $seconds s"
    ;;
  all)
    start=$(date +%s)
    build || exit 1
    built=$(date +%s)
    rm -rf "$OUT/corpus"
    fuzz_all "$seconds" 2 "$OUT/corpus"
    rc=$?
    echo "fuzz smoke: ${#PAM_FUZZ_TARGETS[@]} harnesses x ${seconds} s in $(($(date +%s) - built)) s; total $(($(date +%s) - start)) s"
    [ $rc -eq 0 ] || { echo "fuzz smoke: FAILED (logs and reproducers under $OUT/runs)"; exit 1; }
    echo "fuzz smoke: all ${#PAM_FUZZ_TARGETS[@]} harnesses clean"
    ;;
  *) echo "smoke.sh: unknown mode '$mode' (build, run TARGET)" >&2; exit 2 ;;
esac
