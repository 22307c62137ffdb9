# Sourced by the bench scripts. The bench programs are not part of the default build (issue 25: about
# 48 s of compiler time at -O3 that no test runs; `Bench.compile` in command 2 still compiles their
# sources): each script builds the ones it runs on first use, with the tree's own flags (Release: -O3).
# `cmake --build build --target pam_benches` builds them all.

# The headless Chromium the page benches open the live page with (then "--user-data-dir=DIR" URL; the
# benches kill it by its --user-data-dir).
HEADLESS_CHROMIUM=(chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run
  --disable-background-networking --disable-component-update --disable-sync)

# bench_program BUILD TARGET: builds TARGET in BUILD if it is missing or out of date, prints its path.
bench_program() {
  local build=$1 target=$2 log
  [ -f "$build/CMakeCache.txt" ] || { echo "bench: no build in $build (deploy/build.sh first)" >&2; return 2; }
  log=$(mktemp "/tmp/pam_bench_build.XXXXXX")
  if ! cmake --build "$build" --target "$target" -j"$(nproc)" > "$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "bench: cannot build $target in $build (the full log: $log)" >&2
    return 2
  fi
  rm -f "$log"
  echo "$build/tests/bench/$target"
}

# preemption_model: the kernel's preemption model (none, voluntary, full, lazy; PREEMPT_RT: rt), from
# debugfs where it can be read, else the boot line's preempt= or the kernel's configured default
# (/proc/config.gz), else "unknown". Under "none" a task in the kernel keeps the CPU until it gives it
# up, whatever the priority of the thread that is waiting for it (tests/README.md, "Real time").
preemption_model() {
  local m
  m=$(grep -o '([a-z]*)' /sys/kernel/debug/sched/preempt 2> /dev/null | tr -d '()')
  [ -n "$m" ] || m=$(grep -o 'preempt=[a-z]*' /proc/cmdline 2> /dev/null | tail -1 | cut -d= -f2)
  if [ -z "$m" ] && [ -r /proc/config.gz ]; then
    local cfg; cfg=$(zcat /proc/config.gz 2> /dev/null)
    if grep -q '^CONFIG_PREEMPT_RT=y' <<< "$cfg"; then m=rt
    elif grep -q '^CONFIG_PREEMPT_NONE=y' <<< "$cfg"; then m=none
    elif grep -q '^CONFIG_PREEMPT_VOLUNTARY=y' <<< "$cfg"; then m=voluntary
    elif grep -q '^CONFIG_PREEMPT_LAZY=y' <<< "$cfg"; then m=lazy
    elif grep -q '^CONFIG_PREEMPT=y' <<< "$cfg"; then m=full; fi
  fi
  echo "${m:-unknown}"
}
