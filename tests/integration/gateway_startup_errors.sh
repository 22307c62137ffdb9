#!/usr/bin/env bash
# Issue 4, test 5: a wrong register map, a wrong scaling, an unreachable device or a gateway in
# lockstep gives a clear start-up error (exit 2, the message names what to check), not a hang.
TEST_DOMAIN=93
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
mkdir -p "$RUN"
expect_error() {  # expect_error WORDS SECONDS ARGS...
  local words=$1 limit=$2; shift 2
  local t0=$SECONDS
  timeout 30 "$PLANT" --run-dir "$RUN" "${COMMON[@]}" "$@" > "$WORK/out.txt" 2>&1
  local rc=$? took=$((SECONDS - t0))
  [ $rc = 124 ] && fail "pam-plant hung with $*"
  [ $rc = 2 ] || { cat "$WORK/out.txt"; fail "pam-plant exited $rc with $* (expected 2)"; }
  grep -q -- "$words" "$WORK/out.txt" || { cat "$WORK/out.txt"; fail "no '$words' in the error for $*"; }
  [ $took -le "$limit" ] || fail "the error for $* took $took s"
  echo "ok ($took s): $* -> $(grep -o "gateway:.*\|config:.*" "$WORK/out.txt" | head -n 1 | cut -c1-160)"
}
# Nobody listens on the port: cannot connect, after at most gateway.connect_timeout (2 s).
expect_error "check gateway.host, gateway.port" 5
expect_error "check gateway.host, gateway.port" 5 --set gateway.host=127.0.0.9
"$EMU" "${COMMON[@]}" --duration 60 > "$WORK/emu.log" 2>&1 &
emu=$!
for _ in $(seq 1 50); do grep -q listening "$WORK/emu.log" && break; nap 0.1; done
expect_error "check gateway.angle_register" 5 --set gateway.angle_register=40
expect_error "check gateway.valve_l_register" 5 --set gateway.valve_l_register=7 --set gateway.valve_r_register=5000
expect_error "gateway.angle_offset" 5 --set gateway.angle_offset=5
expect_error "config: plant.clock = 'lockstep'" 5 --set plant.clock=lockstep
expect_error "gateway.response_timeout" 5 --set gateway.response_timeout=0.5
# Real valves without DDS Security, unless asked for (issue 24), and a plant watchdog too long for them.
expect_error "gateway.allow_unsecured" 5 --set security.enabled=false
expect_error "config: plant.watchdog = .0.5.: real valves" 5 --set plant.watchdog=0.5
kill "$emu"
# A device that accepts the connection but never answers: a time-out, not a hang.
"$EMU" "${COMMON[@]}" --duration 60 > "$WORK/emu2.log" 2>&1 &
emu=$!
for _ in $(seq 1 50); do grep -q listening "$WORK/emu2.log" && break; nap 0.1; done
inject dropout
expect_error "no answer within gateway.response_timeout" 5
kill "$emu"
pass "unreachable device, wrong register map, wrong scaling and wrong configuration: each a clear error, exit 2, no hang"
