#!/usr/bin/env bash
# A stuck reader (issue 11): a reliable KEEP_ALL subscriber of memory/upload and memory/download that
# never reads, as a dashboard or recorder subscribing to every topic could be. It stalled every
# commit (the writer waited for its acknowledgments). The transfer topics are in a partition of
# their own (pam.transfer): such a reader does not match them, and the run goes on as if it were
# not there, equal to pam-sim, in about the time of a run without it.
# With DDS Security on, no identity but controller and memory may read memory/* at all, and those two
# only in pam.transfer (Distributed.security checks the dashboard is refused): the partition is what
# protects a run without security, so this one runs with security.enabled=false.
TEST_DOMAIN=74
TEST_DURATION=1.0
source "$(dirname "$0")/lib.sh"
COMMON+=(--set security.enabled=false)
export PAM_SECURITY=off
N=4
"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > /dev/null || fail "pamctl up"
"$BUILD/tests/integration/pam_inject" --rig "$RIG" --stuck-reader --seconds 90 > "$WORK/stuck.txt" 2>&1 &
stuck=$!
trap 'kill $stuck 2> /dev/null; cleanup' EXIT
start=$SECONDS
wait_controller_exit 120
elapsed=$((SECONDS - start))
kill -0 $stuck 2> /dev/null || { cat "$WORK/stuck.txt"; fail "the stuck reader was not there for the whole run"; }
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
! grep -q "did not go out whole" "$RUN/controller.log" || fail "an upload was held up: $(grep -m1 'did not go out whole' "$RUN/controller.log")"
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
pass "$N iterations committed in $elapsed s with a reader of the transfer topics that never reads; summary equal to pam-sim"
