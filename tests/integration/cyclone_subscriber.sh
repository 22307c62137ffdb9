#!/usr/bin/env bash
# Another vendor's DDS reads a run: pam_cyclone_subscriber (Eclipse Cyclone DDS, C, its types
# compiled from idl/ by Cyclone's idlc; tests/interop) subscribes to plant/state, valve/command,
# controller/telemetry, controller/telemetry_sample and controller/metrics during a real 3-iteration
# run, and every value it received equals the run's trace and summary and pam-sim's trace of every
# sample. Debian's Cyclone has no DDS Security plugins: the run has security.enabled=false, as a
# plain-DDS dashboard needs (README, "Subscribing a dashboard").
TEST_DOMAIN=76
source "$(dirname "$0")/lib.sh"
CYC=$BUILD/tests/interop/pam_cyclone_subscriber
[ -x "$CYC" ] || fail "$CYC is not built: Cyclone DDS is missing (deploy/setup.sh installs cyclonedds-dev and cyclonedds-tools)"
N=4  # the subscriber matches by iteration 2 at the latest; the iterations after are checked whole
"$CYC" --rig "$RIG" --domain $TEST_DOMAIN --out "$WORK/cyclone" --iterations $N --timeout 240 2> "$WORK/cyclone.err" &
cyc=$!
trap 'kill $cyc 2> /dev/null; cleanup' EXIT
"$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$N --set security.enabled=false > "$WORK/run.out" 2>&1 ||
  { cat "$WORK/run.out"; fail "pamctl run failed"; }
wait $cyc || { cat "$WORK/cyclone.err"; fail "the Cyclone subscriber did not get the $N iteration summaries"; }
run_sim --iterations $N --trace-period 0
node - "$WORK/cyclone" "$WORK/sim" "$RUN" $N "$ROOT/tests/tools/sample_count.js" <<'JS' > "$WORK/compare.out" || { head -30 "$WORK/compare.out"; fail "what Cyclone received differs from the run"; }
const fs = require("fs");
const [dir, sim, run, n, sampleCount] = process.argv.slice(2);
const { SampleCount } = require(sampleCount);
const N = +n, Ts = 1e-4;
const csv = (f) => fs.readFileSync(f, "utf8").trim().split("\n").slice(1).map((l) => l.split(","));
const cols = (f) => fs.readFileSync(f, "utf8").split("\n")[0].split(",");
let bad = 0;
const firsts = {};
const report = (m) => { if (bad++ < 20) console.log(m); };
const near = (a, b, rel = 1e-8) => Math.abs(a - b) <= rel * Math.max(1, Math.abs(b));
// pam-sim's trace of every sample: sim[k][n] = {t, x1, ...}
const simc = cols(`${sim}/iteration_1.csv`);
const trace = [];
for (let k = 1; k <= N; k++)
  trace[k] = csv(`${sim}/iteration_${k}.csv`).map((r) => Object.fromEntries(simc.map((c, i) => [c, +r[i]])));
const per = trace[1].length;
function check(file, fields, what) {
  const c = cols(`${dir}/${file}`), rows = csv(`${dir}/${file}`);
  // Distinct samples per iteration, a lockstep resend apart (tests/tools/sample_count.js); like every row,
  // a resend must carry pam-sim's values for its sample, and its first copy's.
  const count = new SampleCount();
  for (const r of rows) {
    const v = Object.fromEntries(c.map((name, i) => [name, +r[i]]));
    const k = v.iteration, s = v.sample;
    if (!(k >= 1 && k <= N && s >= 0 && s < per)) { report(`${what}: iteration ${k} sample ${s} out of range`); continue; }
    count.add(k, s, r.join(","));
    if ("t" in v && !near(v.t, s * Ts, 1e-9)) report(`${what} ${k}/${s}: t ${v.t}`);
    for (const f of fields) if (!near(v[f], trace[k][s][f])) report(`${what} ${k}/${s}: ${f} ${v[f]}, pam-sim ${trace[k][s][f]}`);
  }
  // Matched during iteration `first` (discovery of another vendor's participant can take a second or
  // two on a loaded machine, longer than an iteration here: seen in a fresh clone, matched at iteration
  // 2 sample 500), at the latest in iteration 2: from the iteration after it on, every sample (reliable
  // readers).
  const seen = count.distinct;
  for (const x of count.conflicts.slice(0, 5)) report(`${what}: a resend differs from its first copy: ${x}`);
  const first = Math.min(...Object.keys(seen).map(Number));
  if (!(first <= 2)) report(`${what}: first sample in iteration ${first}, expected by iteration 2`);
  for (let k = first + 1; k <= N; k++) if (seen[k] !== per) report(`${what}: ${seen[k] || 0} of ${per} samples of iteration ${k}`);
  firsts[what] = first;
  return `${what} ${rows.length} (whole from iteration ${first + 1}${count.repeats ? `, ${count.repeats} lockstep resends` : ""})`;
}
const out = [
  check("plant_state.csv", ["x1", "x2"], "plant/state"),
  check("valve_command.csv", ["u", "u_l", "u_r"], "valve/command"),
  check("telemetry.csv", ["x1", "e1", "s_phi", "u"], "controller/telemetry"),
  check("telemetry_sample.csv", ["x1", "e1", "s_phi", "u"], "controller/telemetry_sample"),
];
// The run's own trace (the monitor's, every trace period) against what Cyclone got on plant/state.
const ps = {};
for (const r of csv(`${dir}/plant_state.csv`)) ps[`${r[0]},${r[1]}`] = +r[3];
let traced = 0;
for (let k = firsts["plant/state"] + 1; k <= N; k++)
  for (const r of csv(`${run}/iteration_${k}.csv`)) {
    const s = Math.round(+r[0] / Ts), x = ps[`${k},${s}`];
    if (x === undefined || !near(x, +r[1])) report(`run trace ${k}/${s}: x1 ${r[1]}, Cyclone ${x}`); else traced++;
  }
// The iteration summaries against the run's summary.csv.
const sum = Object.fromEntries(csv(`${run}/summary.csv`).map((r) => [r[0], r]));
const m = csv(`${dir}/metrics.csv`);
if (m.length !== N) report(`${m.length} iteration summaries, expected ${N}`);
for (const r of m) {
  const s = sum[r[0]];
  if (!s || !near(+r[1], +s[1]) || r[2] !== s[2] || +r[3] !== per) report(`metrics ${r.join(",")} vs summary ${s}`);
}
if (bad) { console.log(`${bad} mismatches`); process.exit(1); }
console.log(`${out.join(", ")} samples, ${traced} rows of the run's trace and ${m.length} summaries equal`);
JS
pass "Cyclone DDS read the run: $(cat "$WORK/compare.out")"
