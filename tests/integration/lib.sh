# Shared by the integration tests: each test gets its own DDS domain, rig name and run folder,
# starts the real services with deploy/pamctl, and stops every process it started on exit,
# whatever happened. Everything stays on loopback (deploy/profiles/pam_loopback.xml).
set -uo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
# pamctl's nap (a sleep without starting a process, deploy/pamctl.d/shell.sh): the polling loops below
# and in the tests wait this way, 20 times a second, two tests at a time, and each `sleep` was a fork and
# an exec (about 4 ms of CPU) taken from the services under test.
# shellcheck source=../../deploy/pamctl.d/shell.sh
source "$ROOT/deploy/pamctl.d/shell.sh"
BUILD=${PAM_BUILD_DIR:-$ROOT/build}
export PAM_BIN=$BUILD/services
PAMCTL=$ROOT/deploy/pamctl
SIM=$BUILD/services/sim/pam-sim
MEMORY=$BUILD/services/memory/pam-memory
NAME=$(basename "$0" .sh)
WORK=$(mktemp -d "/tmp/pam-it-$NAME.XXXXXX")
RUN=$WORK/run
export PAMCTL_RUNS=$WORK/runs  # runs/current of this test, not of the checkout
export PAM_DDS_DOMAIN=${TEST_DOMAIN:?each test sets TEST_DOMAIN}
RIG="it_$NAME"
# The live page of this test's monitor on a port of its own: lockstep tests run two at a time.
export PAM_HTTP_PORT=${PAM_HTTP_PORT:-$((20000 + TEST_DOMAIN))}
# And its Foxglove server (pam-foxglove, which pamctl up and run start) on one of its own too.
export PAM_WS_PORT=${PAM_WS_PORT:-$((21000 + TEST_DOMAIN))}
# DDS Security is on (security.enabled, the default): one keystore for the tests, made once (pamctl
# keys init is atomic), before a test's own tools (subscribers, pam_inject) start.
export PAM_KEYSTORE=${PAM_KEYSTORE:-$BUILD/keystore}
"$PAMCTL" keys init --quiet || { echo "FAIL: cannot create the keystore $PAM_KEYSTORE"; exit 1; }
# A short trial keeps the test quick: 0.5 s at 0.1 ms = 5,000 samples per iteration.
COMMON=(--set "rig=$RIG" --set trial.duration=${TEST_DURATION:-0.5})
# For the real-time gateway tests whose checks are about faults, not the trajectory (each adds it to its
# command): a reference that ends where it starts, x1d = 0.5 + 0.2 cos(2 pi t / T), the start state's
# 0.7 rad at 0 and at T, at Section V's top speed (0.63 rad/s) for T = 2 s, the iterations of the three
# tests that use it (gateway_controller_crash, plant_killed, multi_host_gateway). The joint then ends each
# iteration next to the next start state, and homing is mostly its 0.3 s hold (0.4-0.5 s instead of
# 1.9-2.0 s: Section V's reference ends 1.1 rad away after 2 s; issue 25).
RETURNING_REFERENCE=(--set reference.offset=0.5 --set reference.amplitude=0.2 --set "reference.period=${TEST_DURATION:-0.5}")

cleanup() {
  "$PAMCTL" down --run-dir "$RUN" > /dev/null 2>&1 || true
  # Anything still alive that this test started (by its run folder) is killed.
  pkill -KILL -f -- "--run-dir $RUN" 2> /dev/null || true
  pkill -KILL -f -- "--record $RUN/" 2> /dev/null || true  # a pam-rig-emulator started by pamctl --emulator
  if [ "${KEEP:-0}" = 1 ] || [ "${FAILED:-0}" = 1 ]; then echo "files kept in $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*"; FAILED=1
  for f in "$RUN"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }; done
  for f in "$RUN"/*.hang; do [ -f "$f" ] && { echo "--- $f"; head -n 200 "$f"; }; done  # pamctl killed a hung service
  exit 1
}
pass() { echo "PASS: $*"; }

pid_of() { cat "$RUN/$1.pid" 2> /dev/null; }
# Waits (at most $2 s) until file $1 exists.
wait_file() { local t=0; while [ ! -e "$1" ]; do nap 0.1; t=$((t + 1)); [ $t -gt $(($2 * 10)) ] && return 1; done; return 0; }
# Waits (at most $3 whole seconds, looking every $4 s, default 0.05) until a line of file $1 holds the
# text $2 (^TEXT: begins with it), reading the file through one descriptor, only what is new at each look
# (shell.sh's next_line): no process started, where a grep and a sleep per look, 200 looks a second, took
# 0.8 s of CPU a second from the services under test.
wait_line() {
  local file=$1 text=$2 every=${4:-0.05} fd line part="" head=""
  [[ $text == ^* ]] && { head=${text#^}; text=""; }
  local deadline=$((${EPOCHREALTIME/[.,]/} + $3 * 1000000))  # (microseconds; the locale's decimal mark)
  until [ -e "$file" ]; do
    nap "$every"
    [ "${EPOCHREALTIME/[.,]/}" -lt "$deadline" ] || return 1
  done
  exec {fd}< "$file"
  while true; do
    while next_line "$fd" line part; do
      if [ -n "$head" ]; then [[ $line == "$head"* ]]; else [[ $line == *"$text"* ]]; fi && { exec {fd}<&-; return 0; }
    done
    nap "$every"
    [ "${EPOCHREALTIME/[.,]/}" -lt "$deadline" ] || { exec {fd}<&-; return 1; }
  done
}
committed() { [ -f "$RUN/controller_summary.csv" ] && echo $(($(wc -l < "$RUN/controller_summary.csv") - 1)) || echo 0; }
# The sample the controller is at, from the plant's status (approximate: the plant log tells iterations).
wait_controller_exit() { wait_file "$RUN/controller.exit" "$1" || fail "the controller did not finish within $1 s"; }

# Runs pam-sim with the same settings into $WORK/sim.
run_sim() { "$SIM" "${COMMON[@]}" "$@" --out "$WORK/sim" --quiet > /dev/null 2>&1 || fail "pam-sim failed"; }

same_files() {
  cmp -s "$1" "$2" || { diff "$1" "$2" | head -5; fail "$1 and $2 differ"; }
}
