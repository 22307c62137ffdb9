#!/usr/bin/env bash
# kill -9 pam-memory while it commits and while it is idle. After its restart every committed
# iteration is intact (checksums), the interrupted one is whole or absent, and the run completes
# with the summary of an uninterrupted run.
TEST_DOMAIN=83
TEST_DURATION=1.0
source "$(dirname "$0")/lib.sh"
N=5
"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
# 1. During a commit: the moment the controller finishes iteration 2, it uploads and commits.
wait_line "$RUN/controller.log" "iteration 2 done" 100 0.005 || fail "iteration 2 never finished"
sleep 0.0$((RANDOM % 5))
kill -KILL "$(pid_of memory)" || fail "no memory process"
echo "killed pam-memory around the commit of iteration 2"
# 2. While idle: in the middle of iteration 4.
wait_line "$RUN/plant.log" "iteration 4 started" 120 || fail "iteration 4 never started"
sleep 0.5
kill -KILL "$(pid_of memory)" || fail "no memory process"
echo "killed pam-memory while idle in iteration 4"
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
[ "$(cat "$RUN/memory.restarts")" -ge 2 ] || fail "memory was restarted $(cat "$RUN/memory.restarts") times"
"$PAMCTL" down --run-dir "$RUN" > /dev/null
"$MEMORY" list --database "$RUN/memory.sqlite" --lineage 1 > "$WORK/list.txt" || fail "pam-memory list"
[ "$(grep -c '^  iteration' "$WORK/list.txt")" = "$N" ] || { cat "$WORK/list.txt"; fail "not exactly $N iterations"; }
for k in $(seq 1 $N); do
  "$MEMORY" export --database "$RUN/memory.sqlite" --lineage 1 --iteration $k --out "$WORK/p$k.csv" > /dev/null ||
    fail "iteration $k is damaged"
done
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
pass "memory killed during a commit and while idle: $N iterations intact, summary equal to pam-sim"
