#!/usr/bin/env bash
# Issue 4, test 4: each sensor fault injected into the emulated rig while an iteration runs leads
# to the safe output and a fault event within its stated time, stays latched (nothing moves)
# until pamctl clear-fault, and then the run goes on. The link faults (dropout: no replies) end
# in the same safe state, applied by the module's own watchdog; delayed replies (200 ms, above
# gateway.response_timeout) and a disconnect (400 ms) too. No setpoint outside the valve
# range is ever written (the emulator's record of every write).
TEST_DOMAIN=92
# Iterations of 2 s: a fault is injected 0.3 s after the joint homed and is seen within 0.6 s (stuck:
# 0.5 s), inside the iteration (issue 25: 3 s before).
TEST_DURATION=2.0
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
N=2
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
# fault; expected words in the plant's log; stated time [s] (gateway.* defaults: stale 0.1, stuck 0.5;
# dropout: the module's own watchdog, 0.2 s, since the gateway's safe output cannot get through)
# (the words are a regular expression; dropout: the reads or the writes fail first, either is right)
FAULTS=("stuck;sensor fault .stuck.;0.5" "stale;sensor fault .stale.;0.1" "jump;sensor fault .jump.;0.005"
        "out-of-range;sensor fault .out of range.;0.005" "nan;sensor fault .not finite.;0.005"
        "dropout;sensor fault .stale.|output fault;0.2" "delay;sensor fault .stale.|output fault;0.5"
        "disconnect;sensor fault .stale.|output fault;0.2")
report=""
extra_clears=0
# The safe outputs counted *before* each clear: pamctl clear-fault returns a moment after the plant has
# cleared (its operator participant waits for the plant's word, then leaves), and a fault of the machine's
# own in that moment (seen in a fresh clone: "no fresh reading for 0.1022 s" 62 ms after the clear) must
# count as new, not be taken for the one just cleared.
# (A fault's line is "iteration K: safe output: ..."; the start's "safe output: both valves at ..." is not one.)
count_safe() { safe_lines=$(grep -c "iteration [0-9]*: safe output" "$RUN/plant.log" 2> /dev/null); }
# A fault of the machine's own since the last count (a reading late on a loaded machine, the module
# still reconnecting) is latched like any other: clear it as an operator would, and count it.
clear_own_fault() {  # WHEN (for the messages)
  [ "$(grep -c "iteration [0-9]*: safe output" "$RUN/plant.log")" -gt "$safe_lines" ] || return 0
  echo "a fault $1: $(grep "iteration [0-9]*: safe output" "$RUN/plant.log" | tail -n 1 | cut -c1-160)"
  sleep 0.5
  count_safe
  "$PAMCTL" clear-fault --run-dir "$RUN" > "$WORK/clear.txt" 2>&1 || { cat "$WORK/clear.txt"; fail "pamctl clear-fault ($1)"; }
  extra_clears=$((extra_clears + 1))
}
count_safe
for spec in "${FAULTS[@]}"; do
  IFS=';' read -r fault words stated <<< "$spec"
  homed=$(grep -c ": homed in" "$RUN/plant.log" 2> /dev/null)
  t=0
  until [ "$(grep -c ": homed in" "$RUN/plant.log")" -gt "$homed" ] || { [ "$homed" -gt 0 ] && [ "$(grep -c 'sensor fault' "$RUN/plant.log")" -eq 0 ] && [ "$fault" = stuck ]; }; do
    nap 0.05; t=$((t + 1)); [ $t -gt 1200 ] && fail "no iteration started before injecting $fault"
    # (seen once on a loaded machine: a reading 0.106 s late after the dropout); then wait again
    clear_own_fault "while homing before $fault"
    [ "$extra_clears" -le 3 ] || fail "more than 3 faults of the machine's own (the last injected fault still acting?)"
  done
  sleep 0.3
  faults_before=$(grep -c "safe output: sample" "$RUN/plant.log")
  at=$(now_wall)
  inject "$fault" "$([ "$fault" = disconnect ] && echo 400 || echo 0)"
  t=0
  until [ "$(grep -c "safe output: sample" "$RUN/plant.log")" -gt "$faults_before" ]; do
    nap 0.05; t=$((t + 1)); [ $t -gt 200 ] && fail "no fault after injecting $fault"
  done
  line=$(grep "safe output: sample" "$RUN/plant.log" | tail -n 1)
  echo "$fault -> $line" | cut -c1-220
  [[ "$line" =~ $words ]] || fail "$fault: expected '$words' in: $line"
  sleep 0.5  # the latched state holds: the emulator keeps getting the safe output
  read -r safe_at by_wd <<< "$(first_safe_after "$at")"
  [ -n "$safe_at" ] || fail "$fault: the emulator never saw the safe output"
  took=$(awk -v a="$safe_at" -v b="$at" 'BEGIN { printf "%.3f", a - b }')
  awk -v t="$took" -v s="$stated" 'BEGIN { exit !(t <= s + 0.1) }' || fail "$fault: safe output after $took s (stated $stated s)"
  report+="$fault ${took}s; "
  # (a disconnect refuses connections for its 400 ms, so the clear may need a few tries)
  cleared_fault=0
  for _ in $(seq 1 30); do "$EMU" inject --port "$GW_PORT" --fault none > /dev/null 2>&1 && { cleared_fault=1; break; }; nap 0.1; done
  [ "$cleared_fault" = 1 ] || fail "$fault: the emulator did not take --fault none in 30 tries"
  # Latched: the controller's restart request is refused until an operator clears the fault.
  grep -q "latched" "$RUN/controller.log" || grep -q "waiting for an operator" "$RUN/controller.log" || sleep 1
  grep -q "waiting for an operator" "$RUN/controller.log" || fail "$fault: the controller did not report the latched fault"
  count_safe
  "$PAMCTL" clear-fault --run-dir "$RUN" > "$WORK/clear.txt" 2>&1 || { cat "$WORK/clear.txt"; fail "pamctl clear-fault"; }
  grep -q "is cleared" "$WORK/clear.txt" || { cat "$WORK/clear.txt"; fail "$fault: pamctl clear-fault did not clear it"; }
done
# After the last clear, the same: a fault of the link's own while homing again (seen in a fresh clone:
# "no fresh reading for 0.1017 s" 0.2 s after the disconnect was cleared, the module still
# reconnecting) is latched like any other and cleared as an operator would, counted (safe_lines: as
# counted before the last clear).
t=0
while [ ! -f "$RUN/controller.exit" ]; do
  nap 0.1; t=$((t + 1)); [ $t -gt 2400 ] && fail "the controller did not finish within 240 s"
  clear_own_fault "after the last one"
  [ "$extra_clears" -le 3 ] || fail "more than 3 faults of the machine's own"
done
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
"$PAMCTL" down --run-dir "$RUN" > /dev/null
[ "$(committed)" = "$N" ] || fail "$(committed) iterations committed, expected $N"
cleared=$(grep -c "warning: the operator cleared the latched rig fault" "$RUN/plant.log")
[ "$cleared" = "$((${#FAULTS[@]} + extra_clears))" ] || fail "$cleared faults cleared, expected ${#FAULTS[@]} + $extra_clears while homing"
[ "$(out_of_range_writes)" = 0 ] || fail "$(out_of_range_writes) setpoints outside the valve range were written"
pass "safe output after: $report each latched until pamctl clear-fault; $(valve_writes) setpoints written, none out of range"
