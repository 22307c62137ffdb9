#!/usr/bin/env bash
# Distributed lockstep equals pam-sim, sample for sample, for every law and for the robust-learning
# variant (robust-1khz.yaml): the monitor's summary.csv and traces and the controller's summary are
# identical to pam-sim's.
TEST_DOMAIN=81
# Trials of 0.2 s (2,000 samples at 0.1 ms; the robust variant 200 at 1 ms), 3 iterations each: what is
# compared is every sample of every iteration, learned from the one before, which a longer trial only
# repeats (issue 25: 0.5 s before; the full 7 s trial is Distributed.full_trial's).
TEST_DURATION=0.2
source "$(dirname "$0")/lib.sh"
for law in blf unconstrained fixed-layer pd-ilc; do
  rm -rf "$RUN" "$WORK/sim"
  # A rig of its own per law: the participants of the previous law's run may linger in discovery
  # for their lease (3 s), and the controller waits for a telemetry reader before it starts.
  "$PAMCTL" run --run-dir "$RUN" "${COMMON[@]}" --set rig=${RIG}_${law//-/_} --set law.name=$law --set trial.iterations=3 > "$WORK/run.out" 2>&1 ||
    { cat "$WORK/run.out"; fail "$law: pamctl run failed"; }
  grep -h "refused\|did not go out whole\|went safe" "$RUN/controller.log" && fail "$law: a transfer or an iteration had to be retried in a run without faults"
  run_sim --set law.name=$law --iterations 3
  same_files "$WORK/sim/summary.csv" "$RUN/summary.csv"
  same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
  for k in 1 2 3; do same_files "$WORK/sim/iteration_$k.csv" "$RUN/iteration_$k.csv"; done
  pass "$law: 3 iterations, summary and traces identical to pam-sim"
done
# The robust variant: its work between iterations (Q filter, leakage) happens in the law's
# end_iteration, which pam-sim's runner and the controller both call, so the runs stay identical.
rm -rf "$RUN" "$WORK/sim"
ROBUST=(--config "$ROOT/deploy/experiments/robust-1khz.yaml" --set trial.iterations=3)
"$PAMCTL" run --run-dir "$RUN" "${ROBUST[@]}" "${COMMON[@]}" --set rig=${RIG}_robust > "$WORK/run.out" 2>&1 ||
  { cat "$WORK/run.out"; fail "robust: pamctl run failed"; }
run_sim "${ROBUST[@]}"
same_files "$WORK/sim/summary.csv" "$RUN/summary.csv"
same_files "$WORK/sim/summary.csv" "$RUN/controller_summary.csv"
for k in 1 2 3; do same_files "$WORK/sim/iteration_$k.csv" "$RUN/iteration_$k.csv"; done
pass "robust-1khz: 3 iterations, summary and traces identical to pam-sim"
