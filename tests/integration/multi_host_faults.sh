#!/usr/bin/env bash
# Several hosts under network faults (mode a, DDS Security on), made with nftables inside the
# test's own namespaces (no netem on this kernel): 1 % random loss on every packet each host sends
# (numgen random mod 100), for the whole run, and a 3 s partition between the rig and the control
# host in the middle of an iteration. Expected, each asserted: the plant goes to the safe output
# within its watchdog time; the controller reruns the interrupted iteration; every iteration is
# committed exactly once and intact; the run ends with the summary of an undisturbed run (pam-sim),
# byte for byte, on the controller and on the monitor.
TEST_DOMAIN=102
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_lib.sh"
netns_up
export_keystores
N=4
COMMON+=(--set trial.iterations=$N --set memory.retention.max_mb=0)
for h in "${HOSTS[@]}"; do
  in_host "$h" nft -f - << EOF2 || fail "cannot add the loss rule on $h"
table inet pam_loss {
  chain out {
    type filter hook output priority 0; policy accept;
    oifname "eth0" numgen random mod 100 < 1 counter drop
  }
}
EOF2
done
start_host rig up > "$WORK/up-rig.txt" 2>&1 || { cat "$WORK/up-rig.txt"; fail "pamctl up --role rig"; }
start_host dashboard up > "$WORK/up-dashboard.txt" 2>&1 || { cat "$WORK/up-dashboard.txt"; fail "pamctl up --role dashboard"; }
start_host control run > "$WORK/run-control.txt" 2>&1 &
runpid=$!
# The partition: 0.2-0.7 s into iteration 2, for 3 s, both ways, cut on the rig host.
wait_log "$WORK/rig/plant.log" "iteration 2 started" 120 "iteration 2 never started"
sleep "0.$((RANDOM % 5 + 2))"
partition_rig_control 3
wait_run "$runpid" 300
rc=$RUN_RC
[ $rc = 0 ] || { tail -n 20 "$WORK/run-control.txt"; fail "pamctl run --role control ended with $rc"; }
sleep 1
for h in rig dashboard; do host_pamctl "$h" down --run-dir "$WORK/$h" > /dev/null; done
# Packets the loss rules dropped (so that the loss was real).
dropped=0
for h in "${HOSTS[@]}"; do
  d=$(in_host "$h" nft list table inet pam_loss | grep -o "packets [0-9]*" | awk '{ s += $2 } END { print s + 0 }')
  dropped=$((dropped + d))
done
[ "$dropped" -gt 0 ] || fail "the 1 % loss rules dropped nothing"
# The plant went safe in iteration 2, within its watchdog time (0.5 s; checked every 50 ms).
grep -q "iteration 2: no valid command for" "$WORK/rig/plant.log" || fail "the plant did not go safe in iteration 2"
worst=$(grep -o "no valid command for [0-9.]* s" "$WORK/rig/plant.log" | awk '{ if ($5 > m) m = $5 } END { print m }')
awk -v w="$worst" 'BEGIN { exit !(w < 0.7) }' || fail "the watchdog took $worst s (deadline 0.5 s)"
# The controller reran it.
# (It hears the plant's safe status, "iteration 2: ... rerunning it", or, when the partition held that
# back too, 5 s of silence: "no state from pam-plant for 5 s in iteration 2; restarting it".)
grep -Eq "iteration 2: .*rerunning it|in iteration 2; restarting it" "$WORK/control/controller.log" || fail "the controller did not rerun iteration 2"
# Every iteration committed once, intact.
"$MEMORY" list --database "$WORK/control/memory.sqlite" --lineage 1 > "$WORK/list.txt" || fail "pam-memory list"
[ "$(grep -c '^  iteration' "$WORK/list.txt")" = "$N" ] || { cat "$WORK/list.txt"; fail "not exactly $N iterations in the store"; }
for k in $(seq 1 $N); do
  "$MEMORY" export --database "$WORK/control/memory.sqlite" --lineage 1 --iteration $k --out "$WORK/p$k.csv" > /dev/null ||
    fail "iteration $k does not export (checksum?)"
done
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$WORK/control/controller_summary.csv"
same_files "$WORK/sim/summary.csv" "$WORK/dashboard/summary.csv"
safe=$(grep -c "no valid command for" "$WORK/rig/plant.log")
pass "1 % loss ($dropped packets dropped) and a 3 s partition in iteration 2: safe output within $worst s ($safe times), iteration 2 rerun, $N iterations committed once each, both summaries equal pam-sim's"
