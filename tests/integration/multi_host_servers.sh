#!/usr/bin/env bash
# Several hosts, mode (b): two Fast DDS discovery servers (pamctl server: id 0 on the control
# host, id 1 on the rig host), every participant a client of both (the dashboard a super client),
# no SIMPLE announcements at all. Unsecured (Fast DDS 2.9.1 has no secure discovery server):
# pamctl refuses --servers while security is on and says why. Server 0 is killed in the middle of
# the run and started again 3 s later: the run goes on (server 1 and the matches already made) and
# its summary, the controller's and the monitor's, equals pam-sim's byte for byte.
TEST_DOMAIN=101
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/netns_lib.sh"
netns_up
firewall_hosts 11811
N=4
COMMON+=(--set trial.iterations=$N)
SERVERS="${ADDR[control]}:11811,${ADDR[rig]}:11811"
# Security on with --servers: refused, nothing started.
out=$(host_pamctl rig up --role rig --address "${ADDR[rig]}" --servers "$SERVERS" --run-dir "$WORK/refused" "${COMMON[@]}" 2>&1)
rc=$?
[ $rc = 2 ] || fail "pamctl up --servers with security on exited $rc, expected 2: $out"
grep -q "without DDS Security on Fast DDS 2.9.1" <<< "$out" || fail "the refusal does not say why: $out"
[ ! -f "$WORK/refused/plant.super" ] || fail "something started although pamctl refused"
COMMON+=(--set security.enabled=false)
server() {  # ID HOST
  # (exec: the pid is the server's own, so that the kill below reaches it)
  (exec ip netns exec "$NS-$2" "$PAMCTL" server --id "$1" --address "${ADDR[$2]}") >> "$WORK/server$1.log" 2>&1 &
  echo $! > "$WORK/server$1.pid"
}
server 0 control
server 1 rig
start() {
  local h=$1 c=$2; shift 2
  host_pamctl "$h" "$c" --role "$h" --address "${ADDR[$h]}" --servers "$SERVERS" --run-dir "$WORK/$h" "${COMMON[@]}" "$@"
}
start rig up > "$WORK/up-rig.txt" 2>&1 || { cat "$WORK/up-rig.txt"; fail "pamctl up --role rig"; }
start dashboard up > "$WORK/up-dashboard.txt" 2>&1 || { cat "$WORK/up-dashboard.txt"; fail "pamctl up --role dashboard"; }
grep -q "PAM_DDS_PARTICIPANT=pam_lan_rig_ds" "$WORK/rig/pamctl.network" || fail "the rig host does not use the discovery-server profile"
start control run > "$WORK/run-control.txt" 2>&1 &
runpid=$!
# Server 0 killed once the first iteration is committed, started again 3 s later.
wait_log "$WORK/control/controller_summary.csv" "^1," 120 "no iteration committed in 120 s"
check_sockets  # while every host's services run
kill -TERM "$(cat "$WORK/server0.pid")"
sleep 0.5
kill -0 "$(cat "$WORK/server0.pid")" 2> /dev/null && fail "discovery server 0 did not stop on SIGTERM"
echo "killed discovery server 0 after iteration 1"
sleep 3
server 0 control
wait_run "$runpid" 300
rc=$RUN_RC
[ $rc = 0 ] || { tail -n 20 "$WORK/run-control.txt"; fail "pamctl run --role control ended with $rc"; }
kill -0 "$(cat "$WORK/server0.pid")" 2> /dev/null || fail "the restarted discovery server 0 is not running"
# The restarted server 0 serves: with server 1 gone, a new client on the dashboard host (pamctl
# topics) still finds the rig's plant.
kill -TERM "$(cat "$WORK/server1.pid")"
host_pamctl dashboard topics --seconds 4 > "$WORK/topics.txt" 2>&1 || { cat "$WORK/topics.txt"; fail "pamctl topics on the dashboard host"; }
grep -Eq "^pam/$RIG/trial/status +pam::msg::TrialStatus +1 " "$WORK/topics.txt" ||
  { cat "$WORK/topics.txt"; fail "through the restarted server 0 alone, pamctl topics does not see the plant's trial/status"; }
sleep 1
for h in rig dashboard; do host_pamctl "$h" down --run-dir "$WORK/$h" > /dev/null; done
run_sim --iterations $N --no-traces
same_files "$WORK/sim/summary.csv" "$WORK/control/controller_summary.csv"
same_files "$WORK/sim/summary.csv" "$WORK/dashboard/summary.csv"
pass "$N iterations across three hosts through two discovery servers (server 0 killed and restarted mid-run, then alone): both summaries equal pam-sim's"
