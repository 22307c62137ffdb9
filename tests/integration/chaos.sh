#!/usr/bin/env bash
# Issue 11's run under faults: the machine loaded by three busy loops, kill -9 of the controller at
# 10 random moments and of pam-memory twice, in one run. The run ends by itself; every iteration is
# committed once and intact; the summary equals an uninterrupted run's (pam-sim). The supervisor's
# back-off is capped at 2 s here (PAMCTL_MAX_BACKOFF; 8 s by default, which made the test's time
# mostly waiting: issue 25), and its sequence, 0.5 s doubling to the cap, is checked.
TEST_DOMAIN=72
export PAMCTL_MAX_BACKOFF=2
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
N=10
busy=()
for _ in 1 2 3; do (while :; do :; done) & busy+=($!); done
stop_busy() { for p in "${busy[@]}"; do kill "$p" 2> /dev/null; done; }
trap 'stop_busy; cleanup' EXIT
"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
start=$SECONDS
kills=0 memory_kills=0
# Ten kills of a live controller (one in back-off is waited for), at random moments 2-5 s apart;
# memory too after the 3rd and the 7th.
while [ "$kills" -lt 10 ] && [ $((SECONDS - start)) -lt 240 ]; do
  sleep "$((RANDOM % 3 + 2)).$((RANDOM % 10))"
  [ -f "$RUN/controller.exit" ] && break  # done already
  pid=$(pid_of controller)
  kill -0 "$pid" 2> /dev/null || continue
  kill -KILL "$pid" && kills=$((kills + 1))
  if [ "$kills" = 3 ] || [ "$kills" = 7 ]; then
    mpid=$(pid_of memory)
    if kill -0 "$mpid" 2> /dev/null && kill -KILL "$mpid"; then memory_kills=$((memory_kills + 1)); fi
  fi
  echo "kill $kills at $((SECONDS - start)) s: $(committed) iterations committed"
done
wait_controller_exit 400
stop_busy
elapsed=$((SECONDS - start))
[ "$kills" = 10 ] || fail "only $kills controller kills happened (the run ended too soon to test)"
[ "$memory_kills" = 2 ] || fail "$memory_kills memory kills, expected 2"
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
# The waits before each restart: 0.5 s, 1 s, then the cap (the controller ran less than a minute each time).
waits=$(grep -o "controller exited with [0-9]*; restart [0-9]* in [0-9.]* s" "$RUN/controller.log" | awk '{ printf "%s ", $(NF - 1) }')
want=$(awk -v n="$(cat "$RUN/controller.restarts")" 'BEGIN { d = 0.5; for (i = 0; i < n; i++) { printf "%s ", d; d *= 2; if (d > 2) d = 2 } }')
[ "$waits" = "$want" ] || fail "back-off waits '$waits', expected '$want'"
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
"$MEMORY" verify --database "$RUN/memory.sqlite" > "$WORK/verify.txt" || { cat "$WORK/verify.txt"; fail "pam-memory verify"; }
"$MEMORY" list --database "$RUN/memory.sqlite" --lineage 1 > "$WORK/list.txt" || fail "pam-memory list"
[ "$(grep -c '^  iteration' "$WORK/list.txt")" = "$N" ] || { cat "$WORK/list.txt"; fail "not exactly $N iterations in the store"; }
pass "$kills controller kills and $memory_kills memory kills under load, back-off ${waits% } s; the run ended in $elapsed s, summary equal to pam-sim, $(tail -n 1 "$WORK/verify.txt")"
