# Sourced by the bench scripts. The bench programs are not part of the default build (issue 25: about
# 48 s of compiler time at -O3 that no test runs; `Bench.compile` in command 2 still compiles their
# sources): each script builds the ones it runs on first use, with the tree's own flags (Release: -O3).
# `cmake --build build --target pam_benches` builds them all.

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
