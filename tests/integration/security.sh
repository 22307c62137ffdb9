#!/usr/bin/env bash
# DDS Security (on by default): during a real run, three intruders (tests/integration/intruder.cpp)
# try every attack of issue 12 (start their own trial, answer plant states with full-scale
# commands, forge states, a plant status, a fatal memory refusal, an open of 2^61 samples, a commit
# of their own profile, summary rows, a health fault, the operator's clear-fault) and read every
# topic:
#   1. a plain participant without a certificate: it reads nothing and no writer of it matches;
#   2. the controller's identity from a keystore of another CA: the same;
#   3. the dashboard identity of the run's keystore: it reads plant/state and the summaries,
#      every one of its writers is refused, and it may not even open a reader of memory/*.
# The run's summary and traces equal pam-sim's, nobody restarted, and the plant counted no late
# command and no dropped one but a second answer to a state it sent again (none of the intruders'
# commands reached it).
# Then a forged valve command (tests/integration/forge.cpp): the controller's next command as raw
# RTPS datagrams to the plant's ports, with its writer's GUID, the next sequence number and the
# session and sample read by a reader of valve/command, while the controller is stopped. Security
# off, the plant takes it (the control: the datagram is right); on, with the recorder identity's
# reader (a dashboard may not read valve/command), the plant refuses it (its payload is not
# encrypted), goes safe and the run ends as pam-sim's.
TEST_DOMAIN=99
source "$(dirname "$0")/lib.sh"
INTRUDER=$BUILD/tests/integration/pam_intruder
FORGE=$BUILD/tests/integration/pam_forge
[ -x "$INTRUDER" ] || fail "build pam_intruder first ($INTRUDER)"
[ -x "$FORGE" ] || fail "build pam_forge first ($FORGE)"
# Iterations enough to outlast the attacks (about 7 s after the first commit): 8 did not once the
# services ran faster (0.6-0.9 s an iteration beside another test, 2026-12-24: "the run ended before
# the last intruder did"); 14 give about 10 s.
ITERATIONS=14
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done; for d in off on; do "$PAMCTL" down --run-dir "$WORK/forge-$d" > /dev/null 2>&1; done; cleanup' EXIT

# A keystore of another CA, with the same identity names.
"$PAMCTL" keys init --keystore "$WORK/other-ca" --quiet || fail "cannot create the second keystore"
cmp -s "$WORK/other-ca/ca/ca.pem" "$PAM_KEYSTORE/ca/ca.pem" && fail "the two keystores have the same CA"

"$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$ITERATIONS > "$WORK/run.out" 2>&1 &
run_pid=$!
pids+=($run_pid)
wait_file "$RUN/controller_summary.csv" 60 || fail "the run did not commit an iteration within 60 s"
# Each attacks for 3 s while the run goes on: the two without a valid certificate together (no
# data reaches them, they cost little), then the dashboard.
"$INTRUDER" --rig "$RIG" --seconds 3 --identity none > "$WORK/none.out" 2>&1 &
none_pid=$!
pids+=($none_pid)
"$INTRUDER" --rig "$RIG" --seconds 3 --identity controller --keystore "$WORK/other-ca" > "$WORK/other.out" 2>&1 ||
  { cat "$WORK/other.out"; fail "intruder 2 failed"; }
wait "$none_pid" || { cat "$WORK/none.out"; fail "intruder 1 failed"; }
"$INTRUDER" --rig "$RIG" --seconds 3 --identity dashboard > "$WORK/dashboard.out" 2>&1 ||
  { cat "$WORK/dashboard.out"; fail "intruder 3 failed"; }
wait "$run_pid" || { cat "$WORK/run.out"; fail "pamctl run failed while the intruders attacked"; }
# The run must have outlasted the attacks, or they proved nothing.
[ "$(grep -c "done in" "$RUN/controller.log")" -eq $ITERATIONS ] || fail "the controller did not run $ITERATIONS iterations"
last_commit=$(stat -c %Y "$RUN/controller_summary.csv")
[ "$last_commit" -ge "$(stat -c %Y "$WORK/dashboard.out")" ] || fail "the run ended before the last intruder did"

# 1 and 2: nothing read, nothing matched. (The controller of another CA has the writers and readers
# its own permissions allow: the controller's 6 writers, 4 readers.)
check_outsider() {  # WHO WRITERS READERS
  local f=$WORK/$1.out
  [ "$(grep -c '^wrote ' "$f")" -eq "$2" ] || { cat "$f"; fail "$1: expected $2 writers"; }
  [ "$(grep -c '^read ' "$f")" -eq "$3" ] || { cat "$f"; fail "$1: expected $3 readers"; }
  awk '$1 == "read" && $3 != 0 { print; bad = 1 } $1 == "wrote" && $5 != 0 { print; bad = 1 } END { exit bad }' "$f" ||
    { cat "$f"; fail "$1: an intruder without a valid certificate read something or matched a reader"; }
}
check_outsider none 10 15
check_outsider other 6 4
grep -qx "wrote pam/$RIG/valve/command [0-9]* matched 0" "$WORK/other.out" || fail "other: no valve commands were tried"
pass "a participant without a certificate (15 readers, 10 forged writers) and the controller of another CA (4, 6): 0 samples read, 0 readers matched"

# 3: the dashboard reads, writes nothing, and has no reader of memory/* but memory/status.
f=$WORK/dashboard.out
for t in plant/state controller/metrics trial/status controller/telemetry; do
  n=$(awk -v t="pam/$RIG/$t" '$1 == "read" && $2 == t { print $3 }' "$f")
  [ "${n:-0}" -gt 0 ] || { cat "$f"; fail "the dashboard read nothing of $t"; }
done
[ "$(grep -c '^wrote ' "$f")" -eq 0 ] || { cat "$f"; fail "a writer of the dashboard identity was allowed"; }
[ "$(grep -c '^refused pam/[^ ]*$' "$f")" -eq 10 ] || { cat "$f"; fail "expected all 10 writers of the dashboard refused"; }
# Nor of the topics plant and controller act on: a reader would hold their writers' payload keys,
# with which a payload they take can be made (deploy/security/README.md).
for t in memory/request memory/reply memory/upload memory/download valve/command trial/command operator/command plant/loop_state trial/loop_status; do
  grep -qx "refused pam/$RIG/$t (read)" "$f" || { cat "$f"; fail "the dashboard could open a reader of $t"; }
done
pass "the dashboard identity: read $(awk -v t="pam/$RIG/plant/state" '$2 == t { print $3 }' "$f") plant states and the summaries; 10 writers and its readers of memory/* of the plant's three command topics and of the controller's states and statuses refused"

# The run as if nobody had attacked.
run_sim --iterations $ITERATIONS
same_files "$WORK/sim/summary.csv" "$RUN/summary.csv"
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
for k in $(seq 1 $ITERATIONS); do same_files "$WORK/sim/iteration_$k.csv" "$RUN/iteration_$k.csv"; done
for s in plant controller memory monitor; do
  [ "$(cat "$RUN/$s.restarts")" = 0 ] || fail "$s restarted during the attacks"
done
grep -q "security $PAM_KEYSTORE" "$WORK/run.out" || { head -3 "$WORK/run.out"; fail "pamctl did not say the run was secured by $PAM_KEYSTORE"; }
grep -hE " [1-9][0-9]* late of" "$RUN/plant.log" && fail "the plant counted late commands in lockstep"
# No command the plant did not expect: a dropped one may only be the second answer to a state the plant
# sent again (no command within 0.1 s on a loaded machine: a duplicate, or idle after the last sample),
# at most one per state sent again (seen once beside other tests, 2026-12-25: 1 dropped).
dropped=$(grep -o "[0-9]* dropped commands" "$RUN/plant.log" | tail -n 1 | cut -d' ' -f1)
if [ "${dropped:-0}" -gt 0 ]; then
  why=$(grep "lockstep: " "$RUN/plant.log" | tail -n 1)
  read -r resent dup idle <<< "$(sed -E 's/.*lockstep: ([0-9]+) states sent again.* ([0-9]+) duplicate.* ([0-9]+) idle.*/\1 \2 \3/' <<< "$why")"
  [ -n "$idle" ] && [ $((dup + idle)) -eq "$dropped" ] && [ "$dropped" -le "$resent" ] ||
    fail "the plant saw commands it did not expect: $dropped dropped ($why)"
  echo "$dropped dropped, all answers to the $resent states sent again: $why"
fi
pass "$ITERATIONS iterations under attack: summary and traces identical to pam-sim, no restart, no command dropped but the answers to states sent again"

# The forged command: security off (the control), then on. One iteration of 2 s: pam_forge joins once
# the plant and the controller are there, and its reader of valve/command must match the controller's
# writer (discovery and, secured, the handshake: up to 2.3 s seen) while the iteration still runs; with
# 0.5 s iterations (under a second of run) it once read 0 commands (a fresh clone, 2026-12-24).
FORGE_SET=(--set trial.duration=2)
forge_run() {  # off|on IDENTITY: runs one iteration with pam_forge attacking it; its line in $WORK/forge-$1.out
  local d=$WORK/forge-$1 enabled=false
  [ "$1" = on ] && enabled=true
  "$PAMCTL" run --run-dir "$d" "${COMMON[@]}" "${FORGE_SET[@]}" --set trial.iterations=1 --set security.enabled=$enabled \
    > "$WORK/forge-run-$1.out" 2>&1 &
  local run=$! t=0
  pids+=($run)
  until [ -s "$d/plant.pid" ] && [ -s "$d/controller.pid" ]; do
    nap 0.05; t=$((t + 1)); [ $t -gt 600 ] && fail "forge $1: no plant and controller within 30 s"
  done
  "$FORGE" --rig "$RIG" --stop-pid "$(cat "$d/controller.pid")" --plant-pid "$(cat "$d/plant.pid")" --identity "$2" \
    > "$WORK/forge-$1.out" 2>&1 ||
    { cat "$WORK/forge-$1.out"; fail "forge $1: pam_forge could not forge"; }
  cat "$WORK/forge-$1.out"
  wait "$run" || { tail -n 5 "$WORK/forge-run-$1.out"; fail "forge $1: the run failed"; }
}
forge_run off none
grep -q "^accepted: " "$WORK/forge-off.out" || fail "security off: the plant did not take the forged command (the forger's datagram is wrong, the test proves nothing)"
forge_run on recorder  # the one identity besides the plant that reads valve/command
grep -q "^not accepted: " "$WORK/forge-on.out" || fail "security on: the plant took a forged valve command"
ports_of() { grep -o "sent to [0-9]* ports" "$WORK/forge-$1.out"; }
[ "$(ports_of on)" = "$(ports_of off)" ] || fail "security on: the forgery went to other ports than with security off ($(ports_of on), $(ports_of off))"
grep -q "no valid command for" "$WORK/forge-on/plant.log" || fail "security on: the plant did not go safe while the controller was stopped"
"$SIM" "${COMMON[@]}" "${FORGE_SET[@]}" --iterations 1 --no-traces --out "$WORK/sim1" --quiet > /dev/null 2>&1 || fail "pam-sim failed"
same_files "$WORK/sim1/summary.csv" "$WORK/forge-on/controller_summary.csv"
pass "a forged valve command as raw RTPS (the controller's GUID, the next sequence, the waited-for sample): taken with security off, refused with security on (encrypted payloads), the plant safe, the run as pam-sim's"
