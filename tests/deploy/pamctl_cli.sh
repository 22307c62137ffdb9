#!/usr/bin/env bash
# pamctl's command line as a user meets it: help, bad commands, options and missing values (exit 2
# and a message), status and logs of the run started last with --run-dir, a missing run folder,
# ROS_DISCOVERY_SERVER in the environment (ignored, said), and `pamctl run` ending when
# `pamctl down` runs in another shell.
source "$(dirname "$0")/lib.sh" cli
export PAM_DDS_DOMAIN=87
QUICK=(--set rig=cli_test --set trial.duration=0.2 --set security.enabled=false)

# expect RC PATTERN CMD...: the exit code and a line of the output (stdout and stderr).
expect() {
  local rc=$1 pattern=$2; shift 2
  local out; out=$("$@" 2>&1); local got=$?
  [ "$got" = "$rc" ] || fail "'$*' exited $got, expected $rc: $out"
  grep -qE -- "$pattern" <<< "$out" || fail "'$*' did not say /$pattern/: $out"
}
for h in --help -h help; do expect 0 "pamctl up .*--config FILE" "$PAMCTL" $h; done
# A sub-command's --help is that sub-command's usage (run: up's options too), and where the rest is.
for c in up run down status logs clear-fault record replay server; do
  expect 0 "^  pamctl $c " "$PAMCTL" $c --help
  expect 0 "pamctl --help: every command" "$PAMCTL" $c --help
  other=status; [ $c = status ] && other=down
  out=$("$PAMCTL" $c --help 2>&1); grep -q "^  pamctl $other " <<< "$out" && fail "pamctl $c --help shows pamctl $other too: $out"
done
expect 0 "--record-all" "$PAMCTL" run --help
# --version (issue 29): pamctl from the checkout, every binary from its build, the same version and commit
# (or "unknown" outside a git clone, or where git refuses the checkout's owner).
v=$(sed -n 's/^project(pam_ilc VERSION \([0-9.]*\).*/\1/p' "$ROOT/CMakeLists.txt")
expect 0 "^pamctl \(pam-ilc $v, commit ([0-9a-f]{12}(-dirty)?|unknown) of ([0-9]{4}-[0-9]{2}-[0-9]{2}|unknown)\)$" "$PAMCTL" --version
for b in plant/pam-plant controller/pam-controller memory/pam-memory monitor/pam-monitor operator/pam-operator \
         sim/pam-sim topic/pam-topic rig_emulator/pam-rig-emulator; do
  expect 0 "^$(basename "$b") \(pam-ilc $v, commit ([0-9a-f]{12}(-dirty)?|unknown) of ([0-9]{4}-[0-9]{2}-[0-9]{2}|unknown)\)$" "$BUILD/services/$b" --version
done
expect 2 "pamctl up" "$PAMCTL"
expect 2 "unknown command 'bogus'" "$PAMCTL" bogus
expect 2 "unknown option '--bogus'" "$PAMCTL" up --bogus
for o in --set --config --run-dir --database --domain --keystore --emulator-arg; do
  expect 2 "$o needs a value" "$PAMCTL" run $o
done
expect 2 "--set expects key=value, got 'trial.iterations'" "$PAMCTL" run --set trial.iterations
expect 2 "no run folder $WORK/nonexistent" "$PAMCTL" status --run-dir "$WORK/nonexistent"
expect 2 "no run folder $WORK/nonexistent" "$PAMCTL" logs plant --run-dir "$WORK/nonexistent"
expect 2 "no run folder: nothing was started" "$PAMCTL" status
expect 2 "logs needs a service" "$PAMCTL" logs
expect 2 "is an option of pamctl logs" "$PAMCTL" status -f
for b in services/plant/pam-plant services/controller/pam-controller services/memory/pam-memory services/monitor/pam-monitor \
         services/operator/pam-operator services/sim/pam-sim services/rig_emulator/pam-rig-emulator \
         tests/examples/pam_typed_subscriber tests/examples/pam_dynamic_subscriber; do
  expect 0 "usage|Usage|--" "$BUILD/$b" --help
done
expect 2 "unknown option --bogus" "$BUILD/tests/examples/pam_typed_subscriber" --bogus 1
pass "help on pamctl, every sub-command and every binary; unknown commands and options, missing values and run folders exit 2 with the reason"
# Several hosts: the role, address, peers and servers are checked before anything starts.
for o in --role --address --peers --servers; do expect 2 "$o needs a value" "$PAMCTL" up $o; done
expect 2 "--role must be rig, control or dashboard, got 'robot'" "$PAMCTL" up --role robot --address 192.0.2.1 --peers 192.0.2.2
expect 2 "--role rig needs --address" "$PAMCTL" up --role rig --peers 192.0.2.2
expect 2 "needs --peers .* or --servers" "$PAMCTL" up --role rig --address 192.0.2.1
expect 2 "--peers and --servers are two ways" "$PAMCTL" up --role rig --address 192.0.2.1 --peers 192.0.2.2 --servers 192.0.2.2:11811
expect 2 "go with --role" "$PAMCTL" up --peers 192.0.2.2
expect 2 "pamctl run waits for the experiment, which the control host runs" "$PAMCTL" run --role rig --address 192.0.2.1 --peers 192.0.2.2
expect 2 "--emulator goes with the rig host" "$PAMCTL" up --role control --address 192.0.2.2 --peers 192.0.2.1 --emulator
expect 2 "--role is an option of pamctl up and run" "$PAMCTL" status --role rig
# A bad address reaches the services' own check: nothing starts, the variable is named.
expect 2 "PAM_DDS_ADDRESS: '192.0.2' is not an IPv4 address" "$PAMCTL" up --role rig --address 192.0.2 --peers 192.0.2.2 \
  --run-dir "$WORK/badaddr" "${QUICK[@]}"
[ ! -e "$WORK/badaddr/plant.super" ] || fail "pamctl up started the plant with a bad address"
expect 2 "PAM_DDS_PEERS: '239.255.0.1' is not a unicast address" "$PAMCTL" up --role rig --address 192.0.2.1 --peers 239.255.0.1 \
  --run-dir "$WORK/badpeer" "${QUICK[@]}"
expect 2 "192.0.2.77' is not an address of this host" "$PAMCTL" up --role rig --address 192.0.2.77 --peers 192.0.2.78 \
  --run-dir "$WORK/notmine" "${QUICK[@]}"
# With --role and security on, no keystore is ever made (its CA would be nobody's), nor one of another role used.
expect 2 "no keystore at $WORK/nokeys: copy this host's there" "$PAMCTL" up --role rig --address 127.0.0.1 --peers 127.0.0.2 \
  --keystore "$WORK/nokeys" --run-dir "$WORK/nokeys-run" --set rig=cli_test --set trial.duration=0.2
[ ! -e "$WORK/nokeys" ] || fail "pamctl up --role made a keystore"
"$PAMCTL" keys init --quiet --keystore "$WORK/fullkeys" && "$PAMCTL" keys export --quiet --role control --out "$WORK/controlkeys" --keystore "$WORK/fullkeys" ||
  fail "cannot make the keystores"
expect 2 "is the control host's, not the rig host's" "$PAMCTL" up --role rig --address 127.0.0.1 --peers 127.0.0.2 \
  --keystore "$WORK/controlkeys" --run-dir "$WORK/wrongkeys-run" --set rig=cli_test --set trial.duration=0.2
expect 2 "pamctl server needs --id" "$PAMCTL" server --address 192.0.2.1
expect 2 "pamctl server needs --address IPv4" "$PAMCTL" server --id 0 --address here
expect 2 "--port must be in \[1, 65535\]" "$PAMCTL" server --id 0 --address 192.0.2.1 --port 0
pass "several hosts: --role, --address, --peers, --servers and pamctl server refuse what does not fit, with the reason, and start nothing"


# A run with --run-dir, ROS_DISCOVERY_SERVER pointing at no server: it runs, says what it ignored,
# and status and logs then show that run without --run-dir.
ROS_DISCOVERY_SERVER=127.0.0.1:11811 timeout 120 "$PAMCTL" run --run-dir "$RUN" "${QUICK[@]}" --set trial.iterations=1 \
  > "$WORK/run.out" 2>&1 || { cat "$WORK/run.out"; fail "a run with ROS_DISCOVERY_SERVER set did not finish"; }
grep -q "ignoring ROS_DISCOVERY_SERVER=127.0.0.1:11811" "$WORK/run.out" || fail "pamctl did not say it ignored ROS_DISCOVERY_SERVER"
"$PAMCTL" status > "$WORK/status.out" 2>&1 || fail "status of the last run failed"
grep -q "committed iterations: 1 (run folder $RUN)" "$WORK/status.out" || { cat "$WORK/status.out"; fail "status did not show the run started last"; }
"$PAMCTL" logs controller | grep "experiment done: 1 iterations" > /dev/null || fail "logs did not show the run started last"
pass "ROS_DISCOVERY_SERVER ignored and said; status and logs show the --run-dir run started last"

# Issue 26: the run folder and the database are the user's and the group's only; a pid file whose
# process is gone and whose pid now names another process (a reboot, a long time) makes neither
# status nor down touch that process.
[ "$(stat -c %a "$RUN")" = 750 ] || fail "the run folder is $(stat -c %a "$RUN"), expected 750"
for f in memory.sqlite controller.log plant.log controller_summary.csv; do
  m=$(stat -c %a "$RUN/$f") || fail "no $f"
  [ "$m" = 640 ] || fail "$f is $m, expected 640"
done
sleep 60 &
stranger=$!
echo "$stranger" > "$RUN/plant.pid"  # the plant.pid.start of the real plant stays: another start time
"$PAMCTL" status --run-dir "$RUN" > "$WORK/status2.out" 2>&1
grep -qE "^plant +stopped" "$WORK/status2.out" || { cat "$WORK/status2.out"; fail "status took pid $stranger for the plant"; }
"$PAMCTL" down --run-dir "$RUN" > /dev/null 2>&1
kill -0 "$stranger" 2> /dev/null || fail "pamctl down signalled pid $stranger, which it did not start"
kill "$stranger"
pass "run folder 750, its files 640; a reused pid is not taken for the service, nor signalled by down"

# pamctl run shows progress within an iteration and a restart as it happens, and ends when
# pamctl down runs elsewhere.
rm -rf "$RUN"
PAMCTL_PROGRESS=1 "$PAMCTL" run --run-dir "$RUN" "${QUICK[@]}" --set trial.duration=2 --set trial.iterations=200 \
  > "$WORK/long.out" 2>&1 &
run_pid=$!
t=0; until [ -s "$RUN/controller_summary.csv" ] && [ "$(wc -l < "$RUN/controller_summary.csv")" -ge 2 ]; do
  sleep 0.2; t=$((t + 1)); [ $t -gt 300 ] && fail "the long run committed nothing within 60 s"
done
kill -KILL "$(cat "$RUN/plant.pid")" || fail "no plant to kill"
t=0; until grep -q "pamctl: plant restarted (restart 1" "$WORK/long.out"; do
  sleep 0.2; t=$((t + 1)); [ $t -gt 100 ] && { cat "$WORK/long.out"; fail "pamctl run did not say the plant restarted"; }
done
t=0; until grep -qE "^iteration +[0-9]+: +[0-9]+% \([0-9]+ of 20000 samples" "$WORK/long.out"; do
  sleep 0.2; t=$((t + 1)); [ $t -gt 100 ] && { cat "$WORK/long.out"; fail "pamctl run showed no progress within an iteration"; }
done
pass "pamctl run: $(grep -m1 -E '^iteration +[0-9]+: ' "$WORK/long.out"); the plant's restart said as it happened"
"$PAMCTL" down > /dev/null || fail "pamctl down (no --run-dir) failed"
t=0; while kill -0 $run_pid 2> /dev/null; do sleep 0.2; t=$((t + 1)); [ $t -gt 75 ] && fail "pamctl run went on for 15 s after pamctl down"; done
wait $run_pid; rc=$?
[ $rc = 1 ] || fail "pamctl run ended with $rc after pamctl down, expected 1"
grep -q "were stopped (pamctl down)" "$WORK/long.out" || { cat "$WORK/long.out"; fail "pamctl run did not say why it ended"; }
pass "pamctl run ends (exit 1, with the reason) $((t / 5)) s after pamctl down in another shell"
