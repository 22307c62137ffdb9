#!/usr/bin/env bash
# A dashboard without our headers decodes plant/state and the flat telemetry: pam_dynamic_subscriber
# (Fast DDS only, no pam type linked in) gets the type from the TypeObject in the real services'
# discovery data, reads the samples of a run as DynamicData by member name, and they equal pam-sim's
# trace of every sample; the typed example (pam_typed_subscriber, our headers) prints the same
# values. Pointed at controller/telemetry (whose type is not announced) it says why and does not crash.
TEST_DOMAIN=98
source "$(dirname "$0")/lib.sh"
DYN=$BUILD/tests/examples/pam_dynamic_subscriber
TYPED=$BUILD/tests/examples/pam_typed_subscriber
PROFILES=$ROOT/deploy/profiles/pam_loopback.xml
export PAM_DDS_PROFILES=$PROFILES
ITERATIONS=3
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done; cleanup' EXIT

# The generic subscriber carries no pam type: none of the generated code is linked into it.
[ -x "$DYN" ] && [ -x "$TYPED" ] || fail "build the examples first ($DYN, $TYPED)"
[ "$(nm -C "$DYN" | grep -c 'pam::')" -eq 0 ] || fail "$DYN contains pam symbols: $(nm -C "$DYN" | grep 'pam::' | head -3)"

# Both subscribers first, so they see the run from its first sample; each stops 3 s after the
# last sample it got. They may lose samples (the plant's writer keeps the last 16 and never waits
# for a dashboard); every sample they do get must be right.
"$DYN" --topic "pam/$RIG/plant/state" --domain "$TEST_DOMAIN" --profiles "$PROFILES" --reader-profile per_sample \
  --samples 1000000 --idle 3 --timeout 120 > "$WORK/dynamic.csv" 2> "$WORK/dynamic.err" &
pids+=($!)
"$DYN" --topic "pam/$RIG/controller/telemetry_sample" --domain "$TEST_DOMAIN" --profiles "$PROFILES" --reader-profile telemetry \
  --samples 1000000 --idle 3 --timeout 120 > "$WORK/flat.csv" 2> "$WORK/flat.err" &
pids+=($!)
"$DYN" --topic "pam/$RIG/controller/telemetry" --domain "$TEST_DOMAIN" --profiles "$PROFILES" \
  --samples 1 --timeout 10 > /dev/null 2> "$WORK/batch.err" &
pids+=($!)
"$TYPED" --rig "$RIG" --samples 1000000 --idle 3 --timeout 120 > "$WORK/typed.csv" 2> "$WORK/typed.err" &
pids+=($!)
"$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$ITERATIONS > "$WORK/run.out" 2>&1 ||
  { cat "$WORK/run.out"; fail "pamctl run failed"; }
wait "${pids[0]}" || { cat "$WORK/dynamic.err"; fail "the dynamic subscriber got no sample"; }
wait "${pids[1]}" || { cat "$WORK/flat.err"; fail "the dynamic subscriber got no flat telemetry"; }
wait "${pids[2]}"; rc=$?
[ $rc = 1 ] && grep -q "does not announce the type of controller/telemetry" "$WORK/batch.err" ||
  { cat "$WORK/batch.err"; fail "the dynamic subscriber on controller/telemetry: exit $rc (expected 1 and the reason, no crash)"; }
wait "${pids[3]}" || { cat "$WORK/typed.err"; fail "the typed subscriber got no sample"; }
grep -q "type pam::msg::PlantState of pam/$RIG/plant/state from the TypeObject in the discovery data" "$WORK/dynamic.err" ||
  { cat "$WORK/dynamic.err"; fail "the type did not come from the plant's discovery data"; }
[ "$(head -n 1 "$WORK/dynamic.csv")" = "iteration,sample,t,x1,x2,flags" ] ||
  fail "member names from the type information: '$(head -n 1 "$WORK/dynamic.csv")', expected iteration,sample,t,x1,x2,flags"
got=$(($(wc -l < "$WORK/dynamic.csv") - 1))
pass "plant/state's type from the discovery data: members iteration,sample,t,x1,x2,flags; $got samples decoded"

# Every decoded sample against pam-sim's trace of every sample (same seed, same settings).
run_sim --iterations $ITERATIONS --trace-period 0
period=$("$SIM" "${COMMON[@]}" --print-config | awk '$1 == "period:" { print $2; exit }')
awk -F, -v sim="$WORK/sim" -v n=$ITERATIONS -v ts="$period" -v per_iter="$(( $(wc -l < "$WORK/sim/iteration_1.csv") - 1 ))" '
  function rel(a, b) { return (a - b) / (b < 0 ? -b : (b > 0 ? b : 1)) }
  function absd(v) { return v < 0 ? -v : v }
  BEGIN {
    for (k = 1; k <= n; k++) {
      f = sim "/iteration_" k ".csv"; row = -1
      while ((getline line < f) > 0) { if (row >= 0) { split(line, c, ","); x1[k, row] = c[2]; x2[k, row] = c[3] } row++ }
      close(f)
    }
  }
  NR == 1 { next }
  {
    k = $1; s = $2
    if (k < 1 || k > n || s < 0 || s >= per_iter) { printf "row %d: iteration %s sample %s out of range\n", NR, k, s; bad++; next }
    if ($6 != 0) { printf "row %d: flags %s\n", NR, $6; bad++ }
    if (absd($3 - s * ts) > 1e-9) { printf "row %d: t = %s, expected %.10g\n", NR, $3, s * ts; bad++ }
    if (absd(rel($4, x1[k, s])) > 1e-8 || absd(rel($5, x2[k, s])) > 1e-8) {
      printf "row %d (iteration %d, sample %d): x1 %s x2 %s, pam-sim %s %s\n", NR, k, s, $4, $5, x1[k, s], x2[k, s]; bad++ }
    checked++; seen[k] = 1
  }
  END {
    for (k = 1; k <= n; k++) if (!(k in seen)) { printf "no sample of iteration %d\n", k; bad++ }
    if (bad) { printf "%d mismatches\n", bad; exit 1 }
    printf "%d samples of iterations 1-%d equal to pam-sim\n", checked, n
  }' "$WORK/dynamic.csv" > "$WORK/compare.out" || { head -20 "$WORK/compare.out"; fail "decoded samples differ from pam-sim"; }
pass "decoded by name, equal to pam-sim's trace: $(cat "$WORK/compare.out")"

# The typed example prints the same text for every sample both received.
awk -F, 'NR == FNR { v[$1 "," $2] = $0; next } FNR > 1 && ($1 "," $2) in v { both++; if (v[$1 "," $2] != $0) { print "differs: " $0 " vs " v[$1 "," $2]; bad++ } }
         END { if (bad || both == 0) exit 1; print both }' "$WORK/typed.csv" "$WORK/dynamic.csv" > "$WORK/both.out" ||
  { head -5 "$WORK/both.out"; fail "the typed and the dynamic subscriber disagree (or share no sample)"; }
pass "the typed subscriber agrees on all $(tail -n 1 "$WORK/both.out") samples both received"

# The flat telemetry, decoded by name: every row's x1, e1, s_phi and u against pam-sim's trace.
node - "$WORK/flat.csv" "$WORK/sim" $ITERATIONS "$period" <<'JS' > "$WORK/flat.out" || { head -20 "$WORK/flat.out"; fail "the flat telemetry differs from pam-sim"; }
const fs = require("fs");
const [file, sim, n, ts] = process.argv.slice(2);
const lines = fs.readFileSync(file, "utf8").trim().split("\n");
const head = lines[0].split(",");
const want = "iteration,sample,t,x1,x2,x1d,x2d,e1,e2,s,s_phi,u1,u2,u,u_l,u_r,rho,varrho,fault,clipped";
if (lines[0] !== want) { console.log(`members ${lines[0]}, expected ${want}`); process.exit(1); }
const simc = fs.readFileSync(`${sim}/iteration_1.csv`, "utf8").split("\n")[0].split(",");
const trace = {};
let bad = 0, checked = 0;
for (const line of lines.slice(1)) {
  const v = Object.fromEntries(line.split(",").map((x, i) => [head[i], +x]));
  const k = v.iteration;
  if (!(k >= 1 && k <= +n)) { console.log(`iteration ${k}`); bad++; continue; }
  trace[k] ??= fs.readFileSync(`${sim}/iteration_${k}.csv`, "utf8").trim().split("\n").slice(1).map((l) => l.split(",").map(Number));
  const row = trace[k][v.sample];
  for (const f of ["x1", "e1", "s_phi", "u"]) {
    const w = row[simc.indexOf(f)];
    if (Math.abs(v[f] - w) > 1e-8 * Math.max(1, Math.abs(w))) { if (bad++ < 10) console.log(`${k}/${v.sample}: ${f} ${v[f]}, pam-sim ${w}`); }
  }
  if (Math.abs(v.t - v.sample * +ts) > 1e-9) bad++;
  checked++;
}
if (bad || checked === 0) { console.log(`${bad} mismatches in ${checked} rows`); process.exit(1); }
console.log(`${checked} flat telemetry samples equal to pam-sim`);
JS
pass "controller/telemetry_sample decoded by name: $(cat "$WORK/flat.out"); controller/telemetry refused with the reason"
