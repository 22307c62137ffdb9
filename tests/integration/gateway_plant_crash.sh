#!/usr/bin/env bash
# Issue 4, test 3: kill -9 the gateway (pam-plant) in the middle of an iteration. Nobody writes
# the valves any more: the emulated I/O module's own watchdog (0.2 s) puts its outputs to the
# safe values. The supervisor restarts the gateway, the controller reruns the iteration.
TEST_DOMAIN=91
TEST_DURATION=2.0
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
N=3
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
kill_in_iteration plant 2
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
"$PAMCTL" down --run-dir "$RUN" > /dev/null
wd=$(awk -F, -v t="$killed_at" 'NR > 1 && $1 >= t && $6 == 1 { print $1; exit }' "$RECORD")
[ -n "$wd" ] || fail "the emulator's watchdog never applied the safe values after the kill"
took=$(awk -v a="$wd" -v b="$killed_at" 'BEGIN { printf "%.3f", a - b }')
echo "the emulator's own watchdog applied the safe values $took s after the kill"
awk -v t="$took" 'BEGIN { exit !(t >= 0.15 && t <= 0.2 + 0.1) }' || fail "module watchdog after $took s (0.2 s)"
grep -q "watchdog: no write" "$RUN/emulator.log" || fail "the emulator did not log its watchdog"
[ "$(cat "$RUN/plant.restarts")" -ge 1 ] || fail "the gateway was not restarted"
[ "$(committed)" = "$N" ] || fail "$(committed) iterations committed, expected $N"
[ "$(out_of_range_writes)" = 0 ] || fail "setpoints outside the valve range were written"
pass "module watchdog put the outputs safe $took s after kill -9 of the gateway; gateway restarted, $N iterations committed"
