#!/usr/bin/env bash
# The live page during a run: pamctl starts the services (the monitor serving the page on a free
# port of 127.0.0.1), headless Chromium loads the page while iterations run, and the charts must
# receive and show rows of two different iterations, the per-iteration (Fig. 7) charts at least one
# iteration, and the services table every service; never more points per chart than the
# decimation allows. The screenshot is kept in the build tree (its path is printed).
TEST_DOMAIN=96
TEST_DURATION=1  # 10,000 samples per iteration
source "$(dirname "$0")/lib.sh"
PROBE=$ROOT/tests/integration/live_page_probe.js
ARTIFACT_DIR=$BUILD/tests/integration/live_page
POINTS=500
# Chromium too, should the probe be stopped before it could stop it (its profile is in $WORK).
trap 'pkill -KILL -f -- "--user-data-dir=$WORK/" 2> /dev/null; cleanup' EXIT

command -v node > /dev/null || fail "node is missing (Debian package nodejs): it drives Chromium for this test"
command -v "${CHROMIUM:-chromium}" > /dev/null || fail "chromium is missing (Debian package chromium)"

# A free port: nothing answers on it.
PORT=""
for p in $(seq 28796 28836); do
  if ! (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null; then PORT=$p; break; fi
done
[ -n "$PORT" ] || fail "no free port in 28796-28836"
URL=http://127.0.0.1:$PORT
# GET $1 into $2 (node, which the probe needs anyway); fails unless the answer is 200.
get() {
  node -e 'require("http").get(process.argv[1], (r) => { let b = ""; r.on("data", (d) => (b += d));
    r.on("end", () => { require("fs").writeFileSync(process.argv[2], b); process.exit(r.statusCode === 200 ? 0 : 1); }); })
    .on("error", () => process.exit(1));' "$1" "$2"
}

# More iterations than the test needs: it stops the services once the page has seen enough.
PAM_HTTP_PORT=$PORT "$PAMCTL" up --run-dir "$RUN" "${COMMON[@]}" --set trial.iterations=40 > "$WORK/up.out" 2>&1 ||
  { cat "$WORK/up.out"; fail "pamctl up failed"; }
t=0
until get "$URL/api/state" "$WORK/state.json"; do
  nap 0.1; t=$((t + 1)); [ $t -gt 200 ] && fail "the live page did not answer on $URL within 20 s"
done
grep -q "live page on $URL/" "$RUN/monitor.log" || fail "the monitor did not log the page's address"
node -e 'const s = JSON.parse(require("fs").readFileSync(process.argv[1])); if (s.meta.rig !== process.argv[2] || s.meta.points !== 500 || s.meta.stride !== 20) { console.log(JSON.stringify(s.meta)); process.exit(1); }' \
  "$WORK/state.json" "$RIG" || fail "/api/state does not describe this run (rig $RIG, 500 points, stride 20)"

# Once the page passed, the monitor is frozen (SIGSTOP: its stream stays open and says nothing);
# 5 s later the page must no longer claim that anything is alive.
( for _ in $(seq 1 1000); do [ -e "$WORK/sync.ready" ] && break; nap 0.1; done
  [ -e "$WORK/sync.ready" ] && kill -STOP "$(pid_of monitor)" && touch "$WORK/sync.stopped" ) &
node "$PROBE" "$URL/" "$WORK/live_page.png" 90 "$WORK/sync" > "$WORK/probe.json" 2> "$WORK/probe.err"
rc=$?
[ -e "$WORK/sync.stopped" ] && kill -CONT "$(pid_of monitor)"
cat "$WORK/probe.json"
[ $rc -eq 2 ] && { cat "$WORK/probe.err"; fail "the probe could not drive Chromium"; }
[ -s "$WORK/live_page.png" ] || fail "no screenshot"
mkdir -p "$ARTIFACT_DIR" && cp "$WORK/live_page.png" "$ARTIFACT_DIR/live_page.png"
echo "screenshot: $ARTIFACT_DIR/live_page.png"
[ $rc -eq 0 ] || fail "the page did not show rows of two iterations and a J point within 90 s"

# What the page showed, checked one by one so that a failure says which.
check() {
  node -e 'const last = JSON.parse(require("fs").readFileSync(process.argv[1])).last;
    if (!('"$1"')) { console.log("page state: " + JSON.stringify(last)); process.exit(1); }' "$WORK/probe.json" ||
    fail "$2"
}
check 'last.error === ""' "the page shows an error"
check 'last.connection === "live"' "the page is not connected to /events"
check 'last.iterations_seen >= 2' "the charts did not get rows of a second iteration while the page was open"
check 'Object.entries(last.charts).every(([id, n]) => n > 0)' "a chart shows no points"
check 'Object.entries(last.charts).every(([id, n]) => n <= '$POINTS')' "a chart has more points than the decimation allows ($POINTS)"
check 'last.summary_points >= 1' "the J chart (Fig. 7) has no iteration"
check '["controller", "memory", "plant", "monitor"].every((s) => last.services.includes(s + ":alive"))' \
  "the services table does not show every service alive"
check '/^(idle|running|done|homing), iteration [0-9]+$/.test(last.plant)' "the plant's state is not shown (or it is safe)"
check 'last.store !== "\u2013"' "the store's committed iterations are not shown"
node -e 'const s = JSON.parse(require("fs").readFileSync(process.argv[1])).stale;
  if (!s || !s.services.length || !s.services.every((x) => /:(unknown|lost [0-9.]+ s)$/.test(x)) || !s.services.some((x) => x.startsWith("monitor:lost"))) {
    console.log("page state with the monitor frozen: " + JSON.stringify(s)); process.exit(1); }' "$WORK/probe.json" ||
  fail "with the monitor frozen for 5 s the page still claims services are alive"

grep -h "went safe" "$RUN/controller.log" && fail "the plant went safe while the page was open"
# The page saw a second iteration run; its commit may still be on the way.
for _ in $(seq 1 300); do [ "$(committed)" -ge 2 ] && break; nap 0.1; done
"$PAMCTL" down --run-dir "$RUN" > /dev/null
committed=$(committed)
[ "$committed" -ge 2 ] || fail "only $committed iterations committed"
pass "the live page showed rows of $(node -e 'console.log(JSON.parse(require("fs").readFileSync(process.argv[1])).last.iterations_seen)' "$WORK/probe.json") iterations and the metrics of $committed committed ones, within $POINTS points per chart"
