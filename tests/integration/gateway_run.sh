#!/usr/bin/env bash
# Issue 4, test 1: a learning run through controller, memory, the gateway and the emulated rig in
# realtime mode at 5 ms. The proposed law keeps J < b_s on every iteration; its tracking error after
# 2 s is close to pam-sim's at the same period and duration (tolerance below); the valves never got
# a setpoint outside their range; the emulator's model ran at its fine internal step.
# Iterations $GATEWAY_RUN_ITERATIONS of $GATEWAY_RUN_DURATION s: by default 6 of 4 s (issue 25: the
# assertions need 5 learning iterations to average, 2-6, and more than the first 2 s; 38 s instead of 160 s);
# GATEWAY_RUN_ITERATIONS=15 GATEWAY_RUN_DURATION=7 is the full Section V run.
TEST_DOMAIN=89
TEST_DURATION=${GATEWAY_RUN_DURATION:-4.0}
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
N=${GATEWAY_RUN_ITERATIONS:-6}
t0=$SECONDS
"$PAMCTL" run --emulator --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > "$WORK/pamctl.txt" 2>&1 &
run_pid=$!
# No fault is injected here, so a latched sensor fault is the machine's (seen once on a loaded
# machine: a reading 0.109 s late while homing, against gateway.stale_time 0.1 s): cleared as an
# operator would (the iteration is rerun), counted, and at most two are tolerated.
spurious=0
while kill -0 $run_pid 2> /dev/null; do
  sleep 0.5
  n=$(grep -c "safe output: sensor fault" "$RUN/plant.log" 2> /dev/null)
  if [ "${n:-0}" -gt "$spurious" ]; then
    echo "a sensor fault of the machine: $(grep 'safe output: sensor fault' "$RUN/plant.log" | tail -n 1 | cut -c1-160); clearing it"
    "$PAMCTL" clear-fault --run-dir "$RUN" > /dev/null 2>&1 && spurious=$n
  fi
done
wait $run_pid || { cat "$WORK/pamctl.txt"; fail "pamctl run"; }
[ "$spurious" -le 2 ] || fail "$spurious sensor faults without an injected one"
took=$((SECONDS - t0))
[ "$(committed)" = "$N" ] || fail "$(committed) iterations committed, expected $N"
run_sim --iterations $N --no-traces
# Columns: 2 J, 3 constraint_ok, 6 max|e1| after 2 s.
awk -F, 'NR > 1 && $3 != 1 { print "iteration " $1 ": J = " $2; bad++ } END { exit bad > 0 }' "$RUN/summary.csv" ||
  fail "J >= b_s in some iteration"
worst_J=$(awk -F, 'NR > 1 && $2 > m { m = $2 } END { print m }' "$RUN/summary.csv")
# Tracking after 2 s, mean over the last 5 iterations, gateway vs pam-sim at the same period.
# Tolerance: twice pam-sim's plus 2 mrad. Why: the gateway measures the angle through a 16-bit
# encoder with 0.1 mrad noise and estimates the velocity (lag 2/omega = 6.7 ms), its setpoints
# reach the valves ~0.3 ms after the reading, and its start state comes from homing, not from the
# seeded draw; in gateway_loop_bench (the same chain on a simulated clock) these together give
# 0.8-1.2x pam-sim's figure, the real-time jitter of a loaded 2-core machine adds the rest.
last() { awk -F, -v n="$N" 'NR > 1 && $1 > n - 5 { s += $6; c++ } END { printf "%.6f", s / c }' "$1"; }
gw=$(last "$RUN/summary.csv") sim=$(last "$WORK/sim/summary.csv")
echo "max|e1| after 2 s, mean of the last 5 iterations: gateway $gw rad, pam-sim $sim rad; worst J $worst_J (b_s 0.25)"
awk -v g="$gw" -v s="$sim" 'BEGIN { exit !(g <= 2 * s + 0.002) }' || fail "tracking $gw rad, pam-sim $sim rad"
[ "$(out_of_range_writes)" = 0 ] || fail "$(out_of_range_writes) setpoints outside the valve range were written"
late=$(grep -o "stopped: [0-9]* late of [0-9]* ticks" "$RUN/plant.log" | tail -n 1)
grep -q "step 0.0001 s" "$RUN/emulator.log" || fail "the emulator did not run at its 0.1 ms internal step"
homed=$(grep -c ": homed in" "$RUN/plant.log")
[ "$homed" -ge "$N" ] || fail "homed $homed times for $N iterations"
pass "$N iterations in $took s ($spurious faults of the machine cleared), J < b_s on all (worst $worst_J), tracking $gw rad vs pam-sim $sim rad, $(valve_writes) setpoints all in range, plant $late"
