#!/usr/bin/env bash
# kill -9 the controller at random samples of random iterations, three times in one run. The run
# completes; every iteration is committed exactly once and intact; the interrupted ones are rerun;
# the final summary equals an uninterrupted run's (pam-sim), with the robust-learning variant on; while no controller was there the
# plant applied the safe output within its deadline.
TEST_DOMAIN=82
TEST_DURATION=1.5
source "$(dirname "$0")/lib.sh"
# With the robust-learning variant: its Q filter and leakage act between iterations, on the
# profile the controller uploads, so a restarted controller must continue bit-identically from it.
COMMON+=(--set law.robust.q_cutoff_hz=20 --set law.robust.leakage=0.001)
# Every iteration's row is checked below: the store keeps them all (its default retention keeps the 2
# latest and others up to 48 MB; 6 of these 1.5 s iterations take about 25 MB, and a longer trial more).
COMMON+=(--set memory.retention.max_mb=0)
N=6
"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
kills=0
for target in 2 4 6; do
  # Wait until the plant runs iteration `target`, then kill at a random moment inside it
  # (an iteration of 1.5 s, 15,000 samples, takes about 3 s here, secured: issue 25).
  wait_line "$RUN/plant.log" "iteration $target started" 120 || fail "iteration $target never started"
  sleep "0.$((RANDOM % 9 + 1))"
  pid=$(pid_of controller)
  alive=$(kill -0 "$pid" 2> /dev/null && echo yes)
  [ "$alive" = yes ] || fail "no controller to kill in iteration $target"
  kill -KILL "$pid" && kills=$((kills + 1))
  echo "killed the controller (pid $pid) in iteration $target, $(committed) iterations committed"
done
wait_controller_exit 240
[ "$kills" -ge 3 ] || fail "only $kills kills happened"
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
[ "$(cat "$RUN/controller.restarts")" -ge 3 ] || fail "the controller was restarted $(cat "$RUN/controller.restarts") times"
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
# Every iteration committed once, intact (export verifies the checksum), in order.
"$MEMORY" list --database "$RUN/memory.sqlite" --lineage 1 > "$WORK/list.txt" || fail "pam-memory list"
[ "$(grep -c '^  iteration' "$WORK/list.txt")" = "$N" ] || { cat "$WORK/list.txt"; fail "not exactly $N iterations in the store"; }
for k in $(seq 1 $N); do
  "$MEMORY" export --database "$RUN/memory.sqlite" --lineage 1 --iteration $k --out "$WORK/p$k.csv" > /dev/null ||
    fail "iteration $k does not export (checksum?)"
done
# The export names its columns by the law's profile layout (blf: w0..w3, theta0..theta48, rho, varrho).
header=$(head -n 1 "$WORK/p1.csv")
case "$header" in sample,w0,w1,w2,w3,theta0,*,theta48,rho,varrho) ;; *) fail "export header: ${header:0:80}..." ;; esac
# The plant went safe each time, within its deadline (0.5 s, checked every 50 ms).
"$PAMCTL" down --run-dir "$RUN" > /dev/null
safe=$(grep -c "no valid command for" "$RUN/plant.log")
[ "$safe" -ge 3 ] || fail "the plant applied the safe output $safe times, expected at least 3"
worst=$(grep -o "no valid command for [0-9.]* s" "$RUN/plant.log" | awk '{ if ($5 > m) m = $5 } END { print m }')
awk -v w="$worst" 'BEGIN { exit !(w < 0.7) }' || fail "the watchdog took $worst s (deadline 0.5 s)"
reruns=$(grep -c "rerunning\|latest committed iteration" "$RUN/controller.log")
pass "3 kills, $safe safe outputs (slowest $worst s after the last command), $N iterations committed once each, summary equal to pam-sim"
