# The proposed law (22)-(28) with the robust-learning variant, at 1 kHz (EtherCAT / DAQ rate): an
# experiment to leave running for hundreds or thousands of repetitions.
#   build/services/sim/pam-sim --config deploy/experiments/robust-1khz.yaml --iterations 1000
#   deploy/pamctl run --config deploy/experiments/robust-1khz.yaml
# The paper's gains (lambda, mu, gamma1-5, b_s, the 49 fuzzy rules) are the built-in Section V values;
# only the discrete-time safeguard and the robust keys below differ. Why each is there and the figures
# of 1,000 iterations: common/math/ROBUST_LEARNING.md. Every key: pam-sim --print-config
trial:
  duration: 7.0
  period: 0.001        # 1 ms: the law as printed diverges here without the safeguard
  iterations: 1000
  seed: 1
law:
  name: blf
  safeguard:
    mode: cap          # per-sample learning loop gain G <= kappa (the high-gain barrier factor capped)
    kappa: 0.1         # G = 0.1: iteration 1 J = 0.037 (b_s/2 = 0.125), stable in the sample domain
    g1_max: 4.0
  robust:
    q_cutoff_hz: 10    # zero-phase Q filter of the learned profile between iterations. In discrete time the
                       # pointwise learning grows every frequency above ~48 Hz here (G = 0.09) by up to 5 %
                       # per iteration; Q removes them and keeps the 0.2 Hz motion and its harmonics
    leakage: 0.001     # sigma-modification: what was learned fades with a memory of ~1,000 iterations, so
                       # nothing can drift without bound (costs nothing measurable in J)
    dead_zone: 0       # not needed with Q (no effect on the figures); the key is there for noisy sensors
    learn_after: 0     # off: freezing the first samples leaves the joint open-loop there (worse, measured)
    projection: false  # off: makes no difference with these bounds (measured)
# With plant.clock realtime (--set plant.clock=realtime): how the loop's processes are scheduled.
# pam-plant and pam-controller run SCHED_FIFO 80 with their memory locked, on the last CPU (their main
# threads at 79, the plant's tick thread at 81); pam-memory and pam-monitor keep to the others
# (tests/README.md: Real time). Without root (or the systemd units' LimitRTPRIO / LimitMEMLOCK) each
# service says what it was refused and runs anyway. Measured on 2 CPUs (2026-12-21): plant and
# controller on one CPU hold 1 ms and 0.5 ms best (0.05-0.13 % and 0.96 % late, no safe event); the
# controller on CPU 0 (controller.realtime_cpus: 0, beside memory and monitor) doubles the late share
# there, and is what makes 0.2 ms run at all. With more CPUs, give the controller one of its own.
# 2026-12-25, the loop's readers best effort in real time (deploy/profiles/pam_loopback.xml), 15 iterations
# a row with the live page and a browser: 1 ms 0.152 % late, 0.5 ms 0.169 %, 0.2 ms 0.492 %, no safe event.
plant:
  realtime_priority: 80
  realtime_cpus: last
  lock_memory: true
controller:
  realtime_cpus: plant    # as plant.realtime_cpus (0 here: the first CPU)
  realtime_priority: -1   # as plant.realtime_priority
