#!/usr/bin/env bash
# Foxglove live: during a 4-iteration `pamctl run` (DDS Security on), a client made with Foxglove's
# own libraries (tests/tools/foxglove_check.js: @foxglove/ws-protocol over ws) connects to the
# pam-foxglove that pamctl started, subscribes to plant state, the controller's telemetry (its
# commands: a dashboard may not read valve/command) and the metrics
# (omgidl) and to plant state as ros2msg, and decodes them with Foxglove's readers. Every sample of
# every iteration it saw start comes, one frame each (no decimation), with the values of the run's
# trace (iteration_K.csv) and summary.csv; the ros2msg channel decodes to the same states. A client
# that stops reading (on a second pam-foxglove with a small queue) loses its own frames, counted,
# and slows nothing: the first client still gets every sample.
TEST_DOMAIN=108
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
TOOLS=$ROOT/tests/tools
N=4
SLOW_PORT=$((PAM_WS_PORT + 1000))
"$TOOLS/npm_install.sh" > "$WORK/npm.log" 2>&1 || { cat "$WORK/npm.log"; fail "the node clients of tests/tools cannot be installed"; }

# The slow client's own server: the same binary, a 16 KiB queue, the run's domain and keystore. It and
# its client come first, so that its reader of the controller's telemetry is there before the run: the
# controller must still wait for the monitor's (pamctl: --wait-for pam-monitor), which then traces
# iteration 1 whole (before, the first reader to match started the run, and the monitor missed it).
"$BUILD/services/foxglove/pam-foxglove" "${COMMON[@]}" --run-dir "$WORK/slowfx" --ws-port $SLOW_PORT --ws-queue-kb 16 \
  > "$WORK/slowfx.log" 2>&1 &
slowfx_pid=$!
wait_line "$WORK/slowfx.log" "foxglove on ws://" 10 || { cat "$WORK/slowfx.log"; fail "the slow client's pam-foxglove did not start"; }
node "$TOOLS/foxglove_check.js" "ws://127.0.0.1:$SLOW_PORT" "$RIG" 60 --slow > "$WORK/slow.json" 2> "$WORK/slow.err" &
slow_pid=$!
for _ in $(seq 1 200); do grep -q "reading pam/$RIG/controller/telemetry$" "$WORK/slowfx.log" && break; nap 0.05; done
grep -q "reading pam/$RIG/controller/telemetry$" "$WORK/slowfx.log" || { cat "$WORK/slowfx.log" "$WORK/slow.err"; kill $slowfx_pid $slow_pid; fail "the slow client's server never read the telemetry"; }
"$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > "$WORK/run.out" 2>&1 &
run_pid=$!
node "$TOOLS/foxglove_check.js" "ws://127.0.0.1:$PAM_WS_PORT" "$RIG" 120 > "$WORK/fast.json" 2> "$WORK/fast.err" &
fast_pid=$!
wait $run_pid || { cat "$WORK/run.out"; kill $slowfx_pid $slow_pid 2> /dev/null; fail "pamctl run failed"; }
grep -qF "pamctl: foxglove: ws://127.0.0.1:$PAM_WS_PORT" "$WORK/run.out" || { cat "$WORK/run.out"; fail "pamctl run did not print the Foxglove server's address"; }
wait $fast_pid || { cat "$WORK/fast.err"; kill $slowfx_pid $slow_pid 2> /dev/null; fail "the Foxglove client failed"; }
kill -TERM $slowfx_pid 2> /dev/null
wait $slowfx_pid
kill -TERM $slow_pid 2> /dev/null
wait $slow_pid 2> /dev/null
grep -q "stopped: [0-9]* frames sent, 0 dropped" "$RUN/foxglove.log" || { tail -5 "$RUN/foxglove.log"; fail "the reading client lost frames"; }
dropped=$(grep -o "stopped: [0-9]* frames sent, [0-9]* dropped" "$WORK/slowfx.log" | awk '{ print $5 }')
[ "${dropped:-0}" -gt 0 ] || { tail -5 "$WORK/slowfx.log"; fail "the client that stopped reading lost no frame (queue bound not applied?)"; }
[ "$(grep -c "warning: client .* frames dropped in the last second" "$WORK/slowfx.log")" = 1 ] ||
  { grep "dropped" "$WORK/slowfx.log" | head -5; fail "pam-foxglove did not warn once of the slow client's drops"; }

# The monitor traced every iteration (a reader of another matched first: see above).
for k in $(seq 1 $N); do
  [ -f "$RUN/iteration_$k.csv" ] || { cat "$RUN/summary_unverified.txt" 2> /dev/null; grep "telemetry reader" "$RUN/controller.log"; fail "the monitor did not trace iteration $k"; }
done
[ ! -e "$RUN/summary_unverified.txt" ] || { cat "$RUN/summary_unverified.txt"; fail "the monitor missed telemetry"; }
! grep -q "starting without a telemetry reader" "$RUN/controller.log" || fail "$(grep "starting without" "$RUN/controller.log")"
node - "$WORK/fast.json" "$RUN" $N <<'JS' > "$WORK/verdict.out" || { cat "$WORK/verdict.out"; FAILED=1; fail "what the Foxglove client decoded is not the run"; }
const fs = require("fs");
const [file, run, n] = process.argv.slice(2);
const N = +n, got = JSON.parse(fs.readFileSync(file));
let bad = 0;
const no = (m) => { console.log(m); bad++; };
if (!got.serverInfo || !/^\d+-\d+$/.test(got.serverInfo.sessionId)) no(`serverInfo ${JSON.stringify(got.serverInfo)}`);
// 7 dashboard topics in omgidl, 6 in ros2msg (not the metrics); not the plant's three command topics.
if (got.schemasParsed !== got.channels || got.channels !== 13) no(`${got.schemasParsed} of ${got.channels} schemas parse (13 channels: 7 topics in omgidl, 6 in ros2msg)`);
const summary = fs.readFileSync(`${run}/summary.csv`, "utf8").trim().split("\n").slice(1).map((l) => l.split(","));
const per = Math.round(0.5 / 1e-4);
// The iterations the client saw from their first sample on: the first it saw may have begun before it subscribed.
const seen = Object.keys(got.states).map(Number).filter((k) => got.states[k][0] !== undefined);
if (seen.length < 2) no(`the client saw ${seen.length} whole iterations of ${N} (at least 2 wanted) (${Object.keys(got.states)})`);
let values = 0;
for (const k of seen) {
  for (const [what, m] of [["plant/state", got.states[k]], ["telemetry u", got.commands[k] || {}], ["ros2 plant/state", got.ros2States[k] || {}]])
    for (let s = 0; s < per; s++) if (m[s] === undefined) { no(`${what}: iteration ${k} lacks sample ${s}`); break; }
  for (let s = 0; s < per; s++)
    if (got.ros2States[k] && got.ros2States[k][s] !== got.states[k][s]) { no(`iteration ${k} sample ${s}: ros2msg x1 ${got.ros2States[k][s]}, omgidl ${got.states[k][s]}`); break; }
  for (const l of fs.readFileSync(`${run}/iteration_${k}.csv`, "utf8").trim().split("\n").slice(1)) {
    const c = l.split(","), s = Math.round(+c[0] / 1e-4);
    const x = got.states[k][s], u = (got.commands[k] || {})[s];
    const close = (a, b) => a !== undefined && Math.abs(a - b) <= 1e-8 * Math.max(1, Math.abs(b));
    if (!close(x, +c[1]) || !close(u, +c[11])) no(`trace ${k}/${s}: x1 ${c[1]} u ${c[11]}, decoded ${x} ${u}`); else values++;
  }
  const m = got.metrics.find((x) => x.iteration === k), r = summary.find((x) => +x[0] === k);
  if (!m || !r || Math.abs(m.J - +r[1]) > 1e-8 * Math.abs(+r[1])) no(`iteration ${k}: J ${m && m.J}, summary ${r && r[1]}`);
}
const frames = got.frames["plant/state"], states = Object.values(got.states).reduce((a, m) => a + Object.keys(m).length, 0);
// One frame per sample, and a lockstep resend one more (the same value again: foxglove_check.js)
if (frames !== states + got.stateCount.repeats) no(`${frames} plant/state frames for ${states} samples and ${got.stateCount.repeats} resends (one frame per sample)`);
for (const x of got.stateCount.conflicts.slice(0, 5)) no(`plant/state: a resend differs from its first frame: ${x}`);
if (bad) { console.log(`${bad} mismatches`); process.exit(1); }
console.log(`${got.channels} channels advertised, every schema parsed by Foxglove's omgidl and ros2msg parsers; iterations ${seen.join(",")} whole: ${seen.length} x ${per} states (omgidl = ros2msg; ${got.stateCount.repeats} lockstep resends) and commands, ${values} trace rows and ${seen.length} J equal to the run's`);
JS
slow_frames=$(node -e 'const g = JSON.parse(require("fs").readFileSync(process.argv[1])); console.log(Object.values(g.frames).reduce((a, b) => a + b, 0))' "$WORK/slow.json" 2> /dev/null)
pass "a Foxglove client during the run: $(cat "$WORK/verdict.out"); a client that stopped reading: $dropped frames dropped (${slow_frames:-?} read before it stopped), the other lost none"
