# Shared by the gateway tests (source after lib.sh): the gateway drives pam-rig-emulator over
# Modbus TCP on 127.0.0.1, at a port of its own per test; the emulator records every setpoint.
GW_CONFIG=$ROOT/deploy/experiments/gateway-emulator.yaml
GW_PORT=$((15000 + TEST_DOMAIN))
EMU=$BUILD/services/rig_emulator/pam-rig-emulator
PLANT=$BUILD/services/plant/pam-plant
COMMON+=(--config "$GW_CONFIG" --set "gateway.port=$GW_PORT")
RECORD=$RUN/emulator_record.csv
# The preload (safe output) in counts: round(2.5 V * 3276.7).
SAFE_COUNTS=8192

inject() { "$EMU" inject --port "$GW_PORT" --fault "$1" --arg "${2:-0}" || fail "could not inject $1"; }
now_wall() { date +%s.%N; }
# The first time at or after $1 from which the valves got the safe values (both at the preload)
# in 3 records in a row (or once by the module's own watchdog, which holds them), and how:
# "<time> <by_watchdog>".
first_safe_after() {
  awk -F, -v t="$1" -v c="$SAFE_COUNTS" 'NR > 1 && $1 >= t {
      if ($2 == c && $3 == c) {
        if (n == 0) { first = $1; wd = $6 }
        n++
        if (n == 3 || $6 == 1) { print first, wd; exit }
      } else n = 0 }' "$RECORD"
}
# Records with a setpoint outside [valves.v_min, valves.v_max] (the emulator's own check).
out_of_range_writes() { awk -F, 'NR > 1 && $7 != 1' "$RECORD" | wc -l; }
valve_writes() { awk -F, 'NR > 1 && $6 == 0' "$RECORD" | wc -l; }
# Waits (at most $2 s) until $1 appears in the plant's log.
wait_plant_log() {
  local t=0
  until grep -q -- "$1" "$RUN/plant.log" 2> /dev/null; do nap 0.05; t=$((t + 1)); [ $t -gt $(($2 * 20)) ] && return 1; done
  return 0
}
# Kills SERVICE (kill -9) at a random moment of iteration K once it has homed; sets killed_at
# (wall clock) and killed_pid.
kill_in_iteration() {
  local service=$1 k=$2
  wait_plant_log "iteration $k: homed" 120 || fail "iteration $k never started"
  sleep "${3:-0.$((RANDOM % 9 + 1))}"
  killed_pid=$(pid_of "$service")
  kill -0 "$killed_pid" 2> /dev/null || fail "no $service to kill"
  killed_at=$(now_wall)
  kill -KILL "$killed_pid"
  echo "killed $service (pid $killed_pid) in iteration $k at $killed_at"
}
