#!/usr/bin/env bash
# Hangs end (issue 11): pam-memory stopped by SIGSTOP (alive, making no progress) is found by
# pamctl's liveness watch (its heartbeat memory.alive goes stale), killed and restarted, and the
# run ends with the summary of an uninterrupted run (pam-sim). And a run folder that cannot be
# written is refused at once with a message, instead of a run that hangs.
TEST_DOMAIN=71
TEST_DURATION=1.0
source "$(dirname "$0")/lib.sh"
export PAMCTL_LIVENESS=4
N=5
"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
t=0
until [ "$(committed)" -ge 1 ]; do nap 0.1; t=$((t + 1)); [ $t -gt 600 ] && fail "no iteration committed in 60 s"; done
pid=$(pid_of memory)
kill -STOP "$pid" || fail "no memory to stop"
echo "stopped pam-memory (pid $pid) after $(committed) committed iterations"
t=0
until grep -q "memory made no progress" "$RUN/memory.log" 2> /dev/null; do
  sleep 0.2; t=$((t + 1)); [ $t -gt 100 ] && fail "pamctl did not notice the stopped memory within 20 s"
done
wait_controller_exit 180
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
[ "$(cat "$RUN/memory.restarts")" -ge 1 ] || fail "memory was not restarted"
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
"$PAMCTL" down --run-dir "$RUN" > /dev/null
age=$(grep -o "made no progress for [0-9]* s" "$RUN/memory.log" | head -n 1)
# Before the kill, what its threads were doing: each of them stopped (state T), not scheduled in real time.
grep -q "what memory's threads were doing (memory.hang)" "$RUN/memory.log" || fail "no thread report in memory.log"
head -n 1 "$RUN/memory.hang" | grep -q "^pid $pid at " || fail "memory.hang: $(head -n 1 "$RUN/memory.hang")"
threads=$(grep -c '^  [0-9]' "$RUN/memory.hang")
stopped=$(grep -Ec '^  [0-9]+ \S+ T other/0 cpu[0-9]+ 0% ' "$RUN/memory.hang")
[ "$threads" -ge 2 ] && [ "$stopped" = "$threads" ] || fail "memory.hang: $stopped of $threads threads stopped: $(cat "$RUN/memory.hang")"

# A read-only run folder: refused at once (a read-only tmpfs as root, where permissions do not stop us).
RO=$WORK/readonly
mkdir -p "$RO"
if [ "$(id -u)" = 0 ]; then
  mount -t tmpfs -o ro,size=64k tmpfs "$RO" || fail "cannot mount a read-only tmpfs (root)"
  trap 'umount "$RO" 2> /dev/null; cleanup' EXIT
else
  chmod 555 "$RO"
fi
start=$(date +%s)
out=$("$PAMCTL" up --run-dir "$RO" "${COMMON[@]}" 2>&1); rc=$?
[ "$rc" = 2 ] || fail "pamctl up on a read-only run folder: exit $rc, expected 2 ($out)"
case "$out" in *"cannot write the run folder $RO"*) ;; *) fail "pamctl up said: $out" ;; esac
[ $(( $(date +%s) - start )) -le 5 ] || fail "pamctl up took more than 5 s to refuse"
pass "a stopped pam-memory was restarted (${age:-?}; $threads threads reported stopped), the run ended equal to pam-sim; a read-only run folder is refused: $out"
