#!/usr/bin/env bash
# One full Section V trial (T = 7 s at 0.1 ms: 70,000 samples) through the four services equals
# pam-sim: summary and trace.
TEST_DOMAIN=86
TEST_DURATION=7
source "$(dirname "$0")/lib.sh"
"$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=1 > "$WORK/run.out" 2>&1 ||
  { cat "$WORK/run.out"; fail "pamctl run failed"; }
grep -h "refused\|did not go out whole\|went safe" "$RUN/controller.log" && fail "a transfer or an iteration had to be retried in a run without faults"
run_sim --iterations 1
same_files "$WORK/sim/summary.csv" "$RUN/summary.csv"
same_files "$WORK/sim/iteration_1.csv" "$RUN/iteration_1.csv"
pass "a full 7 s trial (70,000 samples): summary and trace identical to pam-sim ($(grep -o 'done in [0-9.]* s' "$RUN/controller.log"))"
