#!/usr/bin/env bash
# Bad input at the service level: a bad configuration value stops every service before it
# starts, with the key in the message; a command for the wrong iteration, a NaN voltage and a
# corrupt profile chunk sent onto the live topics are dropped and counted, nothing committed is
# lost, and a controller whose configuration means other profiles gets its own lineage, never another's
# profile, while a gain change continues the lineage.
TEST_DOMAIN=85
source "$(dirname "$0")/lib.sh"
out=$("$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set law.gamma1=-1 2>&1) && fail "pamctl up accepted law.gamma1=-1"
echo "$out" | grep -q "law.gamma1" || fail "the error does not name the key: $out"
[ -f "$RUN/controller.pid" ] && fail "a service was started despite the bad value"
pass "a bad value stops pamctl up before anything starts: $(echo "$out" | grep -o 'config: .*' | head -1)"

"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=8 > /dev/null || fail "pamctl up"
t=0
while [ "$(committed)" -lt 1 ] && [ $t -lt 600 ]; do sleep 0.1; t=$((t + 1)); done
"$BUILD/tests/integration/pam_inject" --rig "$RIG" --seconds 2 > "$WORK/inject.txt" 2>&1 || { cat "$WORK/inject.txt"; fail "pam_inject"; }
cat "$WORK/inject.txt"
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
grep -q "rejected chunk" "$RUN/memory.log" || fail "memory did not report the corrupt chunk"
run_sim --iterations 8 --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
pass "injected wrong-iteration and NaN commands and a corrupt chunk: dropped, run equal to pam-sim"

# Another configuration on the same database. One that changes what a profile means (mu, part of
# w's target) gets a new lineage, which starts from iteration 1; one that only changes a gain
# continues the lineage of the first run (the law-scoped lineage identity).
"$PAMCTL" down --run-dir "$RUN" > /dev/null
db="$RUN/memory.sqlite"
# A run on the first run's database with other settings; lists the lineages into list.txt.
run_on_db() {
  local dir=$1; shift
  "$PAMCTL" run --run-dir "$dir" --database "$db" "${COMMON[@]}" "$@" > "$dir.out" 2>&1 ||
    { cat "$dir.out"; fail "the run with $* did not run"; }
  "$MEMORY" list --database "$db" > "$WORK/list.txt"
}
RUN2=$WORK/run2
run_on_db "$RUN2" --set trial.iterations=1 --set law.mu=4
[ "$(grep -c "$RIG" "$WORK/list.txt")" = 2 ] || { cat "$WORK/list.txt"; fail "expected two lineages"; }
grep -q "latest committed iteration 0" "$RUN2/controller.log" || fail "the new configuration did not start from scratch"
pass "a configuration that changes what a profile means got its own lineage and started from iteration 1"
RUN3=$WORK/run3
run_on_db "$RUN3" --set trial.iterations=9 --set law.gamma1=4
[ "$(grep -c "$RIG" "$WORK/list.txt")" = 2 ] || { cat "$WORK/list.txt"; fail "a gain change made a new lineage"; }
grep -q "latest committed iteration 8" "$RUN3/controller.log" || fail "the gain change did not continue the first lineage"
"$MEMORY" list --database "$db" --lineage 1 | grep -q "^  iteration *9" || { "$MEMORY" list --database "$db" --lineage 1; fail "iteration 9 was not committed to lineage 1"; }
pass "a gain change continued the first lineage (iterations 1-8 there, 9 committed)"
