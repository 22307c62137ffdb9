#!/usr/bin/env bash
# Killing the monitor does not disturb the loop, and a monitor that (re)starts late catches up:
# its summary.csv ends with every iteration, equal to pam-sim's.
TEST_DOMAIN=84
source "$(dirname "$0")/lib.sh"
N=5
"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
t=0
while [ "$(committed)" -lt 2 ] && [ $t -lt 600 ]; do nap 0.1; t=$((t + 1)); done
kill -KILL "$(pid_of monitor)" || fail "no monitor"
echo "killed the monitor after $(committed) iterations"
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
sleep 2
"$PAMCTL" down --run-dir "$RUN" > /dev/null
[ "$(cat "$RUN/monitor.restarts")" -ge 1 ] || fail "the monitor was not restarted"
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
same_files "$WORK/sim/summary.csv" "$RUN/summary.csv"
grep -q "iteration [0-9]*: safe output" "$RUN/plant.log" && fail "the plant went safe: the monitor disturbed the loop"
pass "monitor killed and restarted: the loop went on untouched, the late monitor caught up on all $N iterations"
