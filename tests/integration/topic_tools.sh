#!/usr/bin/env bash
# The topic tools against a real run with DDS Security on (the dashboard identity), told nothing
# but the run started last: `pamctl topics` lists the rig's topics with their writers, readers and
# rates; `pamctl echo plant/state` prints JSON lines whose values are pam-sim's for that iteration
# and sample; `pamctl echo controller/metrics` the summary's J; `pamctl hz` a rate; and a topic the
# dashboard may not read is refused with the reason.
TEST_DOMAIN=95
TEST_DURATION=2
source "$(dirname "$0")/lib.sh"
unset PAM_DDS_DOMAIN  # the tools take the run's domain from the run folder
N=4
"$PAMCTL" up --run-dir "$RUN" --domain $TEST_DOMAIN "${COMMON[@]}" --set trial.iterations=$N > "$WORK/up.out" 2>&1 ||
  { cat "$WORK/up.out"; fail "pamctl up failed"; }
wait_file "$RUN/controller_summary.csv" 60 || fail "nothing committed within 60 s"

"$PAMCTL" topics > "$WORK/topics.out" 2> "$WORK/topics.err" || { cat "$WORK/topics.err"; fail "pamctl topics failed"; }
cat "$WORK/topics.out"
row() { awk -v t="pam/$RIG/$1" '$1 == t' "$WORK/topics.out"; }
[ "$(grep -c "^pam/$RIG/" "$WORK/topics.out")" = 14 ] || fail "pamctl topics did not list the rig's 14 topics"
read -r _ type writers readers rate <<< "$(row plant/state)"
[ "$type" = pam::msg::PlantState ] && [ "$writers" = 1 ] && [ "$readers" -ge 1 ] ||
  fail "plant/state: type $type, $writers writers, $readers readers (expected PlantState, 1, >= 1)"
awk -v r="$rate" 'BEGIN { exit !(r > 100) }' || fail "plant/state at $rate Hz during lockstep"
row memory/upload | grep "(no read)" > /dev/null || fail "the dashboard identity read memory/upload"
pass "pamctl topics: 14 topics; plant/state: $writers writer, $readers reader(s), $rate Hz"

"$PAMCTL" echo plant/state --count 20 > "$WORK/echo.jsonl" 2> "$WORK/echo.err" || { cat "$WORK/echo.err"; fail "pamctl echo failed"; }
[ "$(wc -l < "$WORK/echo.jsonl")" = 20 ] || fail "pamctl echo --count 20 printed $(wc -l < "$WORK/echo.jsonl") lines"
"$PAMCTL" echo controller/metrics --count 1 > "$WORK/metrics.jsonl" 2> "$WORK/echo.err" || fail "pamctl echo controller/metrics failed"
"$PAMCTL" hz plant/state --seconds 3 > "$WORK/hz.out" 2>&1 || { cat "$WORK/hz.out"; fail "pamctl hz failed"; }
last=$(tail -n 1 "$WORK/hz.out")
grep -qE "^pam/$RIG/plant/state: [0-9.]+ Hz \([0-9]+ samples\)$" <<< "$last" || fail "pamctl hz printed '$last'"
"$PAMCTL" echo memory/request --count 1 > /dev/null 2> "$WORK/refused.err"; rc=$?
[ $rc = 2 ] && grep -q "cannot read pam/$RIG/memory/request with the identity 'dashboard'" "$WORK/refused.err" ||
  { cat "$WORK/refused.err"; fail "pamctl echo memory/request: exit $rc, expected 2 and the reason"; }
wait_controller_exit 180
[ "$(cat "$RUN/controller.exit")" = 0 ] || fail "the controller ended with $(cat "$RUN/controller.exit")"

# The echoed values against pam-sim's trace of every sample, and J against the summary.
run_sim --iterations $N --trace-period 0
node -e '
  const fs = require("fs");
  const [echo, sim, metrics, summary] = process.argv.slice(1);
  let bad = 0;
  for (const line of fs.readFileSync(echo, "utf8").trim().split("\n")) {
    const s = JSON.parse(line);
    const rows = fs.readFileSync(`${sim}/iteration_${s.iteration}.csv`, "utf8").trim().split("\n");
    const c = rows[s.sample + 1].split(",");
    if (Math.abs(s.x1 - +c[1]) > 1e-8 * Math.max(1, Math.abs(+c[1])) || Math.abs(s.t - s.sample * 1e-4) > 1e-9) {
      console.log(`iteration ${s.iteration} sample ${s.sample}: x1 ${s.x1} t ${s.t}, pam-sim ${c[1]}`); bad++;
    }
  }
  const m = JSON.parse(fs.readFileSync(metrics, "utf8").trim().split("\n")[0]);
  const row = fs.readFileSync(summary, "utf8").trim().split("\n").find((l) => l.split(",")[0] === String(m.iteration));
  if (!row || Math.abs(+row.split(",")[1] - m.J) > 1e-9 * Math.abs(m.J)) { console.log(`J ${m.J} vs ${row}`); bad++; }
  process.exit(bad ? 1 : 0);' "$WORK/echo.jsonl" "$WORK/sim" "$WORK/metrics.jsonl" "$WORK/sim/summary.csv" ||
  fail "pamctl echo's values differ from pam-sim's"
pass "pamctl echo: 20 plant states equal to pam-sim's trace, iteration $(node -p 'JSON.parse(require("fs").readFileSync(process.argv[1],"utf8").split("\n")[0]).iteration' "$WORK/metrics.jsonl")'s J equal to the summary; hz: $last; memory/request refused to the dashboard"
