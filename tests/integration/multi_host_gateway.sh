#!/usr/bin/env bash
# Several hosts in real time: the hardware gateway and the emulated rig (pam-rig-emulator, Modbus
# TCP on the rig host's own loopback) on the rig host, controller and memory on the control host,
# the monitor on the dashboard host; SIMPLE discovery, DDS Security on, plant.clock realtime at 5 ms
# (deploy/experiments/gateway-emulator.yaml). A 3 s partition between rig and control host in the
# middle of iteration 2: the plant goes to the safe output within its watchdog time (5 periods), the
# controller reruns the iteration; a latched rig fault in iteration 3 is cleared from the rig host
# (pamctl clear-fault); every iteration is committed once, and every J < b_s.
TEST_DOMAIN=105
# Iterations of 2 s (issue 25: 3 s before): the partition starts 0.1-0.9 s into iteration 2.
TEST_DURATION=2.0
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_lib.sh"
netns_up
export_keystores
N=4
COMMON+=(--config "$ROOT/deploy/experiments/gateway-emulator.yaml" --set trial.iterations=$N --set memory.retention.max_mb=0
  "${RETURNING_REFERENCE[@]}")
start_host rig up --emulator > "$WORK/up-rig.txt" 2>&1 || { cat "$WORK/up-rig.txt"; fail "pamctl up --role rig --emulator"; }
start_host dashboard up > "$WORK/up-dashboard.txt" 2>&1 || { cat "$WORK/up-dashboard.txt"; fail "pamctl up --role dashboard"; }
start_host control run > "$WORK/run-control.txt" 2>&1 &
runpid=$!
wait_log "$WORK/rig/plant.log" "iteration 2: homed" 120 "iteration 2 never started"
sleep "0.$((RANDOM % 9 + 1))"
partition_rig_control 3
# A latched rig fault in iteration 3 (a jump of the angle, injected into the emulator on the rig
# host), cleared from the rig host by pamctl clear-fault, whose operator reaches the plant over the
# rig host's LAN profile; the controller waits for it, then reruns the iteration.
wait_log "$WORK/rig/plant.log" "iteration 3: homed" 120 "iteration 3 never started"
sleep 0.5
faults_before=$(grep -c "safe output: sample" "$WORK/rig/plant.log")
in_host rig "$BUILD/services/rig_emulator/pam-rig-emulator" inject --port 1502 --fault jump --arg 0 > /dev/null ||
  fail "cannot inject a fault into the emulator"
t=0
until [ "$(grep -c "safe output: sample" "$WORK/rig/plant.log")" -gt "$faults_before" ]; do
  nap 0.05; t=$((t + 1)); [ $t -gt 200 ] && fail "no fault after injecting a jump"
done
in_host rig "$BUILD/services/rig_emulator/pam-rig-emulator" inject --port 1502 --fault none > /dev/null || fail "cannot end the fault"
t=0
until grep -q "waiting for an operator" "$WORK/control/controller.log"; do
  nap 0.1; t=$((t + 1)); [ $t -gt 100 ] && fail "the controller on the control host did not report the latched fault"
done
host_pamctl rig clear-fault --run-dir "$WORK/rig" > "$WORK/clear.txt" 2>&1 || { cat "$WORK/clear.txt"; fail "pamctl clear-fault on the rig host"; }
grep -q "is cleared" "$WORK/clear.txt" || { cat "$WORK/clear.txt"; fail "pamctl clear-fault on the rig host did not clear it"; }
echo "a latched fault in iteration 3, cleared from the rig host"
# A latched sensor fault that the machine makes (a late reading under load, see gateway_run) is
# cleared as an operator would, from the rig host; at most two are tolerated.
spurious=$(grep -c "safe output: sensor fault" "$WORK/rig/plant.log")
base=$spurious
t=0
while kill -0 "$runpid" 2> /dev/null; do
  sleep 0.5; t=$((t + 1)); [ $t -gt 600 ] && { kill -TERM "$runpid"; fail "the run did not end within 300 s"; }
  n=$(grep -c "safe output: sensor fault" "$WORK/rig/plant.log" 2> /dev/null)
  if [ "${n:-0}" -gt "$spurious" ]; then
    host_pamctl rig clear-fault --run-dir "$WORK/rig" > "$WORK/clear.txt" 2>&1 ||
      { cat "$WORK/clear.txt"; fail "pamctl clear-fault on the rig host failed"; }
    spurious=$n
  fi
done
wait "$runpid"
rc=$?
[ $rc = 0 ] || { tail -n 20 "$WORK/run-control.txt"; fail "pamctl run --role control ended with $rc"; }
[ $((spurious - base)) -le 2 ] || fail "$((spurious - base)) sensor faults without an injected one"
sleep 1
for h in rig dashboard; do host_pamctl "$h" down --run-dir "$WORK/$h" > /dev/null; done
# The plant went safe in iteration 2 within its watchdog time (5 periods = 25 ms; the check runs
# every period, so 35 ms is allowed).
grep -q "iteration 2: no valid command for" "$WORK/rig/plant.log" || fail "the plant did not go safe in iteration 2"
worst=$(grep "iteration 2: no valid command for" "$WORK/rig/plant.log" | grep -o "for [0-9.]* s" | awk '{ if ($2 > m) m = $2 } END { print m }')
awk -v w="$worst" 'BEGIN { exit !(w < 0.035) }' || fail "the watchdog took $worst s (deadline 25 ms)"
grep -Eq "iteration 2: .*rerunning it|in iteration 2; restarting it" "$WORK/control/controller.log" || fail "the controller did not rerun iteration 2"
"$MEMORY" list --database "$WORK/control/memory.sqlite" --lineage 1 > "$WORK/list.txt" || fail "pam-memory list"
[ "$(grep -c '^  iteration' "$WORK/list.txt")" = "$N" ] || { cat "$WORK/list.txt"; fail "not exactly $N iterations in the store"; }
[ "$(($(wc -l < "$WORK/control/controller_summary.csv") - 1))" = "$N" ] || fail "the controller's summary does not have $N rows"
awk -F, 'NR > 1 && $3 != 1 { print "iteration " $1 ": J = " $2; bad++ } END { exit bad > 0 }' "$WORK/control/controller_summary.csv" ||
  fail "J >= b_s in some iteration"
cmp -s "$WORK/control/controller_summary.csv" "$WORK/dashboard/summary.csv" || fail "the monitor's summary differs from the controller's"
worst_J=$(awk -F, 'NR > 1 && $2 > m { m = $2 } END { print m }' "$WORK/control/controller_summary.csv")
pass "gateway in real time across three hosts, a 3 s partition in iteration 2: safe output within $worst s, iteration 2 rerun, a fault cleared from the rig host, $N iterations committed once each, every J < b_s (worst $worst_J)"
