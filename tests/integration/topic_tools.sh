#!/usr/bin/env bash
# The topic tools against a real run with DDS Security on (the dashboard identity), told nothing
# but the run started last: `pamctl topics` lists the rig's topics with their writers, readers and
# rates; `pamctl echo plant/state` prints JSON lines whose values are pam-sim's for that iteration
# and sample; `pamctl echo controller/metrics` the summary's J; `pamctl hz` a rate; and a topic the
# dashboard may not read is refused with the reason. hz counts every sample the plant published (from
# the writer's sequence numbers): within 5 % of the plant's own count over the same span (from its
# trial/status samples_done), each rate it prints within 5 % of its own counts; echo of a topic nobody writes says what it waits for, and --timeout ends it.
TEST_DOMAIN=95
TEST_DURATION=2
source "$(dirname "$0")/lib.sh"
unset PAM_DDS_DOMAIN  # the tools take the run's domain from the run folder
N=8  # iterations left running while hz counts (each 2-3 s here since the message cipher went: 2026-12-24)
"$PAMCTL" up --run-dir "$RUN" --domain $TEST_DOMAIN "${COMMON[@]}" --set trial.iterations=$N > "$WORK/up.out" 2>&1 ||
  { cat "$WORK/up.out"; fail "pamctl up failed"; }
wait_file "$RUN/controller_summary.csv" 60 || fail "nothing committed within 60 s"

"$PAMCTL" topics > "$WORK/topics.out" 2> "$WORK/topics.err" || { cat "$WORK/topics.err"; fail "pamctl topics failed"; }
cat "$WORK/topics.out"
row() { awk -v t="pam/$RIG/$1" '$1 == t' "$WORK/topics.out"; }
[ "$(grep -c "^pam/$RIG/" "$WORK/topics.out")" = 16 ] || fail "pamctl topics did not list the rig's 16 topics"
read -r _ type writers readers rate <<< "$(row plant/state)"
# No service reads plant/state (the dashboards' copy: the controller reads plant/loop_state), and the
# plant writes it while a reader (this tool's) is there.
[ "$type" = pam::msg::PlantState ] && [ "$writers" = 1 ] && [ "$readers" = 0 ] ||
  fail "plant/state: type $type, $writers writers, $readers readers (expected PlantState, 1, 0)"
awk -v r="$rate" 'BEGIN { exit !(r > 100) }' || fail "plant/state at $rate Hz during lockstep"
read -r _ _ lw lr _ <<< "$(row plant/loop_state)"
[ "$lw" = 1 ] && [ "$lr" = 1 ] || fail "plant/loop_state: $lw writers, $lr readers (expected the plant and the controller)"
row memory/upload | grep "(no read)" > /dev/null || fail "the dashboard identity read memory/upload"
row plant/loop_state | grep "(no read)" > /dev/null || fail "the dashboard identity read plant/loop_state (the controller's states)"
read -r _ _ sw sr _ <<< "$(row trial/loop_status)"
[ "$sw" = 1 ] && [ "$sr" = 1 ] || fail "trial/loop_status: $sw writers, $sr readers (expected the plant and the controller)"
row trial/loop_status | grep "(no read)" > /dev/null || fail "the dashboard identity read trial/loop_status (the controller's statuses)"
pass "pamctl topics: 16 topics; plant/state: $writers writer, $readers service reader, $rate Hz; plant/loop_state: $lw writer, $lr reader"

"$PAMCTL" echo plant/state --count 20 > "$WORK/echo.jsonl" 2> "$WORK/echo.err" || { cat "$WORK/echo.err"; fail "pamctl echo failed"; }
[ "$(wc -l < "$WORK/echo.jsonl")" = 20 ] || fail "pamctl echo --count 20 printed $(wc -l < "$WORK/echo.jsonl") lines"
"$PAMCTL" echo controller/metrics --count 1 > "$WORK/metrics.jsonl" 2> "$WORK/echo.err" || fail "pamctl echo controller/metrics failed"
# hz for 8 s (an iteration takes about 4 s here), each line stamped with the wall clock as it comes;
# beside it the plant's own trial/status (samples_done, about 6 a second), stamped the same way.
stamp() { while IFS= read -r l; do echo "$(date +%s.%N) $l"; done; }
# A reader that joins is given the status history at once (stamped alike): the statuses of its first
# second are not used, and hz starts a second after the first one came.
"$PAMCTL" echo trial/status --seconds 11 2> "$WORK/status.err" | stamp > "$WORK/status.out" &
status_pid=$!
for _ in $(seq 50); do [ -s "$WORK/status.out" ] && break; nap 0.1; done
sleep 1
"$PAMCTL" hz plant/state --seconds 8 2>&1 | stamp > "$WORK/hz.out" ||
  { cat "$WORK/hz.out"; fail "pamctl hz failed"; }
wait $status_pid || { cat "$WORK/status.err"; fail "pamctl echo trial/status failed"; }
last=$(tail -n 1 "$WORK/hz.out" | cut -d' ' -f2-)
grep -qE "^pam/$RIG/plant/state: [0-9.]+ Hz \([0-9]+ samples\)$" <<< "$last" || fail "pamctl hz printed '$last'"
# The samples hz counted against the plant's own count over the same span: the plant's count is
# (iteration - first iteration) * samples_total + samples_done, continuous across iterations (the
# gap between two holds it still), interpolated between the two status messages around a time; hz's
# is the "(N samples)" of its lines. The span runs from the first to the last hz line that lies between
# two RUNNING statuses of one iteration (the interpolation holds there), at least 3 s. The statuses
# come once a second and the plant's rate drifts within an iteration (another test shares the cores:
# 1,900 -> 3,700 Hz was seen), so two 2 s windows were compared with an error of up to 5.6 % (a
# fresh clone's CI, 2026-12-24); over the whole span an interpolation's error is a small part.
hz_check=$(python3 - "$WORK/hz.out" "$WORK/status.out" <<'PY'
import json, re, sys
hz = []
for line in open(sys.argv[1]):
    m = re.match(r"([0-9.]+) \S+: ([0-9.]+) Hz \(([0-9]+) samples\)", line)
    if m: hz.append((float(m.group(1)), int(m.group(3)), float(m.group(2))))
st = []
for line in open(sys.argv[2]):
    t, _, j = line.partition(" ")
    try: m = json.loads(j)
    except ValueError: continue
    st.append((float(t), m["iteration"], m["state"], m["samples_done"], m["samples_total"]))
st = [x for x in st if x[0] >= st[0][0] + 1.0] if st else st
first = min((x[1] for x in st), default=0)
def count_at(t):
    # the plant's count at wall time t, if t lies between two RUNNING statuses of one iteration
    for (t0, i0, s0, d0, n0), (t1, i1, s1, d1, _) in zip(st, st[1:]):
        if t0 <= t <= t1 and i0 == i1 and s0 == s1 == 1 and t1 > t0:
            return (i0 - first) * n0 + d0 + (d1 - d0) * (t - t0) / (t1 - t0)
    return None
# Each rate printed from the second line on against hz's own counts over the 2 s before it.
worst = 0.0
for (t0, n0, _), (t1, n1, r1) in zip(hz, hz[2:]):
    if n1 > n0 and t1 > t0: worst = max(worst, abs(r1 - (n1 - n0) / (t1 - t0)) / ((n1 - n0) / (t1 - t0)))
inside = [(t, n, count_at(t)) for t, n, _ in hz if count_at(t) is not None]
if len(inside) < 2 or inside[-1][0] - inside[0][0] < 3.0:
    print("none %d %d" % (len(hz), len(st))); sys.exit(0)
(ta, na, ca), (tb, nb, cb) = inside[0], inside[-1]
print("%.1f %.4f %d %d %.4f" % (tb - ta, abs((nb - na) - (cb - ca)) / (cb - ca), nb - na, round(cb - ca), worst))
PY
)
read -r hz_span hz_diff hz_counted hz_own hz_worst <<< "$hz_check"
[ "$hz_span" != none ] && [ -n "$hz_diff" ] || { cat "$WORK/hz.out" "$WORK/status.out"; fail "no 3 s span of hz lines inside running iterations ($hz_check)"; }
awk -v w="$hz_diff" 'BEGIN { exit !(w <= 0.05) }' ||
  { cat "$WORK/hz.out" "$WORK/status.out"; fail "pamctl hz counted $hz_counted samples in $hz_span s, the plant $hz_own: more than 5 % apart"; }
awk -v w="$hz_worst" 'BEGIN { exit !(w <= 0.05) }' ||
  { cat "$WORK/hz.out"; fail "a rate pamctl hz printed is more than 5 % from its own count over the 2 s before ($hz_worst)"; }
# A domain without a pam-ilc participant: topics says so, and that is not an error.
"$PAMCTL" topics --domain 229 --seconds 1 > "$WORK/empty.out" 2> "$WORK/empty.err" ||
  { cat "$WORK/empty.err"; fail "pamctl topics on an empty domain failed"; }
grep -qx "pamctl topics: nothing on domain 229" "$WORK/empty.out" || { cat "$WORK/empty.out"; fail "pamctl topics on an empty domain printed that"; }
# Another rig's name: topics says which rigs are there.
"$PAMCTL" topics --rig no_such_rig --seconds 1 > "$WORK/other.out" 2> "$WORK/other.err" ||
  { cat "$WORK/other.err"; fail "pamctl topics --rig no_such_rig failed"; }
grep -qx "pamctl topics: nothing of rig no_such_rig on domain $TEST_DOMAIN; rigs there: $RIG (--rig)" "$WORK/other.out" ||
  { cat "$WORK/other.out"; fail "pamctl topics --rig no_such_rig did not name the rig that is there"; }
# echo into a pipe that closes (head): it ends at once, without waiting for --count or --seconds
# (SIGPIPE is ignored, as in the services: echo sees its output gone). health: every service writes
# it once a second as long as it runs, also between iterations and after the last one.
t_pipe=$(date +%s.%N)
"$PAMCTL" echo health --count 100000000 --seconds 60 2> "$WORK/pipe.err" | head -n 3 > "$WORK/pipe.out"
pipe_s=$(awk -v a="$t_pipe" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
[ "$(wc -l < "$WORK/pipe.out")" = 3 ] && awk -v s="$pipe_s" 'BEGIN { exit !(s < 30) }' ||
  { cat "$WORK/pipe.err"; fail "pamctl echo | head -n 3: $(wc -l < "$WORK/pipe.out") lines, $pipe_s s"; }
# A topic nobody writes (another rig): echo says what it waits for, and --timeout ends it.
"$PAMCTL" echo plant/state --rig no_such_rig --timeout 2 > /dev/null 2> "$WORK/timeout.err"; rc=$?
[ $rc = 1 ] && grep -q "waiting for a writer of pam/no_such_rig/plant/state on domain $TEST_DOMAIN (rig no_such_rig)" "$WORK/timeout.err" &&
  grep -q "nothing on pam/no_such_rig/plant/state on domain $TEST_DOMAIN (rig no_such_rig) within 2 s" "$WORK/timeout.err" ||
  { cat "$WORK/timeout.err"; fail "pamctl echo --timeout on a topic without a writer: exit $rc"; }
"$PAMCTL" echo memory/request --count 1 > /dev/null 2> "$WORK/refused.err"; rc=$?
[ $rc = 2 ] && grep -q "cannot read pam/$RIG/memory/request with the identity 'dashboard'" "$WORK/refused.err" ||
  { cat "$WORK/refused.err"; fail "pamctl echo memory/request: exit $rc, expected 2 and the reason"; }
# pamctl record with the dashboard identity (a keystore without the recorder): the plant's command
# topics left out, said, the rest recorded.
PAM_DDS_IDENTITY=dashboard "$PAMCTL" record --seconds 1 --out "$WORK/dashboard.mcap" > /dev/null 2> "$WORK/dashrec.err"; rc=$?
[ $rc = 0 ] && [ -s "$WORK/dashboard.mcap" ] &&
  grep -q "the dashboard identity may not read valve/command, trial/command, operator/command: not recorded" "$WORK/dashrec.err" ||
  { cat "$WORK/dashrec.err"; fail "pamctl record as the dashboard: exit $rc, or no word of the topics left out"; }
grep -q "cannot read" "$WORK/dashrec.err" && { cat "$WORK/dashrec.err"; fail "pamctl record as the dashboard tried a topic it may not read"; }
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
pass "pamctl hz: $hz_counted samples in $hz_span s against the plant's $hz_own ($(awk -v w="$hz_diff" 'BEGIN { printf "%.1f", 100 * w }') %), each rate within $(awk -v w="$hz_worst" 'BEGIN { printf "%.1f", 100 * w }') % of its counts; echo --timeout on a silent topic: exit 1 with what it waited for"
pass "pamctl echo: 20 plant states equal to pam-sim's trace, iteration $(node -p 'JSON.parse(require("fs").readFileSync(process.argv[1],"utf8").split("\n")[0]).iteration' "$WORK/metrics.jsonl")'s J equal to the summary; hz: $last; echo | head ends in $pipe_s s; topics --rig of another names the rig there; memory/request refused to the dashboard; its recording leaves the plant's commands out, saying so"
