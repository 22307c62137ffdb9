# The fuzz harnesses' build and runs, shared by tests/fuzz/smoke.sh (ctest: 15 s each) and
# tests/bench/fuzz_long.sh (10 minutes each). Sourced; needs SRC (the source tree) and OUT (a
# folder of its own, e.g. under the build tree). Nothing here opens a socket: the harnesses link
# the DDS-free cores only and create no participant.

PAM_FUZZ_TARGETS=(config assembler memory plant controller monitor profile_codec mcap_reader http_request cdr_json)

# fuzz_build JOBS OPT: a clang build of the harnesses in $OUT/build: every library of the tree
# with -fsanitize=fuzzer-no-link,address,undefined (tests/fuzz/CMakeLists.txt), OPT (-O1: -O0
# compiles a third faster but runs the harnesses 10 to 50 times slower), line tables. Fails (never
# skips) without clang or libFuzzer.
fuzz_build() {
  local jobs=${1:-2} opt=${2:--O1}
  for tool in clang clang++; do
    command -v "$tool" >/dev/null ||
      { echo "fuzz: $tool is missing (deploy/setup.sh installs clang and libclang-rt-14-dev)" >&2; return 1; }
  done
  local rt
  rt="$(clang -print-resource-dir)/lib/linux/libclang_rt.fuzzer-$(uname -m).a"
  [ -f "$rt" ] || { echo "fuzz: libFuzzer is missing ($rt; Debian: libclang-rt-14-dev, deploy/setup.sh)" >&2; return 1; }
  if [ ! -f "$OUT/build/CMakeCache.txt" ]; then
    # A unity build: 74 s instead of about 140 s from nothing on 2 cores (2026-12-21, AMD EPYC VM).
    CC=clang CXX=clang++ cmake -S "$SRC" -B "$OUT/build" -DPAM_FUZZ=ON -DPAM_BUILD_BENCHMARKS=OFF -DCMAKE_UNITY_BUILD=ON \
      -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_C_FLAGS_FUZZ="$opt -gline-tables-only" \
      -DCMAKE_CXX_FLAGS_FUZZ="$opt -gline-tables-only" >"$OUT/configure.log" 2>&1 ||
      { tail -30 "$OUT/configure.log" >&2; echo "fuzz: configuring the clang build failed ($OUT/configure.log)" >&2; return 1; }
  fi
  cmake --build "$OUT/build" -j"$jobs" --target pam_fuzz >"$OUT/build.log" 2>&1 ||
    { grep -E 'error|Error' "$OUT/build.log" | head -30 >&2; echo "fuzz: building the harnesses failed ($OUT/build.log)" >&2; return 1; }
}

# fuzz_run TARGET SECONDS CORPUS_DIR: runs one harness for SECONDS on CORPUS_DIR (new inputs go
# there) with the seeds of tests/fuzz/corpus/TARGET; its log and any crash go to $OUT/runs/TARGET.
fuzz_run() {
  local t=$1 seconds=$2 corpus=$3
  local dir="$OUT/runs/$t"
  rm -rf "$dir"
  mkdir -p "$dir/tmp" "$corpus"
  local seeds="$SRC/tests/fuzz/corpus/$t" dict=()
  [ -f "$SRC/tests/fuzz/$t.dict" ] && dict=(-dict="$SRC/tests/fuzz/$t.dict")  # the format's magic words
  # -timeout: an input that takes 10 s is a hang; -malloc_limit_mb: one allocation of 256 MiB is a
  # bug in any of these harnesses (their shapes are small); -len_control=0: longer inputs at once
  # (most harnesses read a script of steps, and a 15 s run would otherwise stay at a few bytes).
  # -max_total_time=SECONDS-1: libFuzzer stops once the whole seconds since its start exceed it
  # (seconds are truncated), so SECONDS itself ran a second more: "Done N runs in 16 second(s)" for
  # 15, and 15 s with 14 (2026-12-25).
  (cd "$dir" && TMPDIR="$dir/tmp" ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "${FUZZ_BIN:-$OUT/build/tests/fuzz}/fuzz_$t" "$corpus" "$seeds" -max_total_time="$((seconds > 1 ? seconds - 1 : seconds))" -timeout=10 -len_control=0 "${dict[@]}" \
    -malloc_limit_mb=256 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$dir/" >"$dir/log" 2>&1)
  echo $? >"$dir/rc"
}

# One line per harness from its log: execs, execs/s, coverage (cov: edges, ft: features), the
# corpus (files, bytes), crashes (artifacts written), and libFuzzer's exit code.
fuzz_report() {
  local t=$1 corpus=$2
  local dir="$OUT/runs/$t" log="$OUT/runs/$t/log"
  local execs rate cov ft files bytes crashes rc done_line
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  done_line=$(grep -E '^#[0-9]+[[:space:]]+(DONE|pulse|NEW|REDUCE|INITED)' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$done_line")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$done_line")
  files=$(find "$corpus" -type f | wc -l)
  bytes=$(du -sb "$corpus" | cut -f1)
  crashes=$(find "$dir" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'oom-*' -o -name 'timeout-*' -o -name 'slow-unit-*' \) | wc -l)
  rc=$(cat "$dir/rc")
  printf '%-11s %10s execs %7s/s  cov %5s  ft %6s  corpus %5s files %8s B  crashes %s  rc %s\n' \
    "$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$files" "$bytes" "$crashes" "$rc"
  if [ "$crashes" != 0 ] || [ "$rc" != 0 ]; then
    grep -E 'ERROR|SUMMARY|fuzz property|runtime error|deadly|Test unit written' "$log" | head -8 | sed 's/^/    /'
    find "$dir" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'oom-*' -o -name 'timeout-*' \) |
      sed 's/^/    reproducer: /'
    return 1
  fi
}

# fuzz_all SECONDS JOBS CORPUS_ROOT: every harness for SECONDS, JOBS at a time; one line each;
# non-zero if any crashed.
fuzz_all() {
  local seconds=$1 jobs=$2 root=$3
  local running=0 t
  for t in "${PAM_FUZZ_TARGETS[@]}"; do
    fuzz_run "$t" "$seconds" "$root/$t" &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then
      wait -n
      running=$((running - 1))
    fi
  done
  wait
  local failed=0
  for t in "${PAM_FUZZ_TARGETS[@]}"; do
    fuzz_report "$t" "$root/$t" || failed=1
  done
  return $failed
}
