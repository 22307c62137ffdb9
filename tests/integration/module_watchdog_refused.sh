#!/usr/bin/env bash
# Issue 24: an I/O module that refuses the watchdog registers (pam-rig-emulator --refuse-watchdog:
# a Modbus exception on the write) stops pam-plant at start: exit 2 naming the register and the key,
# within 5 s, and not restarted by pamctl.
TEST_DOMAIN=107
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/gateway_lib.sh"
mkdir -p "$RUN"
"$EMU" "${COMMON[@]}" --refuse-watchdog --duration 30 > "$WORK/emu.log" 2>&1 &
emu=$!
for _ in $(seq 1 50); do grep -q listening "$WORK/emu.log" && break; nap 0.1; done
t0=$(now_wall)
timeout 30 "$PLANT" --run-dir "$RUN" "${COMMON[@]}" > "$WORK/out.txt" 2>&1
rc=$?
took=$(awk -v a="$(now_wall)" -v b="$t0" 'BEGIN { printf "%.2f", a - b }')
kill "$emu" 2> /dev/null
[ $rc = 2 ] || { cat "$WORK/out.txt"; fail "pam-plant exited $rc (expected 2)"; }
grep -q "writing holding register 4096 (gateway.module_watchdog_register" "$WORK/out.txt" || { cat "$WORK/out.txt"; fail "the error does not name the register and the key"; }
awk -v t="$took" 'BEGIN { exit !(t <= 5) }' || fail "the error took $took s"
grep -q "safe output written" "$WORK/out.txt" && fail "pam-plant ran on"
pass "a module refusing its watchdog: exit 2 in $took s: $(grep -o "writing holding register 4096.*failed: [^;]*" "$WORK/out.txt" | head -n 1)"
