#!/usr/bin/env bash
# Runs the DDS exchange tests (plain and with DDS Security) under strace and fails if any datagram or connection goes to an
# address outside 127.0.0.0/8, or if a multicast group is joined.
set -euo pipefail
test_bin=$1
log=$(mktemp)
trap 'rm -f "$log"' EXIT
strace -f -e trace=sendto,sendmsg,connect,setsockopt -o "$log" "$test_bin" --gtest_filter='*Exchange*:Security.ThePlantsState*' > /dev/null
addrs=$(grep -oE 'inet_addr\("[0-9.]+"\)' "$log" | sort -u | sed 's/inet_addr("\(.*\)")/\1/')
[ -n "$addrs" ] || { echo "no IPv4 traffic seen: the check proved nothing"; exit 1; }
bad=$(grep -vE '^127\.' <<< "$addrs" || true)
if [ -n "$bad" ]; then echo "traffic to non-loopback addresses: $bad"; exit 1; fi
if grep -q IP_ADD_MEMBERSHIP "$log"; then echo "a multicast group was joined"; exit 1; fi
echo "loopback only: $(echo $addrs | tr '\n' ' ')"
