#!/usr/bin/env bash
# A dashboard without our headers decodes plant/state: pam_dynamic_subscriber (Fast DDS only, no
# pam type linked in) gets the type from the real pam-plant's TypeLookup service, reads the samples
# of a run as DynamicData by member name, and they equal pam-sim's trace of every sample; the
# typed example (pam_typed_subscriber, our headers) prints the same values.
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
"$TYPED" --rig "$RIG" --samples 1000000 --idle 3 --timeout 120 > "$WORK/typed.csv" 2> "$WORK/typed.err" &
pids+=($!)
"$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=$ITERATIONS > "$WORK/run.out" 2>&1 ||
  { cat "$WORK/run.out"; fail "pamctl run failed"; }
wait "${pids[0]}" || { cat "$WORK/dynamic.err"; fail "the dynamic subscriber got no sample"; }
wait "${pids[1]}" || { cat "$WORK/typed.err"; fail "the typed subscriber got no sample"; }
grep -q "type pam::msg::PlantState of pam/$RIG/plant/state from the TypeLookup service" "$WORK/dynamic.err" ||
  { cat "$WORK/dynamic.err"; fail "the type did not come from the plant's TypeLookup service"; }
[ "$(head -n 1 "$WORK/dynamic.csv")" = "iteration,sample,t,x1,x2,flags" ] ||
  fail "member names from the type information: '$(head -n 1 "$WORK/dynamic.csv")', expected iteration,sample,t,x1,x2,flags"
got=$(($(wc -l < "$WORK/dynamic.csv") - 1))
pass "plant/state's type from the TypeLookup service: members iteration,sample,t,x1,x2,flags; $got samples decoded"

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
