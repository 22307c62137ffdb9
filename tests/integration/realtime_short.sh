#!/usr/bin/env bash
# The real-time loop, short (tests/bench/realtime_bench.sh is the long one): the command a user
# runs, pamctl run --config deploy/experiments/robust-1khz.yaml --set plant.clock=realtime, for 2
# iterations of 1 s at 1 ms. Checks what does not depend on how loaded the machine is: both
# iterations complete and commit; plant and controller say how they were scheduled (as root:
# SCHED_FIFO 80, memory locked, on the last CPU) and memory and monitor keep off that CPU; the
# plant's timing line and its final line are there, in their form, and agree (2,000 ticks, late
# and timed commands within the ticks, quantiles in order). Figures: the bench's.
TEST_DOMAIN=88
TEST_DURATION=1.0
source "$(dirname "$0")/lib.sh"
export PAMCTL_HANG_GDB=1  # a service killed as hung leaves its threads' backtraces in RUN/NAME.hang (printed by fail)
"$PAMCTL" run --run-dir "$RUN" --config "$ROOT/deploy/experiments/robust-1khz.yaml" "${COMMON[@]}" \
  --set plant.clock=realtime --set trial.iterations=2 > "$WORK/pamctl.txt" 2>&1 &
run_pid=$!
# While iteration 1 runs, as root: every thread of plant and controller at one SCHED_FIFO priority
# (services/common/realtime.hpp: a thread above another of its process spun for good on OpenSSL's
# lock held by it, and starved the loop's CPU).
threads_seen=""
if [ "$(id -u)" = 0 ]; then
  t=0
  until grep -q "iteration 1 started" "$RUN/plant.log" 2> /dev/null; do
    nap 0.05; t=$((t + 1)); [ $t -gt 600 ] && fail "iteration 1 did not start within 30 s"
  done
  for s in plant controller; do
    pid=$(pid_of $s)
    # (policy 1 = SCHED_FIFO; a thread at SCHED_OTHER, the stop watcher, takes no lock on the loop's path)
    prios=$(for task in /proc/"$pid"/task/*; do sed 's/.*) //' "$task/stat" | awk '$39 == 1 { print $39 "/" $38 }'; done | sort | uniq -c)
    n=$(echo "$prios" | awk '{ s += $1 } END { print s + 0 }')
    [ "$(echo "$prios" | wc -l)" = 1 ] && echo "$prios" | grep -q " 1/80$" && [ "$n" -ge 4 ] ||
      fail "pam-$s: its SCHED_FIFO threads are not all at 80 (count policy/priority): $(echo $prios)"
    threads_seen="$threads_seen $s $n"
  done
fi
wait $run_pid || { cat "$WORK/pamctl.txt"; fail "pamctl run"; }
[ "$(committed)" = 2 ] || fail "$(committed) iterations committed, expected 2"
for s in plant controller; do
  line=$(grep -h "pam-$s real time:" "$RUN/$s.log" | tail -n 1)
  [ -n "$line" ] || fail "pam-$s did not say how it is scheduled"
  if [ "$(id -u)" = 0 ]; then
    last=$(($(nproc) - 1))
    grep -q "SCHED_FIFO 80, memory locked, CPUs $last$" <<< "$line" || fail "pam-$s as root: $line"
  fi
done
if [ "$(nproc)" -gt 1 ]; then
  for s in memory monitor; do
    grep -q "pam-$s: on CPUs .*, off the real-time loop's last" "$RUN/$s.log" || fail "pam-$s did not keep off the loop's CPU"
  done
fi
stop=$(grep -h "stopped:" "$RUN/plant.log" | tail -n 1)
timing=$(grep -h "timing:" "$RUN/plant.log" | tail -n 1)
grep -Eq "stopped: [0-9]+ late of [0-9]+ ticks, [0-9]+ dropped commands, [0-9]+ safe events$" <<< "$stop" ||
  fail "the final line changed form: $stop"
ticks=$(echo "$stop" | sed -E 's/.* of ([0-9]+) ticks.*/\1/')
late=$(echo "$stop" | sed -E 's/.*stopped: ([0-9]+) late.*/\1/')
# 2 x 1 s at 1 ms; an iteration the watchdog cut short on a loaded machine is rerun (its ticks
# come on top): timing-dependent, so the bench, not this test, holds the "no trip" target.
[ "$ticks" -ge 2000 ] && [ "$ticks" -le 6000 ] || fail "$ticks ticks, expected 2,000 (2 x 1 s at 1 ms) plus reruns"
[ "$late" -le "$ticks" ] || fail "$late late of $ticks"
# The timing line: three parts of median, p99, p99.9, max; the commands timed at most the ticks.
for part in "command response" lateness "tick wake-up"; do
  q=$(echo "$timing" | sed -nE "s/.*$part median (-?[0-9]+) us, p99 (-?[0-9]+) us, p99.9 (-?[0-9]+) us, max (-?[0-9]+) us.*/\1 \2 \3 \4/p")
  [ -n "$q" ] || fail "no '$part' in the timing line: $timing"
  echo "$q" | awk '{ exit !($1 <= $2 && $2 <= $3 && $3 <= $4) }' || fail "$part quantiles out of order: $q"
done
timed=$(echo "$timing" | sed -E 's/.*\(([0-9]+) commands\).*/\1/')
[ "$timed" -gt 0 ] && [ "$timed" -le "$ticks" ] || fail "$timed commands timed for $ticks ticks"
pass "realtime 1 ms (SCHED_FIFO threads all at 80:${threads_seen:- not root}): $stop; $(echo "$timing" | sed -E 's/.*(command response median [0-9]+ us, p99 [0-9]+ us).*/\1/')"
