#!/usr/bin/env bash
# Spread of the Section V reproduction over seeds: the three paper laws, 15 iterations each, for
# seeds 1..S (default 10). Per law: min / median / max over seeds of J at iteration 1 and 15,
# of max|e1| (t >= 2 s) at iteration 15, and how many iterations (of all seeds) had J >= b_s.
#   tests/bench/seed_spread.sh [build/services/sim/pam-sim] [seeds] [iterations]
set -uo pipefail
SIM=${1:-build/services/sim/pam-sim}
S=${2:-10}
N=${3:-15}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
for seed in $(seq 1 "$S"); do
  "$SIM" --law paper --seed "$seed" --iterations "$N" --no-traces --quiet --out "$OUT/$seed" > /dev/null 2>&1
done
stats() { sort -g | awk '{v[NR]=$1} END{printf "%.3g / %.3g / %.3g", v[1], (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2), v[NR]}'; }
echo "| law | J_1 min / median / max | J_$N min / median / max | max abs e1 t>=2 s at $N, min / median / max | iterations with J >= b_s |"
echo "|---|---|---|---|---|"
for law in blf unconstrained fixed-layer; do
  j1=$(for s in $(seq 1 "$S"); do awk -F, 'NR==2{print $2}' "$OUT/$s/$law/summary.csv"; done | stats)
  jn=$(for s in $(seq 1 "$S"); do awk -F, -v n="$N" 'NR==n+1{print $2}' "$OUT/$s/$law/summary.csv"; done | stats)
  en=$(for s in $(seq 1 "$S"); do awk -F, -v n="$N" 'NR==n+1{print $6}' "$OUT/$s/$law/summary.csv"; done | stats)
  viol=$(cat "$OUT"/*/"$law"/summary.csv | awk -F, '$1 != "iteration" && $3 == 0 {c++} END{print c+0}')
  echo "| $law | $j1 | $jn | $en | $viol of $((S * N)) |"
done
