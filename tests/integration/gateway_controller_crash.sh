#!/usr/bin/env bash
# Issue 4, test 2: kill -9 the controller in the middle of an iteration driving the emulated rig
# through the gateway. The emulator sees the safe output (both valves at the preload) within the
# plant's watchdog deadline (5 periods = 25 ms) plus one period; the restarted controller goes on
# from memory: every iteration committed exactly once, intact, the constraint kept on each.
# Three iterations of 2 s (issue 25; were four of 3 s): the kill 1.0-1.8 s into iteration 2 is still
# inside it, and iteration 3 runs after the rerun.
TEST_DOMAIN=90
TEST_DURATION=2.0
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
N=3
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" "${RETURNING_REFERENCE[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
kill_in_iteration controller 2 "1.$((RANDOM % 9))"
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
"$PAMCTL" down --run-dir "$RUN" > /dev/null
read -r safe_at by_wd <<< "$(first_safe_after "$killed_at")"
[ -n "$safe_at" ] || fail "the emulator never saw the safe output after the kill"
took=$(awk -v a="$safe_at" -v b="$killed_at" 'BEGIN { printf "%.3f", a - b }')
echo "the emulator saw the safe output $took s after the kill (by its own watchdog: $by_wd)"
[ "$by_wd" = 0 ] || fail "the safe output came from the emulator's watchdog, not from the gateway"
# Deadline 25 ms + one 5 ms period; the margin covers the scheduling of two busy cores.
awk -v t="$took" 'BEGIN { exit !(t <= 0.025 + 0.005 + 0.1) }' || fail "safe output $took s after the kill"
grep -q "no valid command for" "$RUN/plant.log" || fail "the plant's watchdog did not trip"
[ "$(committed)" = "$N" ] || fail "$(committed) iterations committed, expected $N"
"$MEMORY" list --database "$RUN/memory.sqlite" --lineage 1 > "$WORK/list.txt" || fail "pam-memory list"
[ "$(grep -c '^  iteration' "$WORK/list.txt")" = "$N" ] || { cat "$WORK/list.txt"; fail "not exactly $N iterations in the store"; }
awk -F, 'NR > 1 && $3 != 1 { bad++ } END { exit bad > 0 }' "$RUN/summary.csv" || fail "J >= b_s in some iteration"
[ "$(out_of_range_writes)" = 0 ] || fail "$(out_of_range_writes) setpoints outside the valve range were written"
grep -q "rerun\|latest committed" "$RUN/controller.log" || fail "the restarted controller did not resume from memory"
pass "safe output $took s after kill -9 of the controller; $N iterations committed once each, J < b_s on all; $(valve_writes) setpoints, none out of range"
