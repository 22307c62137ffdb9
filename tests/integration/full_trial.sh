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
# The same run again into the same folder: the lineage already holds its iteration, so nothing runs,
# pamctl says so and exits 5 (issue 29), the old row is not announced as committed, the files stay.
"$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=1 > "$WORK/again.out" 2>&1; rc=$?
[ $rc = 5 ] && grep -q "nothing to run: the lineage in $RUN already holds all 1 iterations" "$WORK/again.out" ||
  { cat "$WORK/again.out"; fail "a second run of a complete lineage: exit $rc"; }
grep -q "^iteration .* committed  J=" "$WORK/again.out" && { cat "$WORK/again.out"; fail "the second run announced the first run's row"; }
[ "$(grep -c "controller exited with 0" "$WORK/again.out")" = 1 ] || { cat "$WORK/again.out"; fail "the first run's log lines were shown again"; }
same_files "$WORK/sim/summary.csv" "$RUN/summary.csv"
pass "a second pamctl run of the complete lineage: exit 5, 'nothing to run' with what to do; the files as they were"
