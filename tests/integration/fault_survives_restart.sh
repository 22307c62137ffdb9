#!/usr/bin/env bash
# Issue 24: a latched sensor fault survives pam-plant's restarts, a kill -9 (the supervisor's
# restart), pamctl down / up of the same run folder, and pamctl up into a new run folder (the latch
# belongs to the rig): each new process latches it again from the safety record, nothing homes, the
# controller waits. pamctl clear-fault clears it, and the run ends with every iteration committed once.
TEST_DOMAIN=106
TEST_DURATION=1.0  # the jump is latched 0.3 s into iteration 1; 2 s before (issue 25)
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
N=2
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
wait_plant_log "iteration 1: homed" 120 || fail "iteration 1 never started"
sleep 0.3
inject jump
wait_plant_log "safe output: sample.*jump" 10 || fail "the jump was not latched"
inject none
head -n 1 "$RUN/plant.safety" | grep "^fault 4$" > /dev/null || fail "the fault is not in the safety record"
homed=$(grep -c ": homed in" "$RUN/plant.log")
latched() { grep -c "latched from before this process: .*jump" "$RUN/plant.log"; }
# 1. kill -9: the supervisor restarts pam-plant, which latches the fault again.
kill -KILL "$(pid_of plant)"
for _ in $(seq 1 300); do [ "$(latched)" -ge 1 ] && break; nap 0.1; done
[ "$(latched)" = 1 ] || fail "the restarted plant did not latch the fault again"
# 2. pamctl down and up of the same run folder.
"$PAMCTL" down --run-dir "$RUN" > /dev/null
grep -q "safe output written" "$RUN/plant.log" || fail "pam-plant did not say it wrote the safe output on pamctl down"
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up (again)"
for _ in $(seq 1 300); do [ "$(latched)" -ge 2 ] && break; nap 0.1; done
[ "$(latched)" = 2 ] || fail "the plant of the second up did not latch the fault again"
# 3. A new run folder: pamctl carries the rig's record over, its pam-plant latches it too.
"$PAMCTL" down --run-dir "$RUN" > /dev/null
RUN2=$WORK/run2
"$PAMCTL" up --emulator --run-dir "$RUN2" "${COMMON[@]}" --set trial.iterations=$N > "$WORK/up2.txt" 2>&1 || { cat "$WORK/up2.txt"; fail "pamctl up (a new folder)"; }
grep -q "carried over" "$WORK/up2.txt" || { cat "$WORK/up2.txt"; fail "pamctl did not say it carried the latch over"; }
for _ in $(seq 1 300); do grep -q "latched from before this process: .*jump" "$RUN2/plant.log" 2> /dev/null && break; nap 0.1; done
grep -q "latched from before this process: .*jump" "$RUN2/plant.log" || fail "the plant of a new run folder did not latch the fault"
grep -q ": homed in" "$RUN2/plant.log" && fail "the joint homed in the new run folder"
"$PAMCTL" down --run-dir "$RUN2" > /dev/null
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up (the first folder again)"
for _ in $(seq 1 300); do [ "$(latched)" -ge 3 ] && break; nap 0.1; done
[ "$(latched)" = 3 ] || fail "the plant of the third up did not latch the fault again"
for _ in $(seq 1 150); do [ "$(grep -c "waiting for an operator" "$RUN/controller.log")" -ge 2 ] && break; nap 0.1; done
[ "$(grep -c "waiting for an operator" "$RUN/controller.log")" -ge 2 ] || fail "the restarted controller did not wait for an operator"
sleep 1
[ "$(grep -c ": homed in" "$RUN/plant.log")" = "$homed" ] || fail "the joint homed while the fault was latched"
"$PAMCTL" clear-fault --run-dir "$RUN" > "$WORK/clear.txt" 2>&1 || { cat "$WORK/clear.txt"; fail "pamctl clear-fault"; }
grep -q "is cleared" "$WORK/clear.txt" || { cat "$WORK/clear.txt"; fail "pamctl clear-fault did not clear it"; }
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
"$PAMCTL" down --run-dir "$RUN" > /dev/null
[ "$(committed)" = "$N" ] || fail "$(committed) iterations committed, expected $N"
[ -e "$RUN/plant.safety" ] && fail "the safety record is left after a clean end"
[ "$(out_of_range_writes)" = 0 ] || fail "setpoints outside the valve range were written"
pass "a latched jump survived kill -9, pamctl down/up and a new run folder (latched again each time, no homing) until clear-fault; $N iterations committed"
