#!/usr/bin/env bash
# pam-report (through pamctl report) on real pam-sim output: the figures of the paper's laws side by
# side, a single law, a run without traces, and the errors on folders it cannot use.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${PAM_BUILD_DIR:-$ROOT/build}
SIM=$BUILD/services/sim/pam-sim
PAMCTL=$ROOT/deploy/pamctl
WORK=$(mktemp -d /tmp/pam-test-report.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
pass() { echo "PASS: $*"; }

# A PNG file: the signature, an IHDR of 900 x 600 pixels, and the IEND chunk at the end.
check_png() {
  local f=$1
  [ -s "$f" ] || fail "$f is missing or empty"
  [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$f: not a PNG signature"
  [ "$(head -c 16 "$f" | tail -c 4)" = IHDR ] || fail "$f: no IHDR chunk first"
  local size; size=$(od -An -tu1 -j16 -N8 "$f" | awk '{ printf "%dx%d", (($1 * 256 + $2) * 256 + $3) * 256 + $4, (($5 * 256 + $6) * 256 + $7) * 256 + $8 }')
  [ "$size" = 900x600 ] || fail "$f: $size pixels, expected 900x600"
  [ "$(tail -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 49454e44ae426082 ] || fail "$f: does not end with IEND (truncated)"
}

# 1. The three laws of the paper, 3 iterations of 2.5 s, into SIM/<law>/.
"$SIM" --law paper --iterations 3 --set trial.duration=2.5 --out "$WORK/sim" --quiet > /dev/null || fail "pam-sim failed"
"$PAMCTL" report "$WORK/sim" --out "$WORK/fig" > "$WORK/report.out" 2>&1 || { cat "$WORK/report.out"; fail "the report failed"; }
n=0
for law in blf unconstrained fixed-layer; do
  for f in angle velocity e1 e2 control s_phi J tracking; do check_png "$WORK/fig/$law-$f.png"; n=$((n + 1)); done
done
for f in angle e1 J tracking control; do check_png "$WORK/fig/compare-$f.png"; n=$((n + 1)); done
[ "$(ls "$WORK/fig"/*.png | wc -l)" -eq $n ] || fail "expected $n figures, found $(ls "$WORK/fig"/*.png | wc -l)"
# The index maps the paper's figures to the files.
for want in "blf-angle.png 2" "blf-velocity.png 3" "blf-e1.png 4" "blf-e2.png 5" "blf-control.png 6" \
            "blf-J.png 7" "unconstrained-J.png 8" "fixed-layer-angle.png 9" "fixed-layer-velocity.png 10" \
            "fixed-layer-J.png 11"; do
  set -- $want
  awk -v f="$1" -v k="$2" '$1 == f && $2 == k { found = 1 } END { exit !found }' "$WORK/fig/index.txt" \
    || fail "index.txt does not map paper Fig. $2 to $1"
done
grep -q "iteration 3" "$WORK/fig/index.txt" || fail "the traces plotted are not of the last iteration (3)"
pass "$n figures of the paper's three laws (Figs. 2-11 mapped in index.txt), valid 900x600 PNGs"

# 1b. A long run (more than 40 iterations: lines and automatic tics) against the robust variant, as
# common/math/PAPER.md "Long runs" draws them: the per-iteration figures and compare-control.
"$SIM" --iterations 45 --set trial.duration=0.2 --no-traces --out "$WORK/long/printed" --quiet > /dev/null || fail "pam-sim (printed) failed"
"$SIM" --iterations 45 --set trial.duration=0.2 --set law.robust.q_cutoff_hz=20 --no-traces --out "$WORK/long/robust" --quiet > /dev/null ||
  fail "pam-sim (robust) failed"
"$PAMCTL" report "$WORK/long/printed" --compare "$WORK/long/robust" --out "$WORK/longfig" > "$WORK/long.out" 2>&1 ||
  { cat "$WORK/long.out"; fail "the long-run report failed"; }
for f in printed-J printed-tracking robust-J robust-tracking compare-J compare-tracking compare-control; do check_png "$WORK/longfig/$f.png"; done
grep -q "compare-control.png .*rms u and max |u|" "$WORK/longfig/index.txt" || fail "index.txt does not list compare-control.png"
pass "a 45-iteration run against the robust variant: J, tracking and control per iteration"

# 2. One law, an earlier iteration, a changed b_s.
"$PAMCTL" report "$WORK/sim/blf" --iteration 2 --bs 0.5 --out "$WORK/one" > "$WORK/one.out" 2>&1 || { cat "$WORK/one.out"; fail "the one-law report failed"; }
[ "$(ls "$WORK/one"/*.png | wc -l)" -eq 8 ] || fail "one law: expected 8 figures"
for f in "$WORK/one"/*.png; do check_png "$f"; done
grep -q "iteration 2" "$WORK/one/index.txt" && grep -q "b_s = 0.5" "$WORK/one.out" || fail "--iteration 2 --bs 0.5 not applied"
pass "one law at iteration 2 with b_s = 0.5: 8 figures"

# 3. No traces: only the per-iteration figures, and it says so.
"$SIM" --iterations 2 --set trial.duration=2.5 --no-traces --out "$WORK/notrace" --quiet > /dev/null || fail "pam-sim --no-traces failed"
"$PAMCTL" report "$WORK/notrace" --out "$WORK/nt" > "$WORK/nt.out" 2>&1 || { cat "$WORK/nt.out"; fail "the report without traces failed"; }
[ "$(ls "$WORK/nt"/*.png | wc -l)" -eq 2 ] && check_png "$WORK/nt/notrace-J.png" && check_png "$WORK/nt/notrace-tracking.png" \
  || fail "without traces: expected the J and tracking figures only"
grep -q "has no traces" "$WORK/nt.out" || fail "without traces: no note that the time figures are skipped"
pass "a run without traces: the 2 per-iteration figures and a note"

# 4. Folders it cannot use: exit 2, a message naming the problem, and nothing written.
expect_error() {
  local want=$1; shift
  local out; out=$("$PAMCTL" report "$@" --out "$WORK/never" 2>&1)
  local rc=$?
  [ $rc -eq 2 ] || fail "report $*: exit $rc, expected 2 (output: $out)"
  grep -q -- "$want" <<< "$out" || fail "report $*: the message '$out' does not say '$want'"
  [ ! -e "$WORK/never" ] || fail "report $*: wrote $WORK/never despite the error"
}
mkdir -p "$WORK/empty" "$WORK/header_only" "$WORK/no_J" "$WORK/bad_trace"
head -n 1 "$WORK/sim/blf/summary.csv" > "$WORK/header_only/summary.csv"
cut -d, -f1,3- "$WORK/sim/blf/summary.csv" > "$WORK/no_J/summary.csv"
cp "$WORK/sim/blf/summary.csv" "$WORK/bad_trace/"
cut -d, -f1-5 "$WORK/sim/blf/iteration_3.csv" > "$WORK/bad_trace/iteration_3.csv"
expect_error "no such run folder" "$WORK/missing"
expect_error "no summary.csv in it or in a subfolder" "$WORK/empty"
expect_error "has no iterations" "$WORK/header_only"
expect_error "missing column(s) J " "$WORK/no_J"
expect_error "missing column(s) e1 e2 s s_phi u1 u2 u u_l u_r" "$WORK/bad_trace"
expect_error "no trace of iteration 9" "$WORK/sim/blf" --iteration 9
expect_error "no RUN_DIR given"
pass "missing, empty, header-only folders, missing columns and a missing iteration: exit 2 with the reason"
