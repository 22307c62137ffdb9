#!/usr/bin/env bash
# Bad input at the service level: a bad configuration value stops every service before it
# starts, with the key in the message; a command for the wrong iteration, a NaN voltage and a
# corrupt profile chunk sent onto the live topics are dropped and counted, nothing committed is
# lost, and a controller whose configuration means other profiles gets its own lineage, never another's
# profile, while a gain change continues the lineage.
TEST_DOMAIN=85
source "$(dirname "$0")/lib.sh"

# Bad input to the service binaries themselves (issue 11, item 4): each case exits 2 with one clear
# line, never an abort, and before any DDS participant: the run folder is made after every check,
# right before the participant, so a run folder that was not made shows that none was. Each case is
# a process that ends in well under a second (timeout 20 s each).
BADRUN=$WORK/bad-run
# bad_service BINARY WORDS ARGS...: exit 2, WORDS in its output, no run folder, no abort.
bad_service() {
  local bin=$1 words=$2; shift 2
  local out rc
  rm -rf "$BADRUN"
  out=$(timeout 20 "$bin" --run-dir "${RUNDIR:-$BADRUN}" "$@" 2>&1); rc=$?
  [ "$rc" = 2 ] || fail "$(basename "$bin") $* exited $rc, not 2: $out"
  grep -qF -- "$words" <<< "$out" || fail "$(basename "$bin") $*: the message lacks '$words': $out"
  grep -q "terminate called\|Aborted\|core dumped" <<< "$out" && fail "$(basename "$bin") $* aborted: $out"
  [ -e "$BADRUN" ] && fail "$(basename "$bin") $*: the run folder was made, it got past the checks"
  return 0
}
CFG=$WORK/bad.yaml
bad_yaml() { printf '%s\n' "$1" > "$CFG"; }
for svc in controller memory plant monitor; do
  bin=$PAM_BIN/$svc/pam-$svc
  bad_yaml 'trial: {duration: [1,2]}'
  bad_service "$bin" "trial.duration = '[1, 2]': expected a number (> 0), found a list" --config "$CFG"
  bad_yaml 'law: {gamma1: {a: 1}}'
  bad_service "$bin" "law.gamma1 = '{a: 1}': expected a number (> 0), found a map of keys" --config "$CFG"
  bad_yaml '{[1]: 2}'
  bad_service "$bin" "a key in the top level is a list" --config "$CFG"
  bad_yaml 'trial: {duration: 1'
  bad_service "$bin" "is not valid YAML" --config "$CFG"
  bad_yaml '[1, 2]'
  bad_service "$bin" "is not a YAML mapping of keys: found a list" --config "$CFG"
  : > "$CFG"
  bad_service "$bin" "is empty (no keys)" --config "$CFG"
  bad_service "$bin" "is not a regular file" --config "$WORK"
  bad_service "$bin" "trial.duration = '1e+12': gives 1e+16 samples" --set trial.duration=1e12
  bad_service "$bin" "and the limit is" --set trial.duration=1e12
  bad_service "$bin" "too big: the experiment would need about 2.4 TiB of memory" --set trial.duration=1e5
  bad_service "$bin" "--domain: Value -1 not in range 0 to 232" --domain -1
  bad_service "$bin" "--domain: Value 233 not in range 0 to 232" --domain 233
  bad_service "$bin" "--set expects key=value, got 'trial.iterations'" --set trial.iterations
  bad_service "$bin" "unknown key 'law.gama1'" --set law.gama1=3
  bad_service "$bin" "'trial' is a section, not a key" --set trial=3
  bad_service "$bin" "cannot read the DDS profiles file '$WORK/none.xml'" --dds-profiles "$WORK/none.xml"
  touch "$WORK/a-file"
  RUNDIR=$WORK/a-file bad_service "$bin" "--run-dir '$WORK/a-file' exists and is not a folder"
  RUNDIR=$WORK/a-file/run bad_service "$bin" "'$WORK/a-file' is a file, not a folder"
  PAM_DDS_DOMAIN=-3 bad_service "$bin" "PAM_DDS_DOMAIN = '-3': must be a whole number in [0, 232]"
done
# pam-rig-emulator (no run folder): a bad argument is exit 2 with CLI11's line, as for the services
# (it was CLI11's own 106 and 109); --help is 0.
EMU=$PAM_BIN/rig_emulator/pam-rig-emulator
for spec in "--bogus;The following argument was not expected: --bogus" "--port abc;Could not convert: --port = abc" \
            "inject;--fault is required"; do
  IFS=';' read -r args words <<< "$spec"
  # shellcheck disable=SC2086
  out=$(timeout 20 "$EMU" $args 2>&1); rc=$?
  [ "$rc" = 2 ] && grep -qF -- "$words" <<< "$out" || fail "pam-rig-emulator $args: exit $rc, not 2 with '$words': $out"
done
timeout 20 "$EMU" --help > /dev/null 2>&1 || fail "pam-rig-emulator --help: exit $?"
out=$("$PAM_BIN/controller/pam-controller" --check-config "${COMMON[@]}" 2>&1) || fail "--check-config: $out"
grep -q "the configuration is valid; memory estimate: a profile of 5000 samples x 55 values = 2.1 MiB" <<< "$out" ||
  fail "--check-config does not print the memory estimate: $out"
out=$("$SIM" --check-config --law pd-ilc "${COMMON[@]}" 2>&1) || fail "pam-sim --check-config: $out"
grep -q "pam-sim: the configuration of pd-ilc is valid; memory estimate: a profile of 5000 samples x 1 values" <<< "$out" ||
  fail "pam-sim --check-config does not print the memory estimate: $out"
out=$("$SIM" --set trial.duration=1e12 --out "$WORK/sim-bad" 2>&1); rc=$?
[ "$rc" = 2 ] && grep -q "gives 1e+16 samples" <<< "$out" || fail "pam-sim trial.duration=1e12: exit $rc: $out"
pass "bad config types, absurd sizes and bad flags: exit 2 with the key and what is wrong, before any participant ($(echo "$out" | grep -o 'config: .*' | cut -c1-120)...)"
out=$("$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set law.gamma1=-1 2>&1) && fail "pamctl up accepted law.gamma1=-1"
grep -q "law.gamma1" <<< "$out" || fail "the error does not name the key: $out"
[ -f "$RUN/controller.pid" ] && fail "a service was started despite the bad value"
# A refused run leaves no run folder and runs/current as it was (issue 29), for up and run alike.
before=$(readlink "$PAMCTL_RUNS/current" 2> /dev/null || echo none)
[ -e "$RUN" ] && fail "the refused pamctl up made its run folder $RUN"
out=$("$PAMCTL" run "${COMMON[@]}" --set law.gamma1=-1 2>&1) && fail "pamctl run accepted law.gamma1=-1"
grep -q "nothing started" <<< "$out" || fail "the refused pamctl run does not say nothing started: $out"
[ "$(readlink "$PAMCTL_RUNS/current" 2> /dev/null || echo none)" = "$before" ] || fail "a refused pamctl run moved runs/current"
[ -z "$(ls -A "$PAMCTL_RUNS" 2> /dev/null | grep -v '^current$')" ] || fail "a refused pamctl run made a folder: $(ls "$PAMCTL_RUNS")"
pass "a bad value stops pamctl up and run before anything starts, with no run folder and runs/current unchanged: $(echo "$out" | grep -o 'config: .*' | head -1)"

"$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=8 > /dev/null || fail "pamctl up"
t=0
while [ "$(committed)" -lt 1 ] && [ $t -lt 600 ]; do nap 0.1; t=$((t + 1)); done
"$BUILD/tests/integration/pam_inject" --rig "$RIG" --seconds 2 > "$WORK/inject.txt" 2>&1 || { cat "$WORK/inject.txt"; fail "pam_inject"; }
cat "$WORK/inject.txt"
wait_controller_exit 240
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"
grep -q "rejected chunk" "$RUN/memory.log" || fail "memory did not report the corrupt chunk"
run_sim --iterations 8 --no-traces
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
pass "injected wrong-iteration and NaN commands and a corrupt chunk: dropped, run equal to pam-sim"

# Another configuration on the same database. One that changes what a profile means (mu, part of
# w's target) gets a new lineage, which starts from iteration 1; one that only changes a gain
# continues the lineage of the first run (the law-scoped lineage identity).
"$PAMCTL" down --run-dir "$RUN" > /dev/null
db="$RUN/memory.sqlite"
# A run on the first run's database with other settings; lists the lineages into list.txt.
run_on_db() {
  local dir=$1; shift
  "$PAMCTL" run --run-dir "$dir" --database "$db" "${COMMON[@]}" "$@" > "$dir.out" 2>&1 ||
    { cat "$dir.out"; fail "the run with $* did not run"; }
  "$MEMORY" list --database "$db" > "$WORK/list.txt"
}
RUN2=$WORK/run2
run_on_db "$RUN2" --set trial.iterations=1 --set law.mu=4
[ "$(grep -c "$RIG" "$WORK/list.txt")" = 2 ] || { cat "$WORK/list.txt"; fail "expected two lineages"; }
grep -q "latest committed iteration 0" "$RUN2/controller.log" || fail "the new configuration did not start from scratch"
pass "a configuration that changes what a profile means got its own lineage and started from iteration 1"
RUN3=$WORK/run3
run_on_db "$RUN3" --set trial.iterations=9 --set law.gamma1=4
[ "$(grep -c "$RIG" "$WORK/list.txt")" = 2 ] || { cat "$WORK/list.txt"; fail "a gain change made a new lineage"; }
grep -q "latest committed iteration 8" "$RUN3/controller.log" || fail "the gain change did not continue the first lineage"
"$MEMORY" list --database "$db" --lineage 1 | grep "^  iteration *9" > /dev/null || { "$MEMORY" list --database "$db" --lineage 1; fail "iteration 9 was not committed to lineage 1"; }
pass "a gain change continued the first lineage (iterations 1-8 there, 9 committed)"
