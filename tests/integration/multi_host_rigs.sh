#!/usr/bin/env bash
# Two rigs at once across the three hosts (the short version of tests/bench/multi_rig_bench.sh,
# which runs 1, 2 and 4): each rig its own pam-plant and pam-controller, one pam-memory
# (--rigs) and one pam-monitor (--rigs) for both, DDS Security on. Each rig's summary, the
# controller's and the monitor's (RUN_DIR/<rig>/summary.csv), equals pam-sim's byte for byte; the
# store holds one lineage per rig with every iteration once; the live page of each rig (port 8787,
# 8788 on the dashboard host) shows that rig, and / of port 8787 is an index linking each rig's page
# at /rig/<rig>/ of its port.
TEST_DOMAIN=103
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_lib.sh"
source "$(dirname "$0")/multi_rig_lib.sh"
netns_up
export_keystores
N=2
multi_rig_run 2 $N "$WORK/rigs"
# The live pages while the monitor still runs: rig i on port 8786 + i.
for i in 1 2; do
  page=$(in_host dashboard curl -s --max-time 5 "http://127.0.0.1:$((8786 + i))/api/state") || fail "no live page on port $((8786 + i))"
  grep -q "\"rig\":\"${RIG_NAMES[$((i - 1))]}\"" <<< "$page" || fail "the live page on port $((8786 + i)) does not show ${RIG_NAMES[$((i - 1))]}: ${page:0:200}"
  rig=${RIG_NAMES[$((i - 1))]} url="http://127.0.0.1:$((8786 + i))/rig/$rig/"
  # Each answer read whole before it is searched: `curl URL | grep -q` under pipefail fails when grep
  # has its match and leaves before curl has written the rest of a large page (curl: exit 23 on
  # SIGPIPE), which is how this test failed once in a ctest run (2026-12-24).
  index=$(in_host dashboard curl -s -S --max-time 5 http://127.0.0.1:8787/ 2>&1) || fail "no index on port 8787: $index"
  grep -qF "href=\"$url\"" <<< "$index" || fail "the index on port 8787 does not link $url"
  out=$(in_host dashboard curl -s -S -w '\nHTTP %{http_code}, %{size_download} bytes' --max-time 5 "$url" 2>&1) ||
    fail "no live page at $url: $(tail -n 2 <<< "$out")"
  grep -qF "<title>pam-ilc live</title>" <<< "$out" || fail "no live page at $url: $(tail -n 1 <<< "$out"); first bytes: $(head -c 160 <<< "$out" | tr '\n' ' ')"
done
sleep 1
stop_hosts
run_sim --iterations $N --no-traces
for rig in "${RIG_NAMES[@]}"; do
  same_files "$WORK/sim/summary.csv" "$WORK/rigs/$rig/controller_summary.csv"
  same_files "$WORK/sim/summary.csv" "$WORK/rigs/monitor/$rig/summary.csv"
done
"$MEMORY" list --database "$WORK/rigs/memory.sqlite" > "$WORK/lineages.txt" || fail "pam-memory list"
for rig in "${RIG_NAMES[@]}"; do
  grep -q "$rig" "$WORK/lineages.txt" || { cat "$WORK/lineages.txt"; fail "no lineage of $rig in the shared store"; }
done
for l in 1 2; do
  "$MEMORY" list --database "$WORK/rigs/memory.sqlite" --lineage $l > "$WORK/list$l.txt" || fail "pam-memory list --lineage $l"
  [ "$(grep -c '^  iteration' "$WORK/list$l.txt")" = "$N" ] || { cat "$WORK/list$l.txt"; fail "lineage $l does not hold exactly $N iterations"; }
done
pass "2 rigs across three hosts, one memory and one monitor: each rig's summaries equal pam-sim's, one lineage per rig in the store, a live page per rig, linked from the index at /"
