# Shared by the multi_host_* tests (source after lib.sh): three "hosts" made of network namespaces,
# rig (192.0.2.1), control (192.0.2.2) and dashboard (192.0.2.3), each with one veth pair to a bridge
# in a fourth namespace, on TEST-NET-1 (192.0.2.0/24, RFC 5737: an address range of our own that is
# routed nowhere). Created here and removed on exit with every process inside them; none of it
# touches the machine's own interfaces: traffic leaves loopback only on these veth pairs, between
# these namespaces. Needs root; where namespaces cannot be made the test says so and is skipped (77).
HOSTS=(rig control dashboard)
declare -A ADDR=([rig]=192.0.2.1 [control]=192.0.2.2 [dashboard]=192.0.2.3)
NS=pamt$$
NETNS_MADE=0

skip() { echo "SKIP: $*"; FAILED=0; exit 77; }
ns_of() { echo "$NS-$1"; }
in_host() { local h=$1; shift; ip netns exec "$NS-$h" "$@"; }
# pamctl on host $1, with that host's own runs/ folder.
host_pamctl() { local h=$1; shift; in_host "$h" env PAMCTL_RUNS="$WORK/runs-$h" "$PAMCTL" "$@"; }
# The addresses of every host but $1, comma separated.
peers_of() { local h out=""; for h in "${HOSTS[@]}"; do [ "$h" = "$1" ] || out+="${out:+,}${ADDR[$h]}"; done; echo "$out"; }

netns_up() {
  [ "$(id -u)" = 0 ] || skip "the multi-host test needs root (network namespaces, veth pairs); run it as root"
  command -v ip > /dev/null || skip "no ip command (iproute2; deploy/setup.sh installs it)"
  command -v nft > /dev/null || skip "no nft (nftables; deploy/setup.sh installs it)"
  # Namespaces left by a test that was killed (ctest's timeout skips the EXIT trap): removed.
  local old p
  for old in $(ip netns list 2> /dev/null | awk '{ print $1 }' | grep -E '^pamt[0-9]+-'); do
    p=${old#pamt}; p=${p%%-*}
    kill -0 "$p" 2> /dev/null && continue
    for q in $(ip netns pids "$old" 2> /dev/null); do kill -KILL "$q" 2> /dev/null; done
    ip netns del "$old" 2> /dev/null
  done
  ip netns add "$NS-sw" 2> "$WORK/netns.err" || skip "cannot create a network namespace here: $(cat "$WORK/netns.err")"
  NETNS_MADE=1
  ip -n "$NS-sw" link add br0 type bridge || fail "cannot make the bridge"
  ip -n "$NS-sw" link set br0 up && ip -n "$NS-sw" link set lo up || fail "cannot bring the bridge up"
  local i=0 h
  for h in "${HOSTS[@]}"; do
    ip netns add "$NS-$h" || fail "cannot create the namespace of $h"
    # The pair is made inside the bridge's namespace and one end moved to the host's: it never
    # exists among the machine's own interfaces.
    ip -n "$NS-sw" link add "p$i" type veth peer name eth0 netns "$NS-$h" || fail "cannot make the veth pair of $h"
    ip -n "$NS-sw" link set "p$i" master br0 up || fail "cannot attach $h to the bridge"
    ip -n "$NS-$h" addr add "${ADDR[$h]}/24" dev eth0 || fail "cannot give $h its address"
    ip -n "$NS-$h" link set eth0 up && ip -n "$NS-$h" link set lo up || fail "cannot bring $h up"
    i=$((i + 1))
  done
  # The bridge forwards once its ports are up (no STP): wait until each host has its link.
  local t=0
  for h in "${HOSTS[@]}"; do
    until ip -n "$NS-$h" link show eth0 | grep "state UP" > /dev/null; do nap 0.1; t=$((t + 1)); [ $t -gt 100 ] && fail "the veth of $h did not come up"; done
  done
}

# Stops every process in the hosts' namespaces: SIGTERM, then SIGKILL what is left after 5 s.
stop_hosts() {
  local h p t
  for h in "${HOSTS[@]}"; do for p in $(ip netns pids "$NS-$h" 2> /dev/null); do kill -TERM "$p" 2> /dev/null; done; done
  for t in $(seq 1 50); do
    local left=0
    for h in "${HOSTS[@]}"; do [ -n "$(ip netns pids "$NS-$h" 2> /dev/null)" ] && left=1; done
    [ $left = 0 ] && return 0
    nap 0.1
  done
  for h in "${HOSTS[@]}"; do for p in $(ip netns pids "$NS-$h" 2> /dev/null); do kill -KILL "$p" 2> /dev/null; done; done
}

netns_down() {
  [ "$NETNS_MADE" = 1 ] || return 0
  local h p
  for h in "${HOSTS[@]}" sw; do
    for p in $(ip netns pids "$NS-$h" 2> /dev/null); do kill -KILL "$p" 2> /dev/null; done
  done
  sleep 0.2
  for h in "${HOSTS[@]}" sw; do ip netns del "$NS-$h" 2> /dev/null; done
  NETNS_MADE=0
}

# The keystore of each host (pamctl keys export): the CA's certificate and its own identities only.
export_keystores() {
  local h
  for h in "${HOSTS[@]}"; do
    "$PAMCTL" keys export --quiet --role "$h" --out "$WORK/keys-$h" --keystore "$PAM_KEYSTORE" || fail "pamctl keys export --role $h"
  done
}

# pamctl COMMAND on host $1 with its role, address, peers (SIMPLE discovery) and exported keystore,
# run folder $WORK/<host>, and the test's COMMON settings: start_host HOST up|run [ARGS...].
start_host() {
  local h=$1 c=$2; shift 2
  host_pamctl "$h" "$c" --role "$h" --address "${ADDR[$h]}" --peers "$(peers_of "$h")" --keystore "$WORK/keys-$h" \
    --run-dir "$WORK/$h" "${COMMON[@]}" "$@"
}

# Cuts the rig host off the control host, both ways, for $1 seconds (nftables on the rig host).
partition_rig_control() {
  in_host rig nft -f - << EOF2 || fail "cannot cut the rig off"
table inet pam_partition {
  chain in { type filter hook input priority -10; policy accept; ip saddr ${ADDR[control]} drop; }
  chain out { type filter hook output priority -10; policy accept; ip daddr ${ADDR[control]} drop; }
}
EOF2
  sleep "$1"
  in_host rig nft delete table inet pam_partition || fail "cannot heal the partition"
  echo "partition rig | control for $1 s"
}

# Waits until file $1 has a line holding $2 (a text; ^ at its start: a line that begins with it), at
# most $3 s; fails with $4 otherwise. (wait_line of lib.sh: no process started per look.)
wait_log() { wait_line "$1" "$2" "$3" || fail "$4"; }

# Waits for the background pamctl run $1 (at most $2 s, then it is stopped and the test fails);
# its exit code in RUN_RC.
wait_run() {
  local t=0
  while kill -0 "$1" 2> /dev/null; do
    sleep 0.5; t=$((t + 1)); [ $t -gt $(($2 * 2)) ] && { kill -TERM "$1"; fail "the run did not end within $2 s"; }
  done
  wait "$1"
  RUN_RC=$?
}

# Runs "$@" in the background and waits for it, killing it after $1 s; its exit code in BOUNDED_RC.
bounded() {
  local secs=$1; shift
  "$@" &
  local pid=$!
  ( exec > /dev/null 2>&1; sleep "$secs"; kill -TERM "$pid" ) &
  local guard=$!
  wait "$pid"
  BOUNDED_RC=$?
  pkill -P "$guard" 2> /dev/null
  kill "$guard" 2> /dev/null
  wait "$guard" 2> /dev/null
  return 0
}

# A firewall on every host that lets in over eth0 only the UDP ports deploy/README.md ("Ports to open")
# says to open: 7400 + 250 D + 10 ... + 199 of the run's domain D, and the ports given
# ($1: an nft set, e.g. "11811"). What it dropped is counted (firewall_drops).
firewall_hosts() {
  local lo=$((7400 + 250 * PAM_DDS_DOMAIN + 10)) hi=$((7400 + 250 * PAM_DDS_DOMAIN + 199)) extra_rule="" h
  [ -n "${1:-}" ] && extra_rule="iifname \"eth0\" udp dport { $1 } accept"
  for h in "${HOSTS[@]}"; do
    in_host "$h" nft -f - << EOF2 || fail "cannot add the firewall on $h"
table inet pam_firewall {
  chain in {
    type filter hook input priority 0; policy accept;
    iifname "eth0" udp dport $lo-$hi accept
    $extra_rule
    iifname "eth0" meta l4proto udp counter drop
  }
}
EOF2
  done
}
firewall_drops() {
  local h total=0 d
  for h in "${HOSTS[@]}"; do
    d=$(in_host "$h" nft list table inet pam_firewall | grep -o "packets [0-9]*" | awk '{ s += $2 } END { print s + 0 }')
    total=$((total + d))
  done
  echo "$total"
}

# Every host's logs on failure, not only $RUN's.
fail() {
  echo "FAIL: $*"
  FAILED=1
  local f
  for f in "$WORK"/{rig,control,dashboard}/*.log "$WORK"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 12 "$f"; }; done
  exit 1
}

multi_cleanup() {
  local h
  for h in "${HOSTS[@]}"; do [ -d "$WORK/$h" ] && host_pamctl "$h" down --run-dir "$WORK/$h" > /dev/null 2>&1; done
  netns_down
  cleanup
}
trap multi_cleanup EXIT

# Checks, while the services run, that every host has pam-ilc UDP sockets and that each is bound
# to that host's own address (the LAN profile binds to PAM_DDS_ADDRESS only).
check_sockets() {
  command -v ss > /dev/null || fail "no ss (iproute2) to list the sockets"
  local h mine bad
  for h in "${HOSTS[@]}"; do
    mine=$(in_host "$h" ss -uanpH 2> /dev/null | grep -E '"(pam-|fast-discovery)')
    [ -n "$mine" ] || fail "no pam-ilc socket on the $h host while the services run"
    bad=$(echo "$mine" | awk -v a="${ADDR[$h]}" '{ split($4, p, ":"); if (p[1] != a) print }')
    [ -z "$bad" ] || { echo "$bad"; fail "a socket on the $h host is bound to another address than ${ADDR[$h]}"; }
  done
}
