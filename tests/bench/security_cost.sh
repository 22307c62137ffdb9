#!/usr/bin/env bash
# What DDS Security costs, measured in one run on this machine: the plant -> controller -> plant
# round trip (pam_roundtrip_bench, without and with the plant's and controller's identities) and
# lockstep throughput through the four services (pamctl run, security.enabled false and true,
# alternated so that both see the same machine), each as a ratio secure / plain.
# Then (issue 27, item 3) the same lockstep run under other governances, signed by the bench's CA:
# the protection of the whole RTPS message against per-topic (submessage) protection of the
# per-sample topics (plant/state, valve/command), each as a ratio to today's (pam-keys) governance.
#   tests/bench/security_cost.sh [round_trips=5000] [repeats=3] [iteration seconds=2]
#   PAM_BENCH_GOVERNANCES=0 skips the governance rows.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${PAM_BUILD_DIR:-$ROOT/build}
source "$ROOT/tests/bench/bench_lib.sh"
RT=$(bench_program "$BUILD" pam_roundtrip_bench) || exit 2
N=${1:-5000} REPEATS=${2:-3} DURATION=${3:-2}
WORK=$(mktemp -d /tmp/pam-security-cost.XXXXXX)
trap '"$ROOT/deploy/pamctl" down --run-dir "$WORK/run" > /dev/null 2>&1; rm -rf "$WORK"' EXIT
export PAM_KEYSTORE=$WORK/keys PAM_DDS_DOMAIN=63 PAM_BIN=$BUILD/services
"$ROOT/deploy/pamctl" keys init --quiet || exit 1
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

echo "== round trip, $N each (median us)"
declare -A rt
for mode in udp udp-secure listener listener-secure; do
  line=$("$RT" "$N" "$mode")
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

[ "${PAM_BENCH_GOVERNANCES:-1}" = 1 ] || exit 0
# A governance variant: a copy of the bench's keystore whose governance.xml has RTPS protection
# $2 and the metadata protection $3 on the per-sample topics, $4 on memory/* (data ENCRYPT, as
# today) and $5 on every other topic, signed by the CA's key (the copy has none beside it: pamctl
# keys init keeps it and says so).
# $6 (NONE unless given) is the data (payload) protection of every topic but memory/*.
variant() {  # NAME RTPS PER_SAMPLE MEMORY OTHERS [DATA]
  local d=$WORK/gov_$1
  rm -rf "$d" && cp -a "$WORK/keys" "$d" || exit 1
  python3 - "$d/governance.xml" "$2" "$3" "$4" "$5" "${6:-NONE}" <<'PY' || exit 1
import re, sys
path, rtps, sample, memory, others, data = sys.argv[1:]
s = open(path).read()
s = re.sub(r"<rtps_protection_kind>[A-Z_]*<", f"<rtps_protection_kind>{rtps}<", s)
rule = lambda expr, meta, data: f"""        <topic_rule>
          <topic_expression>{expr}</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>{meta}</metadata_protection_kind>
          <data_protection_kind>{data}</data_protection_kind>
        </topic_rule>
"""
rules = (rule("pam/*/plant/state", sample, data) + rule("pam/*/valve/command", sample, data)
         + rule("pam/*/memory/*", memory, "ENCRYPT") + rule("*", others, data))
a, b = s.index("        <topic_rule>"), s.index("      </topic_access_rules>")
open(path, "w").write(s[:a] + rules + s[b:])
PY
  openssl smime -sign -in "$d/governance.xml" -text -out "$d/governance.p7s" -signer "$d/ca/ca.pem" \
    -inkey "$WORK/keys.ca/ca.key" 2> "$WORK/sign.err" || { cat "$WORK/sign.err"; exit 1; }
}
declare -A gov=(
  [today]="$WORK/keys"
)
E=ENCRYPT_WITH_ORIGIN_AUTHENTICATION S=SIGN_WITH_ORIGIN_AUTHENTICATION
# The governance before payloads were signed (issue 27: Fast DDS 2.9.1 takes an unprotected RTPS message
# as plain whatever rtps_protection_kind says; only a protected payload is refused unprotected).
variant rtps-only "$E" NONE NONE NONE NONE && gov[rtps-only]=$WORK/gov_rtps-only
variant data-sign "$E" NONE NONE NONE SIGN && gov[data-sign]=$WORK/gov_data-sign
variant rtps-sign SIGN_WITH_ORIGIN_AUTHENTICATION NONE NONE NONE && gov[rtps-sign]=$WORK/gov_rtps-sign
variant proposed-table NONE "$S" "$E" "$E" && gov[proposed-table]=$WORK/gov_proposed-table
variant per-sample-sign-origin NONE "$S" "$E" NONE && gov[per-sample-sign-origin]=$WORK/gov_per-sample-sign-origin
variant per-sample-sign NONE SIGN "$E" NONE && gov[per-sample-sign]=$WORK/gov_per-sample-sign
variant no-message-protection NONE NONE NONE NONE && gov[no-message-protection]=$WORK/gov_no-message-protection
# Every payload encrypted, nothing else per message (Fast DDS 2.9.1 takes an unprotected RTPS message
# or submessage as plain anyway: the payload's protection is the one a forger meets).
variant data-only NONE NONE NONE NONE ENCRYPT && gov[data-only]=$WORK/gov_data-only
order=(today rtps-only data-sign rtps-sign proposed-table per-sample-sign-origin per-sample-sign no-message-protection data-only)
# PAM_BENCH_ORDER="today data-only": only those rows.
[ -n "${PAM_BENCH_ORDER:-}" ] && read -r -a order <<< "$PAM_BENCH_ORDER"
echo
echo "== lockstep under other governances, $REPEATS x (3 iterations of $DURATION s) each (s per iteration)"
declare -A gtimes
for r in $(seq 1 "$REPEATS"); do
  for g in "${order[@]}"; do
    rm -rf "$WORK/run"
    PAM_KEYSTORE=${gov[$g]} "$ROOT/deploy/pamctl" run --run-dir "$WORK/run" --set rig=cost --set trial.iterations=3 \
      --set trial.duration="$DURATION" > "$WORK/out" 2>&1 || { cat "$WORK/out"; exit 1; }
    t=$(grep -ho "done in [0-9.]* s" "$WORK/run/controller.log" | awk '{ print $3 }' | tr '\n' ' ')
    echo "$g  run $r: $t"
    gtimes[$g]="${gtimes[$g]:-} $t"
  done
done
echo
echo "== governance / today's (rtps ENCRYPT_WITH_ORIGIN_AUTHENTICATION, every payload ENCRYPT)"
base=$(echo "${gtimes[today]}" | tr ' ' '\n' | grep . | median)
for g in "${order[@]}"; do
  m=$(echo "${gtimes[$g]}" | tr ' ' '\n' | grep . | median)
  awk -v g="$g" -v m="$m" -v b="$base" -v p="$plain" -v n="$samples" \
    'BEGIN { printf "%-24s per sample %7.1f us   x %.2f of today, x %.2f of security off\n", g, 1e6 * m / n, m / b, m / p }'
done
