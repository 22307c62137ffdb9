#!/usr/bin/env bash
# Several hosts, mode (a): SIMPLE discovery by unicast to the peers, no multicast, DDS Security on
# with one keystore per host (pamctl keys export). pam-plant on the rig host, pam-memory and
# pam-controller on the control host, pam-monitor on the dashboard host, each started by that host's
# pamctl up --role. The run's summary, the controller's and the monitor's, equals pam-sim's byte for
# byte; every pam-ilc socket of a host is bound to that host's address only; a firewall on each host
# that lets in only the ports the README says to open lets the run through; a tool on the dashboard
# host (pamctl topics) sees the rig's topics.
TEST_DOMAIN=100
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_lib.sh"
netns_up
export_keystores
firewall_hosts
N=3
COMMON+=(--set trial.iterations=$N)
start_host rig up > "$WORK/up-rig.txt" 2>&1 || { cat "$WORK/up-rig.txt"; fail "pamctl up --role rig"; }
grep -q "role rig at 192.0.2.1" "$WORK/up-rig.txt" || { cat "$WORK/up-rig.txt"; fail "pamctl up did not say the role"; }
start_host dashboard up > "$WORK/up-dashboard.txt" 2>&1 || { cat "$WORK/up-dashboard.txt"; fail "pamctl up --role dashboard"; }
[ "$(cat "$WORK/rig/pamctl.services")" = plant ] || fail "the rig host runs $(cat "$WORK/rig/pamctl.services")"
[ "$(cat "$WORK/dashboard/pamctl.services")" = "monitor foxglove" ] || fail "the dashboard host runs $(cat "$WORK/dashboard/pamctl.services")"
start_host control run > "$WORK/run-control.txt" 2>&1 &
runpid=$!
# While it runs: every host's sockets on its own address only.
wait_log "$WORK/control/controller_summary.csv" "^1," 120 "no iteration committed in 120 s"
check_sockets
wait_run "$runpid" 300
rc=$RUN_RC
[ $rc = 0 ] || { tail -n 20 "$WORK/run-control.txt"; fail "pamctl run --role control ended with $rc"; }
[ -f "$WORK/control/memory.sqlite" ] || fail "no store on the control host"
# The firewall was on: a datagram to a port outside the range is dropped (and the run got through).
before=$(firewall_drops)
[ "$before" = 0 ] || fail "the firewall dropped $before datagrams of the run (a port outside the documented range)"
in_host rig bash -c "echo probe > /dev/udp/${ADDR[control]}/9" 2> /dev/null
sleep 0.2
[ "$(firewall_drops)" -gt "$before" ] || fail "the firewall did not drop a datagram to port 9"
# A dashboard tool on the dashboard host, with that host's run folder's network and keystore.
host_pamctl dashboard topics --seconds 3 > "$WORK/topics.txt" 2>&1 || { cat "$WORK/topics.txt"; fail "pamctl topics on the dashboard host"; }
grep -q "pam/$RIG/trial/status" "$WORK/topics.txt" || { cat "$WORK/topics.txt"; fail "pamctl topics on the dashboard host does not see the rig's trial/status"; }
sleep 1
for h in rig dashboard; do host_pamctl "$h" down --run-dir "$WORK/$h" > /dev/null; done
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$WORK/control/controller_summary.csv"
same_files "$WORK/sim/summary.csv" "$WORK/dashboard/summary.csv"
pass "$N iterations across three hosts (SIMPLE discovery, unicast, DDS Security on): both summaries equal pam-sim's; every socket on its host's address; through a firewall open on the README's ports only"
