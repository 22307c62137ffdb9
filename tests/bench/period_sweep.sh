#!/usr/bin/env bash
# Period sweep: runs each law for N iterations (default 50) at each control period, with the
# product's valve limits (0-10 V) and with an ideal actuator (no limits, as in the paper), and
# prints a Markdown table. "stable" = all N iterations ran with the state inside the plant's
# limits, max|e1| (t >= 2 s) of the last iteration no more than twice that of the first, and
# rms(u) of the last iteration below 2.5 V (the physical |u| range: no chatter blow-up).
# Whether the constraint J < b_s holds is a separate question: see the J columns.
#   tests/bench/period_sweep.sh [build/services/sim/pam-sim] [iterations]
set -uo pipefail
SIM=${1:-build/services/sim/pam-sim}
N=${2:-50}
PERIODS=${PERIODS:-"0.0001 0.0002 0.0005 0.001 0.002 0.005 0.01"}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

configs=(
  "blf|law.safeguard.mode=off"
  "blf|law.safeguard.mode=cap law.safeguard.kappa=1"
  "blf|law.safeguard.mode=cap law.safeguard.kappa=0.1"
  "blf|law.safeguard.mode=normalize law.safeguard.kappa=0.1"
  "unconstrained|"
  "fixed-layer|"
  "pd-ilc|"
)
echo "| law | safeguard | valves | Ts [ms] | iterations run | J_1 | J_N | max abs e1 t>=2 s, 1 -> N | max abs u_N | rms u_N | clipped_N | verdict |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for valves in "0-10 V" "ideal"; do
  vset=()
  [ "$valves" = "ideal" ] && vset=(--set valves.v_min=-1e9 --set valves.v_max=1e9)
  for c in "${configs[@]}"; do
    law=${c%%|*}; extra=${c#*|}
    sg="-"; xset=()
    if [ -n "$extra" ]; then
      for kv in $extra; do xset+=(--set "$kv"); done
      sg=$(echo "$extra" | sed 's/law.safeguard.mode=//; s/ law.safeguard.kappa=/ kappa=/')
    fi
    for p in $PERIODS; do
      dir="$OUT/run"
      rm -rf "$dir"
      "$SIM" --law "$law" --period "$p" --iterations "$N" --no-traces --quiet --out "$dir" \
        "${vset[@]}" "${xset[@]}" > /dev/null 2> "$OUT/err"
      rc=$?
      if [ ! -f "$dir/summary.csv" ]; then
        echo "| $law | $sg | $valves | $(awk -v p="$p" 'BEGIN{print p*1000}') | error rc=$rc | | | | | | | $(head -c 120 "$OUT/err") |"
        continue
      fi
      awk -F, -v law="$law" -v sg="$sg" -v valves="$valves" -v p="$p" -v n="$N" -v rc="$rc" '
        NR == 2 { j1 = $2; e1 = $6 }
        NR > 1 { last = $1; jn = $2; en = $6; un = $8; rn = $9; cn = $10 }
        END {
          ok = (rc == 0 && last == n && en <= 2 * e1 && rn < 2.5)
          verdict = ok ? "stable" : (rc == 3 ? "diverged" : "unstable")
          printf "| %s | %s | %s | %g | %d | %.3g | %.3g | %.3g -> %.3g | %.3g | %.3g | %d | %s |\n",
                 law, sg, valves, p * 1000, last, j1, jn, e1, en, un, rn, cn, verdict
        }' "$dir/summary.csv"
    done
  done
done
