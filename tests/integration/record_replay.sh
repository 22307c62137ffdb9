#!/usr/bin/env bash
# Record and replay: `pamctl run --record` writes a 3-iteration run (DDS Security on) to
# record.mcap; readers nobody here wrote judge the file: @mcap/core (the MCAP reference library:
# every schema, channel and the summary's counts) and Foxglove's OMG IDL parser and CDR reader
# (every message decoded with its channel's schema only); the counts per iteration and the values
# must be the run's. `pamctl replay` publishes it again on a domain of its own into a monitor of
# its own, whose summary.csv and traces must equal the original's byte for byte. A second replay
# on that domain while the first goes on is refused (a live rig is there), as are bad arguments.
TEST_DOMAIN=77
REPLAY_DOMAIN=78
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
TOOLS=$ROOT/tests/tools
N=3
"$TOOLS/npm_install.sh" > "$WORK/npm.log" 2>&1 || { cat "$WORK/npm.log"; fail "the node readers of tests/tools cannot be installed"; }
"$PAMCTL" run --record --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N > "$WORK/run.out" 2>&1 ||
  { cat "$WORK/run.out"; fail "pamctl run --record failed"; }
REC=$RUN/record.mcap
[ -s "$REC" ] || fail "no $REC"
grep -q "recorded [0-9]* messages" "$WORK/run.out" || fail "pamctl did not say what it recorded"
grep -qF "pamctl: live page: http://127.0.0.1:$PAM_HTTP_PORT/" "$WORK/run.out" || { cat "$WORK/run.out"; fail "pamctl run did not print the live page's address"; }
node "$TOOLS/mcap_check.js" "$REC" > "$WORK/check.json" || fail "@mcap/core does not read $REC"
node "$TOOLS/mcap_decode.js" "$REC" > "$WORK/decode.json" || fail "Foxglove's omgidl reader does not decode $REC"
node - "$WORK/check.json" "$WORK/decode.json" "$RUN" "$ROOT/idl" "$RIG" $N <<'JS' > "$WORK/verdict.out" || { cat "$WORK/verdict.out"; fail "the recording is not the run"; }
const fs = require("fs");
const [checkFile, decodeFile, run, idl, rig, n] = process.argv.slice(2);
const N = +n, check = JSON.parse(fs.readFileSync(checkFile)), dec = JSON.parse(fs.readFileSync(decodeFile));
let bad = 0;
const no = (m) => { console.log(m); bad++; };
const types = {
  "plant/state": "PlantState", "valve/command": "ValveCommand", "trial/command": "TrialCommand",
  "trial/status": "TrialStatus", "operator/command": "OperatorCommand", "controller/telemetry": "ControllerTelemetry",
  "controller/metrics": "IterationSummary",
  "memory/status": "StoreStatus", "health": "Health",
};
const idlOf = (name) => fs.readdirSync(idl).filter((f) => f.endsWith(".idl")).map((f) => fs.readFileSync(`${idl}/${f}`, "utf8"))
  .find((t) => t.includes(`struct ${name} {`));
// Every monitoring topic has its channel, with its type's schema: omgidl, the text of its idl/ file;
// the flat telemetry (its rows are the batched one's) only with --record-all.
if (check.channels.some((x) => x.topic === `pam/${rig}/controller/telemetry_sample`)) no("the flat telemetry was recorded without --record-all");
if (check.channels.length !== Object.keys(types).length) no(`${check.channels.length} channels, expected ${Object.keys(types).length}`);
for (const [what, name] of Object.entries(types)) {
  const topic = `pam/${rig}/${what}`, c = check.channels.find((x) => x.topic === topic), d = dec.channels[topic];
  if (!c || !d) { no(`no channel ${topic}`); continue; }
  const s = check.schemas.find((x) => x.id === c.schemaId);
  if (!s || s.name !== `pam::msg::${name}` || s.encoding !== "omgidl" || c.messageEncoding !== "cdr") no(`${topic}: schema ${JSON.stringify(s)}`);
  if (d.text !== idlOf(name)) no(`${topic}: the schema is not the text of its idl/ file`);
  if (c.messageCount !== c.messagesRead || c.messagesRead !== d.messages) no(`${topic}: summary ${c.messageCount}, read ${c.messagesRead}, decoded ${d.messages}`);
}
if (check.messages !== check.messagesRead) no(`Statistics: ${check.messages} messages, ${check.messagesRead} read`);
// Counts per iteration: every sample of every iteration, every batch, every summary.
const summary = fs.readFileSync(`${run}/summary.csv`, "utf8").trim().split("\n").slice(1).map((l) => l.split(","));
if (summary.length !== N) no(`the run's summary has ${summary.length} rows`);
const per = dec.metrics.length ? dec.metrics[0].samples : 0;
const want = { "plant/state": per, "valve/command": per, "controller/telemetry": Math.ceil(per / 100), "controller/metrics": 1 };
// (plant/state and valve/command: distinct samples; a lockstep resend is a second, equal message on
// the wire, which the recording keeps, and is counted apart; a repeat that differs is a mismatch)
let repeats = 0;
for (const [what, w] of Object.entries(want)) {
  const c = dec.channels[`pam/${rig}/${what}`];
  for (let k = 1; k <= N; k++) {
    const got = (c.samples ? c.samples.distinct[k] : c.iterations[k]) || 0;
    if (got !== w) no(`${what}: ${got} ${c.samples ? "distinct samples" : "messages"} of iteration ${k}, the run had ${w}`);
  }
  if (c.samples) {
    repeats += c.samples.repeats;
    for (const x of c.samples.conflicts.slice(0, 5)) no(`${what}: a repeat differs from its first copy: ${x}`);
  }
}
for (const r of summary) {
  const m = dec.metrics.find((x) => x.iteration === +r[0]);
  if (!m || Math.abs(m.J - +r[1]) > 1e-8 * Math.abs(+r[1])) no(`iteration ${r[0]}: J ${m && m.J}, summary ${r[1]}`);
}
// Plant states against the run's own trace (the monitor's, every trace period).
let traced = 0;
for (let k = 1; k <= N; k++)
  for (const l of fs.readFileSync(`${run}/iteration_${k}.csv`, "utf8").trim().split("\n").slice(1)) {
    const c = l.split(","), s = Math.round(+c[0] / 1e-4), x = (dec.states[k] || {})[s];
    if (x === undefined || Math.abs(x - +c[1]) > 1e-8 * Math.max(1, Math.abs(+c[1]))) no(`trace ${k}/${s}: x1 ${c[1]}, recorded ${x}`); else traced++;
  }
if (bad) { console.log(`${bad} mismatches`); process.exit(1); }
const total = Object.values(dec.channels).reduce((a, c) => a + c.messages, 0);
console.log(`${check.channels.length} channels, ${check.schemas.length} schemas (omgidl = idl/), ${total} messages decoded; ${N} x ${per} plant states, commands and flat telemetry (${repeats} lockstep resends, equal to their first copies), ${N} x ${want["controller/telemetry"]} batches, ${N} summaries as the run; ${traced} trace rows equal`);
JS
pass "the recording, read by @mcap/core and decoded by Foxglove's omgidl reader: $(cat "$WORK/verdict.out")"

# Replay into a monitor of its own, as fast as it takes it: the same summary and traces, byte for byte.
# (no --http-port: the default is any free port, and pamctl prints the address the monitor bound)
"$PAMCTL" replay "$REC" --domain $REPLAY_DOMAIN --rate 0 --run-dir "$WORK/replay" > "$WORK/replay.out" 2>&1 ||
  { cat "$WORK/replay.out"; tail -5 "$WORK/replay/monitor.log"; fail "pamctl replay failed"; }
grep -qE "into a monitor in $WORK/replay \(live page on http://127\.0\.0\.1:[0-9]+/\)" "$WORK/replay.out" ||
  { cat "$WORK/replay.out"; fail "pamctl replay did not print the live page it bound"; }
same_files "$RUN/summary.csv" "$WORK/replay/summary.csv"
for k in $(seq 1 $N); do same_files "$RUN/iteration_$k.csv" "$WORK/replay/iteration_$k.csv"; done
pass "replayed into a monitor on domain $REPLAY_DOMAIN: summary.csv and $N traces equal to the run's, byte for byte ($(grep -o "replayed [0-9]* messages in [0-9.]* s" "$WORK/replay.out"))"

# A replay where another one publishes (rate 1: it takes the run's time) is refused, and so are bad calls.
"$PAMCTL" replay "$REC" --domain $REPLAY_DOMAIN --no-monitor --rate 1 > "$WORK/first.out" 2>&1 &
first=$!
sleep 4
"$PAMCTL" replay "$REC" --domain $REPLAY_DOMAIN --no-monitor > "$WORK/second.out" 2>&1; rc=$?
# TERM: a background job of a script ignores SIGINT (bash), so INT would leave it to run out its 13 s.
kill -TERM $first 2> /dev/null; wait $first 2> /dev/null
[ $rc = 2 ] && grep -q "refusing to replay: domain $REPLAY_DOMAIN already has [0-9]* writer(s) of pam/$RIG/" "$WORK/second.out" ||
  { cat "$WORK/second.out"; fail "a replay onto a domain with a rig's writers: exit $rc"; }
"$PAMCTL" replay "$REC" > "$WORK/nodomain.out" 2>&1; rc1=$?
"$PAMCTL" replay "$RUN/summary.csv" --domain $REPLAY_DOMAIN --no-monitor > "$WORK/notmcap.out" 2>&1; rc2=$?
"$PAMCTL" record --bogus > "$WORK/bogus.out" 2>&1; rc3=$?
[ $rc1 = 2 ] && grep -q "needs --domain N" "$WORK/nodomain.out" && [ $rc2 != 0 ] && grep -q "not an MCAP file" "$WORK/notmcap.out" &&
  [ $rc3 = 2 ] && grep -q "unknown option '--bogus'" "$WORK/bogus.out" ||
  { cat "$WORK/nodomain.out" "$WORK/notmcap.out" "$WORK/bogus.out"; fail "bad replay/record calls: exits $rc1 $rc2 $rc3"; }
pass "a second replay onto a domain with the first one's writers is refused (exit 2, the reason); no --domain, a file that is not MCAP, an unknown option: clear errors"
