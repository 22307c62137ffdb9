#!/usr/bin/env bash
# Issue 24 (supersedes gateway_plant_crash): kill -9 the gateway (pam-plant) in the middle of an
# iteration. Nobody writes the valves any more: the I/O module's own watchdog, which pam-plant set
# at start (gateway.module_watchdog 0.2 s; the emulated module leaves the factory without one),
# puts its outputs to the safe values within the watchdog time + 2 periods. The supervisor
# restarts pam-plant, which finds its "armed" record and stays safe with "plant process lost":
# no homing, nothing but the safe values reaches the valves, the controller waits, until an
# operator's pamctl clear-fault. Then the iteration reruns and every iteration is committed once.
TEST_DOMAIN=91
TEST_DURATION=2.0
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
N=3
WATCHDOG=0.2 PERIOD=0.005
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" "${RETURNING_REFERENCE[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
kill_in_iteration plant 2
grep -q "register 4096 set to 2 (watchdog 0.2" "$RUN/emulator.log" || fail "pam-plant did not set the module's watchdog"
# The restarted plant latches "plant process lost" from its record, before anything moves.
wait_plant_log "latched from before this process: plant process lost" 60 || fail "the restarted plant did not latch 'plant process lost'"
homed=$(grep -c ": homed in" "$RUN/plant.log")
head -n 1 "$RUN/plant.safety" | grep "^fault 5$" > /dev/null || fail "the safety record does not hold SAFE_PROCESS_LOST: $(head -n 1 "$RUN/plant.safety")"
# It stays so: the controller's reruns are refused and it waits for an operator.
for _ in $(seq 1 100); do grep -q "waiting for an operator" "$RUN/controller.log" && break; nap 0.1; done
grep -q "waiting for an operator" "$RUN/controller.log" || fail "the controller did not wait for an operator"
sleep 2
[ "$(grep -c ": homed in" "$RUN/plant.log")" = "$homed" ] || fail "the joint homed again before clear-fault"
[ -f "$RUN/controller.exit" ] && fail "the controller ended while the fault was latched"
clear_at=$(now_wall)
"$PAMCTL" clear-fault --run-dir "$RUN" > "$WORK/clear.txt" 2>&1 || { cat "$WORK/clear.txt"; fail "pamctl clear-fault"; }
grep -q "is cleared" "$WORK/clear.txt" || { cat "$WORK/clear.txt"; fail "pamctl clear-fault did not clear it"; }
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
"$PAMCTL" down --run-dir "$RUN" > /dev/null
# The module's own watchdog: the first record it wrote after the kill, within its time + 2 periods.
wd=$(awk -F, -v t="$killed_at" 'NR > 1 && $1 >= t && $6 == 1 { print $1; exit }' "$RECORD")
[ -n "$wd" ] || fail "the module's watchdog never applied the safe values after the kill"
took=$(awk -v a="$wd" -v b="$killed_at" 'BEGIN { printf "%.3f", a - b }')
echo "the module's own watchdog applied the safe values $took s after the kill (bound $WATCHDOG s + 2 periods)"
awk -v t="$took" -v w=$WATCHDOG -v p=$PERIOD 'BEGIN { exit !(t >= w - 2 * p && t <= w + 2 * p) }' || fail "module watchdog after $took s"
grep -q "watchdog: no write" "$RUN/emulator.log" || fail "the emulator did not log its watchdog"
# From then until the clear: nothing but the safe values (both valves at the preload) reached the valves.
others=$(awk -F, -v a="$wd" -v b="$clear_at" -v c="$SAFE_COUNTS" 'NR > 1 && $1 >= a && $1 < b && ($2 != c || $3 != c)' "$RECORD" | wc -l)
written=$(awk -F, -v a="$wd" -v b="$clear_at" 'NR > 1 && $1 >= a && $1 < b && $6 == 0' "$RECORD" | wc -l)
[ "$others" = 0 ] || fail "$others setpoints other than the safe values reached the valves before clear-fault"
[ "$written" -gt 0 ] || fail "the restarted plant wrote nothing (its keep-alive safe output) before clear-fault"
[ "$(cat "$RUN/plant.restarts")" -ge 1 ] || fail "the gateway was not restarted"
[ "$(committed)" = "$N" ] || fail "$(committed) iterations committed, expected $N"
[ -e "$RUN/plant.safety" ] && fail "the safety record is left after a clean end: $(cat "$RUN/plant.safety")"
[ "$(out_of_range_writes)" = 0 ] || fail "setpoints outside the valve range were written"
pass "module watchdog safe $took s after kill -9 of pam-plant; restarted, 'plant process lost' latched ($written safe writes, nothing else) until clear-fault; $N iterations committed"
