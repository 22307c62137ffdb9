# Several rigs across the three hosts of netns_lib.sh (source after it): each rig its own pam-plant
# (rig host) and pam-controller (control host); one pam-memory for all of them (--rigs, control host)
# and one pam-monitor (--rigs, dashboard host), SIMPLE discovery, DDS Security on with each host's
# own keystore. Used by the multi_host_rigs test and tests/bench/multi_rig_bench.sh.

# MULTI_MODE=simple (default: SIMPLE discovery to the peers, DDS Security on) or servers (two
# discovery servers, start_servers; security off, as Fast DDS 2.9.1 requires).
MULTI_MODE=${MULTI_MODE:-simple}
SERVERS="${ADDR[control]}:11811,${ADDR[rig]}:11811"

# The environment of a service on host $1 (its LAN profile, address, peers or servers, keystore).
host_env() {
  local h=$1
  echo PAM_DDS_PROFILES="$ROOT/deploy/profiles/pam_loopback.xml:$ROOT/deploy/profiles/pam_lan_$h.xml" \
    PAM_DDS_ADDRESS="${ADDR[$h]}" PAM_KEYSTORE="$WORK/keys-$h"
  if [ "$MULTI_MODE" = servers ]; then
    echo PAM_DDS_PARTICIPANT="pam_lan_${h}_ds" PAM_DDS_SERVERS="$SERVERS"
  else
    echo PAM_DDS_PARTICIPANT="pam_lan_$h" PAM_DDS_PEERS="$(peers_of "$h")"
  fi
}

# The two discovery servers of MULTI_MODE=servers: id 0 on the control host, id 1 on the rig host.
start_servers() {
  (exec ip netns exec "$NS-control" "$PAMCTL" server --id 0 --address "${ADDR[control]}") >> "$WORK/server0.log" 2>&1 &
  (exec ip netns exec "$NS-rig" "$PAMCTL" server --id 1 --address "${ADDR[rig]}") >> "$WORK/server1.log" 2>&1 &
  sleep 0.5
}

# The UDP ports of discovery (metatraffic unicast, participant ids 0..31) of domain $1, as an nft set.
discovery_ports() {
  local d=$1 p out=""
  for p in $(seq 0 31); do out+="${out:+, }$((7400 + 250 * d + 10 + 2 * p))"; done
  echo "$out"
}

# Counts, on every host, what it sends to the discovery ports (table pam_count): the participants'
# and, in servers mode, the discovery servers' (11811).
count_discovery() {
  local h
  for h in "${HOSTS[@]}"; do
    in_host "$h" nft -f - << EOF2 || fail "cannot add the discovery counter on $h"
table inet pam_count {
  chain out {
    type filter hook output priority 10; policy accept;
    oifname "eth0" udp dport { $(discovery_ports "$PAM_DDS_DOMAIN"), 11811 } counter
  }
}
EOF2
  done
}
discovery_bytes() {
  local h total=0 b
  for h in "${HOSTS[@]}"; do
    b=$(in_host "$h" nft list table inet pam_count | grep -o "bytes [0-9]*" | awk '{ s += $2 } END { print s + 0 }')
    total=$((total + b))
  done
  echo "$total"
}

# multi_rig_run R N DIR: R rigs (r1..rR), N iterations each, files under DIR. Returns when every
# controller ended (bounded: fails after LIMIT s, default 600). Sets RIG_NAMES.
multi_rig_run() {
  local r=$1 n=$2 dir=$3 i names=""
  mkdir -p "$dir"
  RIG_NAMES=()
  for i in $(seq 1 "$r"); do RIG_NAMES+=("${RIG}_r$i"); names+="${names:+,}${RIG}_r$i"; done
  local args=(--set trial.duration=$TEST_DURATION --set trial.iterations="$n" --set memory.retention.max_mb=0)
  [ "$MULTI_MODE" = servers ] && { args+=(--set security.enabled=false); start_servers; }
  [ "${MULTI_NOSEC:-0}" = 1 ] && args+=(--set security.enabled=false)
  mkdir -p "$dir/memory" "$dir/monitor"
  in_host control env $(host_env control) "$MEMORY" --run-dir "$dir/memory" --database "$dir/memory.sqlite" \
    --rigs "$names" "${args[@]}" > "$dir/memory/memory.log" 2>&1 &
  in_host dashboard env $(host_env dashboard) "$BUILD/services/monitor/pam-monitor" --run-dir "$dir/monitor" \
    --rigs "$names" --http-port 8787 --no-traces "${args[@]}" > "$dir/monitor/monitor.log" 2>&1 &
  for i in $(seq 1 "$r"); do
    local rig=${RIG_NAMES[$((i - 1))]}
    mkdir -p "$dir/$rig"
    in_host rig env $(host_env rig) "$BUILD/services/plant/pam-plant" --run-dir "$dir/$rig" --set "rig=$rig" "${args[@]}" \
      > "$dir/$rig/plant.log" 2>&1 &
  done
  local pids=()
  for i in $(seq 1 "$r"); do
    local rig=${RIG_NAMES[$((i - 1))]}
    in_host control env $(host_env control) "$BUILD/services/controller/pam-controller" --run-dir "$dir/$rig" \
      --set "rig=$rig" "${args[@]}" > "$dir/$rig/controller.log" 2>&1 &
    pids+=($!)
  done
  local t=0 p
  for p in "${pids[@]}"; do
    while kill -0 "$p" 2> /dev/null; do sleep 0.5; t=$((t + 1)); [ $t -gt $((${LIMIT:-600} * 2)) ] && fail "the controllers did not end within ${LIMIT:-600} s"; done
    wait "$p" || fail "a controller ended with $? (see $dir/*/controller.log)"
  done
}

# The samples per second of one rig's controller over its iterations ("iteration K done in X s").
rig_rate() {
  local log=$1 samples=$2
  grep -o "done in [0-9.]* s" "$log" | awk -v s="$samples" '{ t += $3; n++ } END { if (t > 0) printf "%.0f", n * s / t; else print 0 }'
}
