#!/usr/bin/env bash
# Issue 4: SIGTERM to the gateway in the middle of an iteration leaves the valves in the safe
# output, written by the gateway itself before it exits (not by the module's watchdog).
TEST_DOMAIN=94
TEST_DURATION=3.0
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
"$PAMCTL" up --emulator --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=2 > /dev/null || fail "pamctl up"
wait_plant_log "iteration 1: homed" 120 || fail "iteration 1 never started"
sleep 0.5
pid=$(pid_of plant)
at=$(now_wall)
kill -TERM "$pid"
for _ in $(seq 1 50); do kill -0 "$pid" 2> /dev/null || break; nap 0.1; done
kill -0 "$pid" 2> /dev/null && fail "pam-plant did not exit on SIGTERM"
sleep 0.3
"$PAMCTL" down --run-dir "$RUN" > /dev/null
running=$(awk -F, -v t="$at" -v c="$SAFE_COUNTS" 'NR > 1 && $1 < t && ($2 != c || $3 != c)' "$RECORD" | wc -l)
[ "$running" -gt 0 ] || fail "no running setpoints before the SIGTERM: nothing tested"
last=$(awk -F, -v t="$at" 'NR > 1 && $1 >= t && $6 == 0 { l = $0 } END { print l }' "$RECORD")
[ -n "$last" ] || fail "the gateway wrote nothing after the SIGTERM"
IFS=, read -r t_last left right _ <<< "$last"
[ "$left" = "$SAFE_COUNTS" ] && [ "$right" = "$SAFE_COUNTS" ] || fail "the last setpoints the gateway wrote were $left, $right (safe: $SAFE_COUNTS)"
took=$(awk -v a="$t_last" -v b="$at" 'BEGIN { printf "%.3f", a - b }')
pass "after SIGTERM the gateway's last write was the safe output ($left, $right counts), $took s after the signal"
