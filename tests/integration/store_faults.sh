#!/usr/bin/env bash
# The store under faults, with the real services (issue 11): (1) one flipped byte in the latest
# iteration: the next run quarantines it, goes on from the last good one and ends with pam-sim's
# summary; pam-memory verify finds the damage before, and none after. (2) A full disk (the database
# on a 3 MB tmpfs, room for one iteration): the controller stops with exit 4, saying so, and is not
# restarted in a loop; the committed iteration stays intact. (Issue 26: restore refused for a
# superseded iteration; a newer release's encoding is exit 2, not damage.)
TEST_DOMAIN=73
TEST_DURATION=0.5
source "$(dirname "$0")/lib.sh"
DB=$WORK/memory.sqlite
"$PAMCTL" run --run-dir "$RUN" --database "$DB" "${COMMON[@]}" --set trial.iterations=3 > /dev/null 2>&1 || fail "the first run"
# Flip one byte in the middle of iteration 3's profile.
sqlite3 "$DB" "UPDATE iteration SET data = CAST(substr(data, 1, 100) AS BLOB) || x'5a' || CAST(substr(data, 102) AS BLOB) WHERE iteration = 3" ||
  fail "sqlite3 could not damage the database"
"$MEMORY" verify --database "$DB" > "$WORK/verify1.txt"; rc=$?
[ "$rc" = 1 ] && grep -q "DAMAGED store: iteration 3 of lineage 1 fails its checksum" "$WORK/verify1.txt" ||
  { cat "$WORK/verify1.txt"; fail "pam-memory verify did not report the damage (exit $rc)"; }
RUN2=$WORK/run2
"$PAMCTL" run --run-dir "$RUN2" --database "$DB" "${COMMON[@]}" --set trial.iterations=5 > /dev/null 2>&1 || fail "the second run"
grep -q "iteration 3 of lineage 1 fails its checksum.*quarantined" "$RUN2/memory.log" || fail "memory did not say it quarantined iteration 3"
grep -q "lineage 1: latest committed iteration 2" "$RUN2/controller.log" || fail "the controller did not go on from iteration 2"
# This run's folder holds iterations 3 to 5: they equal pam-sim's (3 learned again from 2's profile).
run_sim --iterations 5 --no-traces
{ head -n 1 "$WORK/sim/summary.csv"; tail -n 3 "$WORK/sim/summary.csv"; } > "$WORK/sim_3_5.csv"
same_files "$WORK/sim_3_5.csv" "$RUN2/controller_summary.csv"
"$MEMORY" verify --database "$DB" > "$WORK/verify2.txt" || { cat "$WORK/verify2.txt"; fail "damage left after the run"; }
"$MEMORY" list --database "$DB" > "$WORK/list.txt"
grep -q "quarantined: lineage 1 iteration 3" "$WORK/list.txt" || { cat "$WORK/list.txt"; fail "list does not show the quarantined iteration"; }
# Issue 26: the quarantined iteration 3 cannot be put back, since the lineage went on from 2 (restore
# says so, exit 1); a file with an iteration in an encoding of a newer release: pam-memory exits 2
# saying so, nothing quarantined, nothing changed.
"$MEMORY" restore --database "$DB" --lineage 1 --iteration 3 > "$WORK/restore.txt" 2>&1; rc=$?
[ "$rc" = 1 ] && grep -q "went on to iteration 5 after iteration 3 was quarantined" "$WORK/restore.txt" ||
  { cat "$WORK/restore.txt"; fail "pam-memory restore of a superseded iteration: exit $rc"; }
NEWER=$WORK/newer.sqlite
cp "$DB" "$NEWER"
sqlite3 "$NEWER" "UPDATE iteration SET encoding = 9 WHERE iteration = 5" || fail "sqlite3 could not change the encoding"
before=$(sqlite3 "$NEWER" "SELECT COUNT(*) FROM quarantine")
timeout 20 "$MEMORY" --run-dir "$WORK/newer" --database "$NEWER" "${COMMON[@]}" > "$WORK/newer.txt" 2>&1; rc=$?
[ "$rc" = 2 ] && grep -q "encoding 9, which this release does not know.*written by a newer release" "$WORK/newer.txt" ||
  { cat "$WORK/newer.txt"; fail "pam-memory on a newer release's file: exit $rc, expected 2 with the reason"; }
[ "$(sqlite3 "$NEWER" "SELECT COUNT(*) FROM quarantine")" = "$before" ] || fail "a newer encoding was quarantined"

# (2) A full disk.
FULL=$WORK/full
mkdir -p "$FULL"
if [ "$(id -u)" = 0 ]; then
  mount -t tmpfs -o size=3m tmpfs "$FULL" || fail "cannot mount a 3 MB tmpfs (root)"
  trap 'umount "$FULL" 2> /dev/null; cleanup' EXIT
else
  fail "the full-disk case needs root (a small tmpfs); the store's unit test covers it with a size limit"
fi
RUN3=$WORK/run3
start=$SECONDS
"$PAMCTL" run --run-dir "$RUN3" --database "$FULL/memory.sqlite" "${COMMON[@]}" --set trial.iterations=4 > "$WORK/run3.out" 2>&1; rc=$?
[ "$rc" = 4 ] || { cat "$WORK/run3.out"; fail "pamctl run on a full disk ended with $rc, expected 4"; }
grep -q "refused for good: store: the disk holding" "$RUN3/controller.log" || fail "the controller did not say the disk is full"
[ "$(cat "$RUN3/controller.restarts")" = 0 ] || fail "the controller was restarted $(cat "$RUN3/controller.restarts") times"
"$MEMORY" verify --database "$FULL/memory.sqlite" > "$WORK/verify3.txt" || { cat "$WORK/verify3.txt"; fail "the full store is damaged"; }
pass "a damaged iteration 3 quarantined, the run went on from 2 and equals pam-sim, restore refused; a newer encoding exit 2; a full disk: exit 4 after $((SECONDS - start)) s, $(tail -n 1 "$WORK/verify3.txt")"
