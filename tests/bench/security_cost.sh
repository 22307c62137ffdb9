#!/usr/bin/env bash
# What DDS Security costs, measured in one run on this machine: the plant -> controller -> plant
# round trip (pam_roundtrip_bench, without and with the plant's and controller's identities) and
# lockstep throughput through the four services (pamctl run, security.enabled false and true,
# alternated so that both see the same machine), each as a ratio secure / plain.
#   tests/bench/security_cost.sh [round_trips=5000] [repeats=3] [iteration seconds=2]
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${PAM_BUILD_DIR:-$ROOT/build}
N=${1:-5000} REPEATS=${2:-3} DURATION=${3:-2}
WORK=$(mktemp -d /tmp/pam-security-cost.XXXXXX)
trap '"$ROOT/deploy/pamctl" down --run-dir "$WORK/run" > /dev/null 2>&1; rm -rf "$WORK"' EXIT
export PAM_KEYSTORE=$WORK/keys PAM_DDS_DOMAIN=63 PAM_BIN=$BUILD/services
"$ROOT/deploy/pamctl" keys init --quiet || exit 1
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

echo "== round trip, $N each (median us)"
declare -A rt
for mode in udp udp-secure listener listener-secure; do
  line=$("$BUILD/tests/bench/pam_roundtrip_bench" "$N" "$mode")
  echo "$line"
  rt[$mode]=$(echo "$line" | sed 's/.*median *\([0-9.]*\) us.*/\1/')
done

# The listener mode's echo process outlives its measurement by a few seconds: let it go first.
for _ in $(seq 1 60); do pgrep -f "pam_roundtrip_bench $N" > /dev/null || break; sleep 0.5; done
echo "== lockstep, $REPEATS x (3 iterations of $DURATION s at 0.1 ms) per setting (s per iteration)"
declare -A times
for r in $(seq 1 "$REPEATS"); do
  for sec in false true; do
    rm -rf "$WORK/run"
    "$ROOT/deploy/pamctl" run --run-dir "$WORK/run" --set rig=cost --set trial.iterations=3 \
      --set trial.duration="$DURATION" --set security.enabled=$sec > "$WORK/out" 2>&1 || { cat "$WORK/out"; exit 1; }
    t=$(grep -ho "done in [0-9.]* s" "$WORK/run/controller.log" | awk '{ print $3 }' | tr '\n' ' ')
    echo "security.enabled=$sec  run $r: $t"
    times[$sec]="${times[$sec]:-} $t"
  done
done
plain=$(echo "${times[false]}" | tr ' ' '\n' | grep . | median)
secure=$(echo "${times[true]}" | tr ' ' '\n' | grep . | median)
samples=$(awk -v d="$DURATION" 'BEGIN { print d / 0.0001 }')
echo
echo "== security / plain"
awk -v a="${rt[udp]}" -v b="${rt[udp-secure]}" 'BEGIN { printf "round trip (WaitSet)   %7.1f us -> %7.1f us   x %.2f\n", a, b, b / a }'
awk -v a="${rt[listener]}" -v b="${rt[listener-secure]}" 'BEGIN { printf "round trip (listener)  %7.1f us -> %7.1f us   x %.2f\n", a, b, b / a }'
awk -v a="$plain" -v b="$secure" -v n="$samples" 'BEGIN { printf "lockstep, per sample   %7.1f us -> %7.1f us   x %.2f  (%.0f -> %.0f samples/s; medians of iterations)\n", 1e6 * a / n, 1e6 * b / n, b / a, n / a, n / b }'
