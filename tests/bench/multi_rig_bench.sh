#!/usr/bin/env bash
# Several rigs at once across three hosts (issue 15, part 4): the network namespaces of
# tests/integration/netns_lib.sh (rig, control, dashboard; veth pairs on TEST-NET-1, made and removed
# here, root needed), for 1, 2 and 4 rigs: each rig its own pam-plant (rig host) and pam-controller
# (control host), one pam-memory and one pam-monitor (--rigs) for all, SIMPLE discovery by unicast,
# DDS Security on. Lockstep, N iterations of the default 0.5 s trial (5,000 samples) per rig.
# PAM_BENCH_MODE=servers: through two discovery servers instead (security off, Fast DDS 2.9.1).
# PAM_BENCH_NOSEC=1: SIMPLE discovery with security off (what security costs, apart from discovery).
# Prints per rig count: the samples per second of each rig's loop (its iterations' own time),
# their total, the wall time, and the discovery traffic (what every host sent to the discovery
# ports, nftables counters). Checks each rig's summary against pam-sim's and the store's lineages.
#   sudo tests/bench/multi_rig_bench.sh [iterations=5] [rig counts...=1 2 4]
set -uo pipefail
N=${1:-5}; shift || true
COUNTS=${*:-"1 2 4"}
TEST_DOMAIN=${PAM_DDS_DOMAIN:-104}
TEST_DURATION=${PAM_BENCH_DURATION:-0.5}
HERE=$(cd "$(dirname "$0")" && pwd)
# The test's scaffolding: its own folder, keystore, namespaces and cleanup.
source "$HERE/../integration/lib.sh"
source "$HERE/../integration/netns_lib.sh"
MULTI_MODE=${PAM_BENCH_MODE:-simple}
MULTI_NOSEC=${PAM_BENCH_NOSEC:-0}
source "$HERE/../integration/multi_rig_lib.sh"
netns_up
export_keystores
count_discovery
samples=$(awk -v d="$TEST_DURATION" 'BEGIN { printf "%d", d / 0.0001 + 0.5 }')
run_sim --iterations "$N" --no-traces
what=" (unicast to the peers, DDS Security on)"
[ "$MULTI_NOSEC" = 1 ] && what=" (unicast to the peers, security off)"
[ "$MULTI_MODE" = servers ] && what=" (two discovery servers, security off)"
echo "discovery: $MULTI_MODE$what; $N iterations of $samples samples per rig"
printf "%5s %12s %28s %10s %12s %14s %s\n" rigs "wall [s]" "per rig [samples/s]" "total" "discovery" "disc. [B/s]" "checks"
for r in $COUNTS; do
  in_host rig nft reset counters table inet pam_count > /dev/null
  for h in control dashboard; do in_host "$h" nft reset counters table inet pam_count > /dev/null; done
  t0=$(date +%s.%N)
  multi_rig_run "$r" "$N" "$WORK/r$r"
  t1=$(date +%s.%N)
  bytes=$(discovery_bytes)
  sleep 1
  stop_hosts
  rates="" total=0 ok=yes
  for rig in "${RIG_NAMES[@]}"; do
    x=$(rig_rate "$WORK/r$r/$rig/controller.log" "$samples")
    rates+="${rates:+ }$x"; total=$((total + x))
    cmp -s "$WORK/sim/summary.csv" "$WORK/r$r/$rig/controller_summary.csv" || ok="NO: $rig's summary differs from pam-sim's"
    cmp -s "$WORK/sim/summary.csv" "$WORK/r$r/monitor/$rig/summary.csv" 2> /dev/null || [ "$r" = 1 ] || ok="NO: the monitor's summary of $rig differs"
  done
  [ "$r" = 1 ] && { cmp -s "$WORK/sim/summary.csv" "$WORK/r$r/monitor/summary.csv" || ok="NO: the monitor's summary differs"; }
  lineages=$("$MEMORY" list --database "$WORK/r$r/memory.sqlite" | grep -c "_r[0-9]")
  [ "$lineages" = "$r" ] || ok="NO: $lineages lineages in the store for $r rigs"
  wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
  printf "%5d %12s %28s %10d %10.0f kB %14.0f %s\n" "$r" "$wall" "$rates" "$total" "$(echo "$bytes / 1000" | bc -l)" \
    "$(echo "$bytes / $wall" | bc -l)" "$ok"
done
